#include "bonestream/scene/armature_bake.hpp"

#include <cmath>

#include "bonestream/codec/bba_values.hpp"
#include "bonestream/scene/rotation.hpp"

namespace bonestream::scene {
namespace {

void ScaleDeltas(codec::BoneValues* v, double s) {
  for (int k : {codec::kTx, codec::kTy, codec::kTz, codec::kCx, codec::kCy, codec::kCz}) (*v)[static_cast<size_t>(k)] *= s;
}

void RotateTranslationDelta(codec::BoneValues* v, const glm::dquat& r) {
  const glm::dvec3 d = r * glm::dvec3((*v)[codec::kTx], (*v)[codec::kTy], (*v)[codec::kTz]);
  (*v)[codec::kTx] = d.x, (*v)[codec::kTy] = d.y, (*v)[codec::kTz] = d.z;
}

bool Uniform(const glm::dvec3& v) { return std::fabs(v.x - v.y) <= 1e-12 * std::fabs(v.x) && std::fabs(v.x - v.z) <= 1e-12 * std::fabs(v.x); }

// A bone's own rest scale that can move into its children's offsets: uniform, not 1, no
// center to go with it. Decided from the rest skeleton alone, so that the encoder (which
// knows the tracks) and sb_pose (which only has the model) bake alike. An animated scale
// s + d becomes 1 + d / s on the bone (s I commutes with every rotation, so any d is exact).
bool BakeableScale(const scene::Bone& b) {
  return b.rest.scale.x != 1.0 && b.rest.scale.x != 0.0 && Uniform(b.rest.scale) && glm::length(b.rest.center) == 0.0;
}

void ScaleOwnScaleDeltas(codec::BoneValues* v, double s) {
  for (int k : {codec::kSx, codec::kSy, codec::kSz}) (*v)[static_cast<size_t>(k)] *= s;
}

// factor[i]: the product of the bakeable scales of bone i's ancestors (what its offset and
// translation deltas are multiplied by).
std::vector<double> OffsetFactors(const scene::Skeleton& s) {
  std::vector<double> f(s.bones.size(), 1.0), own(s.bones.size(), 1.0);
  for (size_t i = 0; i < s.bones.size(); ++i) {
    const scene::Bone& b = s.bones[i];
    own[i] = BakeableScale(b) ? b.rest.scale.x : 1.0;
    if (b.parent >= 0 && b.parent < static_cast<int>(i)) f[i] = f[static_cast<size_t>(b.parent)] * own[static_cast<size_t>(b.parent)];
  }
  return f;
}

}  // namespace

ArmatureTransform ArmatureOf(const scene::SBSkinnedModel& m, std::vector<std::string>* warnings) {
  ArmatureTransform a;
  a.translation = m.translation;
  a.rotation = glm::normalize(scene::AxisAngleToQuat(m.rotation));
  const glm::dvec3 s = m.scale;
  a.scale = (s.x + s.y + s.z) / 3.0;
  if (warnings && (std::fabs(s.x - s.y) > 1e-9 * std::fabs(a.scale) || std::fabs(s.x - s.z) > 1e-9 * std::fabs(a.scale)))
    warnings->push_back("the model's transform has a non-uniform scale; its mean " + std::to_string(a.scale) + " is baked into the skeleton");
  if (warnings && glm::length(m.center) > 0) warnings->push_back("the model's transform center is not baked into the skeleton");
  a.identity = glm::length(a.translation) == 0.0 && std::fabs(a.rotation.w) >= 1.0 - 1e-15 && a.scale == 1.0;
  return a;
}

void BakeArmature(const ArmatureTransform& a, scene::Skeleton* skeleton, scene::Motion* motion) {
  // 1. uniform rest scales of bones (a scaled armature bone): into the descendants' offsets
  const std::vector<double> factor = OffsetFactors(*skeleton);
  for (size_t i = 0; i < skeleton->bones.size(); ++i) {
    scene::Bone& b = skeleton->bones[i];
    b.rest.translation *= factor[i];
    b.rest.center *= factor[i];
    const double own = BakeableScale(b) ? b.rest.scale.x : 1.0;
    if (motion)
      for (scene::Pose& pose : motion->frames)
        if (i < pose.size()) {
          ScaleDeltas(&pose[i], factor[i]);
          ScaleOwnScaleDeltas(&pose[i], 1.0 / own);
        }
  }
  for (scene::Bone& b : skeleton->bones)
    if (BakeableScale(b)) b.rest.scale = glm::dvec3(1.0);
  // 2. the model's own transform, above every root
  if (a.identity) return;
  for (scene::Bone& b : skeleton->bones) {
    b.rest.translation *= a.scale;
    b.rest.center *= a.scale;
    if (b.parent < 0) {
      // a rotated translation delta may move along any axis
      constexpr codec::BoneMask kTranslation = (1u << codec::kTx) | (1u << codec::kTy) | (1u << codec::kTz);
      if (b.animated & kTranslation) b.animated = static_cast<codec::BoneMask>(b.animated | kTranslation);
      b.rest.translation = a.translation + a.rotation * b.rest.translation;
      b.rest.rotation = a.rotation * b.rest.rotation;
      b.rest.center = a.rotation * b.rest.center;
    }
  }
  if (!motion) return;
  for (scene::Pose& pose : motion->frames) {
    for (size_t i = 0; i < pose.size() && i < skeleton->bones.size(); ++i) {
      ScaleDeltas(&pose[i], a.scale);
      if (skeleton->bones[i].parent < 0) RotateTranslationDelta(&pose[i], a.rotation);
    }
  }
}

scene::Pose UnbakePose(const ArmatureTransform& a, const scene::Skeleton& unbaked, scene::Pose pose) {
  const std::vector<double> factor = OffsetFactors(unbaked);
  for (size_t i = 0; i < pose.size() && i < unbaked.bones.size(); ++i) {
    if (!a.identity) {
      if (unbaked.bones[i].parent < 0) RotateTranslationDelta(&pose[i], glm::inverse(a.rotation));
      ScaleDeltas(&pose[i], 1.0 / a.scale);
    }
    ScaleDeltas(&pose[i], 1.0 / factor[i]);
    if (BakeableScale(unbaked.bones[i])) ScaleOwnScaleDeltas(&pose[i], unbaked.bones[i].rest.scale.x);
  }
  return pose;
}

}  // namespace bonestream::scene
