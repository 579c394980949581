// The DCT segment coder (codec/dct_segment_coder.hpp): quantizer steps, the exact bits of
// dct_segment(), round trips, DC prediction, partial segments, and corrupted data.
#include "bonestream/codec/dct_segment_coder.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

namespace bonestream::codec {
namespace {

std::string Bits(const BitWriter& w) {
  std::string s;
  for (uint64_t i = 0; i < w.bit_count(); ++i) s += ((w.bytes()[i >> 3] >> (7 - (i & 7))) & 1) ? '1' : '0';
  return s;
}

TEST(DctSteps, FromTheGlobalQuantizer) {
  EXPECT_EQ(*DctStepsForQuant(0), (DctSteps{1, 1}));
  EXPECT_EQ(*DctStepsForQuant(1), (DctSteps{16, 5}));     // S = 1: AC 5/16 ~ 1/3
  EXPECT_EQ(*DctStepsForQuant(4), (DctSteps{80, 27}));    // S = 5: 80 / 3 = 26.67 -> 27
  EXPECT_EQ(*DctStepsForQuant(31), (DctSteps{2032, 677}));  // S = 127
  EXPECT_FALSE(DctStepsForQuant(32).ok());
  EXPECT_FALSE(DctStepsForQuant(-1).ok());
}

TEST(DctSegment, HandComputedBits) {
  DctLevels l{};
  l[0] = 3;
  l[2] = -1;
  const DctTrackContext fresh;  // dc 0, last 15, every Rice parameter 0
  BitWriter w;
  WriteDctSegment(&w, l, fresh);
  // DC se(3) = ue(5) = 00110; last 2: se(2 - 15) = ue(26) = 000011011; AC1 0 -> ue(0) = 1;
  // AC2 -1 -> se = ue(2) = 011.
  EXPECT_EQ(Bits(w), "00110" "000011011" "1" "011");
  EXPECT_EQ(DctSegmentBits(l, fresh), 18u);
  // Predicted from DC 4 and last 2: se(-1) = ue(2) = 011; se(0) = 1.
  DctTrackContext ctx;
  ctx.dc = 4;
  ctx.last = 2;
  BitWriter w2;
  WriteDctSegment(&w2, l, ctx);
  EXPECT_EQ(Bits(w2), "011" "1" "1" "011");
  // A Rice parameter of 3 (mean 80 / 16 = 5 -> the smallest r with 2^r >= 5): the DC code
  // 5 becomes ue(5 >> 3) = 1, then the 3 low bits 101.
  DctTrackContext rice;
  rice.mean[0] = 80;
  EXPECT_EQ(rice.RiceParameter(0), 3);
  BitWriter w3;
  WriteDctSegment(&w3, l, rice);
  EXPECT_EQ(Bits(w3).substr(0, 4), "1101");
}

TEST(DctSegment, ContextUpdate) {
  DctLevels l{};
  l[0] = 3;
  l[2] = -1;
  DctTrackContext ctx;
  ctx.Update(l);
  EXPECT_EQ(ctx.dc, 3);
  EXPECT_EQ(ctx.last, 2);
  EXPECT_EQ(ctx.mean[0], 20u);  // (3 * 0 + 16 * 5) >> 2
  EXPECT_EQ(ctx.mean[1], 0u);
  EXPECT_EQ(ctx.mean[2], 8u);   // (16 * 2) >> 2
  EXPECT_EQ(ctx.RiceParameter(0), 1);  // 16 * 2^1 >= 20
  EXPECT_EQ(ctx.RiceParameter(2), 0);
  l[0] = 1;  // the DC code is the difference to the previous DC: se(1 - 3) = 4
  ctx.Update(l);
  EXPECT_EQ(ctx.mean[0], (3u * 20u + 16u * 4u) >> 2);
  ctx.Reset();
  EXPECT_EQ(ctx.dc, 0);
  EXPECT_EQ(ctx.last, 15);
  EXPECT_EQ(ctx.mean[0], 0u);
}

TEST(DctSegment, AllZeroAcCostsOneBitOnceTheContextKnowsIt) {
  DctLevels l{};
  DctTrackContext ctx;
  BitWriter first;
  WriteDctSegment(&first, l, ctx);
  EXPECT_EQ(Bits(first), "1" "000011111");  // DC 0, last se(0 - 15) = ue(30)
  ctx.Update(l);
  BitWriter w;
  WriteDctSegment(&w, l, ctx);
  EXPECT_EQ(Bits(w), "1" "1");  // DC difference 0, last unchanged (0): nothing else
  BitReader r(w.bytes().data(), w.bytes().size());
  auto back = ReadDctSegment(&r, ctx);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(*back, l);
  EXPECT_EQ(r.position(), 2u);
}

TEST(DctSegment, LastCoefficientNonzero) {
  DctLevels l{};
  l[15] = 2;
  const DctTrackContext fresh;
  BitWriter w;
  WriteDctSegment(&w, l, fresh);
  // DC 0 -> 1; last 15 = predicted -> 1; AC 1..14 zero -> 14 x 1; AC 15: se(2) = ue(3) = 00100.
  EXPECT_EQ(Bits(w), "1" "1" "11111111111111" "00100");
  BitReader r(w.bytes().data(), w.bytes().size());
  auto back = ReadDctSegment(&r, fresh);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(*back, l);
  EXPECT_EQ(r.position(), w.bit_count());
}

TEST(DctSegment, RandomLevelsRoundTripThroughTheAdaptiveContext) {
  std::mt19937_64 rng(21);
  BitWriter w;
  std::vector<DctLevels> all;
  DctTrackContext enc;
  uint64_t expected_bits = 0;
  for (int t = 0; t < 3000; ++t) {
    DctLevels l{};
    const int density = t % 5;  // 0: all-zero AC ... 4: dense
    for (size_t k = 0; k < 16; ++k) {
      if (k > 0 && static_cast<int>(rng() % 4) >= density) continue;
      const int shift = static_cast<int>(rng() % 31);
      l[k] = static_cast<int32_t>(static_cast<int64_t>(rng() % (uint64_t{1} << shift)) * ((rng() & 1) ? 1 : -1));
    }
    if (t % 7 == 0) enc.Reset();
    WriteDctSegment(&w, l, enc);
    expected_bits += DctSegmentBits(l, enc);
    enc.Update(l);
    all.push_back(l);
  }
  EXPECT_EQ(w.bit_count(), expected_bits);
  BitReader r(w.bytes().data(), w.bytes().size());
  DctTrackContext dec;
  for (size_t i = 0; i < all.size(); ++i) {
    if (i % 7 == 0) dec.Reset();
    auto back = ReadDctSegment(&r, dec);
    ASSERT_TRUE(back.ok()) << back.error().ToString();
    ASSERT_EQ(*back, all[i]) << "segment " << i;
    dec.Update(*back);
  }
  EXPECT_EQ(r.position(), w.bit_count());
}

// A smooth, mocap-like track on the fine grid (e.g. 1e-4 rad units).
std::vector<int32_t> SmoothTrack(int frames, double amp, double period, double offset) {
  std::vector<int32_t> t;
  for (int f = 0; f < frames; ++f) {
    t.push_back(static_cast<int32_t>(std::lround(offset + amp * std::sin(2 * std::numbers::pi * f / period) +
                                                 0.3 * amp * std::sin(2 * std::numbers::pi * f / (period / 3.7)))));
  }
  return t;
}

struct Coded {
  std::vector<uint8_t> bytes;
  std::vector<int32_t> recon;
  uint64_t bits = 0;
};

Coded EncodeTrack(const std::vector<int32_t>& track, int quant, int intra_every) {
  DctTrackEncoder enc(*DctStepsForQuant(quant));
  BitWriter w;
  Coded c;
  const int n = static_cast<int>(track.size());
  for (int s = 0; s * 16 < n; ++s) {
    const int len = std::min(16, n - s * 16);
    auto rec = enc.Encode(track.data() + s * 16, len, s % intra_every == 0, &w);
    EXPECT_TRUE(rec.ok());
    for (int i = 0; i < len; ++i) c.recon.push_back((*rec)[static_cast<size_t>(i)]);
  }
  c.bits = w.bit_count();
  c.bytes = w.TakeBytes();
  return c;
}

std::vector<int32_t> DecodeTrack(const std::vector<uint8_t>& bytes, int frames, int quant, int intra_every) {
  DctTrackDecoder dec(*DctStepsForQuant(quant));
  BitReader r(bytes.data(), bytes.size());
  std::vector<int32_t> out;
  for (int s = 0; s * 16 < frames; ++s) {
    auto seg = dec.Decode(&r, s % intra_every == 0);
    EXPECT_TRUE(seg.ok());
    if (!seg.ok()) break;
    for (int i = 0; i < std::min(16, frames - s * 16); ++i) out.push_back((*seg)[static_cast<size_t>(i)]);
  }
  return out;
}

TEST(DctTrack, EncoderAndDecoderReconstructTheSameWithinTheQuantizerBound) {
  for (int quant : {1, 2, 4, 8, 16, 31}) {
    const auto track = SmoothTrack(16 * 20 + 7, 20000, 90, -3000);  // partial last segment of 7
    const Coded c = EncodeTrack(track, quant, 4);
    const auto decoded = DecodeTrack(c.bytes, static_cast<int>(track.size()), quant, 4);
    ASSERT_EQ(decoded, c.recon) << "Q " << quant;
    const DctSteps st = *DctStepsForQuant(quant);
    // Per sample: DC error <= dc/2 sixteenths * 1/4, each AC error <= ac/2 sixteenths * sqrt(1/8),
    // plus the integer transform's rounding.
    const double bound = st.dc / 32.0 * 0.25 + 15 * st.ac / 32.0 * std::sqrt(0.125) + 1.0;
    double max_err = 0;
    for (size_t i = 0; i < track.size(); ++i) max_err = std::max(max_err, std::abs(1.0 * decoded[i] - track[i]));
    EXPECT_LE(max_err, bound) << "Q " << quant;
  }
}

TEST(DctTrack, RateFallsAsQRises) {
  const auto track = SmoothTrack(16 * 30, 20000, 120, 500);
  uint64_t prev = UINT64_MAX;
  for (int quant : {1, 2, 4, 8, 16, 31}) {
    const Coded c = EncodeTrack(track, quant, 1000);
    EXPECT_LT(c.bits, prev) << "Q " << quant;
    prev = c.bits;
  }
}

TEST(DctTrack, QZeroIsLosslessWithin2To16) {
  std::mt19937_64 rng(9);
  std::uniform_int_distribution<int32_t> d(-65536, 65536);
  std::vector<int32_t> track(16 * 50 + 3);
  for (auto& v : track) v = d(rng);  // white noise: the worst case for a transform coder
  const Coded c = EncodeTrack(track, 0, 3);
  EXPECT_EQ(c.recon, track);
  EXPECT_EQ(DecodeTrack(c.bytes, static_cast<int>(track.size()), 0, 3), track);
}

TEST(DctTrack, InterDcPredictionPaysOnASlowTrack) {
  std::vector<int32_t> track(16 * 40);
  for (size_t i = 0; i < track.size(); ++i) track[i] = 100000 + static_cast<int32_t>(i);  // slow ramp, big offset
  const Coded inter = EncodeTrack(track, 2, 1000);
  const Coded intra = EncodeTrack(track, 2, 1);
  EXPECT_LT(inter.bits, intra.bits);
  EXPECT_EQ(DecodeTrack(inter.bytes, static_cast<int>(track.size()), 2, 1000), inter.recon);
}

TEST(DctTrack, DecodingFromAnIntraSegmentEqualsDecodingFromTheStart) {
  const auto track = SmoothTrack(16 * 12, 15000, 70, 2000);
  DctTrackEncoder enc(*DctStepsForQuant(3));
  BitWriter w;
  std::vector<uint64_t> starts;
  for (int s = 0; s < 12; ++s) {
    starts.push_back(w.bit_count());
    ASSERT_TRUE(enc.Encode(track.data() + s * 16, 16, s % 4 == 0, &w).ok());
  }
  const auto full = DecodeTrack(w.bytes(), 16 * 12, 3, 4);
  DctTrackDecoder dec(*DctStepsForQuant(3));
  BitReader r(w.bytes().data(), w.bytes().size());
  ASSERT_TRUE(r.Skip(starts[8]).ok());  // join at the intra segment 8
  for (int s = 8; s < 12; ++s) {
    auto seg = dec.Decode(&r, s % 4 == 0);
    ASSERT_TRUE(seg.ok());
    for (int i = 0; i < 16; ++i) EXPECT_EQ((*seg)[static_cast<size_t>(i)], full[static_cast<size_t>(s * 16 + i)]);
  }
}

TEST(DctTrack, EncodingIsDeterministic) {
  const auto track = SmoothTrack(16 * 9 + 1, 30000, 50, 0);
  const Coded a = EncodeTrack(track, 5, 2);
  const Coded b = EncodeTrack(track, 5, 2);
  EXPECT_EQ(a.bytes, b.bytes);
  EXPECT_EQ(a.bits, b.bits);
}

TEST(DctTrack, BadLengthAndOutOfRangeSamplesAreErrors) {
  DctTrackEncoder enc(*DctStepsForQuant(1));
  BitWriter w;
  const int32_t s[16] = {};
  EXPECT_EQ(enc.Encode(s, 0, true, &w).status().error().code, ErrorCode::kInvalidArgument);
  EXPECT_EQ(enc.Encode(s, 17, true, &w).status().error().code, ErrorCode::kInvalidArgument);
  int32_t big[16] = {};
  big[4] = kDctMaxSample + 1;
  EXPECT_EQ(enc.Encode(big, 16, true, &w).status().error().code, ErrorCode::kOutOfRange);
}

TEST(DctCorrupt, EndOfBlockOutsideTheSegment) {
  BitWriter w;
  w.WriteUe(0);  // DC 0
  w.WriteUe(1);  // last = 15 + se^-1(1) = 16: past coefficient 15
  w.WriteUe(0);
  BitReader r(w.bytes().data(), w.bytes().size());
  auto l = ReadDctSegment(&r, DctTrackContext{});
  ASSERT_FALSE(l.ok());
  EXPECT_EQ(l.error().code, ErrorCode::kCorrupt);
  EXPECT_NE(l.error().message.find("bit 1: "), std::string::npos) << l.error().message;
  BitWriter neg;
  neg.WriteUe(0);
  neg.WriteUe(32);  // last = 15 - 16 = -1
  BitReader rn(neg.bytes().data(), neg.bytes().size());
  EXPECT_EQ(ReadDctSegment(&rn, DctTrackContext{}).status().error().code, ErrorCode::kCorrupt);
}

TEST(DctCorrupt, ZeroLevelAtTheEndOfBlockPosition) {
  BitWriter w;
  w.WriteUe(0);   // DC 0
  w.WriteUe(25);  // last = 15 - 13 = 2
  w.WriteUe(1);   // AC1 = +1
  w.WriteUe(0);   // AC2 = 0 at the end-of-block position
  BitReader r(w.bytes().data(), w.bytes().size());
  auto l = ReadDctSegment(&r, DctTrackContext{});
  ASSERT_FALSE(l.ok());
  EXPECT_EQ(l.error().code, ErrorCode::kCorrupt);
}

TEST(DctCorrupt, HugeLevelIsAnErrorNotAnOverflow) {
  BitWriter w;
  w.WriteUe(0xfffffffe);  // DC level -2^31 + 1: in 32 bits, but * step 16 > 2^31
  w.WriteUe(30);  // last 0
  DctTrackDecoder dec(*DctStepsForQuant(1));
  BitReader r(w.bytes().data(), w.bytes().size());
  auto s = dec.Decode(&r, true);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, ErrorCode::kCorrupt);
  // The DC prediction cannot push the level past 32 bits either.
  BitWriter w2;
  w2.WriteUe(0xfffffffd);  // +2^31 - 1
  w2.WriteUe(30);
  BitReader r2(w2.bytes().data(), w2.bytes().size());
  DctTrackContext ctx;
  ctx.dc = 5;
  auto l = ReadDctSegment(&r2, ctx);
  ASSERT_FALSE(l.ok());
  EXPECT_EQ(l.error().code, ErrorCode::kCorrupt);
}

TEST(DctCorrupt, TruncatedStreamsAreReportedAtEveryCut) {
  const auto track = SmoothTrack(16 * 6, 20000, 40, 100);
  const Coded c = EncodeTrack(track, 1, 2);
  for (uint64_t cut = 0; cut + 8 <= c.bits; ++cut) {
    // Keep the first `cut` bits: whole bytes plus a zero-padded tail would fake data, so
    // cut at byte granularity and check that the decoder stops with an error.
    if (cut % 8 != 0) continue;
    std::vector<uint8_t> part(c.bytes.begin(), c.bytes.begin() + static_cast<std::ptrdiff_t>(cut / 8));
    DctTrackDecoder dec(*DctStepsForQuant(1));
    BitReader r(part.data(), part.size());
    bool failed = false;
    for (int s = 0; s < 6 && !failed; ++s) {
      auto seg = dec.Decode(&r, s % 2 == 0);
      if (!seg.ok()) {
        failed = true;
        EXPECT_EQ(seg.error().code, ErrorCode::kTruncated) << seg.error().ToString();
      }
    }
    EXPECT_TRUE(failed) << "cut at byte " << cut / 8;
  }
}

TEST(DctCorrupt, RandomBytesNeverCrash) {
  std::mt19937_64 rng(77);
  int errors = 0;
  for (int t = 0; t < 3000; ++t) {
    std::vector<uint8_t> junk(1 + rng() % 40);
    for (auto& b : junk) b = static_cast<uint8_t>(rng());
    DctTrackDecoder dec(*DctStepsForQuant(static_cast<int>(rng() % 32)));
    BitReader r(junk.data(), junk.size());
    for (int s = 0; s < 40; ++s) {
      auto seg = dec.Decode(&r, s % 3 == 0);
      if (!seg.ok()) {
        ++errors;
        break;
      }
      // Whatever decodes is bounded by the inverse transform's limits.
      for (int32_t v : *seg) ASSERT_LE(std::abs(int64_t{v}), int64_t{1} << 31);
    }
  }
  EXPECT_GT(errors, 0);
}

}  // namespace
}  // namespace bonestream::codec
