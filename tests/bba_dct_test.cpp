// The BBA stream in DCT coding mode (codec/bba_dct.hpp) through BbaEncoder / BbaDecoder:
// round trips within the quantizer bound, segments (partial last one, intra refresh rounded to
// segments, force_intra), masks (held tracks dropped, values hold, mask repeat), random
// access, determinism, corrupt / truncated / lost units, and the CMU clip.
#include "bonestream/codec/bba_dct.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "bba_jobs.hpp"
#include "bonestream/codec/bba_decoder.hpp"
#include "bonestream/codec/bba_stream.hpp"
#include "bonestream/codec/bit_writer.hpp"
#include "bonestream/codec/dct_segment_coder.hpp"

using namespace bonestream;
using namespace bonestream::codec;

namespace {

BbaHeader MakeHeader(int bones, int muscles, int quant, uint32_t period) {
  BbaHeader h;
  h.frame_rate = 30;
  h.mode = BbaCodingMode::kDct;
  h.quant = quant;
  h.intra_period = period;
  h.step.fill(1e-3);
  for (int b = 0; b < bones; ++b) h.bones.push_back({static_cast<uint16_t>(b * 5 + 2), static_cast<uint8_t>(b % 24)});
  for (int m = 0; m < muscles; ++m) h.muscles.push_back({static_cast<uint16_t>(900 + m)});
  return h;
}

constexpr BoneMask kTransRot = 0x3f;  // translation + rotation

// Smooth motion on the components of `mask` (others 0), and one muscle with 2 control points
// and 5 knots when the header has muscles.
std::vector<BbaSourceFrame> MakeFrames(const BbaHeader& h, int n, BoneMask mask, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> phase(0, 6.28), amp(0.1, 1.5), speed(0.02, 0.2);
  std::vector<std::array<double, 16>> ph(h.bones.size()), am(h.bones.size()), sp(h.bones.size());
  for (size_t b = 0; b < h.bones.size(); ++b) {
    for (int c = 0; c < 16; ++c) {
      ph[b][c] = phase(rng);
      am[b][c] = amp(rng);
      sp[b][c] = speed(rng);
    }
  }
  std::vector<BbaSourceFrame> frames(static_cast<size_t>(n));
  for (int f = 0; f < n; ++f) {
    BbaSourceFrame& fr = frames[static_cast<size_t>(f)];
    fr.frame_number = static_cast<uint32_t>(f);
    fr.bones.resize(h.bones.size());
    for (size_t b = 0; b < h.bones.size(); ++b) {
      for (int c = 0; c < 16; ++c) {
        fr.bones[b][c] = (mask & (1u << c)) ? am[b][c] * std::sin(sp[b][c] * f + ph[b][c]) : 0.0;
      }
      fr.mask.bones.push_back({static_cast<uint16_t>(b), mask});
    }
    fr.muscles.resize(h.muscles.size());
    for (size_t m = 0; m < h.muscles.size(); ++m) {
      MuscleValues& mv = fr.muscles[m];
      for (int i = 0; i < 6; ++i) mv.control_points.push_back(0.3 * std::cos(0.07 * f + i));
      mv.weights = {1.0 + 0.1 * std::sin(0.03 * f), 1.0};
      for (int k = 0; k < 5; ++k) mv.knots.push_back(0.01 * k * std::sin(0.01 * f));
      fr.mask.muscles.push_back({static_cast<uint16_t>(m), {2, 5, true, true, true}});
    }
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

// The per-value error bound of SPEC-DCT.md in model units: DC error dc/32 sixteenths * 1/4,
// 15 AC errors of ac/32 sixteenths * sqrt(1/8), one level of transform rounding, and the
// half level of the sample grid.
double ErrorBound(const BbaHeader& h) {
  const DctSteps st = *DctStepsForQuant(h.quant);
  return (st.dc / 32.0 * 0.25 + 15 * st.ac / 32.0 * std::sqrt(0.125) + 1.5) * 1e-3;
}

double MaxError(const std::vector<BbaSourceFrame>& src, const std::vector<BbaDecodedFrame>& dec) {
  double e = 0;
  for (size_t f = 0; f < src.size(); ++f) {
    for (size_t b = 0; b < src[f].bones.size(); ++b) {
      for (int c = 0; c < 16; ++c) e = std::max(e, std::abs(src[f].bones[b][c] - dec[f].bones[b][c]));
    }
    for (size_t m = 0; m < src[f].muscles.size(); ++m) {
      const auto& a = src[f].muscles[m];
      const auto& d = dec[f].muscles[m];
      EXPECT_EQ(a.control_points.size(), d.control_points.size());
      EXPECT_EQ(a.knots.size(), d.knots.size());
      for (size_t i = 0; i < a.control_points.size() && i < d.control_points.size(); ++i) {
        e = std::max(e, std::abs(a.control_points[i] - d.control_points[i]));
      }
      for (size_t i = 0; i < a.weights.size() && i < d.weights.size(); ++i) e = std::max(e, std::abs(a.weights[i] - d.weights[i]));
      for (size_t i = 0; i < a.knots.size() && i < d.knots.size(); ++i) e = std::max(e, std::abs(a.knots[i] - d.knots[i]));
    }
  }
  return e;
}

TEST(BbaDct, RoundTripWithinTheQuantizerBoundAtEveryQ) {
  for (int quant : {1, 2, 5, 12, 31}) {
    BbaHeader h = MakeHeader(5, 1, quant, 48);
    const auto frames = MakeFrames(h, 16 * 9 + 5, kTransRot, 3);  // partial last segment of 5
    BbaEncoder enc;
    auto units = enc.Encode(&h, frames);
    ASSERT_TRUE(units.ok()) << units.error().ToString();
    EXPECT_EQ(units->size(), 10u);
    const auto dec = DecodeAll(h, *units);
    ASSERT_EQ(dec.size(), frames.size());
    for (size_t f = 0; f < dec.size(); ++f) {
      EXPECT_EQ(dec[f].frame_number, f);
      EXPECT_FALSE(dec[f].interpolated);
    }
    EXPECT_LE(MaxError(frames, dec), ErrorBound(h)) << "Q " << quant;
    EXPECT_EQ(enc.stats().intra_frames + enc.stats().predicted_frames, frames.size());
  }
}

TEST(BbaDct, QuantZeroIsExactOnTheLevelGrid) {
  BbaHeader h = MakeHeader(3, 1, 0, 32);
  auto frames = MakeFrames(h, 70, kTransRot, 8);
  for (auto& f : frames) {  // put every value on the grid so that "exact" means equal
    for (auto& b : f.bones) {
      for (double& v : b) v = std::round(v / 1e-3) * 1e-3;
    }
    for (auto& m : f.muscles) {
      for (auto* a : {&m.control_points, &m.weights, &m.knots}) {
        for (double& v : *a) v = std::round(v / 1e-3) * 1e-3;
      }
    }
  }
  auto units = BbaEncoder().Encode(&h, frames);
  ASSERT_TRUE(units.ok()) << units.error().ToString();
  const auto dec = DecodeAll(h, *units);
  ASSERT_EQ(dec.size(), frames.size());
  EXPECT_LE(MaxError(frames, dec), 1e-9);
}

TEST(BbaDct, SegmentsAndIntraRefreshRoundedToWholeSegments) {
  BbaHeader h = MakeHeader(2, 0, 3, 20);  // intra due after 20 frames: at the next boundary, 32
  const auto frames = MakeFrames(h, 100, kTransRot, 5);
  auto units = BbaEncoder().Encode(&h, frames);
  ASSERT_TRUE(units.ok());
  ASSERT_EQ(units->size(), 7u);  // 6 x 16 + 4
  const uint32_t starts[7] = {0, 16, 32, 48, 64, 80, 96};
  const bool intra[7] = {true, false, true, false, true, false, true};
  for (size_t i = 0; i < 7; ++i) {
    EXPECT_EQ((*units)[i].frame_number, starts[i]) << i;  // a DCT unit is stamped with its first frame
    EXPECT_EQ((*units)[i].intra, intra[i]) << i;
    auto info = InspectBbaDctUnit(h, (*units)[i]);
    ASSERT_TRUE(info.ok());
    EXPECT_EQ(info->frames, i == 6 ? 4 : 16);
    EXPECT_EQ(info->intra, intra[i]);
    auto summary = InspectBbaUnit(h, (*units)[i]);
    ASSERT_TRUE(summary.ok());
    EXPECT_EQ(summary->intra, intra[i]);
    EXPECT_EQ(summary->key_frame_index, 0u);
    // the mask repeats in every inter segment (same components move all the time)
    EXPECT_EQ(summary->mask_repeat, !intra[i]);
    EXPECT_EQ(summary->has_mask, intra[i]);
  }
  h.intra_period = 0;  // the first segment only
  units = BbaEncoder().Encode(&h, frames);
  ASSERT_TRUE(units.ok());
  for (size_t i = 0; i < units->size(); ++i) EXPECT_EQ((*units)[i].intra, i == 0);
}

TEST(BbaDct, ForceIntraEndsTheSegment) {
  BbaHeader h = MakeHeader(2, 0, 2, 0);
  auto frames = MakeFrames(h, 60, kTransRot, 6);
  frames[40].force_intra = true;
  auto units = BbaEncoder().Encode(&h, frames);
  ASSERT_TRUE(units.ok());
  ASSERT_EQ(units->size(), 5u);  // 0-15, 16-31, 32-39, 40-55, 56-59
  EXPECT_EQ((*units)[2].frame_number, 32u);
  EXPECT_EQ(InspectBbaDctUnit(h, (*units)[2])->frames, 8);
  EXPECT_EQ((*units)[3].frame_number, 40u);
  EXPECT_TRUE((*units)[3].intra);
  EXPECT_FALSE((*units)[4].intra);
  EXPECT_LE(MaxError(frames, DecodeAll(h, *units)), ErrorBound(h));
}

TEST(BbaDct, DecodingFromAnIntraSegmentMidStreamEqualsDecodingFromTheStart) {
  BbaHeader h = MakeHeader(4, 1, 6, 32);
  const auto frames = MakeFrames(h, 16 * 12 + 3, kTransRot, 11);
  auto units = BbaEncoder().Encode(&h, frames);
  ASSERT_TRUE(units.ok());
  const auto full = DecodeAll(h, *units);
  size_t checked = 0;
  for (size_t u = 1; u < units->size(); ++u) {
    if (!(*units)[u].intra) continue;
    const auto part = DecodeAll(h, *units, u);
    const size_t offset = (*units)[u].frame_number;
    ASSERT_EQ(part.size(), full.size() - offset);
    for (size_t f = 0; f < part.size(); ++f) {
      ASSERT_EQ(part[f].frame_number, full[offset + f].frame_number);
      ASSERT_EQ(part[f].bones, full[offset + f].bones) << "frame " << offset + f;  // bit-identical
      ASSERT_EQ(part[f].muscles[0].control_points, full[offset + f].muscles[0].control_points);
      ASSERT_EQ(part[f].muscles[0].knots, full[offset + f].muscles[0].knots);
    }
    ++checked;
  }
  EXPECT_EQ(checked, 6u);  // segments 2, 4, 6, 8, 10, 12 (the partial last one)
  // joining at an inter unit: units are skipped up to the next intra one
  const auto joined = DecodeAll(h, *units, 3);
  EXPECT_EQ(joined.front().frame_number, 64u);
}

TEST(BbaDct, HeldTracksLeaveTheMaskAndKeepTheirValue) {
  BbaHeader h = MakeHeader(3, 0, 1, 0);
  auto frames = MakeFrames(h, 48, kTransRot, 2);
  for (auto& f : frames) {
    f.bones[1] = BoneValues{};  // bone 1 never moves (0)
    f.bones[2][kTy] = 0.5;      // a constant away from 0: coded once, then held
  }
  auto units = BbaEncoder().Encode(&h, frames);
  ASSERT_TRUE(units.ok());
  auto first = InspectBbaUnit(h, (*units)[0]);
  ASSERT_TRUE(first.ok());
  ASSERT_EQ(first->mask.bones.size(), 2u);  // bone 1 is not sent at all
  EXPECT_EQ(first->mask.bones[0].bone, 0u);
  EXPECT_EQ(first->mask.bones[1].bone, 2u);
  EXPECT_TRUE(first->mask.bones[1].mask & (1u << kTy));
  auto second = InspectBbaUnit(h, (*units)[1]);
  ASSERT_TRUE(second.ok());
  ASSERT_TRUE(second->has_mask);  // the mask changed: kTy of bone 2 is held now
  EXPECT_FALSE(second->mask.bones[1].mask & (1u << kTy));
  const auto dec = DecodeAll(h, *units);
  ASSERT_EQ(dec.size(), frames.size());
  for (const auto& f : dec) {
    EXPECT_EQ(f.bones[1], BoneValues{});
    EXPECT_NEAR(f.bones[2][kTy], 0.5, 1e-12);
  }
  EXPECT_LE(MaxError(frames, dec), ErrorBound(h));
  // keep_masks sends the masks as given
  BbaEncoderOptions keep;
  keep.keep_masks = true;
  auto kept = BbaEncoder(keep).Encode(&h, frames);
  ASSERT_TRUE(kept.ok());
  EXPECT_EQ(InspectBbaUnit(h, (*kept)[0])->mask.bones.size(), 3u);
  EXPECT_TRUE(InspectBbaUnit(h, (*kept)[1])->mask_repeat);
  size_t kept_bytes = 0, dropped_bytes = 0;
  for (const auto& u : *kept) kept_bytes += u.bytes.size();
  for (const auto& u : *units) dropped_bytes += u.bytes.size();
  EXPECT_LT(dropped_bytes, kept_bytes);
}

TEST(BbaDct, AnglesAreUnwrappedAcrossPlusMinusPi) {
  BbaHeader h = MakeHeader(1, 0, 1, 0);
  std::vector<BbaSourceFrame> frames(40);
  for (int f = 0; f < 40; ++f) {
    auto& fr = frames[static_cast<size_t>(f)];
    fr.frame_number = static_cast<uint32_t>(f);
    fr.bones.resize(1);
    double a = 3.0 + 0.02 * f;  // passes pi at frame 8 and wraps to -pi
    if (a > std::numbers::pi) a -= 2 * std::numbers::pi;
    fr.bones[0][kRb] = a;
    fr.mask.bones.push_back({0, static_cast<BoneMask>(1u << kRb)});
  }
  auto units = BbaEncoder().Encode(&h, frames);
  ASSERT_TRUE(units.ok());
  const auto dec = DecodeAll(h, *units);
  ASSERT_EQ(dec.size(), 40u);
  for (int f = 0; f < 40; ++f) {
    const double want = 3.0 + 0.02 * f;  // the unwrapped track
    EXPECT_NEAR(dec[static_cast<size_t>(f)].bones[0][kRb], want, ErrorBound(h)) << f;
  }
}

TEST(BbaDct, EncodingIsDeterministic) {
  BbaHeader h1 = MakeHeader(6, 1, 9, 30), h2 = MakeHeader(6, 1, 9, 30);
  const auto frames = MakeFrames(h1, 77, kTransRot, 4);
  auto a = BbaEncoder().Encode(&h1, frames);
  auto b = BbaEncoder().Encode(&h2, frames);
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->size(), b->size());
  for (size_t i = 0; i < a->size(); ++i) EXPECT_EQ((*a)[i].bytes, (*b)[i].bytes);
  EXPECT_EQ(SerializeBbaHeader(h1), SerializeBbaHeader(h2));
}

TEST(BbaDct, EncoderRefusesGapsAndValuesBeyondTheRange) {
  BbaHeader h = MakeHeader(1, 0, 1, 0);
  auto frames = MakeFrames(h, 20, kTransRot, 1);
  frames[10].frame_number = 30;  // a KeyFrameIndex gap
  for (size_t f = 11; f < frames.size(); ++f) frames[f].frame_number = static_cast<uint32_t>(f + 20);
  auto r = BbaEncoder().Encode(&h, frames);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(r.error().message.find("frame 30"), std::string::npos) << r.error().message;
  frames = MakeFrames(h, 20, kTransRot, 1);
  frames[7].bones[0][kTx] = 9000.0;  // 9e6 steps of 1e-3 > 2^23
  r = BbaEncoder().Encode(&h, frames);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kOutOfRange);
  EXPECT_NE(r.error().message.find("frame 7"), std::string::npos) << r.error().message;
}

TEST(BbaDct, LostUnitIsAnErrorAndTheDecoderResumesAtTheNextIntraSegment) {
  BbaHeader h = MakeHeader(3, 0, 4, 32);
  const auto frames = MakeFrames(h, 16 * 8, kTransRot, 9);
  auto units = BbaEncoder().Encode(&h, frames);
  ASSERT_TRUE(units.ok());
  const auto full = DecodeAll(h, *units);
  BbaDecoder d;
  ASSERT_TRUE(d.Init(h).ok());
  std::vector<BbaDecodedFrame> out;
  ASSERT_TRUE(DecodeUnitInto(d, (*units)[0], &out).ok());
  ASSERT_TRUE(DecodeUnitInto(d, (*units)[1], &out).ok());
  // unit 2 (intra) is lost; unit 3 does not follow unit 1
  Status st = DecodeUnitInto(d, (*units)[3], &out);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().code, ErrorCode::kCorrupt);
  EXPECT_EQ(out.size(), 32u);
  for (size_t u = 4; u < units->size(); ++u) ASSERT_TRUE(DecodeUnitInto(d, (*units)[u], &out).ok());
  // frames 32..63 (units 2 and 3) are concealed by holding frame 31 (SPEC.md §6.8); the
  // next intra segment (frame 64) decodes as from the start
  ASSERT_EQ(out.size(), 128u);
  for (size_t i = 32; i < 64; ++i) {
    EXPECT_TRUE(out[i].concealed);
    EXPECT_EQ(out[i].frame_number, i);
    EXPECT_EQ(out[i].bones, full[31].bones);
  }
  for (size_t i = 64; i < out.size(); ++i) {
    EXPECT_FALSE(out[i].concealed);
    EXPECT_EQ(out[i].bones, full[i].bones);
  }
}

TEST(BbaDct, CorruptAndTruncatedUnitsAreErrorsNeverCrashes) {
  BbaHeader h = MakeHeader(4, 1, 3, 32);
  const auto frames = MakeFrames(h, 16 * 6 + 9, kTransRot, 13);
  auto units = BbaEncoder().Encode(&h, frames);
  ASSERT_TRUE(units.ok());
  // truncation at every byte of an intra, an inter and the partial last unit
  for (size_t u : {size_t{0}, size_t{1}, units->size() - 1}) {
    for (size_t cut = 0; cut < (*units)[u].bytes.size(); cut += 1 + cut / 6) {
      BbaDecoder d;
      ASSERT_TRUE(d.Init(h).ok());
      std::vector<BbaDecodedFrame> out;
      for (size_t i = 0; i < u; ++i) ASSERT_TRUE(DecodeUnitInto(d, (*units)[i], &out).ok());
      BbaAccessUnit bad = (*units)[u];
      bad.bytes.resize(cut);
      const size_t before = out.size();
      Status st = DecodeUnitInto(d, bad, &out);
      if (u > 0 && !(*units)[u].intra && cut == 0) {
        EXPECT_FALSE(st.ok());
      }
      if (!st.ok()) {
        EXPECT_EQ(out.size(), before);  // nothing half-decoded is emitted
      }
    }
  }
  // trailing data
  BbaAccessUnit longer = (*units)[0];
  longer.bytes.push_back(0x80);
  BbaDecoder d;
  ASSERT_TRUE(d.Init(h).ok());
  std::vector<BbaDecodedFrame> out;
  Status st = DecodeUnitInto(d, longer, &out);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().code, ErrorCode::kCorrupt);
  // random bit flips
  std::mt19937 rng(17);
  int errors = 0;
  for (int t = 0; t < 120; ++t) {
    std::vector<BbaAccessUnit> bad = *units;
    BbaAccessUnit& u = bad[rng() % bad.size()];
    if (u.bytes.empty()) continue;
    for (int k = 0; k < 1 + static_cast<int>(rng() % 4); ++k) u.bytes[rng() % u.bytes.size()] ^= static_cast<uint8_t>(1u << (rng() % 8));
    BbaDecoder dd;
    ASSERT_TRUE(dd.Init(h).ok());
    std::vector<BbaDecodedFrame> o;
    for (const auto& unit : bad) {
      if (!DecodeUnitInto(dd, unit, &o).ok()) ++errors;
    }
    for (const auto& f : o) {
      for (const auto& b : f.bones) {
        for (double v : b) ASSERT_TRUE(std::isfinite(v));
      }
    }
  }
  EXPECT_GT(errors, 30);
}

// A stream written bit by bit from SPEC-DCT.md §3-§4 (and SPEC.md's frame_mask()), decoded
// against a double-precision inverse DCT written here.
TEST(BbaDct, HandWrittenUnitsDecodeAsTheSpecSays) {
  BbaHeader h = MakeHeader(1, 0, 1, 0);  // boneID 2, Q 1: DC step 16/16, AC step 5/16; step 1e-3
  BitWriter w;
  w.WriteBit(true);     // segment_intra
  w.WriteBits(3, 4);    // frame_count_minus1: 4 frames
  w.WriteBits(1, 11);   // frame_mask: 1 bone entry
  w.WriteBits(2, 10);   //   boneID 2
  w.WriteBit(true);     //   translation group
  w.WriteBit(true);     //     x
  w.WriteBit(false);    //     y
  w.WriteBit(false);    //     z
  for (int g = 0; g < 4; ++g) w.WriteBit(false);  // rotation, scale, scaleOrientation, center
  w.WriteBits(0, 11);   //   no muscle entries
  // dct_segment() of Tx with a fresh context (every Rice parameter 0, dc 0, last 15):
  w.WriteUe(15);        // DC level 8: se(8) = 15
  w.WriteUe(26);        // last 2: se(2 - 15) = 26
  w.WriteUe(10);        // AC1 = -5: se = 10
  w.WriteUe(39);        // AC2 = 20: se = 39
  w.AlignZero();
  const std::vector<uint8_t> intra_bytes = w.TakeBytes();
  // The context now: dc 8, last 2, mean = {16*15/4, 16*10/4, 16*39/4, 0...} = {60, 40, 156},
  // so Rice parameters 2, 2, 4, 0...
  BitWriter p;
  p.WriteBit(false);    // inter
  p.WriteBits(1, 4);    // 2 frames
  p.WriteBit(true);     // mask_repeat
  p.WriteUe(0);         // DC difference 0 with r = 2: ue(0) then 2 bits
  p.WriteBits(0, 2);
  p.WriteUe(4);         // last 0: se(0 - 2) = 4
  p.AlignZero();
  const std::vector<BbaAccessUnit> units = {{0, true, intra_bytes}, {4, false, p.TakeBytes()}};
  const auto dec = DecodeAll(h, units);
  ASSERT_EQ(dec.size(), 6u);

  auto ref = [](const std::array<double, 16>& x16, int n) {  // x16: coefficients in 1/16 levels
    double s = 0;
    for (int k = 0; k < 16; ++k) {
      const double c = k == 0 ? std::sqrt(1.0 / 16) : std::sqrt(2.0 / 16);
      s += c * std::cos(std::numbers::pi * (2 * n + 1) * k / 32.0) * x16[static_cast<size_t>(k)] / 16.0;
    }
    return std::floor(s + 0.5);
  };
  const std::array<double, 16> first = {8 * 16.0, -5 * 5.0, 20 * 5.0};
  for (int n = 0; n < 4; ++n) {
    EXPECT_EQ(dec[static_cast<size_t>(n)].frame_number, static_cast<uint32_t>(n));
    EXPECT_NEAR(dec[static_cast<size_t>(n)].bones[0][kTx], ref(first, n) * 1e-3, 1e-12) << n;
    EXPECT_EQ(dec[static_cast<size_t>(n)].bones[0][kTy], 0.0);
  }
  for (int n = 4; n < 6; ++n) {
    EXPECT_EQ(dec[static_cast<size_t>(n)].frame_number, static_cast<uint32_t>(n));
    EXPECT_NEAR(dec[static_cast<size_t>(n)].bones[0][kTx], 2e-3, 1e-12);  // DC 8 * 16 / 16 / 4 = 2 levels
  }
  // the unit inspection (bba_info) reads the same head
  auto info = InspectBbaDctUnit(h, units[1]);
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->frames, 2);
  EXPECT_TRUE(info->mask_repeat);
}

TEST(BbaDct, CmuClipAtQ1StaysWithinTheTargetError) {
  auto clip = tools::LoadSkeletalClip(BONESTREAM_SOURCE_DIR "/data/cmu_01_01.bvh");
  ASSERT_TRUE(clip.ok()) << clip.error().ToString();
  tools::BbaEncodeSettings s;
  s.quant = 1;
  s.mode = BbaCodingMode::kDct;
  auto r = tools::EncodeClipToBba(*clip, s);
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  EXPECT_EQ(r->file.header.mode, BbaCodingMode::kDct);
  EXPECT_LE(r->error.err_pct_height, 0.05);
  // at a coarse Q the error grows but stays bounded, and the stream shrinks
  s.quant = 16;
  auto coarse = tools::EncodeClipToBba(*clip, s);
  ASSERT_TRUE(coarse.ok());
  EXPECT_LT(coarse->stream_bytes, r->stream_bytes);
  EXPECT_GT(coarse->error.mse, r->error.mse);
  EXPECT_LE(coarse->error.err_pct_height, 1.0);
}

}  // namespace
