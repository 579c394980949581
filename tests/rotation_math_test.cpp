// SPEC.md §6.6.8's Sin, Cos, Acos, Atan2 as the codec implements them
// (codec/src/rotation_math.hpp): accuracy against long double libm (an independent, more
// precise implementation) on sampled and edge arguments, the exact values and symmetries the
// text implies, and the C99 Annex F special cases of atan2 that the text reproduces.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "../codec/src/rotation_math.hpp"

namespace bonestream::codec::rotation_math {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr long double kPiL = 3.141592653589793238462643383279502884L;

uint64_t Bits(double v) {
  uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

// |got − want| in units of the last place of want rounded to binary64.
double Ulps(double got, long double want) {
  const double w = std::fabs(static_cast<double>(want));
  const double ulp = w == 0 ? std::numeric_limits<double>::denorm_min() : std::nextafter(w, kInf) - w;
  return static_cast<double>(fabsl(static_cast<long double>(got) - want) / ulp);
}

struct Worst {
  double ulps = 0, at = 0, at2 = 0;
  void Add(double e, double x, double y = 0) {
    if (e > ulps) {
      ulps = e;
      at = x;
      at2 = y;
    }
  }
};

// Arguments for Sin/Cos: uniform near the decoder's angles, wide, tiny, and the doubles
// nearest k·π/2 (the hardest reductions) up to the Cody–Waite limit 2^20.
std::vector<double> AngleArguments() {
  std::mt19937_64 rng(615);
  std::vector<double> x = {0.0, -0.0, 1e-300, -1e-300, 4.9e-324, 1e-8, 0.5, 1.0, 0x1p-27, 0x1p+20, -0x1p+20};
  std::uniform_real_distribution<double> near(-8.0, 8.0), wide(-0x1p+20, 0x1p+20), unit(-1.0, 1.0);
  for (int i = 0; i < 150000; ++i) {
    x.push_back(near(rng));
    x.push_back(wide(rng));
    x.push_back(std::ldexp(unit(rng), -static_cast<int>(rng() % 80)));
  }
  for (int k = 1; k < 40000; k += (k < 2000 ? 1 : 37)) {
    const double m = static_cast<double>(k * (kPiL / 2));
    for (double v : {m, std::nextafter(m, kInf), std::nextafter(m, -kInf), -m}) x.push_back(v);
  }
  for (int k : {123457, 543211, 666666}) x.push_back(static_cast<double>(k * (kPiL / 2)));
  return x;
}

TEST(RotationMath, SinCosWithinOneUlpOfLongDouble) {
  Worst s, c;
  size_t n = 0;
  for (double x : AngleArguments()) {
    s.Add(Ulps(Sin(x), sinl(x)), x);
    c.Add(Ulps(Cos(x), cosl(x)), x);
    double ss, cc;
    SinCos(x, &ss, &cc);
    ASSERT_EQ(Bits(ss), Bits(Sin(x))) << x;
    ASSERT_EQ(Bits(cc), Bits(Cos(x))) << x;
    ++n;
  }
  EXPECT_GT(n, 450000u);
  EXPECT_LE(s.ulps, 1.0) << "Sin at " << s.at;
  EXPECT_LE(c.ulps, 1.0) << "Cos at " << c.at;
}

TEST(RotationMath, AcosWithinTwoUlpsOfLongDouble) {
  std::mt19937_64 rng(616);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Worst w;
  std::vector<double> d = {0.0, -0.0, 0.5, -0.5, std::nextafter(0.5, 1.0), std::nextafter(-0.5, -1.0), 1.0 - 1e-12,
                           std::nextafter(1.0, 0.0), std::nextafter(-1.0, 0.0), 1e-300};
  for (int i = 0; i < 100000; ++i) {
    d.push_back(unit(rng));
    const double near_one = 1.0 - std::ldexp(static_cast<double>(rng() % 4096 + 1), -static_cast<int>(rng() % 52) - 1);
    d.push_back(near_one);
    d.push_back(-near_one);
  }
  for (double v : d) w.Add(Ulps(Acos(v), acosl(v)), v);
  EXPECT_LE(w.ulps, 2.0) << "Acos at " << w.at;
}

TEST(RotationMath, Atan2WithinTwoUlpsOfLongDoubleInEveryQuadrant) {
  std::mt19937_64 rng(617);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Worst w;
  auto check = [&](double y, double x) { w.Add(Ulps(Atan2(y, x), atan2l(y, x)), y, x); };
  for (int i = 0; i < 120000; ++i) {
    const double y = unit(rng), x = unit(rng);
    check(y, x);
    check(std::ldexp(y, -static_cast<int>(rng() % 60)), x);  // near the axes and ±π
    check(y, std::ldexp(x, -static_cast<int>(rng() % 60)));
    // around the table's bounds (2g − 1)/16 of min/max(|y|, |x|), and |y| = |x|
    const double bound = static_cast<double>(2 * (rng() % 9) + 1) / 16.0;
    const double ratio = rng() % 2 ? bound : 1.0 / bound;
    const double b = ratio * (1.0 + unit(rng) * 1e-3);
    check(b * std::fabs(x) * (y < 0 ? -1 : 1), x);
  }
  for (double big : {1e300, 1e-300, 4.9e-324}) {
    check(big, 1.0);
    check(1.0, big);
    check(-big, -1.0);
  }
  EXPECT_LE(w.ulps, 2.0) << "Atan2(" << w.at << ", " << w.at2 << ")";
}

TEST(RotationMath, ExactValuesAndSignsOfZero) {
  EXPECT_EQ(Bits(Sin(0.0)), Bits(0.0));
  EXPECT_EQ(Bits(Sin(-0.0)), Bits(-0.0));
  EXPECT_EQ(Cos(0.0), 1.0);
  EXPECT_EQ(Cos(-0.0), 1.0);
  EXPECT_EQ(Bits(Sin(1e-300)), Bits(1e-300));  // sin x = x below 2^-26
  EXPECT_EQ(Cos(1e-9), 1.0);
  EXPECT_EQ(Bits(Acos(1.0)), Bits(0.0));
  EXPECT_EQ(Acos(-1.0), kPiHi);
  EXPECT_EQ(Acos(0.0), kPiO2Hi);
  EXPECT_EQ(Acos(-0.0), kPiO2Hi);
  // the nearest binary64 to π/2, π/4, π: what glibc returns too
  EXPECT_EQ(kPiO2Hi, static_cast<double>(kPiL / 2));
  EXPECT_EQ(kPiHi, static_cast<double>(kPiL));
  EXPECT_EQ(kPiO4Hi, static_cast<double>(kPiL / 4));
  EXPECT_EQ(kThreePiO4, static_cast<double>(3 * kPiL / 4));
  EXPECT_EQ(Atan2(1.0, 1.0), kPiO4Hi);
  EXPECT_EQ(Bits(Sin(-0x1p-28)), Bits(-0x1p-28));
  EXPECT_EQ(Cos(-0x1p-28), 1.0);
}

TEST(RotationMath, Atan2AxesZerosInfinitiesAndNaN) {
  // C99 Annex F (glibc's results), which SPEC.md §6.6.8 reproduces
  EXPECT_EQ(Bits(Atan2(0.0, 1.0)), Bits(0.0));
  EXPECT_EQ(Bits(Atan2(-0.0, 1.0)), Bits(-0.0));
  EXPECT_EQ(Bits(Atan2(0.0, 0.0)), Bits(0.0));
  EXPECT_EQ(Bits(Atan2(-0.0, 0.0)), Bits(-0.0));
  EXPECT_EQ(Atan2(0.0, -0.0), kPiHi);
  EXPECT_EQ(Atan2(-0.0, -0.0), -kPiHi);
  EXPECT_EQ(Atan2(0.0, -2.0), kPiHi);
  EXPECT_EQ(Atan2(-0.0, -2.0), -kPiHi);
  EXPECT_EQ(Atan2(3.0, 0.0), kPiO2Hi);
  EXPECT_EQ(Atan2(3.0, -0.0), kPiO2Hi);
  EXPECT_EQ(Atan2(-3.0, 0.0), -kPiO2Hi);
  EXPECT_EQ(Atan2(kInf, 5.0), kPiO2Hi);
  EXPECT_EQ(Atan2(-kInf, -5.0), -kPiO2Hi);
  EXPECT_EQ(Atan2(kInf, kInf), kPiO4Hi);
  EXPECT_EQ(Atan2(kInf, -kInf), kThreePiO4);
  EXPECT_EQ(Atan2(-kInf, -kInf), -kThreePiO4);
  EXPECT_EQ(Bits(Atan2(5.0, kInf)), Bits(0.0));
  EXPECT_EQ(Bits(Atan2(-5.0, kInf)), Bits(-0.0));
  EXPECT_EQ(Atan2(5.0, -kInf), kPiHi);
  EXPECT_EQ(Atan2(-5.0, -kInf), -kPiHi);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(std::isnan(Atan2(nan, 1.0)));
  EXPECT_TRUE(std::isnan(Atan2(1.0, nan)));
  EXPECT_TRUE(std::isnan(Sin(nan)));
  EXPECT_TRUE(std::isnan(Sin(kInf)));
  EXPECT_TRUE(std::isnan(Cos(-kInf)));
  EXPECT_TRUE(std::isnan(Acos(nan)));
  EXPECT_TRUE(std::isnan(Acos(1.0000000000000002)));
  EXPECT_TRUE(std::isnan(Acos(-2.0)));
  // and glibc agrees on every exact case above
  for (double y : {0.0, -0.0, 3.0, -3.0, kInf, -kInf})
    for (double x : {0.0, -0.0, 2.0, -2.0, kInf, -kInf}) {
      if (y == 0 || x == 0 || std::isinf(x) || std::isinf(y)) {
        EXPECT_EQ(Bits(Atan2(y, x)), Bits(std::atan2(y, x))) << y << " " << x;
      }
    }
}

TEST(RotationMath, SymmetriesHoldBitForBit) {
  std::mt19937_64 rng(618);
  std::uniform_real_distribution<double> any(-100.0, 100.0), unit(-1.0, 1.0);
  for (int i = 0; i < 20000; ++i) {
    const double x = any(rng);
    ASSERT_EQ(Bits(Sin(-x)), Bits(-Sin(x))) << x;
    ASSERT_EQ(Bits(Cos(-x)), Bits(Cos(x))) << x;
    const double y = unit(rng), z = unit(rng);
    ASSERT_EQ(Bits(Atan2(-y, z)), Bits(-Atan2(y, z))) << y << " " << z;
    // π − atan2(y, |x|) and atan2(y, −|x|) agree within an ulp of π
    EXPECT_NEAR(Atan2(std::fabs(y), -std::fabs(z)), kPiHi - Atan2(std::fabs(y), std::fabs(z)), 4.5e-16);
    // Pythagoras and acos ∘ cos on [0, π]
    const double s = Sin(x), c = Cos(x);
    EXPECT_NEAR(s * s + c * c, 1.0, 4.5e-16);
    const double t = std::fabs(unit(rng)) * 3.1;
    EXPECT_NEAR(Acos(Cos(t)), t, 1e-7 + 1e-15 / std::max(1e-8, Sin(t)));
  }
}

TEST(RotationMath, TheUnreducedFastPathIsTheSameFunction) {
  // |x| < kNoReduce skips Reduce (k = 0 there: r = x, c = 0); the result must be Reduce's.
  std::mt19937_64 rng(619);
  std::uniform_real_distribution<double> u(-kNoReduce, kNoReduce);
  std::vector<double> xs = {kTiny, -kTiny, std::nextafter(kNoReduce, 0.0), -std::nextafter(kNoReduce, 0.0), 0.5, -0.25};
  for (int i = 0; i < 50000; ++i) xs.push_back(u(rng));
  for (double x : xs) {
    if (std::fabs(x) < kTiny) continue;
    ASSERT_EQ(Bits(Sin(x)), Bits(SinReduced(x))) << x;
    ASSERT_EQ(Bits(Cos(x)), Bits(CosReduced(x))) << x;
  }
  // and just above it Sin is SinReduced by definition
  EXPECT_EQ(Bits(Sin(kNoReduce)), Bits(SinReduced(kNoReduce)));
}

TEST(RotationMath, BeyondTwoToTheTwentyTheArgumentIsReducedByExactFmod) {
  for (double x : {0x1p+20 + 0.5, -0x1p+20 - 3.0, 1e7, -3.3e15, 1e300, -1.7976931348623157e308}) {
    const double m = std::fmod(x, 2.0 * kPiHi);
    EXPECT_EQ(Bits(Sin(x)), Bits(Sin(m))) << x;
    EXPECT_EQ(Bits(Cos(x)), Bits(Cos(m))) << x;
    EXPECT_LE(std::fabs(Sin(x)), 1.0);
  }
  // below the limit it is Cody–Waite: accurate where fmod by 2·PI_hi would not be
  const double x = 0x1p+20;
  EXPECT_LE(Ulps(Sin(x), sinl(x)), 1.0);
  EXPECT_GT(Ulps(Sin(std::fmod(x, 2.0 * kPiHi)), sinl(x)), 10.0);
}

}  // namespace
}  // namespace bonestream::codec::rotation_math
