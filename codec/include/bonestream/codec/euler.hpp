// Euler angles of the 24 rotation orders (SBBone.rotationOrder) <-> quaternions and
// matrices, in plain double arrays (codec/ uses no math library). Order codes and the
// meaning of the angle triple are those of scene/rotation.hpp (Shoemake's codes; the triple
// in the order the name spells; static "ABCs": R = R_C R_B R_A; rotating "ABCr":
// R = R_A R_B R_C; column vectors). The BBA decoder needs them to slerp key frames. Every
// function here is SPEC.md §6.6's arithmetic, with §6.6.8's Sin/Cos/Acos/Atan2 in place of the
// C library's: the same bits on every platform (tests/interpolation_spec_test.cpp).
#pragma once

#include <array>
#include <string>

namespace bonestream::codec {

using Quat = std::array<double, 4>;     // w, x, y, z
using Mat3 = std::array<std::array<double, 3>, 3>;  // m[row][col]
using Euler = std::array<double, 3>;

inline constexpr int kEulerOrders = 24;

// "XYZs", "XYXs", ..., "ZYXr", ... (Shoemake's names).
std::string EulerOrderName(int order);
// -1 when the name is not one of the 24.
int EulerOrderFromName(const std::string& name);

Mat3 EulerToMat3(const Euler& angles, int order);
Quat EulerToQuat(const Euler& angles, int order);
Euler Mat3ToEuler(const Mat3& m, int order);
Euler QuatToEuler(const Quat& q, int order);
Mat3 QuatToMat3(const Quat& q);

// Shortest-arc spherical interpolation of unit quaternions (t in [0, 1]).
Quat Slerp(const Quat& a, const Quat& b, double t);
// Slerp split for many t between the same two quaternions: what depends only on a and b
// (the shortest-arc sign, the angle and its sine), then one evaluation per t. Slerp(plan of
// a, b; t) is bit for bit Slerp(a, b, t) (Slerp is written with them).
struct SlerpPlan {
  Quat a{};
  Quat b{};          // b0, or -b0 for the shortest arc
  bool linear = false;  // a and b (nearly) equal: weights 1 - t, t
  double theta = 0;
  double sin_theta = 0;
};
SlerpPlan PlanSlerp(const Quat& a, const Quat& b);
Quat Slerp(const SlerpPlan& plan, double t);
// VRML axis-angle (x, y, z, angle) -> quaternion; a zero axis is the identity.
Quat AxisAngleToQuat(double x, double y, double z, double angle);
// Quaternion -> axis-angle (angle in [0, pi], axis 0 0 1 for the identity).
std::array<double, 4> QuatToAxisAngle(const Quat& q);

}  // namespace bonestream::codec
