#include "bonestream/codec/euler.hpp"

#include <cfloat>
#include <cmath>
#include <utility>

#include "rotation_math.hpp"

namespace bonestream::codec {
namespace {

// SPEC.md §6.6.8: the rotation arithmetic's own sin, cos, acos, atan2 (the same bits on every
// C library), not <cmath>'s.
using rotation_math::Acos;
using rotation_math::Atan2;
using rotation_math::Cos;
using rotation_math::Sin;
using rotation_math::SinCos;

// Shoemake's order decomposition: inner axis i, parity n, repetition s, frame f, and the
// other two axes j, k.
struct OrderParts {
  int i, j, k, n, s, f;
};

constexpr int kSafe[4] = {0, 1, 2, 0};
constexpr int kNext[4] = {1, 2, 0, 1};

constexpr OrderParts Parts(int order) {
  OrderParts p{};
  int o = order;
  p.f = o & 1;
  o >>= 1;
  p.s = o & 1;
  o >>= 1;
  p.n = o & 1;
  o >>= 1;
  p.i = kSafe[o & 3];
  p.j = kNext[p.i + p.n];
  p.k = kNext[p.i + 1 - p.n];
  return p;
}

constexpr double kGimbal = 16 * DBL_EPSILON;

}  // namespace

std::string EulerOrderName(int order) {
  if (order < 0 || order >= kEulerOrders) return "";
  const OrderParts p = Parts(order);
  static constexpr char kAxis[3] = {'X', 'Y', 'Z'};
  std::string name{kAxis[p.i], kAxis[p.j], kAxis[p.s ? p.i : p.k]};
  if (p.f) name = std::string{name[2], name[1], name[0]};
  return name + (p.f ? "r" : "s");
}

int EulerOrderFromName(const std::string& name) {
  for (int o = 0; o < kEulerOrders; ++o) {
    if (EulerOrderName(o) == name) return o;
  }
  return -1;
}

Mat3 EulerToMat3(const Euler& angles, int order) {
  const OrderParts p = Parts(order);
  double ti = angles[0], tj = angles[1], th = angles[2];
  if (p.f) std::swap(ti, th);
  if (p.n) {
    ti = -ti;
    tj = -tj;
    th = -th;
  }
  double ci, cj, ch, si, sj, sh;
  SinCos(ti, &si, &ci);
  SinCos(tj, &sj, &cj);
  SinCos(th, &sh, &ch);
  const double cc = ci * ch, cs = ci * sh, sc = si * ch, ss = si * sh;
  Mat3 m{};
  const int i = p.i, j = p.j, k = p.k;
  if (p.s) {
    m[i][i] = cj;       m[i][j] = sj * si;       m[i][k] = sj * ci;
    m[j][i] = sj * sh;  m[j][j] = -cj * ss + cc; m[j][k] = -cj * cs - sc;
    m[k][i] = -sj * ch; m[k][j] = cj * sc + cs;  m[k][k] = cj * cc - ss;
  } else {
    m[i][i] = cj * ch; m[i][j] = sj * sc - cs; m[i][k] = sj * cc + ss;
    m[j][i] = cj * sh; m[j][j] = sj * ss + cc; m[j][k] = sj * cs - sc;
    m[k][i] = -sj;     m[k][j] = cj * si;      m[k][k] = cj * ci;
  }
  return m;
}

namespace {

// The body of Mat3ToEuler for given order parts: inlined where the parts are constants
// (QuatToEulerFor), the indices fold and only the matrix entries read are computed.
[[gnu::always_inline]] inline Euler Mat3ToEulerWith(const Mat3& m, const OrderParts& p) {
  const int i = p.i, j = p.j, k = p.k;
  Euler e{};
  if (p.s) {
    const double sy = std::sqrt(m[i][j] * m[i][j] + m[i][k] * m[i][k]);
    if (sy > kGimbal) {
      e[0] = Atan2(m[i][j], m[i][k]);
      e[1] = Atan2(sy, m[i][i]);
      e[2] = Atan2(m[j][i], -m[k][i]);
    } else {
      e[0] = Atan2(-m[j][k], m[j][j]);
      e[1] = Atan2(sy, m[i][i]);
      e[2] = 0;
    }
  } else {
    const double cy = std::sqrt(m[i][i] * m[i][i] + m[j][i] * m[j][i]);
    if (cy > kGimbal) {
      e[0] = Atan2(m[k][j], m[k][k]);
      e[1] = Atan2(-m[k][i], cy);
      e[2] = Atan2(m[j][i], m[i][i]);
    } else {
      e[0] = Atan2(-m[j][k], m[j][j]);
      e[1] = Atan2(-m[k][i], cy);
      e[2] = 0;
    }
  }
  if (p.n) {
    e[0] = -e[0];
    e[1] = -e[1];
    e[2] = -e[2];
  }
  if (p.f) std::swap(e[0], e[2]);
  return e;
}

}  // namespace

Euler Mat3ToEuler(const Mat3& m, int order) { return Mat3ToEulerWith(m, Parts(order)); }

Quat EulerToQuat(const Euler& angles, int order) {
  const OrderParts p = Parts(order);
  double ti = angles[0], tj = angles[1], th = angles[2];
  if (p.f) std::swap(ti, th);
  if (p.n) tj = -tj;
  ti *= 0.5;
  tj *= 0.5;
  th *= 0.5;
  double ci, cj, ch, si, sj, sh;
  SinCos(ti, &si, &ci);
  SinCos(tj, &sj, &cj);
  SinCos(th, &sh, &ch);
  const double cc = ci * ch, cs = ci * sh, sc = si * ch, ss = si * sh;
  double a[3];
  double w;
  if (p.s) {
    a[p.i] = cj * (cs + sc);
    a[p.j] = sj * (cc + ss);
    a[p.k] = sj * (cs - sc);
    w = cj * (cc - ss);
  } else {
    a[p.i] = cj * sc - sj * cs;
    a[p.j] = cj * ss + sj * cc;
    a[p.k] = cj * cs - sj * sc;
    w = cj * cc + sj * ss;
  }
  if (p.n) a[p.j] = -a[p.j];
  return {w, a[0], a[1], a[2]};
}

namespace {

[[gnu::always_inline]] inline Mat3 QuatToMat3Inline(const Quat& q) {
  const double n = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
  const double s = n > 0 ? 2.0 / n : 0.0;
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  const double xs = x * s, ys = y * s, zs = z * s;
  const double wx = w * xs, wy = w * ys, wz = w * zs;
  const double xx = x * xs, xy = x * ys, xz = x * zs;
  const double yy = y * ys, yz = y * zs, zz = z * zs;
  Mat3 m{};
  m[0] = {1.0 - (yy + zz), xy - wz, xz + wy};
  m[1] = {xy + wz, 1.0 - (xx + zz), yz - wx};
  m[2] = {xz - wy, yz + wx, 1.0 - (xx + yy)};
  return m;
}

// QuatToEuler of one rotation order, its parts constants (the interpolator's per-bone call):
// the same operations as Mat3ToEuler(QuatToMat3(q), order), without the ones whose results
// that order never reads.
template <int kOrder>
Euler QuatToEulerFor(const Quat& q) {
  static constexpr OrderParts kParts = Parts(kOrder);
  return Mat3ToEulerWith(QuatToMat3Inline(q), kParts);
}

template <size_t... kOrders>
constexpr std::array<Euler (*)(const Quat&), sizeof...(kOrders)> QuatToEulerTable(std::index_sequence<kOrders...>) {
  return {&QuatToEulerFor<static_cast<int>(kOrders)>...};
}
constexpr auto kQuatToEuler = QuatToEulerTable(std::make_index_sequence<kEulerOrders>{});

}  // namespace

Mat3 QuatToMat3(const Quat& q) { return QuatToMat3Inline(q); }

Euler QuatToEuler(const Quat& q, int order) { return kQuatToEuler[static_cast<size_t>(order)](q); }

SlerpPlan PlanSlerp(const Quat& a, const Quat& b0) {
  SlerpPlan p;
  p.a = a;
  p.b = b0;
  double d = a[0] * b0[0] + a[1] * b0[1] + a[2] * b0[2] + a[3] * b0[3];
  if (d < 0) {  // shortest arc
    for (double& c : p.b) c = -c;
    d = -d;
  }
  if (d > 1.0 - 1e-12) {
    p.linear = true;
  } else {
    p.theta = Acos(d);  // d <= 1 - 1e-12 here (SPEC.md §6.6.6)
    p.sin_theta = Sin(p.theta);
  }
  return p;
}

Quat Slerp(const SlerpPlan& p, double t) {
  double wa, wb;
  if (p.linear) {
    wa = 1.0 - t;
    wb = t;
  } else {
    const double u = 1.0 - t;
    wa = Sin(u * p.theta) / p.sin_theta;
    // t = 0.5 (the one frame of a gap of one): the same operands, so the same weight
    wb = u == t ? wa : Sin(t * p.theta) / p.sin_theta;
  }
  Quat r{};
  double n = 0;
  for (int c = 0; c < 4; ++c) {
    r[c] = wa * p.a[c] + wb * p.b[c];
    n += r[c] * r[c];
  }
  n = std::sqrt(n);
  if (n > 0) {
    for (double& c : r) c /= n;
  }
  return r;
}

Quat Slerp(const Quat& a, const Quat& b0, double t) { return Slerp(PlanSlerp(a, b0), t); }

Quat AxisAngleToQuat(double x, double y, double z, double angle) {
  const double len = std::sqrt(x * x + y * y + z * z);
  if (len == 0.0) return {1.0, 0.0, 0.0, 0.0};
  const double s = Sin(angle * 0.5) / len;
  return {Cos(angle * 0.5), x * s, y * s, z * s};
}

std::array<double, 4> QuatToAxisAngle(const Quat& q0) {
  Quat q = q0;
  if (q[0] < 0) {
    for (double& c : q) c = -c;
  }
  const double s = std::sqrt(q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (s < 1e-15) return {0.0, 0.0, 1.0, 0.0};
  const double angle = 2.0 * Atan2(s, q[0]);
  return {q[1] / s, q[2] / s, q[3] / s, angle};
}

}  // namespace bonestream::codec
