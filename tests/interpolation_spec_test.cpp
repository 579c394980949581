// SPEC.md §6.5 / §6.6 written out again from the text alone (not from codec/src/euler.cpp or
// the decoder): every interpolated frame of every BBA conformance stream, computed here from
// the decoder's key frames, must equal the expected dump bit for bit (glibc), and the sum
// order of N in QuatToMat must matter (the textbook order gives other bits on
// rotation_orders_24.bba), so the text's order is the one that reproduces the suite. Streams
// with linear interpolation (header extension 6) take §6.5's InterpolateLinear, and must not
// match the slerp.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "../conformance/conformance_common.hpp"
#include "bonestream/codec/file_io.hpp"

namespace bonestream::conformance {
namespace {

namespace fs = std::filesystem;
using Q = std::array<double, 4>;
using M3 = std::array<std::array<double, 3>, 3>;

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
  const double ci = std::cos(ti), cj = std::cos(tj), ch = std::cos(th);
  const double si = std::sin(ti), sj = std::sin(tj), sh = std::sin(th);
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
      e0 = std::atan2(M[i][j], M[i][k]);
      e1 = std::atan2(sy, M[i][i]);
      e2 = std::atan2(M[j][i], -M[k][i]);
    } else {
      e0 = std::atan2(-M[j][k], M[j][j]);
      e1 = std::atan2(sy, M[i][i]);
      e2 = 0;
    }
  } else {
    const double cy = std::sqrt(M[i][i] * M[i][i] + M[j][i] * M[j][i]);
    if (cy > G) {
      e0 = std::atan2(M[k][j], M[k][k]);
      e1 = std::atan2(-M[k][i], cy);
      e2 = std::atan2(M[j][i], M[i][i]);
    } else {
      e0 = std::atan2(-M[j][k], M[j][j]);
      e1 = std::atan2(-M[k][i], cy);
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
    const double theta = std::acos(d), st = std::sin(theta);
    wa = std::sin((1.0 - t) * theta) / st;
    wb = std::sin(t * theta) / st;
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
  const double h = angle * 0.5, S = std::sin(h) / len;
  return {std::cos(h), x * S, y * S, z * S};
}

std::array<double, 4> QuatToAxisAngle(Q q) {
  if (q[0] < 0) q = {-q[0], -q[1], -q[2], -q[3]};
  const double L = std::sqrt(q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (L < 1e-15) return {0, 0, 1, 0};
  return {q[1] / L, q[2] / L, q[3] / L, 2.0 * std::atan2(L, q[0])};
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
size_t RecomputedDifferences(const fs::path& stream, const std::string& expected, bool textbook_sum, size_t* lines,
                             bool other_rule = false) {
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
    if (DumpBbaFrame(r) != want + "\n") ++differ;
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

}  // namespace
}  // namespace bonestream::conformance
