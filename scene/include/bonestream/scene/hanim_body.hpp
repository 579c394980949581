// The default H-Anim 1.1 humanoid that MPEG-4 BAPs animate, and the BAP -> joint/axis
// mapping: BAP frames become a scene::Skeleton + scene::Motion (and back), so that .bap
// files can be drawn, transcoded into BBA streams or written as BVH.
//
// Frame: metres, +Y up, the humanoid faces +Z, +X is its left (H-Anim). The rest pose
// stands with the arms hanging at the sides; every joint frame is aligned with the world
// in the rest pose, so a BAP rotates about the world axis its axis code names (fact sheet
// §13: 1e-5 rad; ±1/±2/±3 = ±X/±Y/±Z). Decisions (codec/README.md "FBA / BAP"):
//  * The rotation BAPs of one joint compose in increasing BAP number, each about the axis
//    of the frame the previous ones rotated (a rotating Euler order whose first axes are
//    the BAP axes, completed with the missing axes in X, Y, Z order).
//  * BAPs 181..183 translate HumanoidRoot along Y, X, Z by value / 1000 model units.
//  * A BAP a frame does not set keeps the value of the previous frame (0 before the first).
//  * Extension BAPs (187..296) have no joint and are not applied.
#pragma once

#include <array>
#include <span>
#include <string_view>

#include <glm/glm.hpp>

#include "bonestream/codec/bap_frame.hpp"
#include "bonestream/codec/status.hpp"
#include "bonestream/scene/skeleton.hpp"

namespace bonestream::scene {

struct HanimJointDef {
  std::string_view name;    // H-Anim joint name ("l_elbow")
  std::string_view parent;  // "" for HumanoidRoot
  glm::dvec3 center;        // default joint centre in metres (world, rest pose)
};

// The 87 joints that BAPs 1..186 name, parents first (HumanoidRoot, sacroiliac, legs,
// spine vl5 .. vc1, skullbase, clavicles, arms, hands with 5 fingers of 4 / 3 joints).
std::span<const HanimJointDef> DefaultHanimJoints();

struct BapSlot {
  int bone = -1;       // index in HanimBody::skeleton.bones; -1: not applied
  int component = -1;  // codec::BoneComponent (kRa/kRb/kRc or kTx/kTy/kTz)
  double scale = 0;    // model value = scale * BAP value (sign of the axis included)
};

struct HanimBody {
  Skeleton skeleton;                               // one bone per joint, IDs 0..94
  std::array<BapSlot, codec::kNumBaps + 1> slots;  // index = BAP number (0 unused)
  double height() const { return skeleton.Height(); }
};

// The default body, its joint centres multiplied by `scale` (1 = metres). Translation
// BAPs are value / 1000 model units whatever the scale.
HanimBody MakeDefaultHanimBody(double scale = 1.0);

// The pose of one frame given the previous pose (BAPs the frame does not set keep their
// value from `previous`; pass RestPose for the first frame).
Pose BapFrameToPose(const HanimBody& body, const codec::BapFrame& frame, const Pose& previous);
// A motion with one pose per frame number 0..last (numbers missing in the sequence repeat
// the previous pose), frame_time = 1 / fps.
Motion BapSequenceToMotion(const HanimBody& body, const codec::BapSequence& sequence);
// The BAP values (1..186, every BAP of the body set) that reproduce `pose`'s rotations and
// root translation; angles are rounded to 1e-5 rad. Components outside the BAP slots
// (scale, center, non-root translation) are ignored.
codec::BapFrame PoseToBapFrame(const HanimBody& body, const Pose& pose, int number);

// The world rotation of every joint in `pose` (quaternions), for comparisons.
std::vector<glm::dquat> WorldRotations(const Skeleton& skeleton, const Pose& pose);

}  // namespace bonestream::scene
