// The animated values of one BBA frame: per bone, 16 components relative to the bone's
// initial registration; per muscle, control points / weights / knots relative to the
// model's curve. DESIGN.md §4; the syntax is conformance/SPEC.md §5.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace bonestream::codec {

inline constexpr int kMaxBoneId = 1023;
inline constexpr int kMaxMuscleId = 1023;
inline constexpr int kMaxIdCount = 1024;
inline constexpr int kMaxCurveCount = 63;  // control points / knots of one muscle in a frame

// Component index within a bone's 16 values, in mask order.
enum BoneComponent : int {
  kTx = 0, kTy, kTz,              // translation delta (model units), added to the rest value
  kRa, kRb, kRc,                  // rotation: 3 Euler angles (rad) in the bone's rotationOrder,
                                  // composed after the rest rotation: R = R_rest * R_euler
  kSx, kSy, kSz,                  // scale delta, added to the rest scale
  kSoX, kSoY, kSoZ, kSoAngle,     // scaleOrientation: a rotation (axis x, y, z, angle rad)
                                  // composed after the rest one: SO = SO_rest * AA(d); a
                                  // zero axis or zero angle is the identity
  kCx, kCy, kCz,                  // center delta (model units)
  kBoneComponents                 // = 16
};

// The five groups of a bone mask, each a group flag plus its component flags.
enum BoneGroup : int { kGroupTranslation = 0, kGroupRotation, kGroupScale, kGroupScaleOrientation, kGroupCenter, kBoneGroups };
inline constexpr std::array<int, kBoneGroups> kGroupFirst = {kTx, kRa, kSx, kSoX, kCx};
inline constexpr std::array<int, kBoneGroups> kGroupSize = {3, 3, 3, 4, 3};
inline constexpr int GroupOf(int component) {
  return component < kRa ? 0 : component < kSx ? 1 : component < kSoX ? 2 : component < kCx ? 3 : 4;
}

using BoneValues = std::array<double, kBoneComponents>;
// Which of a bone's 16 components a frame carries (bit c = component c).
using BoneMask = uint16_t;
inline constexpr BoneMask kAllBoneComponents = 0xffff;

struct MuscleValues {
  // control points (x y z each), their weights, and the knots; deltas to the model's curve
  std::vector<double> control_points;  // 3 * num_control_points
  std::vector<double> weights;         // num_control_points
  std::vector<double> knots;           // num_knots
};

// What a muscle entry of a frame mask says.
struct MuscleMask {
  int num_control_points = 0;  // 0..63
  int num_knots = 0;           // 0..63
  bool control_points = false;
  bool weights = false;
  bool knots = false;
};

}  // namespace bonestream::codec
