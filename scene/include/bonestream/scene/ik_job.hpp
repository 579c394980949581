// Inverse kinematics of one SBBone chain (DESIGN.md §3 "IK", conformance/SPEC.md §6.8), in
// the pattern of ozz-animation's jobs: fill the plain struct, call Validate(), then Run().
//
// Chain. `chain` lists skeleton bone indices from the chain root (ikChainPosition 1) through
// the middle bones (3) to the end effector (2); each bone is the parent of the next. The
// *bones* of the chain, in the sense of "a two-bone chain", are its rotating joints: every
// entry but the last (the end effector's own rotation does not move its position). So a
// two-bone chain is root, one middle, end (shoulder, elbow, wrist).
//
// Inputs:
//  * skeleton: rest fields, rotationOrder and the IK limits (Bone::ik) of every bone.
//  * local: the quaternion local pose (TransformFields per bone, Skeleton::bones order) that
//    the solver starts from; bones outside the chain are read only (they give the world frame
//    of the chain root's parent).
//  * target: the desired world position (the skeleton's world frame, i.e. before the
//    SBSkinnedModel transform) of the end effector's origin, world_end * (0, 0, 0, 1).
//  * models: optional anatomical joint models (joint_limits.hpp) on top of the SBBone limits.
// Degrees of freedom: the rotation of the root and of every middle bone (relative to rest,
// as Euler angles of its rotationOrder); the translation delta of a middle or end bone along
// an axis whose ikT*Limit is present (an absent translation limit fixes that axis; the root
// is never translated). Every SBBone limit (yaw/pitch/roll about X/Y/Z: every Euler angle
// about that axis within [min, max]; ikT*Limit: the translation delta) and every joint model
// holds in the output, whatever the start pose (the start is projected onto the limits).
// Method (deterministic: no randomness, fixed iteration order):
//  1. a two-bone chain without translation freedom: the analytic solution (law of cosines at
//     the middle joint in the current bend plane, then a shortest-arc swing of the root);
//     accepted when it satisfies every limit;
//  2. otherwise (or when 1 violates a limit): damped least squares (Levenberg-Marquardt on the
//     Euler angles and translations, central-difference Jacobian, box limits by an active set,
//     joint models by projection), starting from 1's clamped result or from the input;
//  3. when 2 ends away from the target: cyclic coordinate descent sweeps, then 2 again; the
//     best pose found is kept.
// An unreachable target (out of reach or behind a limit) gives the pose of least distance
// that the method finds: the chain stretched toward the target within its limits.
// Outputs: `local` rewritten for the chain bones (rotation; translation on free axes), and
// `result`.
#pragma once

#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "bonestream/codec/status.hpp"
#include "bonestream/scene/joint_limits.hpp"
#include "bonestream/scene/skeleton.hpp"
#include "bonestream/scene/transform.hpp"

namespace bonestream::scene {

enum class IkMethod { kNone, kTwoBone, kDampedLeastSquares, kCcd };

struct IkResult {
  double distance = 0;      // |end effector - target| after solving (model units)
  double chain_length = 0;  // sum of the chain's segment lengths in the start pose
  bool reached = false;     // distance <= tolerance * chain_length
  IkMethod method = IkMethod::kNone;  // the method that produced the output pose
  int iterations = 0;       // damped-least-squares iterations + CCD sweeps
};

struct IkJob {
  const Skeleton* skeleton = nullptr;
  std::vector<int> chain;                       // root .. end (>= 2 entries)
  std::vector<TransformFields>* local = nullptr;  // in/out, one per skeleton bone
  glm::dvec3 target{0.0};
  const JointModels* models = nullptr;          // optional
  double tolerance = 1e-6;                      // fraction of the chain length
  int max_iterations = 200;
  IkResult* result = nullptr;                   // optional

  // Checks pointers, sizes, the chain's parent links and ikChainPosition codes (1, 3..., 2),
  // finite target, valid joint models.
  Status Validate() const;
  // Validate(), then solve.
  Status Run() const;
};

struct IkChain {
  std::vector<int> bones;  // root .. end
};

// Every chain of the skeleton: for each end effector (2), its ancestors through middle bones
// (3) up to a root (1). Error (naming the bone) for an end whose chain meets a bone that is
// not 3 before a 1, for a root or middle bone no end uses, and for a bone in two chains.
// Chains come in increasing root index (a chain inside another's subtree after it).
Result<std::vector<IkChain>> FindIkChains(const Skeleton& skeleton);
// The lenient form the poser uses: malformed chains are left out (posed by forward
// kinematics) and each problem is appended to `skipped` as a message.
std::vector<IkChain> FindIkChains(const Skeleton& skeleton, std::vector<std::string>* skipped);

// Encoder side of SPEC.md §6.8: rewrites every chain end's translation values, in every
// frame of `motion`, as its world position in that frame's forward kinematics (the stream then
// drives the end by position; mark the end's translation as animated in the encoder's mask).
void WriteIkTargets(const Skeleton& skeleton, const std::vector<IkChain>& chains, Motion* motion);

// World matrices from a local pose (world = parent world * ComposeTransform(local)).
std::vector<glm::dmat4> WorldFromLocal(const Skeleton& skeleton, const std::vector<TransformFields>& local);
// The local fields of every bone in a delta pose (AnimatedFields of each bone).
std::vector<TransformFields> LocalFromPose(const Skeleton& skeleton, const Pose& pose);
// The BBA values (rotation relative to rest in the bone's rotationOrder, translation delta)
// that give local fields `t` for bone `b` (scale, scaleOrientation and center deltas are
// taken from `base`). The angles are unwrapped to the multiple of 2 pi nearest `base`'s.
codec::BoneValues PoseValuesOf(const Bone& b, const TransformFields& t, const codec::BoneValues& base);

}  // namespace bonestream::scene
