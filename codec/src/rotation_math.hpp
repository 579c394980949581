// Sin, Cos, Acos and Atan2 of SPEC.md §6.6.8: the rotation arithmetic's four functions, built
// from binary64 + − × ÷ and sqrt alone (plus fmod, exact, for |x| > 2^20 in Sin/Cos), written
// operation by operation as the text specifies, so that every decoder following it computes
// the same bits on every C library and compiler (no FMA: the codec compiles with
// -ffp-contract=off). Inline: the interpolation loops (codec/src/euler.cpp) call them per bone
// and frame. Accuracy against long double libm (tests/rotation_math_test.cpp): Sin, Cos within
// 0.94 ulp for |x| ≤ 2^20, Acos 1.12 ulp, Atan2 1.45 ulp (measured maxima). The constants are
// those conformance/derive_trig_coefficients.cpp prints.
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

// sin(r + c) = r + ((r·z)·S(z) + (c − (z·0.5)·c)), z = r·r, |r| ≲ π/4, |c| ≤ ulp(r)
[[gnu::always_inline]] inline double SinKernel(double r, double c) {
  const double z = r * r;
  const double z2 = z * z;
  // Estrin: ((S1 + z·S2) + z2·(S3 + z·S4)) + (z2·z2)·(S5 + z·S6)
  const double p = ((-0x1.5555555555555p-3 + z * 0x1.1111111110b8fp-7) + z2 * (-0x1.a01a019e7b5d5p-13 + z * 0x1.71de378bcc9c1p-19)) + (z2 * z2) * (-0x1.ae5fffd81755bp-26 + z * 0x1.5e07167c67231p-33);
  return r + ((r * z) * p + (c - (z * 0.5) * c));
}

// cos(r + c) = w + ((((1 − w) − h) + (z·z)·C(z)) − r·c), h = z·0.5, w = 1 − h
[[gnu::always_inline]] inline double CosKernel(double r, double c) {
  const double z = r * r;
  const double z2 = z * z;
  // Estrin: ((C1 + z·C2) + z2·(C3 + z·C4)) + (z2·z2)·(C5 + z·C6)
  const double p = ((0x1.5555555555555p-5 + z * -0x1.6c16c16c16955p-10) + z2 * (0x1.a01a019f4a7f7p-16 + z * -0x1.27e4fa127110ap-22)) + (z2 * z2) * (0x1.1eeb634a813acp-29 + z * -0x1.9079998856e1bp-37);
  const double h = z * 0.5;
  const double w = 1.0 - h;
  return w + ((((1.0 - w) - h) + z2 * p) - r * c);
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

// Atan2's K table (SPEC.md §6.6.8): row j = 2·signbit(x) + swapped, column g = round(8a):
// atan c, π/2 − atan c, π − atan c, π/2 + atan c for c = kAtanC[g], as hi + lo.
inline constexpr double kAtanKHi[4][9] = {
    {0x0p+0, 0x0p+0, 0x1.f5b75f92c80ddp-3, 0x1.6f61941e4def1p-2, 0x1.dac670561bb4fp-2, 0x1.1e00babdefeb4p-1, 0x1.4978fa3269ee1p-1, 0x1.700a7c5784634p-1, 0x1.921fb54442d18p-1},
    {0x1.921fb54442d18p+0, 0x1.921fb54442d18p+0, 0x1.5368c951e9cfdp+0, 0x1.3647503caf55cp+0, 0x1.1b6e192ebbe44p+0, 0x1.031f57e54adbep+0, 0x1.dac670561bb4fp-1, 0x1.b434ee31013fdp-1, 0x1.921fb54442d18p-1},
    {0x1.921fb54442d18p+1, 0x1.921fb54442d18p+1, 0x1.72c43f4b1650ap+1, 0x1.643382c07913ap+1, 0x1.56c6e7397f5aep+1, 0x1.4a9f8694c6d6bp+1, 0x1.3fc176b7a856p+1, 0x1.361d162e61b8bp+1, 0x1.2d97c7f3321d2p+1},
    {0x1.921fb54442d18p+0, 0x1.921fb54442d18p+0, 0x1.d0d6a1369bd34p+0, 0x1.edf81a4bd64d4p+0, 0x1.0468a8ace4df6p+1, 0x1.109009519d639p+1, 0x1.1b6e192ebbe44p+1, 0x1.251279b802819p+1, 0x1.2d97c7f3321d2p+1}};
inline constexpr double kAtanKLo[4][9] = {
    {0x0p+0, 0x0p+0, 0x1.8ab6e3cf7afbdp-57, -0x1.c63aae6f6e918p-56, 0x1.a2b7f222f65e2p-56, -0x1.928df287a668fp-58, 0x1.2419a87f2a458p-56, -0x1.8c34d25aadef6p-56, 0x1.1a62633145c07p-55},
    {0x1.1a62633145c07p-54, 0x1.1a62633145c07p-54, -0x1.96f47948a99f1p-54, 0x1.17e21d9a42c9ap-55, 0x1.b1b466a88828ep-54, 0x1.338b4259c027p-54, 0x1.a2b7f222f65e2p-55, -0x1.0520d0701d877p-55, 0x1.1a62633145c07p-55},
    {0x1.1a62633145c07p-53, 0x1.1a62633145c07p-53, 0x1.c1b6f4f44e10bp-53, 0x1.a65371fe67254p-54, 0x1.660b64ece6f4bp-53, 0x1.26f6d2c582f3bp-53, -0x1.441a3bd3f1083p-58, 0x1.4be8fd7c9b7e6p-53, 0x1.a79394c9e8a0ap-54},
    {0x1.1a62633145c07p-54, 0x1.1a62633145c07p-54, -0x1.a23602a65700cp-57, 0x1.a8d3b7956a1c1p-54, 0x1.0620bf7406affp-55, 0x1.01398408cb59ep-54, 0x1.b1b466a88828ep-53, 0x1.6eaa5d3534893p-55, 0x1.a79394c9e8a0ap-54}};
inline constexpr double kAtanSigma[4] = {1.0, -1.0, -1.0, 1.0};
// c = g/8, except g = 1: c = 0 (b = a), so that no small result is a difference of larger terms
inline constexpr double kAtanC[9] = {0.0, 0.0, 0.25, 0.375, 0.5, 0.625, 0.75, 0.875, 1.0};
inline constexpr double kSign[2] = {1.0, -1.0};  // by a sign bit

// atan b − b = (b·z)·T(z), z = b·b, |b| ≤ 3/16
[[gnu::always_inline]] inline double AtanTail(double b) {
  const double z = b * b;
  const double z2 = z * z, z4 = z2 * z2;
  // Estrin: ((T1 + z·T2) + z2·(T3 + z·T4)) + z4·(((T5 + z·T6) + z2·(T7 + z·T8)))
  const double p = ((-0x1.5555555555555p-2 + z * 0x1.999999999979bp-3) + z2 * (-0x1.249249244979cp-3 + z * 0x1.c71c71485df76p-4)) +
                   z4 * ((-0x1.745ce103839ecp-4 + z * 0x1.3b070b7ed0397p-4) + z2 * (-0x1.0f6cc46a53343p-4 + z * 0x1.a851135295149p-5));
  return (b * z) * p;
}

[[gnu::always_inline]] inline double Atan2(double y, double x) {
  if (std::isnan(x) || std::isnan(y)) return x + y;
  const double ax = std::fabs(x), ay = std::fabs(y);
  const int nx = std::signbit(x) ? 1 : 0, ny = std::signbit(y) ? 1 : 0;
  double r;
  if (ay == 0) {
    r = nx ? kPiHi : 0.0;
  } else if (ax == std::numeric_limits<double>::infinity()) {
    if (ay == ax) r = nx ? kThreePiO4 : kPiO4Hi;
    else r = nx ? kPiHi : 0.0;
  } else if (ay == std::numeric_limits<double>::infinity() || ax == 0) {
    r = kPiO2Hi;
  } else {
    const int w = ay > ax ? 1 : 0;  // swapped: atan(ay/ax) = π/2 − atan(ax/ay)
    const double pair[2] = {ay, ax};
    const double a = pair[w] / pair[1 - w];  // in [0, 1]
    const int g = static_cast<int>(a * 8.0 + 0.5);  // 0..8, truncated
    const double c = kAtanC[g];
    const double b = (a - c) / (1.0 + a * c);
    const int j = 2 * nx + w;
    const double s = kAtanSigma[j];
    r = kAtanKHi[j][g] + (b * s + (AtanTail(b) * s + kAtanKLo[j][g]));
  }
  return r * kSign[ny];
}

// asin s − s = (s·z)·A(z), z = s·s ≤ 1/4, A in Estrin form:
// ((q0 + z4·q1) + z8·q2), q0 = (A1 + z·A2) + z2·(A3 + z·A4), q1 and q2 likewise of A5..A8, A9..A12
[[gnu::always_inline]] inline double AsinPoly(double z) {
  const double z2 = z * z, z4 = z2 * z2, z8 = z4 * z4;
  const double q0 = (0x1.555555555554fp-3 + z * 0x1.3333333336da5p-4) + z2 * (0x1.6db6db684b70cp-5 + z * 0x1.f1c71f9524cfap-6);
  const double q1 = (0x1.6e8b2b3b2d353p-6 + z * 0x1.1c593c7a6bda7p-6) + z2 * (0x1.c87265cee3568p-7 + z * 0x1.8522de9a6dad7p-7);
  const double q2 = (0x1.ff5fbc09d40f8p-8 + z * 0x1.06b9da85cc237p-6) + z2 * (-0x1.6039b0b746e95p-7 + z * 0x1.cd864face5e8p-6);
  return (q0 + z4 * q1) + z8 * q2;
}

// asin √z for z in (0, 1/4], s = sqrt(z): 2·asin √z = 2·(sh + (c + (s·z)·A(z))), sh = s's
// upper 26 bits (Veltkamp split), c = (z − sh·sh) / (s + sh).
[[gnu::always_inline]] inline double TwiceAsinSqrt(double z) {
  const double s = std::sqrt(z);
  const double v = s * 134217729.0;  // 2^27 + 1
  const double sh = v - (v - s);
  const double c = (z - sh * sh) / (s + sh);
  const double p = AsinPoly(z);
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
  const double p = AsinPoly(z);
  return kPiO2Hi - (d + ((d * z) * p - kPiO2Lo));
}

}  // namespace bonestream::codec::rotation_math
