#include "bonestream/scene/sb_nodes.hpp"

#include <algorithm>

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

IkFields IkFieldsOf(const SBBone& b) {
  IkFields ik;
  ik.chain_position = b.ik_chain_position;
  const std::vector<double>* rot[3] = {&b.ik_yaw_limit, &b.ik_pitch_limit, &b.ik_roll_limit};
  const std::vector<double>* tr[3] = {&b.ik_tx_limit, &b.ik_ty_limit, &b.ik_tz_limit};
  for (int k = 0; k < 3; ++k) {
    if (rot[k]->size() >= 2) {
      ik.has_rotation[k] = true;
      ik.rotation[k] = {std::min((*rot[k])[0], (*rot[k])[1]), std::max((*rot[k])[0], (*rot[k])[1])};
    }
    if (tr[k]->size() >= 2) {
      ik.has_translation[k] = true;
      ik.translation[k] = {std::min((*tr[k])[0], (*tr[k])[1]), std::max((*tr[k])[0], (*tr[k])[1])};
    }
  }
  return ik;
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
    out.ik = IkFieldsOf(b);
    s.bones.push_back(std::move(out));
  }
  return s;
}

}  // namespace bonestream::scene
