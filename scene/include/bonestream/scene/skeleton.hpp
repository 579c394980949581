// A skeleton as SB bone data (boneID, name, parent, rest transform fields, rotationOrder)
// plus the motion that animates it, and forward kinematics. DESIGN.md §3.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "bonestream/codec/bba_values.hpp"
#include "bonestream/codec/status.hpp"
#include "bonestream/scene/transform.hpp"

namespace bonestream::scene {

// BVH channel kinds, kept so that a decoded stream can be written back as the same BVH.
enum class BvhChannel : uint8_t { kXposition = 0, kYposition, kZposition, kXrotation, kYrotation, kZrotation };

// The IK fields of an SBBone (DESIGN.md §3 "IK", scene/include/bonestream/scene/ik_job.hpp).
// Rotation limits bound the bone's rotation relative to its rest registration (the value a
// BBA stream carries), decomposed into Euler angles of its rotationOrder: `rotation[0]`
// (ikYawLimit) every angle about X, `rotation[1]` (ikPitchLimit) about Y, `rotation[2]`
// (ikRollLimit) about Z. Translation limits bound the translation delta along X, Y, Z
// (ikTxLimit, ikTyLimit, ikTzLimit). An absent limit (`has_*` false: the SBBone list is
// empty) leaves a rotation axis free and a translation axis fixed (IK does not translate it).
struct IkFields {
  int chain_position = 0;                    // ikChainPosition: 0 none, 1 root, 2 end, 3 middle
  std::array<bool, 3> has_rotation{};        // yaw (X), pitch (Y), roll (Z) limit present
  std::array<glm::dvec2, 3> rotation{};      // min, max (rad)
  std::array<bool, 3> has_translation{};     // tx, ty, tz limit present
  std::array<glm::dvec2, 3> translation{};   // min, max (model units)

  bool operator==(const IkFields&) const = default;
};

struct Bone {
  int id = 0;                 // SBBone.boneID, 0..1023, unique in the skeleton
  std::string name;
  int parent = -1;            // index into Skeleton::bones, -1 for a root; parents come first
  TransformFields rest;       // initial registration (BVH: translation = OFFSET)
  int rotation_order = 0;     // 0..23, see rotation.hpp
  bool end_site = false;      // a BVH End Site (never animated)
  std::vector<BvhChannel> channels;  // BVH channel layout, in file order (may be empty)
  codec::BoneMask animated = 0;      // components the source animates (the encoder's mask)
  IkFields ik;                       // SBBone ikChainPosition and limits
};

struct Skeleton {
  std::vector<Bone> bones;

  // Index of the bone with this boneID, or -1.
  int IndexOfId(int id) const;
  int IndexOfName(const std::string& name) const;
  // Checks parents-before-children, unique IDs in 0..1023, orders in 0..23.
  Status Validate() const;
  // The largest extent of the bounding box of the rest-pose joint positions (model units):
  // the "height" that error percentages refer to.
  double Height() const;
};

// One pose: the 16 animated values of every bone (Skeleton::bones order), relative to the
// rest registration as a BBA stream carries them (codec/bba_values.hpp). All zero = rest.
using Pose = std::vector<codec::BoneValues>;

struct Motion {
  double frame_time = 1.0 / 30.0;  // seconds per frame
  std::vector<Pose> frames;
  double fps() const { return frame_time > 0 ? 1.0 / frame_time : 0.0; }
};

// The local transform fields of bone `b` in pose `values`:
// translation = rest + d, rotation = rest * Euler(d_rot, order), scale = rest + d,
// scaleOrientation = rest * AxisAngle(d_so) (d_so = axis x y z, angle; a zero axis or a zero
// angle is the identity), center = rest + d.
TransformFields AnimatedFields(const Bone& b, const codec::BoneValues& values);
// World matrices of every bone (world = parent world * local).
std::vector<glm::dmat4> WorldTransforms(const Skeleton& s, const Pose& pose);
// World position of every joint (the origin of each bone's frame, i.e. world * (0,0,0,1)).
std::vector<glm::dvec3> JointPositions(const Skeleton& s, const Pose& pose);
// A pose with every value zero (the rest registration).
Pose RestPose(const Skeleton& s);

}  // namespace bonestream::scene
