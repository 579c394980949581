// The decoder's gap interpolator (codec/src/bba_frame_interpolator.hpp: per-pair
// precomputation) against bba::InterpolateFrame, the per-frame definition of SPEC.md §6.5:
// bit for bit, over random key-frame pairs (every rotation order, bones at rest in both
// frames, moving and still scaleOrientations, near-equal rotations that take the linear
// branch of slerp, muscles) and many t.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "../codec/src/bba_frame_interpolator.hpp"
#include "../codec/src/bba_syntax.hpp"

namespace bonestream::codec {
namespace {

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void ExpectSameFrames(const BbaDecodedFrame& want, const BbaDecodedFrame& got, double t) {
  ASSERT_EQ(want.bones.size(), got.bones.size());
  for (size_t i = 0; i < want.bones.size(); ++i) {
    for (int c = 0; c < kBoneComponents; ++c) {
      ASSERT_TRUE(SameBits(want.bones[i][c], got.bones[i][c]))
          << "bone " << i << " component " << c << " t " << t << ": " << want.bones[i][c] << " vs " << got.bones[i][c];
    }
  }
  ASSERT_EQ(want.muscles.size(), got.muscles.size());
  for (size_t m = 0; m < want.muscles.size(); ++m) {
    ASSERT_EQ(want.muscles[m].control_points, got.muscles[m].control_points);
    ASSERT_EQ(want.muscles[m].weights, got.muscles[m].weights);
    ASSERT_EQ(want.muscles[m].knots, got.muscles[m].knots);
  }
}

TEST(BbaFrameInterpolator, MatchesInterpolateFrameBitForBit) {
  std::mt19937_64 rng(15);
  std::uniform_real_distribution<double> angle(-3.0, 3.0);
  std::uniform_real_distribution<double> small(-1e-7, 1e-7);
  std::uniform_real_distribution<double> value(-20.0, 20.0);
  for (int trial = 0; trial < 40; ++trial) {
    BbaHeader h;
    const size_t bones = 30;
    for (size_t i = 0; i < bones; ++i) h.bones.push_back({static_cast<uint16_t>(i), static_cast<uint8_t>((i + static_cast<size_t>(trial)) % kEulerOrders)});
    h.muscles.resize(2);
    BbaDecodedFrame a, b;
    a.bones.assign(bones, BoneValues{});
    b.bones.assign(bones, BoneValues{});
    for (size_t i = 0; i < bones; ++i) {
      const int kind = static_cast<int>(i % 6);
      if (kind == 0) continue;  // at rest in both frames
      for (int c : {kTx, kTy, kTz, kSx, kCx, kCz}) {
        a.bones[i][c] = value(rng);
        b.bones[i][c] = value(rng);
      }
      for (int c = kRa; c <= kRc; ++c) {
        a.bones[i][c] = angle(rng);
        // kind 1: nearly the same rotation (slerp's linear branch); kind 2: a rotation
        // more than pi away in quaternion terms (the shortest-arc sign)
        b.bones[i][c] = kind == 1 ? a.bones[i][c] + small(rng) : kind == 2 ? a.bones[i][c] + 3.0 : angle(rng);
      }
      if (kind >= 3) {  // a scaleOrientation: moving (3, 4) or the same in both (5)
        for (int c = kSoX; c <= kSoAngle; ++c) a.bones[i][c] = angle(rng);
        for (int c = kSoX; c <= kSoAngle; ++c) b.bones[i][c] = kind == 5 ? a.bones[i][c] : angle(rng);
      }
      if (kind == 4) b.bones[i][kRb] = -0.0;  // signed zeros pass through
    }
    a.muscles.resize(2);
    b.muscles.resize(2);
    for (int m = 0; m < 2; ++m) {
      const size_t points = m == 0 ? 3 : 2;
      a.muscles[m].control_points.resize(3 * points);
      b.muscles[m].control_points.resize(3 * (m == 0 ? points : points + 1));  // muscle 1: counts change
      a.muscles[m].weights.resize(points);
      b.muscles[m].weights.resize(points);
      for (double& v : a.muscles[m].control_points) v = value(rng);
      for (double& v : b.muscles[m].control_points) v = value(rng);
      for (double& v : a.muscles[m].weights) v = value(rng);
      for (double& v : b.muscles[m].weights) v = value(rng);
    }
    bba::FrameInterpolator interp;
    interp.Prepare(h, a, b);
    const int gap = 1 + trial % 9;
    BbaDecodedFrame want, got;
    for (int k = 1; k <= gap; ++k) {
      const double t = static_cast<double>(k) / static_cast<double>(gap + 1);
      bba::InterpolateFrame(h, a, b, t, &want);
      interp.Interpolate(t, &got);
      ExpectSameFrames(want, got, t);
    }
  }
}

// An interpolator reused for the next pair forgets the first one.
TEST(BbaFrameInterpolator, PrepareStartsAFreshPair) {
  BbaHeader h;
  h.bones = {{0, 0}, {1, 5}};
  BbaDecodedFrame a, b, c;
  a.bones.assign(2, BoneValues{});
  b.bones.assign(2, BoneValues{});
  c.bones.assign(2, BoneValues{});
  b.bones[0][kRa] = 1.0;
  c.bones[1][kRc] = -2.0;
  c.bones[1][kTx] = 4.0;
  bba::FrameInterpolator interp;
  interp.Prepare(h, a, b);
  BbaDecodedFrame want, got;
  interp.Interpolate(0.5, &got);
  bba::InterpolateFrame(h, a, b, 0.5, &want);
  ExpectSameFrames(want, got, 0.5);
  EXPECT_NE(got.bones[0][kRa], 0.0);
  interp.Prepare(h, b, c);
  interp.Interpolate(0.25, &got);
  bba::InterpolateFrame(h, b, c, 0.25, &want);
  ExpectSameFrames(want, got, 0.25);
  EXPECT_EQ(got.bones[1][kTx], 1.0);  // 0 + (4 - 0) * 0.25
}

// Consecutive gaps (frames dropped on both sides of a key frame): the second pair starts
// at the key frame where the first ended, and the interpolator reuses that frame's
// quaternions only while the values are the same bits: a chain of random key frames, then
// a pair whose first frame differs from the last second frame by one ulp, by the sign of a
// zero, or in the rotation order, each bit for bit InterpolateFrame.
TEST(BbaFrameInterpolator, ConsecutiveGapsMatchInterpolateFrameBitForBit) {
  std::mt19937_64 rng(16);
  std::uniform_real_distribution<double> angle(-3.0, 3.0);
  const size_t bones = 24;
  BbaHeader h;
  for (size_t i = 0; i < bones; ++i) h.bones.push_back({static_cast<uint16_t>(i), static_cast<uint8_t>(i % kEulerOrders)});
  auto random_frame = [&] {
    BbaDecodedFrame f;
    f.bones.assign(bones, BoneValues{});
    for (size_t i = 1; i < bones; ++i) {  // bone 0 at rest
      for (int c = kRa; c <= kRc; ++c) f.bones[i][c] = angle(rng);
      if (i % 3 == 0) {
        for (int c = kSoX; c <= kSoAngle; ++c) f.bones[i][c] = angle(rng);
      }
      f.bones[i][kTx] = angle(rng);
    }
    return f;
  };
  bba::FrameInterpolator interp;
  BbaDecodedFrame want, got;
  auto check = [&](const BbaDecodedFrame& a, const BbaDecodedFrame& b, const BbaHeader& hh) {
    interp.Prepare(hh, a, b);
    for (double t : {0.25, 0.5, 0.75}) {
      bba::InterpolateFrame(hh, a, b, t, &want);
      interp.Interpolate(t, &got);
      ExpectSameFrames(want, got, t);
    }
  };
  std::vector<BbaDecodedFrame> keys;
  for (int k = 0; k < 6; ++k) keys.push_back(random_frame());
  for (size_t k = 0; k + 1 < keys.size(); ++k) check(keys[k], keys[k + 1], h);
  // the first frame is not the last second frame: one ulp off, -0 for 0, another order
  BbaDecodedFrame a = keys.back();
  a.bones[1][kRb] = std::nextafter(a.bones[1][kRb], 10.0);
  a.bones[3][kSoAngle] = std::nextafter(a.bones[3][kSoAngle], -10.0);
  const BbaDecodedFrame b = random_frame();
  check(a, b, h);
  BbaDecodedFrame z = b;
  z.bones[2][kRa] = 0.0;
  BbaDecodedFrame zn = z;
  zn.bones[2][kRa] = -0.0;
  check(b, z, h);
  check(zn, random_frame(), h);
  BbaHeader h2 = h;
  for (auto& bone : h2.bones) bone.rotation_order = static_cast<uint8_t>((bone.rotation_order + 7) % kEulerOrders);
  const BbaDecodedFrame c = random_frame();
  check(zn, c, h);
  check(c, random_frame(), h2);
}

}  // namespace
}  // namespace bonestream::codec
