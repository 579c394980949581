// SPEC.md §6.5 / §6.6 written out again from the text alone (not from codec/src/euler.cpp or
// the decoder): every interpolated frame of every BBA conformance stream, computed here from
// the decoder's key frames, must equal the expected dump bit for bit, and the sum
// order of N in QuatToMat must matter (the textbook order gives other bits on
// rotation_orders_24.bba), so the text's order is the one that reproduces the suite. Streams
// with linear interpolation (header extension 6) take §6.5's InterpolateLinear, and must not
// match the slerp.
// §6.6.8's Sin, Cos, Acos, Atan2 are written out here too (not taken from
// codec/src/rotation_math.hpp); the C library's functions in their place give other bits on
// some frames, but within the tolerance of §6.6.7.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <filesystem>
#include <sstream>

#include "../conformance/conformance_common.hpp"
#include "bonestream/codec/file_io.hpp"

namespace bonestream::conformance {
namespace {

namespace fs = std::filesystem;
using Q = std::array<double, 4>;
using M3 = std::array<std::array<double, 3>, 3>;

// §6.6.8, from the text: constants, Reduce, Sin, Cos, Atan2, Acos.
namespace spec {

constexpr double P1 = 0x1.921fb544p+0, P2 = 0x1.0b4611a6p-34, P3 = 0x1.3198a2ep-69, P4 = 0x1.b839a252049cp-104;
constexpr double TWO_OVER_PI = 0x1.45f306dc9c883p-1;
constexpr double PIO2_hi = 0x1.921fb54442d18p+0, PIO2_lo = 0x1.1a62633145c07p-54;
constexpr double PI_hi = 0x1.921fb54442d18p+1, PI_lo = 0x1.1a62633145c07p-53;
constexpr double PIO4_hi = 0x1.921fb54442d18p-1, PIO4_lo = 0x1.1a62633145c07p-55;
constexpr double THREE_PIO4 = 0x1.2d97c7f3321d2p+1;
constexpr double S[] = {-0x1.5555555555555p-3, 0x1.1111111110b8fp-7, -0x1.a01a019e7b5d5p-13,
                        0x1.71de378bcc9c1p-19, -0x1.ae5fffd81755bp-26, 0x1.5e07167c67231p-33};
constexpr double C[] = {0x1.5555555555555p-5, -0x1.6c16c16c16955p-10, 0x1.a01a019f4a7f7p-16,
                        -0x1.27e4fa127110ap-22, 0x1.1eeb634a813acp-29, -0x1.9079998856e1bp-37};
constexpr double T[] = {-0x1.5555555555555p-2, 0x1.999999999979bp-3, -0x1.249249244979cp-3, 0x1.c71c71485df76p-4,
                        -0x1.745ce103839ecp-4, 0x1.3b070b7ed0397p-4, -0x1.0f6cc46a53343p-4, 0x1.a851135295149p-5};
constexpr double KHI[4][9] = {{0x0p+0, 0x0p+0, 0x1.f5b75f92c80ddp-3, 0x1.6f61941e4def1p-2, 0x1.dac670561bb4fp-2, 0x1.1e00babdefeb4p-1, 0x1.4978fa3269ee1p-1, 0x1.700a7c5784634p-1, 0x1.921fb54442d18p-1},
                              {0x1.921fb54442d18p+0, 0x1.921fb54442d18p+0, 0x1.5368c951e9cfdp+0, 0x1.3647503caf55cp+0, 0x1.1b6e192ebbe44p+0, 0x1.031f57e54adbep+0, 0x1.dac670561bb4fp-1, 0x1.b434ee31013fdp-1, 0x1.921fb54442d18p-1},
                              {0x1.921fb54442d18p+1, 0x1.921fb54442d18p+1, 0x1.72c43f4b1650ap+1, 0x1.643382c07913ap+1, 0x1.56c6e7397f5aep+1, 0x1.4a9f8694c6d6bp+1, 0x1.3fc176b7a856p+1, 0x1.361d162e61b8bp+1, 0x1.2d97c7f3321d2p+1},
                              {0x1.921fb54442d18p+0, 0x1.921fb54442d18p+0, 0x1.d0d6a1369bd34p+0, 0x1.edf81a4bd64d4p+0, 0x1.0468a8ace4df6p+1, 0x1.109009519d639p+1, 0x1.1b6e192ebbe44p+1, 0x1.251279b802819p+1, 0x1.2d97c7f3321d2p+1}};
constexpr double KLO[4][9] = {{0x0p+0, 0x0p+0, 0x1.8ab6e3cf7afbdp-57, -0x1.c63aae6f6e918p-56, 0x1.a2b7f222f65e2p-56, -0x1.928df287a668fp-58, 0x1.2419a87f2a458p-56, -0x1.8c34d25aadef6p-56, 0x1.1a62633145c07p-55},
                              {0x1.1a62633145c07p-54, 0x1.1a62633145c07p-54, -0x1.96f47948a99f1p-54, 0x1.17e21d9a42c9ap-55, 0x1.b1b466a88828ep-54, 0x1.338b4259c027p-54, 0x1.a2b7f222f65e2p-55, -0x1.0520d0701d877p-55, 0x1.1a62633145c07p-55},
                              {0x1.1a62633145c07p-53, 0x1.1a62633145c07p-53, 0x1.c1b6f4f44e10bp-53, 0x1.a65371fe67254p-54, 0x1.660b64ece6f4bp-53, 0x1.26f6d2c582f3bp-53, -0x1.441a3bd3f1083p-58, 0x1.4be8fd7c9b7e6p-53, 0x1.a79394c9e8a0ap-54},
                              {0x1.1a62633145c07p-54, 0x1.1a62633145c07p-54, -0x1.a23602a65700cp-57, 0x1.a8d3b7956a1c1p-54, 0x1.0620bf7406affp-55, 0x1.01398408cb59ep-54, 0x1.b1b466a88828ep-53, 0x1.6eaa5d3534893p-55, 0x1.a79394c9e8a0ap-54}};
constexpr double A[] = {0x1.555555555554fp-3, 0x1.3333333336da5p-4, 0x1.6db6db684b70cp-5, 0x1.f1c71f9524cfap-6,
                        0x1.6e8b2b3b2d353p-6, 0x1.1c593c7a6bda7p-6, 0x1.c87265cee3568p-7, 0x1.8522de9a6dad7p-7,
                        0x1.ff5fbc09d40f8p-8, 0x1.06b9da85cc237p-6, -0x1.6039b0b746e95p-7, 0x1.cd864face5e8p-6};

double AsinPoly(double z) {
  const double z2 = z * z, z4 = z2 * z2, z8 = z4 * z4;
  auto quad = [&](int i) { return (A[i] + z * A[i + 1]) + z2 * (A[i + 2] + z * A[i + 3]); };
  return (quad(0) + z4 * quad(4)) + z8 * quad(8);
}

struct RCQ {
  double r, c;
  int64_t q;
};
RCQ Reduce(double x) {
  if (!(-0x1p20 <= x && x <= 0x1p20)) x = std::fmod(x, 2.0 * PI_hi);
  const double k = (x * TWO_OVER_PI + 0x1.8p52) - 0x1.8p52;
  const double r1 = x - k * P1, t = k * P2;
  const double r2 = r1 - t, v = r2 - r1, e = (r1 - (r2 - v)) + (-t - v);
  const double u = (e - k * P3) - k * P4;
  const double r = r2 + u, w = r - r2, c = (r2 - (r - w)) + (u - w);
  int64_t q = static_cast<int64_t>(k) % 4;
  if (q < 0) q += 4;
  return {r, c, q};
}
double SinK(double r, double c) {
  const double z = r * r, z2 = z * z;
  const double p = ((S[0] + z * S[1]) + z2 * (S[2] + z * S[3])) + (z2 * z2) * (S[4] + z * S[5]);
  return r + ((r * z) * p + (c - (z * 0.5) * c));
}
double CosK(double r, double c) {
  const double z = r * r, z2 = z * z;
  const double p = ((C[0] + z * C[1]) + z2 * (C[2] + z * C[3])) + (z2 * z2) * (C[4] + z * C[5]);
  const double h = z * 0.5, w = 1.0 - h;
  return w + ((((1.0 - w) - h) + z2 * p) - r * c);
}
double Sin(double x) {
  if (std::isnan(x) || std::isinf(x)) return std::numeric_limits<double>::quiet_NaN();
  if (-0x1p-27 < x && x < 0x1p-27) return x;
  const RCQ d = Reduce(x);
  return d.q == 0 ? SinK(d.r, d.c) : d.q == 1 ? CosK(d.r, d.c) : d.q == 2 ? -SinK(d.r, d.c) : -CosK(d.r, d.c);
}
double Cos(double x) {
  if (std::isnan(x) || std::isinf(x)) return std::numeric_limits<double>::quiet_NaN();
  if (-0x1p-27 < x && x < 0x1p-27) return 1.0;
  const RCQ d = Reduce(x);
  return d.q == 0 ? CosK(d.r, d.c) : d.q == 1 ? -SinK(d.r, d.c) : d.q == 2 ? -CosK(d.r, d.c) : SinK(d.r, d.c);
}
double AtanTail(double b) {
  const double z = b * b, z2 = z * z, z4 = z2 * z2;
  const double p = ((T[0] + z * T[1]) + z2 * (T[2] + z * T[3])) + z4 * ((T[4] + z * T[5]) + z2 * (T[6] + z * T[7]));
  return (b * z) * p;
}
double Atan2(double y, double x) {
  if (std::isnan(x) || std::isnan(y)) return std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const double ax = std::fabs(x), ay = std::fabs(y);
  const bool nx = std::signbit(x), ny = std::signbit(y);
  double r;
  if (ay == 0) {
    r = nx ? PI_hi : 0.0;
  } else if (ax == inf) {
    r = ay == inf ? (nx ? THREE_PIO4 : PIO4_hi) : (nx ? PI_hi : 0.0);
  } else if (ay == inf || ax == 0) {
    r = PIO2_hi;
  } else {
    const bool w = ay > ax;
    const double a = w ? ax / ay : ay / ax;
    const int g = static_cast<int>(std::trunc(a * 8.0 + 0.5));
    static constexpr double kC[9] = {0.0, 0.0, 0.25, 0.375, 0.5, 0.625, 0.75, 0.875, 1.0};
    const double c = kC[g];
    const double b = (a - c) / (1.0 + a * c);
    const int j = 2 * (nx ? 1 : 0) + (w ? 1 : 0);
    const double sigma = j == 1 || j == 2 ? -1.0 : 1.0;
    r = KHI[j][g] + (b * sigma + (AtanTail(b) * sigma + KLO[j][g]));
  }
  return r * (ny ? -1.0 : 1.0);
}
double TwiceAsinSqrt(double z) {
  const double s = std::sqrt(z);
  const double v = s * 134217729.0, sh = v - (v - s);
  const double c = (z - sh * sh) / (s + sh);
  return 2.0 * (sh + (c + (s * z) * AsinPoly(z)));
}
double Acos(double d) {
  if (std::isnan(d) || d > 1.0 || d < -1.0) return std::numeric_limits<double>::quiet_NaN();
  if (d == 1.0) return 0.0;
  if (d == -1.0) return PI_hi;
  if (d > 0.5) return TwiceAsinSqrt((1.0 - d) * 0.5);
  if (d < -0.5) return PI_hi - (TwiceAsinSqrt((1.0 + d) * 0.5) - PI_lo);
  const double z = d * d;
  return PIO2_hi - (d + ((d * z) * AsinPoly(z) - PIO2_lo));
}

}  // namespace spec

// The functions the §6.6 text below calls: §6.6.8's, or (to show that they matter) the C
// library's.
bool g_libm = false;
double Sin(double x) { return g_libm ? std::sin(x) : spec::Sin(x); }
double Cos(double x) { return g_libm ? std::cos(x) : spec::Cos(x); }
double Acos(double x) { return g_libm ? std::acos(x) : spec::Acos(x); }
double Atan2(double y, double x) { return g_libm ? std::atan2(y, x) : spec::Atan2(y, x); }

struct Parts {
  int f, s, n, i, j, k;
};
Parts PartsOf(int order) {  // §6.6.2
  static constexpr int kSafe[4] = {0, 1, 2, 0}, kNext[4] = {1, 2, 0, 1};
  Parts p{};
  p.f = order & 1;
  p.s = (order >> 1) & 1;
  p.n = (order >> 2) & 1;
  p.i = kSafe[(order >> 3) & 3];
  p.j = kNext[p.i + p.n];
  p.k = kNext[p.i + 1 - p.n];
  return p;
}

Q EulerToQuat(double a0, double a1, double a2, int order) {  // §6.6.3
  const Parts p = PartsOf(order);
  double ti = a0, tj = a1, th = a2;
  if (p.f == 1) std::swap(ti, th);
  if (p.n == 1) tj = -tj;
  ti = ti * 0.5;
  tj = tj * 0.5;
  th = th * 0.5;
  const double ci = Cos(ti), cj = Cos(tj), ch = Cos(th);
  const double si = Sin(ti), sj = Sin(tj), sh = Sin(th);
  const double cc = ci * ch, cs = ci * sh, sc = si * ch, ss = si * sh;
  double v[3], w;
  if (p.s == 1) {
    v[p.i] = cj * (cs + sc);
    v[p.j] = sj * (cc + ss);
    v[p.k] = sj * (cs - sc);
    w = cj * (cc - ss);
  } else {
    v[p.i] = cj * sc - sj * cs;
    v[p.j] = cj * ss + sj * cc;
    v[p.k] = cj * cs - sj * sc;
    w = cj * cc + sj * ss;
  }
  if (p.n == 1) v[p.j] = -v[p.j];
  return {w, v[0], v[1], v[2]};
}

M3 QuatToMat(const Q& q, bool textbook_sum = false) {  // §6.6.4
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  const double N = textbook_sum ? x * x + y * y + z * z + w * w : w * w + x * x + y * y + z * z;
  const double S = N > 0 ? 2.0 / N : 0.0;
  const double xs = x * S, ys = y * S, zs = z * S;
  const double wx = w * xs, wy = w * ys, wz = w * zs;
  const double xx = x * xs, xy = x * ys, xz = x * zs;
  const double yy = y * ys, yz = y * zs, zz = z * zs;
  return {{{1.0 - (yy + zz), xy - wz, xz + wy}, {xy + wz, 1.0 - (xx + zz), yz - wx}, {xz - wy, yz + wx, 1.0 - (xx + yy)}}};
}

std::array<double, 3> MatToEuler(const M3& M, int order) {  // §6.6.5
  const Parts p = PartsOf(order);
  const int i = p.i, j = p.j, k = p.k;
  const double G = 16.0 * std::ldexp(1.0, -52);
  double e0, e1, e2;
  if (p.s == 1) {
    const double sy = std::sqrt(M[i][j] * M[i][j] + M[i][k] * M[i][k]);
    if (sy > G) {
      e0 = Atan2(M[i][j], M[i][k]);
      e1 = Atan2(sy, M[i][i]);
      e2 = Atan2(M[j][i], -M[k][i]);
    } else {
      e0 = Atan2(-M[j][k], M[j][j]);
      e1 = Atan2(sy, M[i][i]);
      e2 = 0;
    }
  } else {
    const double cy = std::sqrt(M[i][i] * M[i][i] + M[j][i] * M[j][i]);
    if (cy > G) {
      e0 = Atan2(M[k][j], M[k][k]);
      e1 = Atan2(-M[k][i], cy);
      e2 = Atan2(M[j][i], M[i][i]);
    } else {
      e0 = Atan2(-M[j][k], M[j][j]);
      e1 = Atan2(-M[k][i], cy);
      e2 = 0;
    }
  }
  if (p.n == 1) {
    e0 = -e0;
    e1 = -e1;
    e2 = -e2;
  }
  if (p.f == 1) std::swap(e0, e2);
  return {e0, e1, e2};
}

Q Slerp(const Q& a, Q b, double t) {  // §6.6.6
  double d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
  if (d < 0) {
    b = {-b[0], -b[1], -b[2], -b[3]};
    d = -d;
  }
  double wa, wb;
  if (d > 1.0 - 1e-12) {
    wa = 1.0 - t;
    wb = t;
  } else {
    const double theta = Acos(d), st = Sin(theta);
    wa = Sin((1.0 - t) * theta) / st;
    wb = Sin(t * theta) / st;
  }
  Q r;
  for (int c = 0; c < 4; ++c) r[c] = wa * a[c] + wb * b[c];
  const double N = r[0] * r[0] + r[1] * r[1] + r[2] * r[2] + r[3] * r[3];
  const double L = std::sqrt(N);
  if (L > 0) {
    for (double& c : r) c = c / L;
  }
  return r;
}

Q AxisAngleToQuat(double x, double y, double z, double angle) {
  const double len = std::sqrt(x * x + y * y + z * z);
  if (len == 0) return {1, 0, 0, 0};
  const double h = angle * 0.5, S = Sin(h) / len;
  return {Cos(h), x * S, y * S, z * S};
}

std::array<double, 4> QuatToAxisAngle(Q q) {
  if (q[0] < 0) q = {-q[0], -q[1], -q[2], -q[3]};
  const double L = std::sqrt(q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (L < 1e-15) return {0, 0, 1, 0};
  return {q[1] / L, q[2] / L, q[3] / L, 2.0 * Atan2(L, q[0])};
}

// §6.5 Interpolate(A, B, t)
// (§6.5 InterpolateLinear when `linear`: the lerp of every component, nothing else)
codec::BbaDecodedFrame Interpolate(const codec::BbaHeader& h, const codec::BbaDecodedFrame& A, const codec::BbaDecodedFrame& B,
                                   double t, bool textbook_sum = false, bool linear = false) {
  codec::BbaDecodedFrame R = B;
  R.interpolated = true;
  for (size_t b = 0; b < B.bones.size(); ++b) {
    const auto& a = A.bones[b];
    const auto& v = B.bones[b];
    auto& r = R.bones[b];
    const int order = h.bones[b].rotation_order;
    for (size_t c = 0; c < 16; ++c) r[c] = a[c] + (v[c] - a[c]) * t;
    if (linear) continue;
    const Q qa = EulerToQuat(a[3], a[4], a[5], order), qb = EulerToQuat(v[3], v[4], v[5], order);
    const auto e = MatToEuler(QuatToMat(Slerp(qa, qb, t), textbook_sum), order);
    r[3] = e[0];
    r[4] = e[1];
    r[5] = e[2];
    const Q sa = AxisAngleToQuat(a[9], a[10], a[11], a[12]), sb = AxisAngleToQuat(v[9], v[10], v[11], v[12]);
    if (sa != sb) {
      const auto aa = QuatToAxisAngle(Slerp(sa, sb, t));
      for (size_t c = 0; c < 4; ++c) r[9 + c] = aa[c];
    } else {
      for (size_t c = 9; c <= 12; ++c) r[c] = a[c];
    }
  }
  for (size_t m = 0; m < B.muscles.size(); ++m) {
    const auto& x = A.muscles[m];
    const auto& y = B.muscles[m];
    if (x.control_points.size() != y.control_points.size() || x.knots.size() != y.knots.size()) continue;  // B's arrays
    auto lerp = [t](const std::vector<double>& p, const std::vector<double>& q, std::vector<double>& o) {
      for (size_t i = 0; i < o.size(); ++i) o[i] = p[i] + (q[i] - p[i]) * t;
    };
    lerp(x.control_points, y.control_points, R.muscles[m].control_points);
    lerp(x.weights, y.weights, R.muscles[m].weights);
    lerp(x.knots, y.knots, R.muscles[m].knots);
  }
  return R;
}

// The interpolated lines of a stream's dump recomputed from its key frames (with the
// header's interpolation, or with the other one when `other_rule`); returns how many
// interpolated lines differ from `expected` (and counts them in *lines).
// Lines beyond §6.6.7's tolerance are counted in *beyond (when given).
size_t RecomputedDifferences(const fs::path& stream, const std::string& expected, bool textbook_sum, size_t* lines,
                             bool other_rule = false, size_t* beyond = nullptr) {
  auto bytes = ReadFileBytes(stream.string());
  EXPECT_TRUE(bytes.ok());
  auto file = codec::ParseBbaFile(bytes->data(), bytes->size(), stream.string());
  EXPECT_TRUE(file.ok());
  auto frames = codec::DecodeBbaUnits(*file, 0);
  EXPECT_TRUE(frames.ok());
  std::istringstream in(expected);
  std::string want;
  size_t differ = 0;
  for (size_t i = 0; i < frames->size() && std::getline(in, want); ++i) {
    const auto& f = (*frames)[i];
    if (!f.interpolated) continue;
    size_t a = i, b = i;
    while ((*frames)[a].interpolated) --a;
    while ((*frames)[b].interpolated) ++b;
    const uint32_t k = f.frame_number - (*frames)[a].frame_number, n1 = (*frames)[b].frame_number - (*frames)[a].frame_number;
    const bool linear = (file->header.interpolation == codec::BbaInterpolation::kLinear) != other_rule;
    codec::BbaDecodedFrame r = Interpolate(file->header, (*frames)[a], (*frames)[b], static_cast<double>(k) / static_cast<double>(n1),
                                           textbook_sum, linear);
    r.frame_number = f.frame_number;
    ++*lines;
    const std::string got = DumpBbaFrame(r);
    if (got != want + "\n") {
      ++differ;
      if (beyond && !CompareDumpLine(got.substr(0, got.size() - 1), want).empty()) ++*beyond;
    }
  }
  return differ;
}

TEST(InterpolationSpec, TheTextReproducesEveryInterpolatedFrameOfTheSuite) {
  const fs::path dir = fs::path(BONESTREAM_SOURCE_DIR) / "conformance" / "streams";
  auto manifest = ReadFileText((dir / "MANIFEST.txt").string());
  ASSERT_TRUE(manifest.ok());
  auto entries = ParseStreamManifest(*manifest, "MANIFEST.txt");
  ASSERT_TRUE(entries.ok());
  size_t lines = 0, streams = 0, linear_streams = 0;
  for (const auto& e : *entries) {
    if (!e.file.ends_with(".bba")) continue;
    auto expected = ReadFileText((dir / (e.file.substr(0, e.file.size() - 4) + ".expected.txt")).string());
    ASSERT_TRUE(expected.ok());
    const size_t before = lines;
    EXPECT_EQ(RecomputedDifferences(dir / e.file, *expected, false, &lines), 0u) << e.file;
    streams += lines > before ? 1 : 0;
    if (e.features.find("interpolation=linear") != std::string::npos) {
      // the linear rule reproduces its frames; the slerp rule does not (the header decides)
      size_t n = 0;
      EXPECT_GT(RecomputedDifferences(dir / e.file, *expected, false, &n, true), 0u) << e.file;
      ++linear_streams;
    }
  }
  // linear_keyframes.bba (17 interpolated frames), rans_linear_keyframes.bba (14)
  EXPECT_GE(linear_streams, 2u);
  // keyframe_slerp 5, rotation_orders_24 5 (of 24 bones), interp_scale_orientation 7,
  // interp_muscles 5, interp_across_intra 2 interpolated frames
  EXPECT_GE(streams, 5u);
  EXPECT_GE(lines, 24u);
  // x^2 + y^2 + z^2 + w^2 instead of w^2 + x^2 + y^2 + z^2 changes the last bits of some
  // frames: 24 of the 120 interpolated triples of rotation_orders_24.bba (measured: up to 4 ulps)
  const fs::path orders = dir / "rotation_orders_24.bba";
  auto expected = ReadFileText((dir / "rotation_orders_24.expected.txt").string());
  ASSERT_TRUE(expected.ok());
  size_t n = 0;
  EXPECT_GT(RecomputedDifferences(orders, *expected, true, &n), 0u);
}

TEST(InterpolationSpec, TheCLibraryFunctionsGiveOtherBitsWithinTheTolerance) {
  // §6.6.7: a decoder using its C library's sin, cos, acos, atan2 instead of §6.6.8's (here
  // glibc's) differs in the last bits of some interpolated frames, never beyond 1e-9.
  const fs::path dir = fs::path(BONESTREAM_SOURCE_DIR) / "conformance" / "streams";
  g_libm = true;
  size_t lines = 0, differ = 0, beyond = 0;
  for (const char* name : {"rotation_orders_24", "rans_order2_keyframes", "interp_scale_orientation", "keyframe_slerp"}) {
    auto expected = ReadFileText((dir / (std::string(name) + ".expected.txt")).string());
    ASSERT_TRUE(expected.ok());
    differ += RecomputedDifferences(dir / (std::string(name) + ".bba"), *expected, false, &lines, false, &beyond);
  }
  g_libm = false;
  EXPECT_GE(lines, 20u);
  EXPECT_GT(differ, 0u);  // the functions matter: §6.6.8 is what reproduces the suite
  EXPECT_EQ(beyond, 0u);
}

}  // namespace
}  // namespace bonestream::conformance
