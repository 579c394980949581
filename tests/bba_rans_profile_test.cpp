// The rANS entropy-coding profile of the predictive BBA stream (SPEC.md §10) on real data:
// the header field (absent = FBA coder), the decoded values equal the FBA coder's exactly
// (same quantized levels) on the CMU clip for every encoder path, its rate beside the FBA
// coder's, and truncated / damaged units reported, never crashed.
#include <gtest/gtest.h>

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

TEST(BbaRansProfile, TruncatedAndDamagedUnitsAreReported) {
  const BbaEncodeReport rans = Encode({}, codec::BbaEntropyCoder::kRans);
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
