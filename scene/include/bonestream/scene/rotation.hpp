// Rotation conventions: the 24 Euler orders of SBBone.rotationOrder, quaternions, matrices
// and VRML SFRotation (axis + angle). DESIGN.md §3.
//
// Order codes 0..23 are Shoemake's (Graphics Gems IV, "Euler angle conversion"):
// code = ((inner_axis * 2 + parity) * 2 + repetition) * 2 + frame, inner_axis 0/1/2 = X/Y/Z,
// parity 0 even / 1 odd, repetition 0 no / 1 yes, frame 0 static / 1 rotating.
//
// Angle meaning (the triple is in the order the name spells, e.g. "ZYXr" or "XYZs"):
//  * static order "ABCs": first a[0] about A, then a[1] about B, then a[2] about C, all about
//    the fixed axes: R = R_C(a[2]) * R_B(a[1]) * R_A(a[0]).
//  * rotating order "ABCr": a[0] about A, then a[1] about the new B, then a[2] about the
//    newer C: R = R_A(a[0]) * R_B(a[1]) * R_C(a[2]).
// Matrices act on column vectors (v' = R v), right-handed, angles in radians.
// BVH "CHANNELS ... Zrotation Yrotation Xrotation" is the rotating order ZYXr with the
// channel values in that order.
#pragma once

#include <string>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include "bonestream/codec/status.hpp"

namespace bonestream::scene {

inline constexpr int kRotationOrderCount = 24;

// The order's name as Shoemake spells it: "XYZs", "XYXs", ..., "ZYXr", "XYXr", ...
std::string RotationOrderName(int order);
// Parses "XYZs" / "ZYXr" style names. Error for anything else.
Result<int> RotationOrderFromName(const std::string& name);
// The order of three distinct or repeated axis letters (e.g. 'Z','Y','X') in a static or
// rotating frame. Error when the letters name no order (e.g. "XXY").
Result<int> RotationOrderFromAxes(char a0, char a1, char a2, bool rotating);

glm::dmat3 EulerToMatrix(const glm::dvec3& angles, int order);
glm::dquat EulerToQuat(const glm::dvec3& angles, int order);
// The angles of a rotation matrix (orthonormal) in `order`; round-trips EulerToMatrix to
// 1e-9 rad for non-degenerate inputs (the middle angle away from its gimbal-lock values).
glm::dvec3 MatrixToEuler(const glm::dmat3& m, int order);
glm::dvec3 QuatToEuler(const glm::dquat& q, int order);

// VRML SFRotation (x y z angle) <-> unit quaternion. A zero axis is the identity.
glm::dquat AxisAngleToQuat(const glm::dvec4& axis_angle);
glm::dvec4 QuatToAxisAngle(const glm::dquat& q);

}  // namespace bonestream::scene
