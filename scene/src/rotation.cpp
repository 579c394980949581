// The 24 Euler orders (Shoemake's numbering), quaternions, matrices and axis-angle.
//
// Construction is the literal product of elementary rotations of rotation.hpp. Extraction
// works on a static order with axes (i, j, h) (h = i when the order repeats its first axis,
// else k) in the permuted coordinates (i, j, k): an odd permutation is a reflection, which
// negates every angle, and a rotating order is the static order of the reversed axes with
// the first and last angles swapped. The first angle comes from atan2 of two matrix entries;
// the other two are read from M * R_i(-a0), whose entries are all well conditioned, so the
// result reproduces the rotation to rounding error even at gimbal lock.
#include "bonestream/scene/rotation.hpp"

#include <array>
#include <cctype>
#include <cmath>

namespace bonestream::scene {
namespace {

struct OrderParts {
  int i, j, k;  // the permuted axes (0 = X, 1 = Y, 2 = Z)
  bool odd;
  bool repeat;
  bool rotating;
};

OrderParts Parts(int order) {
  static constexpr std::array<int, 4> kNext = {1, 2, 0, 1};
  OrderParts p{};
  p.rotating = (order & 1) != 0;
  p.repeat = ((order >> 1) & 1) != 0;
  p.odd = ((order >> 2) & 1) != 0;
  p.i = (order >> 3) % 3;
  p.j = kNext[static_cast<size_t>(p.i + (p.odd ? 1 : 0))];
  p.k = kNext[static_cast<size_t>(p.i + 1 - (p.odd ? 1 : 0))];
  return p;
}

bool ValidOrder(int order) { return order >= 0 && order < kRotationOrderCount; }

// The three axes in the order the name spells them (the order of the angle triple).
std::array<int, 3> SpelledAxes(int order) {
  const OrderParts p = Parts(order);
  const int h = p.repeat ? p.i : p.k;
  if (p.rotating) return {h, p.j, p.i};
  return {p.i, p.j, h};
}

glm::dvec3 AxisVector(int axis) {
  glm::dvec3 v(0.0);
  v[axis] = 1.0;
  return v;
}

glm::dmat3 ElementaryMatrix(int axis, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  const int a = (axis + 1) % 3, b = (axis + 2) % 3;  // the plane (a, b) rotates a -> b
  glm::dmat3 m(1.0);
  // glm is column-major: m[col][row].
  m[a][a] = c;
  m[b][a] = -s;
  m[a][b] = s;
  m[b][b] = c;
  return m;
}

}  // namespace

std::string RotationOrderName(int order) {
  if (!ValidOrder(order)) return "?";
  const std::array<int, 3> axes = SpelledAxes(order);
  std::string name;
  for (int a : axes) name.push_back(static_cast<char>('X' + a));
  name.push_back((order & 1) ? 'r' : 's');
  return name;
}

Result<int> RotationOrderFromName(const std::string& name) {
  for (int order = 0; order < kRotationOrderCount; ++order) {
    if (RotationOrderName(order) == name) return order;
  }
  return MakeError(ErrorCode::kInvalidArgument,
                   "rotation order \"" + name + "\": expected one of XYZs, XYXs, ..., ZYXr (3 axes + s|r)");
}

Result<int> RotationOrderFromAxes(char a0, char a1, char a2, bool rotating) {
  std::string name;
  for (char c : {a0, a1, a2}) name.push_back(static_cast<char>(std::toupper(static_cast<unsigned char>(c))));
  name.push_back(rotating ? 'r' : 's');
  for (int order = 0; order < kRotationOrderCount; ++order) {
    if (RotationOrderName(order) == name) return order;
  }
  return MakeError(ErrorCode::kInvalidArgument,
                   "rotation axes \"" + name.substr(0, 3) +
                       "\": expected three axes from X, Y, Z with neighbours distinct (e.g. ZYX or XYX)");
}

glm::dmat3 EulerToMatrix(const glm::dvec3& angles, int order) {
  if (!ValidOrder(order)) return glm::dmat3(1.0);
  const std::array<int, 3> axes = SpelledAxes(order);
  const glm::dmat3 m0 = ElementaryMatrix(axes[0], angles[0]);
  const glm::dmat3 m1 = ElementaryMatrix(axes[1], angles[1]);
  const glm::dmat3 m2 = ElementaryMatrix(axes[2], angles[2]);
  if (order & 1) return m0 * m1 * m2;  // rotating: intrinsic, first angle outermost
  return m2 * m1 * m0;                 // static: extrinsic, first angle applied first
}

glm::dquat EulerToQuat(const glm::dvec3& angles, int order) {
  if (!ValidOrder(order)) return glm::dquat(1.0, 0.0, 0.0, 0.0);
  const std::array<int, 3> axes = SpelledAxes(order);
  const glm::dquat q0 = glm::angleAxis(angles[0], AxisVector(axes[0]));
  const glm::dquat q1 = glm::angleAxis(angles[1], AxisVector(axes[1]));
  const glm::dquat q2 = glm::angleAxis(angles[2], AxisVector(axes[2]));
  if (order & 1) return q0 * q1 * q2;
  return q2 * q1 * q0;
}

glm::dvec3 MatrixToEuler(const glm::dmat3& m, int order) {
  if (!ValidOrder(order)) return glm::dvec3(0.0);
  const OrderParts p = Parts(order);
  const int i = p.i, j = p.j, k = p.k;
  // M(r, c) = row r, column c.
  auto M = [&m](int r, int c) { return m[c][r]; };
  double x = 0, y = 0, z = 0;  // static angles about i, j, h (h = i or k)
  // At gimbal lock the first angle is free: 0 (the other two then carry the rotation).
  constexpr double kLock = 1e-14;
  if (p.repeat) {
    // R = R_i(z) R_j(y) R_i(x): row i = [cos y, sin y sin x, sin y cos x], taken with
    // sin y >= 0 as Shoemake does (and codec/euler.hpp): the middle angle is in [0, pi] for
    // even orders and, after the negation below, in [-pi, 0] for odd ones.
    x = std::hypot(M(i, j), M(i, k)) < kLock ? 0.0 : std::atan2(M(i, j), M(i, k));
    const double cx = std::cos(x), sx = std::sin(x);
    // N = R R_i(-x) = R_i(z) R_j(y).
    y = std::atan2(M(i, j) * sx + M(i, k) * cx, M(i, i));
    if (y < 0.0) y = -y;  // only at gimbal lock (y = -0 or -pi): the same rotation
    z = std::atan2(M(k, j) * cx - M(k, k) * sx, M(j, j) * cx - M(j, k) * sx);
  } else {
    // R = R_k(z) R_j(y) R_i(x): row k = [-sin y, cos y sin x, cos y cos x].
    x = std::hypot(M(k, j), M(k, k)) < kLock ? 0.0 : std::atan2(M(k, j), M(k, k));
    const double cx = std::cos(x), sx = std::sin(x);
    // N = R R_i(-x) = R_k(z) R_j(y).
    y = std::atan2(-M(k, i), M(k, j) * sx + M(k, k) * cx);
    z = std::atan2(M(i, k) * sx - M(i, j) * cx, M(j, j) * cx - M(j, k) * sx);
  }
  if (p.odd) {
    x = -x;
    y = -y;
    z = -z;
  }
  if (p.rotating) return glm::dvec3(z, y, x);
  return glm::dvec3(x, y, z);
}

glm::dvec3 QuatToEuler(const glm::dquat& q, int order) {
  const double n = glm::length(q);
  if (!(n > 0.0)) return glm::dvec3(0.0);
  return MatrixToEuler(glm::mat3_cast(q / n), order);
}

glm::dquat AxisAngleToQuat(const glm::dvec4& axis_angle) {
  const glm::dvec3 axis(axis_angle.x, axis_angle.y, axis_angle.z);
  const double len = glm::length(axis);
  if (!(len > 0.0) || !std::isfinite(len)) return glm::dquat(1.0, 0.0, 0.0, 0.0);
  return glm::angleAxis(axis_angle.w, axis / len);
}

glm::dvec4 QuatToAxisAngle(const glm::dquat& q_in) {
  const double n = glm::length(q_in);
  if (!(n > 0.0)) return glm::dvec4(0.0, 0.0, 1.0, 0.0);
  glm::dquat q = q_in / n;
  if (q.w < 0.0) q = -q;  // the angle in [0, pi]
  const glm::dvec3 v(q.x, q.y, q.z);
  const double s = glm::length(v);
  if (!(s > 0.0)) return glm::dvec4(0.0, 0.0, 1.0, 0.0);  // VRML's default SFRotation
  const double angle = 2.0 * std::atan2(s, q.w);
  return glm::dvec4(v / s, angle);
}

}  // namespace bonestream::scene
