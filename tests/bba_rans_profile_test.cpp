// The rANS entropy-coding profile of the predictive BBA stream (SPEC.md §10) on real data:
// the header field (absent = FBA coder), the decoded values equal the FBA coder's exactly
// (same quantized levels) on the CMU clip for every encoder path, its rate beside the FBA
// coder's, and truncated / damaged units reported, never crashed.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <random>

#include "bba_jobs.hpp"
#include "cmu_clip.hpp"
#include "bonestream/codec/bba_container.hpp"
#include "bonestream/codec/bba_decoder.hpp"

using namespace bonestream;
using namespace bonestream::tools;

namespace {

const SkeletalClip& Clip() { return test_data::CmuClip(); }

std::vector<codec::BbaDecodedFrame> DecodeAll(const codec::BbaFile& file) {
  codec::BbaDecoder d;
  EXPECT_TRUE(d.Init(file.header).ok());
  std::vector<codec::BbaDecodedFrame> out;
  for (const auto& u : file.units) {
    const Status st = codec::DecodeUnitInto(d, u, &out);
    EXPECT_TRUE(st.ok()) << st.error().ToString();
  }
  return out;
}

BbaEncodeReport Encode(BbaEncodeSettings s, codec::BbaEntropyCoder coder) {
  s.entropy_coder = coder;
  auto r = EncodeClipToBba(Clip(), s);
  EXPECT_TRUE(r.ok()) << r.error().ToString();
  return r.ok() ? *r : BbaEncodeReport{};
}

void ExpectSameValues(const BbaEncodeSettings& s, double max_rate_ratio) {
  const BbaEncodeReport fba = Encode(s, codec::BbaEntropyCoder::kFba);
  const BbaEncodeReport rans = Encode(s, codec::BbaEntropyCoder::kRans);
  EXPECT_EQ(fba.file.header.entropy_coder, codec::BbaEntropyCoder::kFba);
  ASSERT_EQ(rans.file.header.entropy_coder, codec::BbaEntropyCoder::kRans);
  // through the container bytes: the header field survives serialization
  const auto bytes = codec::SerializeBbaFile(rans.file);
  auto parsed = codec::ParseBbaFile(bytes.data(), bytes.size(), "mem.bba");
  ASSERT_TRUE(parsed.ok()) << parsed.error().ToString();
  EXPECT_EQ(parsed->header.entropy_coder, codec::BbaEntropyCoder::kRans);
  const auto a = DecodeAll(fba.file);
  const auto b = DecodeAll(*parsed);
  ASSERT_EQ(a.size(), Clip().motion.frames.size());
  ASSERT_EQ(a.size(), b.size());
  for (size_t f = 0; f < a.size(); ++f) {
    ASSERT_EQ(a[f].frame_number, b[f].frame_number);
    ASSERT_EQ(a[f].interpolated, b[f].interpolated);
    ASSERT_EQ(a[f].bones, b[f].bones) << "frame " << f;  // bit-exact doubles
  }
  EXPECT_EQ(fba.error.max_err, rans.error.max_err);
  EXPECT_LT(static_cast<double>(rans.stream_bytes), max_rate_ratio * static_cast<double>(fba.stream_bytes))
      << "rANS " << rans.stream_bytes << " bytes, FBA " << fba.stream_bytes;
  // entropy_coder 2 (chained states, SPEC.md §10.2): the same levels, hence the same values;
  // only the bits differ
  const BbaEncodeReport chained = Encode(s, codec::BbaEntropyCoder::kRansChained);
  ASSERT_EQ(chained.file.header.entropy_coder, codec::BbaEntropyCoder::kRansChained);
  const auto cbytes = codec::SerializeBbaFile(chained.file);
  auto cparsed = codec::ParseBbaFile(cbytes.data(), cbytes.size(), "mem.bba");
  ASSERT_TRUE(cparsed.ok()) << cparsed.error().ToString();
  EXPECT_EQ(cparsed->header.entropy_coder, codec::BbaEntropyCoder::kRansChained);
  const auto c = DecodeAll(*cparsed);
  ASSERT_EQ(c.size(), b.size());
  for (size_t f = 0; f < c.size(); ++f) {
    ASSERT_EQ(c[f].frame_number, b[f].frame_number);
    ASSERT_EQ(c[f].bones, b[f].bones) << "frame " << f;
  }
  ASSERT_EQ(chained.file.units.size(), rans.file.units.size());
  size_t intra = 0;
  for (const auto& u : rans.file.units) intra += u.intra ? 1 : 0;
  const size_t predicted = rans.file.units.size() - intra;
  if (s.live && s.latency == codec::BbaLatency::kLow) {
    // every unit explicit: at most the carry_states bit (one byte) more a unit
    EXPECT_GE(chained.stream_bytes, rans.stream_bytes);
    EXPECT_LE(chained.stream_bytes, rans.stream_bytes + rans.file.units.size());
  } else {
    // each chained unit saves its 8 bytes of initial states less log2(X / 2^23) < 8 bits
    // and the carry_states bit
    EXPECT_LT(chained.stream_bytes + 6 * predicted, rans.stream_bytes)
        << "chained " << chained.stream_bytes << " bytes, explicit " << rans.stream_bytes << ", " << predicted << " predicted units";
  }
}

// Decodes `units` through one decoder, with the units of `lost` replaced by SendLost (or, with
// `silent`, simply left out); the errors SendUnit reported are counted in *errors.
std::vector<codec::BbaDecodedFrame> DecodeWithLoss(const codec::BbaFile& file, const std::vector<size_t>& lost, bool silent,
                                                   int* errors) {
  codec::BbaDecoder d;
  EXPECT_TRUE(d.Init(file.header).ok());
  std::vector<codec::BbaDecodedFrame> out;
  *errors = 0;
  for (size_t k = 0; k < file.units.size(); ++k) {
    if (std::find(lost.begin(), lost.end(), k) != lost.end()) {
      if (!silent) d.SendLost();
      continue;
    }
    if (!codec::DecodeUnitInto(d, file.units[k], &out).ok()) ++*errors;
  }
  d.Flush();
  codec::BbaDecodedFrame f;
  while (d.ReceiveFrame(&f) == codec::BbaReceiveStatus::kFrame) out.push_back(f);
  return out;
}

}  // namespace

TEST(BbaRansProfile, HeaderFieldRoundTripsAndIsAbsentForTheFbaCoder) {
  auto h = MakeBbaHeader(Clip(), {});
  ASSERT_TRUE(h.ok());
  const auto plain = codec::SerializeBbaHeader(*h);
  EXPECT_EQ(plain[0], 1);  // the FBA coder: a version-1 header
  h->entropy_coder = codec::BbaEntropyCoder::kRans;
  const auto fast = codec::SerializeBbaHeader(*h);
  // version 2 (SPEC.md §4.1): after the muscle set, ue(1) extensions, ue(4) type, ue(3) bits,
  // ue(1) = "010": 1 + 5 + 3 + 3 = 12 bits more before the padding
  EXPECT_EQ(fast[0], 2);
  EXPECT_TRUE(std::equal(plain.begin() + 1, plain.end() - 2, fast.begin() + 1));
  EXPECT_GE(fast.size(), plain.size() + 1);
  EXPECT_LE(fast.size(), plain.size() + 2);
  auto p = codec::ParseBbaHeader(fast.data(), fast.size());
  ASSERT_TRUE(p.ok()) << p.error().ToString();
  EXPECT_EQ(p->entropy_coder, codec::BbaEntropyCoder::kRans);
  auto q = codec::ParseBbaHeader(plain.data(), plain.size());
  ASSERT_TRUE(q.ok());
  EXPECT_EQ(q->entropy_coder, codec::BbaEntropyCoder::kFba);
  // every shorter header fails
  for (size_t n = 0; n < fast.size(); ++n) EXPECT_FALSE(codec::ParseBbaHeader(fast.data(), n).ok()) << n;
  // entropy_coder 2 (chained states): the same layout, ue(2) = "011" in place of "010"
  h->entropy_coder = codec::BbaEntropyCoder::kRansChained;
  const auto chained = codec::SerializeBbaHeader(*h);
  ASSERT_EQ(chained.size(), fast.size());
  EXPECT_EQ(chained[0], 2);
  auto c = codec::ParseBbaHeader(chained.data(), chained.size());
  ASSERT_TRUE(c.ok()) << c.error().ToString();
  EXPECT_EQ(c->entropy_coder, codec::BbaEntropyCoder::kRansChained);
  size_t differing_bits = 0;
  for (size_t i = 0; i < fast.size(); ++i) differing_bits += static_cast<size_t>(std::popcount(static_cast<unsigned>(fast[i] ^ chained[i])));
  EXPECT_EQ(differing_bits, 1u);
  h->entropy_coder = codec::BbaEntropyCoder::kRans;
  // DCT mode has no rANS profile
  h->mode = codec::BbaCodingMode::kDct;
  EXPECT_FALSE(h->Validate().ok());
}

TEST(BbaRansProfile, DecodesTheFbaCodersValuesExactlyAtQ1) {
  BbaEncodeSettings s;
  s.quant = 1;
  ExpectSameValues(s, 1.10);
}

TEST(BbaRansProfile, DecodesTheFbaCodersValuesExactlyAtQ8OrderTwo) {
  BbaEncodeSettings s;
  s.quant = 8;
  s.prediction_order = 2;
  // ~3 bits a value: the 8 bytes of the two rANS states per unit (SPEC.md §10.2) weigh
  // ~10 % here (1.07 with one state)
  ExpectSameValues(s, 1.25);
}

TEST(BbaRansProfile, DecodesTheFbaCodersValuesExactlyWithDroppedFramesAndLiveEncoding) {
  BbaEncodeSettings s;
  s.quant = 4;
  s.keyframe_tolerance = 0.05;  // KeyFrameIndex gaps: interpolated frames
  ExpectSameValues(s, 1.15);
  BbaEncodeSettings live;
  live.live = true;
  live.latency = codec::BbaLatency::kLow;  // header fixed first, one unit per frame
  ExpectSameValues(live, 1.15);
}

// A lost unit inside a chain (SPEC.md §6.8, §10.2): the decoder conceals to the next intra
// unit and from there decodes exactly; a unit left out silently makes its successor's
// KeyFrameIndex wrong (an error, then the same concealment), never a decode from states it
// does not have.
TEST(BbaRansProfile, ChainedUnitLostConcealsToTheNextIntraUnit) {
  const BbaEncodeReport chained = Encode({}, codec::BbaEntropyCoder::kRansChained);
  const auto& units = chained.file.units;
  ASSERT_GT(units.size(), 260u);
  int errors = 0;
  const auto clean = DecodeWithLoss(chained.file, {}, false, &errors);
  ASSERT_EQ(errors, 0);
  ASSERT_EQ(clean.size(), Clip().motion.frames.size());
  const size_t lost = 57;  // a predicted unit in the middle of the first intra period's chain
  ASSERT_FALSE(units[lost].intra);
  size_t next_intra = lost;
  while (!units[next_intra].intra) ++next_intra;
  for (bool silent : {false, true}) {
    const auto got = DecodeWithLoss(chained.file, {lost}, silent, &errors);
    EXPECT_EQ(errors, silent ? 1 : 0);
    ASSERT_EQ(got.size(), clean.size()) << silent;
    for (size_t f = 0; f < got.size(); ++f) {
      ASSERT_EQ(got[f].frame_number, clean[f].frame_number);
      const uint32_t n = got[f].frame_number;
      if (n >= units[lost].frame_number && n < units[next_intra].frame_number) {
        EXPECT_TRUE(got[f].concealed) << n;
      } else {
        EXPECT_FALSE(got[f].concealed) << n;
        EXPECT_EQ(got[f].bones, clean[f].bones) << "frame " << n;
      }
    }
  }
}

// Seeking lands on an intra unit, which starts its chain with explicit states: the frames
// from the target on equal the whole decode's.
TEST(BbaRansProfile, ChainedStreamSeeksToAnyFrame) {
  const BbaEncodeReport chained = Encode({}, codec::BbaEntropyCoder::kRansChained);
  const auto& units = chained.file.units;
  int errors = 0;
  const auto clean = DecodeWithLoss(chained.file, {}, false, &errors);
  for (uint32_t target : {uint32_t{1}, uint32_t{130}, uint32_t{245}}) {
    size_t start = 0;  // the intra unit at or before the target
    for (size_t k = 0; k < units.size() && units[k].frame_number <= target; ++k) {
      if (units[k].intra) start = k;
    }
    codec::BbaDecoder d;
    ASSERT_TRUE(d.Init(chained.file.header).ok());
    d.Seek(target);
    std::vector<codec::BbaDecodedFrame> got;
    for (size_t k = start; k < units.size(); ++k) ASSERT_TRUE(codec::DecodeUnitInto(d, units[k], &got).ok()) << k;
    d.Flush();
    codec::BbaDecodedFrame f;
    while (d.ReceiveFrame(&f) == codec::BbaReceiveStatus::kFrame) got.push_back(f);
    ASSERT_FALSE(got.empty());
    EXPECT_EQ(got.front().frame_number, target);
    for (const auto& g : got) {
      ASSERT_LT(g.frame_number, clean.size());
      EXPECT_EQ(g.bones, clean[g.frame_number].bones) << "frame " << g.frame_number;
    }
  }
}

class BbaRansTruncation : public ::testing::TestWithParam<codec::BbaEntropyCoder> {};

INSTANTIATE_TEST_SUITE_P(Coders, BbaRansTruncation,
                         ::testing::Values(codec::BbaEntropyCoder::kRans, codec::BbaEntropyCoder::kRansChained),
                         [](const ::testing::TestParamInfo<codec::BbaEntropyCoder>& p) {
                           return std::string(p.param == codec::BbaEntropyCoder::kRans ? "ExplicitStates" : "ChainedStates");
                         });

TEST_P(BbaRansTruncation, TruncatedAndDamagedUnitsAreReported) {
  const BbaEncodeReport rans = Encode({}, GetParam());
  const auto& units = rans.file.units;
  ASSERT_GT(units.size(), 130u);
  std::mt19937 rng(5);
  for (size_t u : {size_t{0}, size_t{1}, size_t{57}, size_t{120}, size_t{121}}) {
    for (size_t n = 0; n < units[u].bytes.size(); ++n) {
      codec::BbaDecoder d;
      ASSERT_TRUE(d.Init(rans.file.header).ok());
      for (size_t k = 0; k < u; ++k) ASSERT_TRUE(d.SendUnit(units[k]).ok());
      // exactly n bytes (a heap copy: ASan sees any read beyond)
      const std::vector<uint8_t> cut(units[u].bytes.begin(), units[u].bytes.begin() + static_cast<std::ptrdiff_t>(n));
      const Status st = d.SendUnit(codec::BbaUnitView{units[u].frame_number, units[u].intra, cut.data(), cut.size()});
      ASSERT_FALSE(st.ok()) << "unit " << u << " cut to " << n << " bytes";
      EXPECT_NE(st.error().message.find("frame " + std::to_string(units[u].frame_number)), std::string::npos) << st.error().message;
    }
    // A flipped bit is reported, or (a raw mantissa bit, a mask bit into another valid
    // mask) decodes to a whole frame; never a crash or a partial frame.
    int reported = 0;
    for (size_t i = 0; i < units[u].bytes.size(); ++i) {
      codec::BbaDecoder d;
      ASSERT_TRUE(d.Init(rans.file.header).ok());
      for (size_t k = 0; k < u; ++k) ASSERT_TRUE(d.SendUnit(units[k]).ok());
      codec::BbaDecodedFrame frame;
      while (d.ReceiveFrame(&frame) == codec::BbaReceiveStatus::kFrame) {
      }
      auto bad = units[u].bytes;
      bad[i] ^= static_cast<uint8_t>(1u << (rng() % 8));
      const Status st = d.SendUnit(codec::BbaUnitView{units[u].frame_number, units[u].intra, bad.data(), bad.size()});
      if (!st.ok()) {
        ++reported;
        EXPECT_EQ(d.ReceiveFrame(&frame), codec::BbaReceiveStatus::kAgain);
        continue;
      }
      ASSERT_EQ(d.ReceiveFrame(&frame), codec::BbaReceiveStatus::kFrame);
      EXPECT_EQ(frame.bones.size(), rans.file.header.bones.size());
    }
    EXPECT_GT(reported, 0) << "unit " << u;
  }
}
