// Sin, Cos, Acos and Atan2 of SPEC.md §6.6.8: the rotation arithmetic's four functions, built
// from binary64 + − × ÷ and sqrt alone (plus fmod, exact, for |x| > 2^20 in Sin/Cos), written
// operation by operation as the text specifies, so that every decoder following it computes
// the same bits on every C library and compiler (no FMA: the codec compiles with
// -ffp-contract=off). Inline: the interpolation loops (codec/src/euler.cpp) call them per bone
// and frame. Accuracy (tests/rotation_math_test.cpp, against long double libm): within 1 ulp
// measured for |x| ≤ 2^20 (Sin, Cos) and everywhere (Acos, Atan2). The coefficients are those
// conformance/derive_trig_coefficients.cpp prints.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

namespace bonestream::codec::rotation_math {

// Cody–Waite π/2 = kP1 + kP2 + kP3 + kP4 (33, 33, 33 bits: k·kP1, k·kP2, k·kP3 are exact for
// |k| < 2^20; kP4 the next bits, rounded).
inline constexpr double kP1 = 0x1.921fb544p+0;
inline constexpr double kP2 = 0x1.0b4611a6p-34;
inline constexpr double kP3 = 0x1.3198a2ep-69;
inline constexpr double kP4 = 0x1.b839a252049cp-104;
inline constexpr double kTwoOverPi = 0x1.45f306dc9c883p-1;
inline constexpr double kRound = 0x1.8p+52;  // (v + kRound) − kRound: v rounded to an integer
inline constexpr double kReduceLimit = 0x1p+20;
inline constexpr double kTiny = 0x1p-27;  // |x| < kTiny: Sin x = x, Cos x = 1
inline constexpr double kPiO2Hi = 0x1.921fb54442d18p+0, kPiO2Lo = 0x1.1a62633145c07p-54;
inline constexpr double kPiHi = 0x1.921fb54442d18p+1, kPiLo = 0x1.1a62633145c07p-53;
inline constexpr double kPiO4Hi = 0x1.921fb54442d18p-1, kPiO4Lo = 0x1.1a62633145c07p-55;
inline constexpr double kThreePiO4 = 0x1.2d97c7f3321d2p+1;
inline constexpr double kAtanHalfHi = 0x1.dac670561bb4fp-2, kAtanHalfLo = 0x1.a2b7f222f65e2p-56;
inline constexpr double kAtan3HalvesHi = 0x1.f730bd281f69bp-1, kAtan3HalvesLo = 0x1.007887af0cbbdp-56;

// sin(r + c) = r + ((r·z)·S(z) + (c − (z·0.5)·c)), z = r·r, |r| ≲ π/4, |c| ≤ ulp(r)
[[gnu::always_inline]] inline double SinKernel(double r, double c) {
  const double z = r * r;
  const double p = -0x1.5555555555555p-3 +
                   z * (0x1.1111111110b8fp-7 +
                        z * (-0x1.a01a019e7b5d5p-13 +
                             z * (0x1.71de378bcc9c1p-19 + z * (-0x1.ae5fffd81755bp-26 + z * 0x1.5e07167c67231p-33))));
  return r + ((r * z) * p + (c - (z * 0.5) * c));
}

// cos(r + c) = w + ((((1 − w) − h) + (z·z)·C(z)) − r·c), h = z·0.5, w = 1 − h
[[gnu::always_inline]] inline double CosKernel(double r, double c) {
  const double z = r * r;
  const double p = 0x1.5555555555555p-5 +
                   z * (-0x1.6c16c16c16955p-10 +
                        z * (0x1.a01a019f4a7f7p-16 +
                             z * (-0x1.27e4fa127110ap-22 + z * (0x1.1eeb634a813acp-29 + z * -0x1.9079998856e1bp-37))));
  const double h = z * 0.5;
  const double w = 1.0 - h;
  return w + ((((1.0 - w) - h) + (z * z) * p) - r * c);
}

struct Reduced {
  double r, c;  // x − k·π/2 ≈ r + c
  int q;        // k mod 4
};

// Reduce(x) for finite x (the caller maps inf and NaN to NaN).
[[gnu::always_inline]] inline Reduced Reduce(double x) {
  if (!(x <= kReduceLimit && x >= -kReduceLimit)) x = std::fmod(x, 2.0 * kPiHi);  // exact
  const double k = (x * kTwoOverPi + kRound) - kRound;
  const double r1 = x - k * kP1;  // exact
  const double t = k * kP2;       // exact
  const double r2 = r1 - t;
  const double v = r2 - r1;
  const double e = (r1 - (r2 - v)) + (-t - v);  // r1 − t = r2 + e exactly (two-sum)
  const double u = (e - k * kP3) - k * kP4;
  const double r = r2 + u;
  const double w = r - r2;
  const double c = (r2 - (r - w)) + (u - w);  // r2 + u = r + c exactly (two-sum)
  return {r, c, static_cast<int>(static_cast<int64_t>(k) & 3)};
}

// Quadrant selection without a branch: the kernel q's low bit picks, then a multiplication by
// ±1.0 (exactly the spec's negation, signs of zero included).
[[gnu::always_inline]] inline double Quadrant(double first, double second, int q, int negate_from) {
  const double pick[2] = {first, second};
  return pick[q & 1] * (((q + negate_from) & 2) ? -1.0 : 1.0);
}

// Sin through Reduce, for every finite x with |x| ≥ kTiny.
[[gnu::always_inline]] inline double SinReduced(double x) {
  const Reduced d = Reduce(x);
  return Quadrant(SinKernel(d.r, d.c), CosKernel(d.r, d.c), d.q, 0);
}
[[gnu::always_inline]] inline double CosReduced(double x) {
  const Reduced d = Reduce(x);
  return Quadrant(CosKernel(d.r, d.c), SinKernel(d.r, d.c), d.q, 1);
}

// |x| < kNoReduce: k = 0 in Reduce, which then gives r = x, c = 0 exactly, so the kernels
// alone are the same function (tests/rotation_math_test.cpp checks it against SinReduced).
inline constexpr double kNoReduce = 0.78;

[[gnu::always_inline]] inline double Sin(double x) {
  if (!std::isfinite(x)) return x - x;  // NaN
  if (x < kTiny && x > -kTiny) return x;  // sin x = x rounded; keeps −0
  if (x < kNoReduce && x > -kNoReduce) return SinKernel(x, 0.0);
  return SinReduced(x);
}

[[gnu::always_inline]] inline double Cos(double x) {
  if (!std::isfinite(x)) return x - x;
  if (x < kTiny && x > -kTiny) return 1.0;
  if (x < kNoReduce && x > -kNoReduce) return CosKernel(x, 0.0);
  return CosReduced(x);
}

// *s = Sin(x), *c = Cos(x) bit for bit, one reduction.
[[gnu::always_inline]] inline void SinCos(double x, double* s, double* c) {
  if (!std::isfinite(x)) {
    *s = *c = x - x;
    return;
  }
  if (x < kTiny && x > -kTiny) {
    *s = x;
    *c = 1.0;
    return;
  }
  if (x < kNoReduce && x > -kNoReduce) {
    *s = SinKernel(x, 0.0);
    *c = CosKernel(x, 0.0);
    return;
  }
  const Reduced d = Reduce(x);
  const double sk = SinKernel(d.r, d.c), ck = CosKernel(d.r, d.c);
  *s = Quadrant(sk, ck, d.q, 0);
  *c = Quadrant(ck, sk, d.q, 1);
}

// atan b − b = (b·z)·T(z), z = b·b, |b| ≤ 7/16
[[gnu::always_inline]] inline double AtanTail(double b) {
  const double z = b * b;
  const double p =
      -0x1.5555555555555p-2 +
      z * (0x1.99999999998c5p-3 +
           z * (-0x1.2492492485514p-3 +
                z * (0x1.c71c71bd2c65fp-4 +
                     z * (-0x1.745d154cb0affp-4 +
                          z * (0x1.3b1375d35f6a5p-4 +
                               z * (-0x1.110c9d417a0d6p-4 +
                                    z * (0x1.e17087f0cbbbfp-5 +
                                         z * (-0x1.ab59ec37040bp-5 +
                                              z * (0x1.7002752b88ab3p-5 + z * (-0x1.0f650a1288673p-5 + z * 0x1.e41ffffc5297ep-7))))))))));
  return (b * z) * p;
}

// The five argument regions of Atan2 (a = |y| / |x|, bounds 7/16, 11/16, 19/16, 39/16):
// b = (a·kM1 − kM0) / (kN0 + a·kN1), atan a = kHi + (b + (AtanTail(b) + kLo)). Region 0 is
// b = a, region 4 b = −1/a. Tables instead of branches: the region is data, not control.
inline constexpr double kAtanM1[5] = {1.0, 2.0, 1.0, 1.0, 0.0};
inline constexpr double kAtanM0[5] = {0.0, 1.0, 1.0, 1.5, 1.0};
inline constexpr double kAtanN0[5] = {1.0, 2.0, 1.0, 1.0, 0.0};
inline constexpr double kAtanN1[5] = {0.0, 1.0, 1.0, 1.5, 1.0};
inline constexpr double kAtanHi[5] = {0.0, kAtanHalfHi, kPiO4Hi, kAtan3HalvesHi, kPiO2Hi};
inline constexpr double kAtanLo[5] = {0.0, kAtanHalfLo, kPiO4Lo, kAtan3HalvesLo, kPiO2Lo};
inline constexpr double kAtanBase[2] = {0.0, kPiHi};   // by signbit(x)
inline constexpr double kAtanSlope[2] = {-1.0, 1.0};   // by signbit(x)
inline constexpr double kAtanLoPi[2] = {0.0, kPiLo};   // by signbit(x)
inline constexpr double kSign[2] = {1.0, -1.0};        // by a sign bit

[[gnu::always_inline]] inline double Atan2(double y, double x) {
  if (std::isnan(x) || std::isnan(y)) return x + y;
  const double ax = std::fabs(x), ay = std::fabs(y);
  const int x_neg = std::signbit(x) ? 1 : 0, y_neg = std::signbit(y) ? 1 : 0;
  double r;
  if (ay == 0) {
    r = kAtanBase[x_neg];
  } else if (ax == std::numeric_limits<double>::infinity()) {
    if (ay == ax) r = x_neg ? kThreePiO4 : kPiO4Hi;
    else r = kAtanBase[x_neg];
  } else if (ay == std::numeric_limits<double>::infinity() || ax == 0) {
    r = kPiO2Hi;
  } else {
    double a = ay / ax;
    if (a > 0x1p+60) a = 0x1p+60;  // atan a rounds to PIO2_hi beyond; keeps a finite
    const int g = (a > 0x1.cp-2) + (a > 0x1.6p-1) + (a > 0x1.3p+0) + (a > 0x1.38p+1);
    const double b = (a * kAtanM1[g] - kAtanM0[g]) / (kAtanN0[g] + a * kAtanN1[g]);
    const double t = kAtanHi[g] + (b + (AtanTail(b) + kAtanLo[g]));
    r = kAtanBase[x_neg] - (t * kAtanSlope[x_neg] - kAtanLoPi[x_neg]);  // t, or π − t
  }
  return r * kSign[y_neg];
}

// asin √z for z in (0, 1/4], s = sqrt(z): 2·asin √z = 2·(sh + (c + (s·z)·A(z))), sh = s's
// upper 26 bits (Veltkamp split), c = (z − sh·sh) / (s + sh).
[[gnu::always_inline]] inline double TwiceAsinSqrt(double z) {
  const double s = std::sqrt(z);
  const double v = s * 134217729.0;  // 2^27 + 1
  const double sh = v - (v - s);
  const double c = (z - sh * sh) / (s + sh);
  const double p =
      0x1.555555555554fp-3 +
      z * (0x1.3333333336da5p-4 +
           z * (0x1.6db6db684b70cp-5 +
                z * (0x1.f1c71f9524cfap-6 +
                     z * (0x1.6e8b2b3b2d353p-6 +
                          z * (0x1.1c593c7a6bda7p-6 +
                               z * (0x1.c87265cee3568p-7 +
                                    z * (0x1.8522de9a6dad7p-7 +
                                         z * (0x1.ff5fbc09d40f8p-8 +
                                              z * (0x1.06b9da85cc237p-6 + z * (-0x1.6039b0b746e95p-7 + z * 0x1.cd864face5e8p-6))))))))));
  return 2.0 * (sh + (c + (s * z) * p));
}

[[gnu::always_inline]] inline double Acos(double d) {
  if (std::isnan(d)) return d + d;
  if (d > 1.0 || d < -1.0) return std::numeric_limits<double>::quiet_NaN();
  if (d == 1.0) return 0.0;
  if (d == -1.0) return kPiHi;
  if (d > 0.5) return TwiceAsinSqrt((1.0 - d) * 0.5);
  if (d < -0.5) return kPiHi - (TwiceAsinSqrt((1.0 + d) * 0.5) - kPiLo);
  // acos d = π/2 − asin d, asin d = d + (d·z)·A(z), z = d·d
  const double z = d * d;
  const double p =
      0x1.555555555554fp-3 +
      z * (0x1.3333333336da5p-4 +
           z * (0x1.6db6db684b70cp-5 +
                z * (0x1.f1c71f9524cfap-6 +
                     z * (0x1.6e8b2b3b2d353p-6 +
                          z * (0x1.1c593c7a6bda7p-6 +
                               z * (0x1.c87265cee3568p-7 +
                                    z * (0x1.8522de9a6dad7p-7 +
                                         z * (0x1.ff5fbc09d40f8p-8 +
                                              z * (0x1.06b9da85cc237p-6 + z * (-0x1.6039b0b746e95p-7 + z * 0x1.cd864face5e8p-6))))))))));
  return kPiO2Hi - (d + ((d * z) * p - kPiO2Lo));
}

}  // namespace bonestream::codec::rotation_math
