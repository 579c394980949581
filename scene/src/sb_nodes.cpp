#include "bonestream/scene/sb_nodes.hpp"

#include "bonestream/scene/rotation.hpp"

namespace bonestream::scene {

int SBSkinnedModel::BoneIndexOfId(int32_t bone_id) const {
  for (size_t i = 0; i < bones.size(); ++i) {
    if (bones[i].bone_id == bone_id) return static_cast<int>(i);
  }
  return -1;
}

int SBSkinnedModel::MuscleIndexOfId(int32_t muscle_id) const {
  for (size_t i = 0; i < muscles.size(); ++i) {
    if (muscles[i].muscle_id == muscle_id) return static_cast<int>(i);
  }
  return -1;
}

TransformFields BoneTransformFields(const SBBone& b) {
  TransformFields t;
  t.translation = b.translation;
  t.center = b.center;
  t.rotation = AxisAngleToQuat(b.rotation);
  t.scale = b.scale;
  t.scale_orientation = AxisAngleToQuat(b.scale_orientation);
  return t;
}

TransformFields SiteTransformFields(const SBSite& s) {
  TransformFields t;
  t.translation = s.translation;
  t.center = s.center;
  t.rotation = AxisAngleToQuat(s.rotation);
  t.scale = s.scale;
  t.scale_orientation = AxisAngleToQuat(s.scale_orientation);
  return t;
}

TransformFields ModelTransformFields(const SBSkinnedModel& m) {
  TransformFields t;
  t.translation = m.translation;
  t.center = m.center;
  t.rotation = AxisAngleToQuat(m.rotation);
  t.scale = m.scale;
  t.scale_orientation = AxisAngleToQuat(m.scale_orientation);
  return t;
}

Skeleton SkeletonOf(const SBSkinnedModel& model) {
  Skeleton s;
  s.bones.reserve(model.bones.size());
  for (const SBBone& b : model.bones) {
    Bone out;
    out.id = b.bone_id;
    out.name = b.name;
    out.parent = b.parent;
    out.rest = BoneTransformFields(b);
    out.rotation_order = b.rotation_order;
    s.bones.push_back(std::move(out));
  }
  return s;
}

}  // namespace bonestream::scene
