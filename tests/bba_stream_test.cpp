// The BBA stream: header syntax, encode/decode round trips (levels exact, no drift), masks,
// muscles, key-frame interpolation, random access, corrupt and truncated units.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "bonestream/codec/bba_decoder.hpp"
#include "bonestream/codec/bba_stream.hpp"
#include "bonestream/codec/euler.hpp"

using namespace bonestream;
using namespace bonestream::codec;

namespace {

BbaHeader MakeHeader(int bones, int muscles, int quant = 1, uint32_t period = 10) {
  BbaHeader h;
  h.frame_rate = 30;
  h.quant = quant;
  h.intra_period = period;
  h.step.fill(1e-3);
  for (int b = 0; b < bones; ++b) h.bones.push_back({static_cast<uint16_t>(b * 3 + 1), static_cast<uint8_t>(b % 24)});
  for (int m = 0; m < muscles; ++m) h.muscles.push_back({static_cast<uint16_t>(1000 - m)});
  return h;
}

// Smooth random motion for every component of every bone.
std::vector<BbaSourceFrame> MakeFrames(const BbaHeader& h, int n, BoneMask mask, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> phase(0, 6.28), amp(0.1, 2.0);
  std::vector<std::array<double, 16>> ph(h.bones.size()), am(h.bones.size());
  for (size_t b = 0; b < h.bones.size(); ++b) {
    for (int c = 0; c < 16; ++c) {
      ph[b][c] = phase(rng);
      am[b][c] = amp(rng);
    }
  }
  std::vector<BbaSourceFrame> frames(static_cast<size_t>(n));
  for (int f = 0; f < n; ++f) {
    BbaSourceFrame& fr = frames[static_cast<size_t>(f)];
    fr.frame_number = static_cast<uint32_t>(f);
    fr.bones.resize(h.bones.size());
    for (size_t b = 0; b < h.bones.size(); ++b) {
      for (int c = 0; c < 16; ++c) fr.bones[b][c] = (mask & (1u << c)) ? am[b][c] * std::sin(0.05 * f + ph[b][c]) : 0.0;
      fr.mask.bones.push_back({static_cast<uint16_t>(b), mask});
    }
    fr.muscles.resize(h.muscles.size());
  }
  return frames;
}

std::vector<BbaDecodedFrame> DecodeAll(const BbaHeader& h, const std::vector<BbaAccessUnit>& units, size_t first = 0) {
  BbaDecoder d;
  EXPECT_TRUE(d.Init(h).ok());
  std::vector<BbaDecodedFrame> out;
  for (size_t i = first; i < units.size(); ++i) {
    Status st = DecodeUnitInto(d, units[i], &out);
    EXPECT_TRUE(st.ok()) << st.error().ToString();
  }
  return out;
}

}  // namespace

TEST(BbaHeader, SerializeParseRoundTrip) {
  BbaHeader h = MakeHeader(40, 3, 17, 0);
  h.prediction_order = 2;
  h.frame_rate = 120.00048;
  h.ranges[kClassRotation] = {{-31416, 31416}, {-40, 55}};
  h.ranges[kClassMuscleKnot] = {{0, 9}, {0, 0}};
  const auto bytes = SerializeBbaHeader(h);
  auto p = ParseBbaHeader(bytes.data(), bytes.size());
  ASSERT_TRUE(p.ok()) << p.error().ToString();
  EXPECT_EQ(p->frame_rate, h.frame_rate);
  EXPECT_EQ(p->quant, 17);
  EXPECT_EQ(p->prediction_order, 2);
  EXPECT_EQ(p->intra_period, 0u);
  EXPECT_EQ(p->ranges[kClassRotation].predicted.min, -40);
  EXPECT_EQ(p->ranges[kClassRotation].predicted.max, 55);
  ASSERT_EQ(p->bones.size(), 40u);
  EXPECT_EQ(p->bones[39].id, 118);
  EXPECT_EQ(p->bones[39].rotation_order, 39 % 24);
  ASSERT_EQ(p->muscles.size(), 3u);
  EXPECT_EQ(p->muscles[2].id, 998);
  EXPECT_EQ(SerializeBbaHeader(*p), bytes);
}

TEST(BbaHeader, RejectsBadFields) {
  BbaHeader h = MakeHeader(2, 0);
  h.quant = 32;
  EXPECT_FALSE(h.Validate().ok());
  h = MakeHeader(2, 0);
  h.bones[1].id = h.bones[0].id;
  EXPECT_NE(h.Validate().error().message.find("twice"), std::string::npos);
  h = MakeHeader(2, 0);
  h.step[kClassScale] = 0;
  EXPECT_FALSE(h.Validate().ok());
  // every truncation of a valid header fails cleanly
  const auto bytes = SerializeBbaHeader(MakeHeader(5, 2));
  for (size_t n = 0; n < bytes.size(); ++n) EXPECT_FALSE(ParseBbaHeader(bytes.data(), n).ok()) << n;
}

TEST(BbaStream, RoundTripIsExactInLevels) {
  for (int quant : {0, 1, 7, 31}) {
    for (int order : {1, 2}) {
      BbaHeader h = MakeHeader(6, 0, quant, 12);
      h.prediction_order = order;
      const auto frames = MakeFrames(h, 50, kAllBoneComponents, 7u + static_cast<uint32_t>(quant));
      BbaEncoder enc;
      auto units = enc.Encode(&h, frames);
      ASSERT_TRUE(units.ok()) << units.error().ToString();
      ASSERT_EQ(units->size(), 50u);
      const auto out = DecodeAll(h, *units);
      ASSERT_EQ(out.size(), 50u);
      for (size_t f = 0; f < out.size(); ++f) {
        EXPECT_FALSE(out[f].interpolated);
        for (size_t b = 0; b < h.bones.size(); ++b) {
          for (int c = 0; c < 16; ++c) {
            const double step = h.LevelStep(ClassOfBoneComponent(c));
            double v = frames[f].bones[b][c];
            const double got = out[f].bones[b][c];
            // angles may come back unwrapped by 2 pi; everything else is the nearest level
            if ((c >= kRa && c <= kRc) || c == kSoAngle) v += 2 * std::numbers::pi * std::round((got - v) / (2 * std::numbers::pi));
            EXPECT_NEAR(got, std::round(v / step) * step, 1e-9) << "Q " << quant << " frame " << f << " bone " << b << " c " << c;
            EXPECT_LE(std::fabs(got - v), step / 2 + 1e-12);
          }
        }
      }
    }
  }
}

TEST(BbaStream, IntraPeriodAndRandomAccess) {
  BbaHeader h = MakeHeader(4, 0, 2, 8);
  const auto frames = MakeFrames(h, 40, 0x00ff, 3);
  BbaEncoder enc;
  auto units = enc.Encode(&h, frames);
  ASSERT_TRUE(units.ok());
  size_t intra = 0;
  for (size_t i = 0; i < units->size(); ++i) {
    EXPECT_EQ((*units)[i].intra, i % 8 == 0) << i;
    intra += (*units)[i].intra;
  }
  EXPECT_EQ(intra, 5u);
  const auto all = DecodeAll(h, *units);
  const auto tail = DecodeAll(h, *units, 16);  // join at an intra frame
  ASSERT_EQ(tail.size(), all.size() - 16);
  for (size_t f = 0; f < tail.size(); ++f) EXPECT_EQ(tail[f].bones, all[f + 16].bones);
  // joining at a predicted frame skips to the next intra frame
  const auto late = DecodeAll(h, *units, 13);
  ASSERT_EQ(late.size(), all.size() - 16);
  EXPECT_EQ(late.front().frame_number, 16u);
}

TEST(BbaStream, SameInputSameBytes) {
  BbaHeader h1 = MakeHeader(10, 0), h2 = MakeHeader(10, 0);
  const auto frames = MakeFrames(h1, 30, kAllBoneComponents, 11);
  auto a = BbaEncoder().Encode(&h1, frames);
  auto b = BbaEncoder().Encode(&h2, frames);
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->size(), b->size());
  for (size_t i = 0; i < a->size(); ++i) EXPECT_EQ((*a)[i].bytes, (*b)[i].bytes);
  EXPECT_EQ(SerializeBbaHeader(h1), SerializeBbaHeader(h2));
}

TEST(BbaStream, EveryValueCodingMethodDecodes) {
  // header_ranges_only forces method 0; otherwise the encoder picks per period
  for (bool header_only : {true, false}) {
    BbaHeader h = MakeHeader(3, 0, 1, 20);
    const auto frames = MakeFrames(h, 60, 0x0038, 5);
    BbaEncoderOptions o;
    o.header_ranges_only = header_only;
    auto units = BbaEncoder(o).Encode(&h, frames);
    ASSERT_TRUE(units.ok());
    for (const auto& u : *units) {
      if (!u.intra) continue;
      auto s = InspectBbaUnit(h, u);
      ASSERT_TRUE(s.ok());
      if (header_only) {
        EXPECT_EQ(s->value_coding, 0u);
      }
    }
    const auto out = DecodeAll(h, *units);
    ASSERT_EQ(out.size(), 60u);
    EXPECT_NEAR(out[59].bones[2][kRa], frames[59].bones[2][kRa], h.QStep(kClassRotation));
  }
}

TEST(BbaStream, EscapesCarryJumps) {
  // a jump far outside the class range of residuals: header ranges only -> escape
  BbaHeader h = MakeHeader(1, 0, 1, 0);
  auto frames = MakeFrames(h, 300, 0x0007, 9);
  frames[150].bones[0][kTx] += 500.0;  // 500000 levels
  BbaEncoderOptions o;
  o.header_ranges_only = true;
  BbaEncoder enc(o);
  auto units = enc.Encode(&h, frames);
  ASSERT_TRUE(units.ok());
  EXPECT_GE(enc.stats().escapes, 2u);
  const auto out = DecodeAll(h, *units);
  EXPECT_NEAR(out[150].bones[0][kTx], frames[150].bones[0][kTx], 1e-3);
  EXPECT_NEAR(out[151].bones[0][kTx], frames[151].bones[0][kTx], 1e-3);
}

TEST(BbaStream, MaskRepeatAndExplicitMaskChange) {
  BbaHeader h = MakeHeader(3, 0, 1, 0);
  auto frames = MakeFrames(h, 6, kAllBoneComponents, 2);
  // frames 3..5 carry only bone 1's rotation: one explicit mask, then repeats
  for (int f = 3; f < 6; ++f) frames[static_cast<size_t>(f)].mask.bones = {{1, 0x0038}};
  BbaEncoderOptions o;
  o.keep_masks = true;
  auto units = BbaEncoder(o).Encode(&h, frames);
  ASSERT_TRUE(units.ok());
  auto s1 = InspectBbaUnit(h, (*units)[1]);
  auto s3 = InspectBbaUnit(h, (*units)[3]);
  auto s4 = InspectBbaUnit(h, (*units)[4]);
  ASSERT_TRUE(s1.ok() && s3.ok() && s4.ok());
  EXPECT_TRUE(s1->mask_repeat);
  EXPECT_FALSE(s3->mask_repeat);
  ASSERT_TRUE(s3->has_mask);
  ASSERT_EQ(s3->mask.bones.size(), 1u);
  EXPECT_EQ(s3->mask.bones[0].mask, 0x0038);
  EXPECT_TRUE(s4->mask_repeat);
  const auto out = DecodeAll(h, *units);
  // unmasked values keep their frame-2 values
  EXPECT_EQ(out[5].bones[0], out[2].bones[0]);
  EXPECT_NEAR(out[5].bones[1][kRb], frames[5].bones[1][kRb], h.QStep(kClassRotation));
  EXPECT_EQ(out[5].bones[1][kTx], out[2].bones[1][kTx]);
}

TEST(BbaStream, MusclesWithControlPointsWeightsKnots) {
  BbaHeader h = MakeHeader(1, 2, 1, 0);
  std::vector<BbaSourceFrame> frames(8);
  for (int f = 0; f < 8; ++f) {
    auto& fr = frames[static_cast<size_t>(f)];
    fr.frame_number = static_cast<uint32_t>(f);
    fr.bones.assign(1, BoneValues{});
    fr.mask.bones = {{0, 0x0008}};
    fr.bones[0][kRa] = 0.01 * f;
    const int ncp = f < 5 ? 3 : 4;  // a count change forces an intra frame
    fr.muscles.resize(2);
    for (int m = 0; m < 2; ++m) {
      MuscleValues& mv = fr.muscles[static_cast<size_t>(m)];
      for (int p = 0; p < 3 * ncp; ++p) mv.control_points.push_back(0.1 * p + 0.01 * f * (m + 1));
      for (int p = 0; p < ncp; ++p) mv.weights.push_back(0.001 * f * p);
      for (int k = 0; k < ncp + 3; ++k) mv.knots.push_back(0.002 * f * k);
      fr.mask.muscles.push_back({static_cast<uint16_t>(m), {ncp, ncp + 3, true, m == 0, true}});
    }
  }
  auto units = BbaEncoder().Encode(&h, frames);
  ASSERT_TRUE(units.ok()) << units.error().ToString();
  EXPECT_TRUE((*units)[5].intra);
  const auto out = DecodeAll(h, *units);
  ASSERT_EQ(out.size(), 8u);
  for (int f : {2, 7}) {
    for (int m = 0; m < 2; ++m) {
      const auto& got = out[static_cast<size_t>(f)].muscles[static_cast<size_t>(m)];
      const auto& want = frames[static_cast<size_t>(f)].muscles[static_cast<size_t>(m)];
      ASSERT_EQ(got.control_points.size(), want.control_points.size());
      for (size_t i = 0; i < want.control_points.size(); ++i) EXPECT_NEAR(got.control_points[i], want.control_points[i], 1e-4);
      for (size_t i = 0; i < want.knots.size(); ++i) EXPECT_NEAR(got.knots[i], want.knots[i], 1e-4);
      for (size_t i = 0; i < want.weights.size(); ++i) EXPECT_NEAR(got.weights[i], m == 0 ? want.weights[i] : 0.0, 1e-4);
    }
  }
}

TEST(BbaStream, KeyFrameIndexInterpolatesWithSlerp) {
  BbaHeader h = MakeHeader(1, 0, 1, 0);
  h.bones[0].rotation_order = 1;  // ZYXr
  std::vector<BbaSourceFrame> frames(2);
  for (int k = 0; k < 2; ++k) {
    frames[static_cast<size_t>(k)].frame_number = k == 0 ? 0u : 4u;
    frames[static_cast<size_t>(k)].bones.assign(1, BoneValues{});
    frames[static_cast<size_t>(k)].mask.bones = {{0, 0x0039}};  // tx + rotation
  }
  frames[1].bones[0][kTx] = 2.0;
  frames[1].bones[0][kRa] = 1.2;  // 1.2 rad about Z
  auto units = BbaEncoder().Encode(&h, frames);
  ASSERT_TRUE(units.ok());
  auto s = InspectBbaUnit(h, (*units)[1]);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->key_frame_index, 3u);
  const auto out = DecodeAll(h, *units);
  ASSERT_EQ(out.size(), 5u);
  for (int f = 1; f <= 3; ++f) {
    EXPECT_TRUE(out[static_cast<size_t>(f)].interpolated);
    EXPECT_EQ(out[static_cast<size_t>(f)].frame_number, static_cast<uint32_t>(f));
    EXPECT_NEAR(out[static_cast<size_t>(f)].bones[0][kTx], 2.0 * f / 4.0, 1e-3);
    // slerp about one axis = linear angle
    EXPECT_NEAR(out[static_cast<size_t>(f)].bones[0][kRa], 1.2 * f / 4.0, 1e-3);
    EXPECT_NEAR(out[static_cast<size_t>(f)].bones[0][kRb], 0.0, 1e-9);
  }
}

TEST(BbaStream, InterpolationTakesTheShortestArc) {
  BoneValues a{}, b{};
  a[kRa] = 3.0;   // about X in XYZs
  b[kRa] = -3.0;  // 0.28 rad away the short way round
  const BoneValues m = InterpolateBoneValues(a, b, 0.5, 0);
  const Quat q = EulerToQuat({m[kRa], m[kRb], m[kRc]}, 0);
  const Quat pi = EulerToQuat({std::numbers::pi, 0, 0}, 0);
  EXPECT_NEAR(std::fabs(q[0] * pi[0] + q[1] * pi[1] + q[2] * pi[2] + q[3] * pi[3]), 1.0, 1e-9);
}

TEST(BbaStream, CorruptAndTruncatedUnitsFailCleanly) {
  BbaHeader h = MakeHeader(5, 1, 3, 6);
  auto frames = MakeFrames(h, 20, kAllBoneComponents, 4);
  for (auto& f : frames) {
    f.muscles[0].control_points = {1, 2, 3, 4, 5, 6};
    f.mask.muscles = {{0, {2, 0, true, false, false}}};
  }
  auto units = BbaEncoder().Encode(&h, frames);
  ASSERT_TRUE(units.ok());
  std::mt19937 rng(1);
  size_t errors = 0;
  for (size_t u = 0; u < units->size(); ++u) {
    for (int trial = 0; trial < 40; ++trial) {
      auto mutated = *units;
      auto& bytes = mutated[u].bytes;
      if (trial % 2 == 0) {
        bytes.resize(rng() % bytes.size());
      } else {
        bytes[rng() % bytes.size()] ^= static_cast<uint8_t>(1u << (rng() % 8));
      }
      BbaDecoder d;
      ASSERT_TRUE(d.Init(h).ok());
      std::vector<BbaDecodedFrame> out;
      bool failed = false;
      for (const auto& unit : mutated) failed |= !DecodeUnitInto(d, unit, &out).ok();
      errors += failed;
      EXPECT_LE(out.size(), frames.size());
    }
  }
  EXPECT_GT(errors, units->size() * 20);  // every truncation fails; most bit flips are caught
}
