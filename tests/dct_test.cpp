// The integer 16-point DCT of DCT coding mode (codec/dct.hpp) against a double-precision
// DCT-II written here, plus exactness, determinism and range checks.
#include "bonestream/codec/dct.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

namespace bonestream::codec {
namespace {

// Orthonormal DCT-II basis in double precision: the reference the integer table approximates.
double RefBasis(int k, int n) {
  const double c = k == 0 ? std::sqrt(1.0 / 16.0) : std::sqrt(2.0 / 16.0);
  return c * std::cos(std::numbers::pi * (2 * n + 1) * k / 32.0);
}

std::array<double, 16> RefForward(const DctSamples& x) {
  std::array<double, 16> out{};
  for (int k = 0; k < 16; ++k) {
    double s = 0;
    for (int n = 0; n < 16; ++n) s += RefBasis(k, n) * x[static_cast<size_t>(n)];
    out[static_cast<size_t>(k)] = s;
  }
  return out;
}

std::array<double, 16> RefInverse(const std::array<double, 16>& c) {
  std::array<double, 16> out{};
  for (int n = 0; n < 16; ++n) {
    double s = 0;
    for (int k = 0; k < 16; ++k) s += RefBasis(k, n) * c[static_cast<size_t>(k)];
    out[static_cast<size_t>(n)] = s;
  }
  return out;
}

TEST(DctBasis, MatchesTheRoundedCosineTable) {
  for (int k = 0; k < 16; ++k) {
    for (int n = 0; n < 16; ++n) {
      const double exact = RefBasis(k, n) * 16777216.0;
      EXPECT_LE(std::abs(kDctBasis[static_cast<size_t>(k)][static_cast<size_t>(n)] - exact), 0.5 + 1e-6)
          << "k=" << k << " n=" << n;
    }
  }
  EXPECT_EQ(kDctBasis[0][0], 4194304);  // 2^24 / 4 exactly
  EXPECT_EQ(kDctBasis[8][1], -4194304);  // sqrt(1/8) * cos(24 pi / 32) = -1/4 exactly
}

TEST(DctBasis, RowsAreNearlyOrthogonalAndAcRowsSumToZero) {
  for (int a = 0; a < 16; ++a) {
    int64_t row_sum = 0;
    for (int n = 0; n < 16; ++n) row_sum += kDctBasis[static_cast<size_t>(a)][static_cast<size_t>(n)];
    if (a > 0) {
      EXPECT_EQ(row_sum, 0) << "row " << a;  // a constant track has no AC at all
    }
    for (int b = 0; b < 16; ++b) {
      int64_t dot = 0;
      for (int n = 0; n < 16; ++n) {
        dot += int64_t{kDctBasis[static_cast<size_t>(a)][static_cast<size_t>(n)]} *
               kDctBasis[static_cast<size_t>(b)][static_cast<size_t>(n)];
      }
      const double expected = a == b ? 281474976710656.0 : 0.0;  // 2^48
      EXPECT_LE(std::abs(static_cast<double>(dot) - expected), 16.0 * 16777216.0) << a << "," << b;
    }
  }
}

TEST(Dct, HandComputedImpulse) {
  DctSamples x{};
  x[0] = 1;
  auto c = ForwardDct(x);
  ASSERT_TRUE(c.ok());
  // X[0] = round(2^22 / 2^20) = 4 sixteenths; X[1] = round(5903079 / 2^20) = round(5.63) = 6.
  EXPECT_EQ((*c)[0], 4);
  EXPECT_EQ((*c)[1], 6);
  EXPECT_EQ((*c)[15], 1);  // 581403 / 2^20 = 0.554 -> 1
  // A DC of 64 sixteenths (4 samples) is the constant 1.
  DctCoefficients dc{};
  dc[0] = 64;
  auto s = InverseDct(dc);
  ASSERT_TRUE(s.ok());
  for (int32_t v : *s) EXPECT_EQ(v, 1);
}

TEST(Dct, ConstantSegmentHasOnlyDc) {
  DctSamples x;
  x.fill(-1234);
  auto c = ForwardDct(x);
  ASSERT_TRUE(c.ok());
  EXPECT_EQ((*c)[0], -1234 * 4 * 16);
  for (int k = 1; k < 16; ++k) EXPECT_EQ((*c)[static_cast<size_t>(k)], 0);
  auto back = InverseDct(*c);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(*back, x);
}

TEST(Dct, ForwardMatchesDoubleReference) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 2000; ++trial) {
    const int32_t amp = trial % 2 ? 1 << 16 : kDctMaxSample;
    std::uniform_int_distribution<int32_t> d(-amp, amp);
    DctSamples x;
    for (auto& v : x) v = d(rng);
    auto c = ForwardDct(x);
    ASSERT_TRUE(c.ok());
    const auto ref = RefForward(x);
    // Rounding to 1/16 (1/32) plus the basis rounding (16 samples * amp * 2^-25).
    const double bound = 1.0 / 32 + 16.0 * amp / 33554432.0 + 1e-9;
    for (size_t k = 0; k < 16; ++k) EXPECT_LE(std::abs((*c)[k] / 16.0 - ref[k]), bound) << k;
  }
}

TEST(Dct, InverseMatchesDoubleReferenceRoundedToNearest) {
  std::mt19937_64 rng(11);
  std::uniform_int_distribution<int64_t> d(-(int64_t{1} << 24), int64_t{1} << 24);
  for (int trial = 0; trial < 2000; ++trial) {
    DctCoefficients c;
    std::array<double, 16> cd{};
    for (size_t k = 0; k < 16; ++k) {
      c[k] = d(rng) >> (k == 0 ? 0 : (trial % 8));  // AC usually smaller than DC
      cd[k] = c[k] / 16.0;
    }
    auto x = InverseDct(c);
    ASSERT_TRUE(x.ok());
    const auto ref = RefInverse(cd);
    double coef_abs = 0;
    for (auto v : cd) coef_abs += std::abs(v);
    const double bound = 0.5 + coef_abs / 33554432.0 + 1e-9;
    for (size_t n = 0; n < 16; ++n) EXPECT_LE(std::abs((*x)[n] - ref[n]), bound) << n;
  }
}

TEST(Dct, RoundTripIsExactForSamplesWithin2To16) {
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 20000; ++trial) {
    const int32_t amp = 1 << (trial % 17);
    std::uniform_int_distribution<int32_t> d(-amp, amp);
    DctSamples x;
    for (auto& v : x) v = d(rng);
    auto c = ForwardDct(x);
    ASSERT_TRUE(c.ok());
    auto back = InverseDct(*c);
    ASSERT_TRUE(back.ok());
    ASSERT_EQ(*back, x) << "trial " << trial;
  }
}

TEST(Dct, RoundTripNearlyExactAtFullRange) {
  std::mt19937_64 rng(5);
  std::uniform_int_distribution<int32_t> d(-kDctMaxSample, kDctMaxSample);
  int max_err = 0;
  for (int trial = 0; trial < 5000; ++trial) {
    DctSamples x;
    for (auto& v : x) v = d(rng);
    x[static_cast<size_t>(trial % 16)] = trial % 2 ? kDctMaxSample : -kDctMaxSample;
    auto c = ForwardDct(x);
    ASSERT_TRUE(c.ok());
    auto back = InverseDct(*c);
    ASSERT_TRUE(back.ok());
    for (size_t n = 0; n < 16; ++n) max_err = std::max(max_err, std::abs((*back)[n] - x[n]));
  }
  EXPECT_LE(max_err, 2);  // the documented bound at |x| <= 2^23 (SPEC-DCT.md §2.2)
}

TEST(Dct, OutOfRangeInputsAreErrors) {
  DctSamples x{};
  x[3] = kDctMaxSample + 1;
  auto c = ForwardDct(x);
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.error().code, ErrorCode::kOutOfRange);
  DctCoefficients big{};
  big[7] = -kDctMaxCoefficient - 1;
  auto s = InverseDct(big);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, ErrorCode::kCorrupt);
  big[7] = -kDctMaxCoefficient;  // the largest accepted value stays within 32 bits
  for (auto& v : big) v = kDctMaxCoefficient;
  EXPECT_TRUE(InverseDct(big).ok());
}

TEST(Dct, PaddingRepeatsTheLastSample) {
  const int32_t in[5] = {1, 2, 3, 4, 9};
  const DctSamples p = PadDctSegment(in, 5);
  for (int n = 0; n < 16; ++n) EXPECT_EQ(p[static_cast<size_t>(n)], n < 5 ? in[n] : 9);
  const int32_t one[1] = {-7};
  const DctSamples q = PadDctSegment(one, 1);
  for (int32_t v : q) EXPECT_EQ(v, -7);
}

}  // namespace
}  // namespace bonestream::codec
