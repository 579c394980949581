// Rotation orders: all 24 Shoemake orders against an independent construction written here.
#include "bonestream/scene/rotation.hpp"

#include "bonestream/codec/euler.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>
#include <random>
#include <string>

namespace bonestream::scene {
namespace {

constexpr double kPi = std::numbers::pi;

// Row-major 3x3 matrices, independent of glm.
using M3 = std::array<std::array<double, 3>, 3>;

M3 Elementary(char axis, double a) {
  const double c = std::cos(a), s = std::sin(a);
  switch (axis) {
    case 'X': return M3{{{1, 0, 0}, {0, c, -s}, {0, s, c}}};
    case 'Y': return M3{{{c, 0, s}, {0, 1, 0}, {-s, 0, c}}};
    default: return M3{{{c, -s, 0}, {s, c, 0}, {0, 0, 1}}};
  }
}

M3 Mul(const M3& a, const M3& b) {
  M3 r{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) r[i][j] += a[i][k] * b[k][j];
  return r;
}

// The rotation rotation.hpp documents, from the order's name alone.
M3 Expected(const std::string& name, const glm::dvec3& a) {
  const M3 m0 = Elementary(name[0], a[0]), m1 = Elementary(name[1], a[1]), m2 = Elementary(name[2], a[2]);
  if (name[3] == 's') return Mul(m2, Mul(m1, m0));  // fixed axes: first rotation applied first
  return Mul(m0, Mul(m1, m2));                      // moving axes
}

double MaxDiff(const glm::dmat3& g, const M3& m) {
  double d = 0;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(g[c][r] - m[r][c]));  // glm: [col][row]
  return d;
}

double MaxDiff(const glm::dmat3& a, const glm::dmat3& b) {
  double d = 0;
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) d = std::max(d, std::abs(a[c][r] - b[c][r]));
  return d;
}

// Shoemake's table (Graphics Gems IV, EulerAngles.h), in code order.
const std::array<std::string, 24> kNames = {"XYZs", "ZYXr", "XYXs", "XYXr", "XZYs", "YZXr", "XZXs", "XZXr",
                                            "YZXs", "XZYr", "YZYs", "YZYr", "YXZs", "ZXYr", "YXYs", "YXYr",
                                            "ZXYs", "YXZr", "ZXZs", "ZXZr", "ZYXs", "XYZr", "ZYZs", "ZYZr"};

bool Repeats(int order) { return kNames[static_cast<size_t>(order)][0] == kNames[static_cast<size_t>(order)][2]; }
bool Odd(int order) { return ((order >> 2) & 1) != 0; }

// Angles inside the range the extraction returns: first/last in (-pi, pi), middle away from
// gimbal lock by `margin`.
glm::dvec3 CanonicalAngles(std::mt19937_64& rng, int order, double margin) {
  std::uniform_real_distribution<double> outer(-kPi + 1e-6, kPi - 1e-6);
  // repeating orders: the middle angle is in [0, pi] (even) or [-pi, 0] (odd), as Shoemake's
  std::uniform_real_distribution<double> mid_rep(Odd(order) ? -kPi + margin : margin, Odd(order) ? -margin : kPi - margin);
  std::uniform_real_distribution<double> mid(-kPi / 2 + margin, kPi / 2 - margin);
  const double b = Repeats(order) ? mid_rep(rng) : mid(rng);
  return {outer(rng), b, outer(rng)};
}

TEST(RotationOrderTest, NamesMatchShoemakeTableAndRoundTrip) {
  for (int o = 0; o < kRotationOrderCount; ++o) {
    EXPECT_EQ(RotationOrderName(o), kNames[static_cast<size_t>(o)]) << o;
    Result<int> back = RotationOrderFromName(kNames[static_cast<size_t>(o)]);
    ASSERT_TRUE(back.ok());
    EXPECT_EQ(*back, o);
    const std::string& n = kNames[static_cast<size_t>(o)];
    Result<int> ax = RotationOrderFromAxes(n[0], n[1], n[2], n[3] == 'r');
    ASSERT_TRUE(ax.ok());
    EXPECT_EQ(*ax, o);
  }
  for (const char* bad : {"", "XYZ", "XXYs", "XYZq", "XYZss", "WYZs", "xyzs"}) {
    EXPECT_FALSE(RotationOrderFromName(bad).ok()) << bad;
  }
  EXPECT_FALSE(RotationOrderFromAxes('X', 'X', 'Y', false).ok());
  EXPECT_FALSE(RotationOrderFromAxes('X', 'Y', 'Y', true).ok());
  EXPECT_FALSE(RotationOrderFromAxes('X', 'Y', 'W', true).ok());
  EXPECT_EQ(*RotationOrderFromAxes('z', 'y', 'x', true), 1);  // lower case is accepted
}

TEST(RotationOrderTest, CodeFieldsMatchTheName) {
  // code = ((inner * 2 + parity) * 2 + repetition) * 2 + frame
  for (int o = 0; o < kRotationOrderCount; ++o) {
    const std::string& n = kNames[static_cast<size_t>(o)];
    const int frame = o & 1, rep = (o >> 1) & 1, parity = (o >> 2) & 1, inner = o >> 3;
    EXPECT_EQ(frame, n[3] == 'r' ? 1 : 0);
    EXPECT_EQ(rep, n[0] == n[2] ? 1 : 0);
    // The static sequence (a rotating name read backwards) starts with the inner axis.
    const std::string s = frame ? std::string{n[2], n[1], n[0]} : n.substr(0, 3);
    EXPECT_EQ(s[0], "XYZ"[inner]) << n;
    const bool even = (s[0] == 'X' && s[1] == 'Y') || (s[0] == 'Y' && s[1] == 'Z') || (s[0] == 'Z' && s[1] == 'X');
    EXPECT_EQ(parity, even ? 0 : 1) << n;
  }
}

TEST(RotationOrderTest, MatrixIsTheProductOfElementaryRotations) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> any(-7.0, 7.0);
  for (int o = 0; o < kRotationOrderCount; ++o) {
    for (int t = 0; t < 300; ++t) {
      const glm::dvec3 a(any(rng), any(rng), any(rng));
      EXPECT_LT(MaxDiff(EulerToMatrix(a, o), Expected(kNames[static_cast<size_t>(o)], a)), 1e-14) << kNames[static_cast<size_t>(o)];
      // the quaternion is the same rotation
      EXPECT_LT(MaxDiff(glm::mat3_cast(EulerToQuat(a, o)), EulerToMatrix(a, o)), 1e-14);
    }
  }
}

TEST(RotationOrderTest, MatrixAndQuatRoundTripAnglesTo1e9) {
  std::mt19937_64 rng(11);
  for (int o = 0; o < kRotationOrderCount; ++o) {
    double worst = 0;
    for (int t = 0; t < 2000; ++t) {
      const glm::dvec3 a = CanonicalAngles(rng, o, 1e-3);
      const glm::dvec3 from_m = MatrixToEuler(EulerToMatrix(a, o), o);
      const glm::dvec3 from_q = QuatToEuler(EulerToQuat(a, o), o);
      for (int k = 0; k < 3; ++k) {
        worst = std::max(worst, std::abs(from_m[k] - a[k]));
        worst = std::max(worst, std::abs(from_q[k] - a[k]));
      }
    }
    EXPECT_LT(worst, 1e-9) << kNames[static_cast<size_t>(o)];
  }
}

TEST(RotationOrderTest, GridOfAnglesRoundTrips) {
  const std::array<double, 9> outer = {-kPi + 1e-3, -2.5, -1.0, -0.25, 0.0, 0.5, 1.5, 2.75, kPi - 1e-3};
  const std::array<double, 7> mid = {-kPi / 2 + 1e-4, -1.2, -0.4, 0.0, 0.4, 1.2, kPi / 2 - 1e-4};
  const std::array<double, 7> mid_rep = {1e-4, 0.3, 1.0, kPi / 2, 2.0, 3.0, kPi - 1e-4};
  for (int o = 0; o < kRotationOrderCount; ++o) {
    for (double a0 : outer)
      for (size_t m = 0; m < mid.size(); ++m)
        for (double a2 : outer) {
          const glm::dvec3 a(a0, Repeats(o) ? (Odd(o) ? -mid_rep[m] : mid_rep[m]) : mid[m], a2);
          const glm::dvec3 b = QuatToEuler(EulerToQuat(a, o), o);
          // Near gimbal lock only the rotation is defined; elsewhere the angles are.
          EXPECT_LT(MaxDiff(EulerToMatrix(b, o), EulerToMatrix(a, o)), 1e-12) << kNames[static_cast<size_t>(o)];
          const bool far = Repeats(o) ? std::abs(std::sin(a[1])) > 1e-2 : std::abs(std::cos(a[1])) > 1e-2;
          if (far) {
            for (int k = 0; k < 3; ++k) EXPECT_NEAR(b[k], a[k], 1e-9) << kNames[static_cast<size_t>(o)] << " " << k;
          }
        }
  }
}

TEST(RotationOrderTest, ArbitraryAnglesAndGimbalLockReproduceTheRotation) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> any(-10.0, 10.0);
  for (int o = 0; o < kRotationOrderCount; ++o) {
    const std::array<double, 4> locks =
        Repeats(o) ? std::array<double, 4>{0.0, kPi, 1e-9, kPi - 1e-9} : std::array<double, 4>{kPi / 2, -kPi / 2, kPi / 2 - 1e-9, -kPi / 2 + 1e-10};
    for (int t = 0; t < 200; ++t) {
      glm::dvec3 a(any(rng), any(rng), any(rng));
      if (t % 2 == 0) a[1] = locks[static_cast<size_t>(t / 2) % 4];
      const glm::dmat3 m = EulerToMatrix(a, o);
      const glm::dvec3 b = MatrixToEuler(m, o);
      EXPECT_LT(MaxDiff(EulerToMatrix(b, o), m), 1e-12) << kNames[static_cast<size_t>(o)] << " t=" << t;
      // the extracted angles are in the documented principal ranges
      EXPECT_LE(std::abs(b[0]), kPi);
      EXPECT_LE(std::abs(b[2]), kPi);
      if (Repeats(o) && !Odd(o)) {
        EXPECT_GE(b[1], 0.0);
        EXPECT_LE(b[1], kPi);
      } else if (Repeats(o)) {
        EXPECT_LE(b[1], 0.0);
        EXPECT_GE(b[1], -kPi);
      } else {
        EXPECT_LE(std::abs(b[1]), kPi / 2 + 1e-15);
      }
    }
  }
}

TEST(RotationOrderTest, RotatingOrderIsStaticOrderOfReversedAxesWithReversedAngles) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> any(-4.0, 4.0);
  for (int o = 1; o < kRotationOrderCount; o += 2) {
    const std::string& n = kNames[static_cast<size_t>(o)];
    Result<int> st = RotationOrderFromName(std::string{n[2], n[1], n[0], 's'});
    ASSERT_TRUE(st.ok());
    for (int t = 0; t < 100; ++t) {
      const glm::dvec3 a(any(rng), any(rng), any(rng));
      EXPECT_LT(MaxDiff(EulerToMatrix(a, o), EulerToMatrix(glm::dvec3(a[2], a[1], a[0]), *st)), 1e-14) << n;
    }
  }
}

TEST(RotationOrderTest, BvhZyxIsRzRyRx) {
  const int zyx = *RotationOrderFromName("ZYXr");
  EXPECT_EQ(zyx, 1);
  const double d = kPi / 180.0;
  // Hand-computed: Rz(90) Ry(90) maps z to y and x to -z.
  const glm::dmat3 m = EulerToMatrix(glm::dvec3(90 * d, 90 * d, 0.0), zyx);
  const glm::dvec3 ez = m * glm::dvec3(0, 0, 1), ex = m * glm::dvec3(1, 0, 0);
  EXPECT_NEAR(ez.x, 0, 1e-15);
  EXPECT_NEAR(ez.y, 1, 1e-15);
  EXPECT_NEAR(ez.z, 0, 1e-15);
  EXPECT_NEAR(ex.x, 0, 1e-15);
  EXPECT_NEAR(ex.y, 0, 1e-15);
  EXPECT_NEAR(ex.z, -1, 1e-15);
  // Only an X angle: (1, 0, 0) stays, (0, 1, 0) goes to (0, cos, sin).
  const glm::dvec3 ey = EulerToMatrix(glm::dvec3(0, 0, 30 * d), zyx) * glm::dvec3(0, 1, 0);
  EXPECT_NEAR(ey.y, std::sqrt(3.0) / 2, 1e-15);
  EXPECT_NEAR(ey.z, 0.5, 1e-15);
  const glm::dvec3 a(0.3, -0.7, 1.1);
  EXPECT_LT(MaxDiff(EulerToMatrix(a, zyx), Mul(Elementary('Z', a[0]), Mul(Elementary('Y', a[1]), Elementary('X', a[2])))),
            1e-15);
}

TEST(RotationOrderTest, AgreesWithTheCodecEulerConversions) {
  // The BBA decoder interpolates with codec/euler.hpp while FK uses this file: the same
  // names, matrices and (away from gimbal lock) the same extracted angles.
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> any(-3.0, 3.0);
  for (int o = 0; o < kRotationOrderCount; ++o) {
    EXPECT_EQ(codec::EulerOrderName(o), RotationOrderName(o));
    for (int t = 0; t < 500; ++t) {
      const glm::dvec3 a(any(rng), any(rng), any(rng));
      const codec::Mat3 c = codec::EulerToMat3({a[0], a[1], a[2]}, o);
      const glm::dmat3 m = EulerToMatrix(a, o);
      M3 cm{};
      for (int r = 0; r < 3; ++r)
        for (int k = 0; k < 3; ++k) cm[r][k] = c[static_cast<size_t>(r)][static_cast<size_t>(k)];
      EXPECT_LT(MaxDiff(m, cm), 1e-14);
      const codec::Euler ce = codec::Mat3ToEuler(c, o);
      const glm::dvec3 se = MatrixToEuler(m, o);
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(se[k], ce[static_cast<size_t>(k)], 1e-9) << kNames[static_cast<size_t>(o)];
    }
  }
}

TEST(AxisAngleTest, ConversionsAndEdgeCases) {
  // 90 degrees about +z (axis not normalized) takes x to y.
  const glm::dquat q = AxisAngleToQuat(glm::dvec4(0, 0, 2, kPi / 2));
  const glm::dvec3 v = q * glm::dvec3(1, 0, 0);
  EXPECT_NEAR(v.x, 0, 1e-15);
  EXPECT_NEAR(v.y, 1, 1e-15);
  EXPECT_NEAR(glm::length(q), 1.0, 1e-15);
  // zero axis -> identity
  const glm::dquat id = AxisAngleToQuat(glm::dvec4(0, 0, 0, 1.3));
  EXPECT_EQ(id.w, 1.0);
  EXPECT_EQ(id.x, 0.0);
  const glm::dvec4 aa_id = QuatToAxisAngle(glm::dquat(1, 0, 0, 0));
  EXPECT_EQ(aa_id, glm::dvec4(0, 0, 1, 0));
  // round trips; q and -q give the same axis-angle with the angle in [0, pi]
  std::mt19937_64 rng(9);
  std::normal_distribution<double> n(0, 1);
  std::uniform_real_distribution<double> ang(0.01, kPi - 0.01);
  for (int t = 0; t < 500; ++t) {
    const glm::dvec3 axis = glm::normalize(glm::dvec3(n(rng), n(rng), n(rng)));
    const double a = ang(rng);
    const glm::dquat r = AxisAngleToQuat(glm::dvec4(axis, a));
    for (const glm::dquat& qq : {r, -r, r * 4.0}) {
      const glm::dvec4 back = QuatToAxisAngle(qq);
      EXPECT_NEAR(back.w, a, 1e-12);
      EXPECT_NEAR(glm::distance(glm::dvec3(back), axis), 0.0, 1e-12);
    }
  }
}

TEST(RotationOrderTest, QuatToEulerNormalizesItsInput) {
  for (int o = 0; o < kRotationOrderCount; ++o) {
    const glm::dvec3 a(0.4, Repeats(o) && Odd(o) ? -1.0 : 1.0, -0.2);
    const glm::dvec3 b = QuatToEuler(EulerToQuat(a, o) * 2.5, o);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(b[k], a[k], 1e-12);
  }
}

}  // namespace
}  // namespace bonestream::scene
