// Skeleton queries, validation and forward kinematics (DESIGN.md §3).
#include "bonestream/scene/skeleton.hpp"

#include <algorithm>
#include <limits>
#include <unordered_set>

#include "bonestream/scene/rotation.hpp"

namespace bonestream::scene {

int Skeleton::IndexOfId(int id) const {
  for (size_t i = 0; i < bones.size(); ++i) {
    if (bones[i].id == id) return static_cast<int>(i);
  }
  return -1;
}

int Skeleton::IndexOfName(const std::string& name) const {
  for (size_t i = 0; i < bones.size(); ++i) {
    if (bones[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

Status Skeleton::Validate() const {
  if (bones.size() > static_cast<size_t>(codec::kMaxIdCount)) {
    return MakeError(ErrorCode::kLimit, "skeleton: " + std::to_string(bones.size()) + " bones, expected at most " +
                                            std::to_string(codec::kMaxIdCount));
  }
  std::unordered_set<int> ids;
  for (size_t i = 0; i < bones.size(); ++i) {
    const Bone& b = bones[i];
    const std::string where = "skeleton: bone " + std::to_string(i) + " \"" + b.name + "\": ";
    if (b.parent < -1 || b.parent >= static_cast<int>(i)) {
      return MakeError(ErrorCode::kInvalidArgument, where + "parent index " + std::to_string(b.parent) +
                                                        ", expected -1 or an index below " + std::to_string(i) +
                                                        " (parents come before children)");
    }
    if (b.id < 0 || b.id > codec::kMaxBoneId) {
      return MakeError(ErrorCode::kOutOfRange,
                       where + "boneID " + std::to_string(b.id) + ", expected 0.." + std::to_string(codec::kMaxBoneId));
    }
    if (!ids.insert(b.id).second) {
      return MakeError(ErrorCode::kInvalidArgument, where + "boneID " + std::to_string(b.id) + " is used twice");
    }
    if (b.rotation_order < 0 || b.rotation_order >= kRotationOrderCount) {
      return MakeError(ErrorCode::kOutOfRange,
                       where + "rotationOrder " + std::to_string(b.rotation_order) + ", expected 0..23");
    }
  }
  return Status::Ok();
}

double Skeleton::Height() const {
  if (bones.empty()) return 0.0;
  const std::vector<glm::dvec3> p = JointPositions(*this, RestPose(*this));
  glm::dvec3 lo(std::numeric_limits<double>::infinity());
  glm::dvec3 hi(-std::numeric_limits<double>::infinity());
  for (const glm::dvec3& v : p) {
    lo = glm::min(lo, v);
    hi = glm::max(hi, v);
  }
  const glm::dvec3 ext = hi - lo;
  return std::max({ext.x, ext.y, ext.z});
}

TransformFields AnimatedFields(const Bone& b, const codec::BoneValues& v) {
  using namespace codec;
  TransformFields t = b.rest;
  t.translation += glm::dvec3(v[kTx], v[kTy], v[kTz]);
  if (v[kRa] != 0.0 || v[kRb] != 0.0 || v[kRc] != 0.0) {
    t.rotation = b.rest.rotation * EulerToQuat(glm::dvec3(v[kRa], v[kRb], v[kRc]), b.rotation_order);
  }
  t.scale += glm::dvec3(v[kSx], v[kSy], v[kSz]);
  // scaleOrientation = rest * AxisAngle(d); a zero axis or a zero angle is the identity.
  if (v[kSoAngle] != 0.0 && (v[kSoX] != 0.0 || v[kSoY] != 0.0 || v[kSoZ] != 0.0)) {
    t.scale_orientation = b.rest.scale_orientation * AxisAngleToQuat(glm::dvec4(v[kSoX], v[kSoY], v[kSoZ], v[kSoAngle]));
  }
  t.center += glm::dvec3(v[kCx], v[kCy], v[kCz]);
  return t;
}

std::vector<glm::dmat4> WorldTransforms(const Skeleton& s, const Pose& pose) {
  static const codec::BoneValues kZero{};
  std::vector<glm::dmat4> world(s.bones.size(), glm::dmat4(1.0));
  for (size_t i = 0; i < s.bones.size(); ++i) {
    const Bone& b = s.bones[i];
    const codec::BoneValues& v = i < pose.size() ? pose[i] : kZero;
    const glm::dmat4 local = ComposeTransform(AnimatedFields(b, v));
    // A parent that does not come first (an invalid skeleton) is treated as a root.
    if (b.parent >= 0 && b.parent < static_cast<int>(i)) {
      world[i] = world[static_cast<size_t>(b.parent)] * local;
    } else {
      world[i] = local;
    }
  }
  return world;
}

std::vector<glm::dvec3> JointPositions(const Skeleton& s, const Pose& pose) {
  const std::vector<glm::dmat4> world = WorldTransforms(s, pose);
  std::vector<glm::dvec3> p(world.size());
  for (size_t i = 0; i < world.size(); ++i) p[i] = glm::dvec3(world[i][3]);
  return p;
}

Pose RestPose(const Skeleton& s) { return Pose(s.bones.size(), codec::BoneValues{}); }

}  // namespace bonestream::scene
