// BBA streams in MP4 (ISO/IEC 14496-12/-14): progressive (moov first or last), fragmented
// and DASH segments; the incremental demuxer at any chunk size; decoding from a later
// fragment; errors on truncated and damaged boxes. The independent parser (mp4box.js) runs
// in mp4_mp4box_test.cpp.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "bba_jobs.hpp"
#include "cmu_clip.hpp"
#include "bonestream/codec/bba_container.hpp"
#include "bonestream/codec/bba_decoder.hpp"
#include "bonestream/codec/iso_box.hpp"
#include "bonestream/codec/mp4_demuxer.hpp"
#include "bonestream/codec/mp4_muxer.hpp"

using namespace bonestream;
using namespace bonestream::codec;

namespace {

const tools::SkeletalClip& Clip() { return test_data::CmuClip200(); }

BbaFile Encode(BbaCodingMode mode, double keyframe_tolerance = 0.0) { return test_data::EncodeCmuPeriods(mode, keyframe_tolerance); }

const BbaFile& Pred() {
  static const BbaFile f = Encode(BbaCodingMode::kPredictive);
  return f;
}

std::vector<uint8_t> Mp4Of(const BbaFile& file, Mp4WriteOptions options = {}) {
  auto track = BbaTrackInfo(file);
  EXPECT_TRUE(track.ok());
  auto bytes = WriteMp4(*track, BbaSamples(file, static_cast<uint32_t>(Clip().motion.frames.size())), options);
  EXPECT_TRUE(bytes.ok()) << bytes.error().ToString();
  return bytes.ok() ? *bytes : std::vector<uint8_t>{};
}

// The demuxer fed `chunk` bytes at a time: the header, model and units it yields.
Result<BbaFile> DemuxChunked(const std::vector<uint8_t>& bytes, size_t chunk, std::vector<uint32_t>* durations = nullptr) {
  Mp4Demuxer d;
  BbaFile file;
  Mp4DemuxEvent ev;
  auto drain = [&]() -> Result<bool> {
    while (true) {
      auto r = d.Next(&ev);
      if (!r.ok()) return r.error();
      if (*r == Mp4DemuxStatus::kEnd) return true;
      if (*r == Mp4DemuxStatus::kAgain) return false;
      if (ev.type == Mp4DemuxEventType::kTrack) {
        auto h = ParseBbaHeader(d.track().decoder_specific_info.data() + 1, d.track().decoder_specific_info.size() - 1);
        if (!h.ok()) return h.error();
        file.header = *h;
        file.model.type = d.track().model_type;
        file.model.bytes = d.track().model;
      } else {
        file.units.push_back({ev.sample.frame_number, ev.sample.sync, std::vector<uint8_t>(ev.sample.data, ev.sample.data + ev.sample.size)});
        if (durations) durations->push_back(ev.sample.duration_frames);
      }
    }
  };
  for (size_t at = 0; at < bytes.size(); at += chunk) {
    d.Push(bytes.data() + at, std::min(chunk, bytes.size() - at));
    auto r = drain();
    if (!r.ok()) return r.error();
  }
  d.PushEnd();
  auto r = drain();
  if (!r.ok()) return r.error();
  return file;
}

void ExpectSameStream(const BbaFile& a, const BbaFile& b) {
  EXPECT_EQ(SerializeBbaHeader(a.header), SerializeBbaHeader(b.header));
  EXPECT_EQ(a.model.type, b.model.type);
  EXPECT_EQ(a.model.bytes, b.model.bytes);
  ASSERT_EQ(a.units.size(), b.units.size());
  for (size_t i = 0; i < a.units.size(); ++i) {
    EXPECT_EQ(a.units[i].frame_number, b.units[i].frame_number) << i;
    EXPECT_EQ(a.units[i].intra, b.units[i].intra) << i;
    EXPECT_EQ(a.units[i].bytes, b.units[i].bytes) << i;
  }
}

void ExpectSameFrames(const std::vector<BbaDecodedFrame>& a, const std::vector<BbaDecodedFrame>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].frame_number, b[i].frame_number);
    ASSERT_EQ(a[i].bones.size(), b[i].bones.size());
    for (size_t k = 0; k < a[i].bones.size(); ++k) EXPECT_EQ(a[i].bones[k], b[i].bones[k]) << "frame " << i << " bone " << k;
  }
}

std::vector<BbaDecodedFrame> Decode(const BbaFile& f, size_t first_unit = 0) {
  auto r = DecodeBbaUnits(f, first_unit);
  EXPECT_TRUE(r.ok()) << r.error().ToString();
  return r.ok() ? *r : std::vector<BbaDecodedFrame>{};
}

// Offsets of the top-level boxes of `bytes`.
std::vector<std::pair<uint32_t, size_t>> TopBoxes(const std::vector<uint8_t>& bytes) {
  std::vector<std::pair<uint32_t, size_t>> boxes;
  size_t at = 0;
  while (at + 8 <= bytes.size()) {
    BoxHeader h;
    bool complete = false;
    EXPECT_TRUE(ParseBoxHeader(bytes.data() + at, bytes.size() - at, at, &h, &complete).ok());
    boxes.push_back({h.type, at});
    at += h.size;
  }
  return boxes;
}

size_t Find(const std::vector<uint8_t>& bytes, const char* fourcc) {
  const std::string s(bytes.begin(), bytes.end());
  return s.find(fourcc);
}

}  // namespace

TEST(Mp4Timing, RatesAndFrameDurations) {
  auto t = Mp4TimingFor(120.0);
  ASSERT_TRUE(t.ok());
  EXPECT_EQ(t->timescale, 120u);
  EXPECT_EQ(t->frame_duration, 1u);
  t = Mp4TimingFor(30000.0 / 1001.0);
  ASSERT_TRUE(t.ok());
  EXPECT_EQ(t->timescale, 30000u);
  EXPECT_EQ(t->frame_duration, 1001u);
  t = Mp4TimingFor(12.5);
  ASSERT_TRUE(t.ok());
  EXPECT_EQ(t->timescale, 25u);
  EXPECT_EQ(t->frame_duration, 2u);
  t = Mp4TimingFor(1.0 / 0.0083333);  // a BVH frame time: no small ratio
  ASSERT_TRUE(t.ok());
  EXPECT_EQ(t->frame_duration, 1000u);
  EXPECT_EQ(t->timescale, 120000u);
  EXPECT_FALSE(Mp4TimingFor(0.0).ok());
}

TEST(Mp4File, ProgressiveRoundTripMoovFirstAndLast) {
  const BbaFile& f = Pred();
  ASSERT_FALSE(f.units.empty());
  for (bool faststart : {true, false}) {
    const auto bytes = Mp4Of(f, {.faststart = faststart});
    const auto boxes = TopBoxes(bytes);
    ASSERT_EQ(boxes.size(), 3u);
    EXPECT_EQ(boxes[0].first, FourCC("ftyp"));
    EXPECT_EQ(boxes[1].first, faststart ? FourCC("moov") : FourCC("mdat"));
    auto back = ReadBbaFromMp4(bytes.data(), bytes.size(), "walk.mp4");
    ASSERT_TRUE(back.ok()) << back.error().ToString();
    ExpectSameStream(f, *back);
    ExpectSameFrames(Decode(f), Decode(*back));
  }
}

TEST(Mp4File, ByteByByteEqualsWhole) {
  const BbaFile& f = Pred();
  for (bool faststart : {true, false}) {
    const auto bytes = Mp4Of(f, {.faststart = faststart});
    for (size_t chunk : {size_t{1}, size_t{7}, size_t{4096}}) {
      auto back = DemuxChunked(bytes, chunk);
      ASSERT_TRUE(back.ok()) << back.error().ToString();
      ExpectSameStream(f, *back);
    }
  }
  const auto frag = Mp4Of(f, {.fragment_seconds = 0.5});
  auto back = DemuxChunked(frag, 1);
  ASSERT_TRUE(back.ok()) << back.error().ToString();
  ExpectSameStream(f, *back);
}

TEST(Mp4File, MoovFirstStreamsSamplesBeforeTheEnd) {
  // moov first: the first unit comes out once its bytes are in, long before the file ends
  const auto bytes = Mp4Of(Pred());
  const size_t mdat = TopBoxes(bytes)[2].second;
  Mp4Demuxer d;
  d.Push(bytes.data(), mdat + 8 + Pred().units[0].bytes.size());
  Mp4DemuxEvent ev;
  auto r = d.Next(&ev);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(*r, Mp4DemuxStatus::kEvent);
  EXPECT_EQ(ev.type, Mp4DemuxEventType::kTrack);
  r = d.Next(&ev);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(*r, Mp4DemuxStatus::kEvent);
  ASSERT_EQ(ev.type, Mp4DemuxEventType::kSample);
  EXPECT_EQ(ev.sample.size, Pred().units[0].bytes.size());
  EXPECT_TRUE(ev.sample.sync);
  r = d.Next(&ev);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(*r, Mp4DemuxStatus::kAgain);
}

TEST(Mp4File, KeyFrameGapsAreLongerSamplesAndDctSegmentsLastSixteenFrames) {
  const BbaFile kf = Encode(BbaCodingMode::kPredictive, 0.01);
  ASSERT_LT(kf.units.size(), Clip().motion.frames.size());  // some frames were dropped
  std::vector<uint32_t> durations;
  auto back = DemuxChunked(Mp4Of(kf), 4096, &durations);
  ASSERT_TRUE(back.ok()) << back.error().ToString();
  ExpectSameStream(kf, *back);
  bool longer = false;
  for (size_t i = 0; i + 1 < kf.units.size(); ++i) {
    EXPECT_EQ(durations[i], kf.units[i + 1].frame_number - kf.units[i].frame_number);
    longer = longer || durations[i] > 1;
  }
  EXPECT_TRUE(longer);
  ExpectSameFrames(Decode(kf), Decode(*back));

  const BbaFile dct = Encode(BbaCodingMode::kDct);
  durations.clear();
  back = DemuxChunked(Mp4Of(dct), 4096, &durations);
  ASSERT_TRUE(back.ok()) << back.error().ToString();
  ExpectSameStream(dct, *back);
  EXPECT_EQ(durations.front(), 16u);
  EXPECT_EQ(durations.back(), 200u - dct.units.back().frame_number);  // 200 frames: the last segment has 8
  ExpectSameFrames(Decode(dct), Decode(*back));
}

TEST(Mp4File, FragmentsStartAtIntraUnitsAndDecodeFromAnyFragment) {
  const BbaFile& f = Pred();
  const auto bytes = Mp4Of(f, {.fragment_seconds = 0.5});  // 120 fps, intra every 40: a fragment per 80 frames
  const auto boxes = TopBoxes(bytes);
  ASSERT_GE(boxes.size(), 4u);
  EXPECT_EQ(boxes[1].first, FourCC("moov"));
  std::vector<size_t> moofs;
  for (const auto& [type, at] : boxes)
    if (type == FourCC("moof")) moofs.push_back(at);
  ASSERT_EQ(moofs.size(), 3u);  // frames 0, 80, 160
  const std::vector<uint8_t> init(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(moofs[0]));
  const auto full = Decode(f);
  for (size_t k = 0; k < moofs.size(); ++k) {
    std::vector<uint8_t> joined = init;
    joined.insert(joined.end(), bytes.begin() + static_cast<std::ptrdiff_t>(moofs[k]), bytes.end());
    auto back = DemuxChunked(joined, 13);
    ASSERT_TRUE(back.ok()) << back.error().ToString();
    ASSERT_FALSE(back->units.empty());
    EXPECT_TRUE(back->units.front().intra);
    EXPECT_EQ(back->units.front().frame_number, 80u * k);
    // the units from there on, and the frames: those of the full decode from that intra unit
    size_t first = 0;
    while (f.units[first].frame_number != back->units.front().frame_number) ++first;
    ASSERT_EQ(back->units.size(), f.units.size() - first);
    for (size_t i = 0; i < back->units.size(); ++i) EXPECT_EQ(back->units[i].bytes, f.units[first + i].bytes);
    const auto part = Decode(*back);
    const std::vector<BbaDecodedFrame> tail(full.end() - static_cast<std::ptrdiff_t>(part.size()), full.end());
    EXPECT_EQ(part.front().frame_number, 80u * k);
    ExpectSameFrames(tail, part);
  }
}

TEST(Mp4File, DashSegmentsFromTheFragmentWriter) {
  const BbaFile& f = Pred();
  auto track = BbaTrackInfo(f);
  ASSERT_TRUE(track.ok());
  Mp4FragmentWriter w;
  std::vector<uint8_t> init;
  ASSERT_TRUE(w.Start(*track, &init, true).ok());
  std::vector<std::vector<uint8_t>> segments;
  for (const auto& group : GroupSamples(BbaSamples(f, 200), f.header.frame_rate, 0.0)) {  // one per intra unit
    segments.emplace_back();
    ASSERT_TRUE(w.WriteFragment(group, true, &segments.back()).ok());
    EXPECT_EQ(TopBoxes(segments.back())[0].first, FourCC("styp"));
  }
  ASSERT_EQ(segments.size(), 5u);
  EXPECT_EQ(w.fragments(), 5u);
  const auto full = Decode(f);
  std::vector<uint8_t> joined = init;
  for (size_t k = 3; k < segments.size(); ++k) joined.insert(joined.end(), segments[k].begin(), segments[k].end());
  auto back = DemuxChunked(joined, 100);
  ASSERT_TRUE(back.ok()) << back.error().ToString();
  EXPECT_EQ(back->units.front().frame_number, 120u);
  const auto part = Decode(*back);
  ExpectSameFrames(std::vector<BbaDecodedFrame>(full.begin() + 120, full.end()), part);
  // a segment out of order is refused by the writer
  std::vector<uint8_t> again;
  EXPECT_FALSE(w.WriteFragment(GroupSamples(BbaSamples(f, 200), f.header.frame_rate, 0.0)[1], true, &again).ok());
}

TEST(Mp4File, ModelTravelsAsAMetaItem) {
  const BbaFile& f = Pred();
  ASSERT_NE(f.model.type, BbaModelType::kNone);
  const auto bytes = Mp4Of(f);
  EXPECT_NE(Find(bytes, "bsmo"), std::string::npos);
  EXPECT_NE(Find(bytes, Mp4ModelContentType(f.model.type)), std::string::npos);
  BbaFile bare = f;
  bare.model = {};
  auto back = ReadBbaFromMp4(Mp4Of(bare).data(), Mp4Of(bare).size(), "bare.mp4");
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->model.type, BbaModelType::kNone);
}

TEST(Mp4File, TruncatedAndDamagedInputGiveErrorsWithOffsetsAndBoxes) {
  const auto bytes = Mp4Of(Pred());
  const auto boxes = TopBoxes(bytes);
  // cut inside the mdat: the missing samples are named
  for (size_t cut : {bytes.size() - 1, boxes[2].second + 20, boxes[1].second + 100, size_t{5}}) {
    const std::vector<uint8_t> part(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(cut));
    auto r = DemuxChunked(part, 1000);
    ASSERT_FALSE(r.ok()) << cut;
    EXPECT_EQ(r.error().code, ErrorCode::kTruncated) << r.error().ToString();
    EXPECT_NE(r.error().message.find("byte "), std::string::npos) << r.error().message;
  }
  // an stsz count beyond its box
  std::vector<uint8_t> bad = bytes;
  const size_t stsz = Find(bad, "stsz");
  ASSERT_NE(stsz, std::string::npos);
  bad[stsz + 4 + 4 + 4] = 0x7F;  // version/flags, sample_size, then sample_count's top byte
  auto r = DemuxChunked(bad, 64);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("moov/trak/mdia/minf/stbl/stsz"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("byte " + std::to_string(stsz + 12)), std::string::npos) << r.error().message;
  // a child box longer than its parent
  bad = bytes;
  const size_t stts = Find(bad, "stts");
  bad[stts - 4] = 0x40;
  r = DemuxChunked(bad, 64);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("'stts'"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("overruns"), std::string::npos) << r.error().message;
  // not an MP4 at all
  const std::vector<uint8_t> bba = SerializeBbaFile(Pred());
  r = DemuxChunked(bba, 64);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("not an MP4"), std::string::npos) << r.error().message;
  // a track of another kind: the tracks are named
  bad = bytes;
  const size_t esds = Find(bad, "esds");
  ASSERT_NE(esds, std::string::npos);
  // esds: type(4) version/flags(4) ES tag, size (1..4 bytes), ES_ID(2), flags, DCD tag, size, OTI
  size_t at = esds + 9;
  while (bad[at] & 0x80) ++at;
  at += 1 + 3;
  ASSERT_EQ(bad[at], 0x04);
  ++at;
  while (bad[at] & 0x80) ++at;
  ASSERT_EQ(bad[at + 1], 0x05);
  bad[at + 1] = 0x40;  // objectTypeIndication: AAC
  r = DemuxChunked(bad, 64);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kUnsupported);
  EXPECT_NE(r.error().message.find("track 1 (handler 'sdsm', sample entry 'mp4s', streamType 3, objectTypeIndication 64)"), std::string::npos)
      << r.error().message;
  // a fragment without its init segment
  const auto frag = Mp4Of(Pred(), {.fragment_seconds = 0.5});
  const size_t moof = Find(frag, "moof") - 4;
  r = DemuxChunked(std::vector<uint8_t>(frag.begin() + static_cast<std::ptrdiff_t>(moof), frag.end()), 64);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("before the moov"), std::string::npos) << r.error().message;
}

// 64-bit sizes and offsets of a damaged file: offset + size must not wrap (a box with a
// largesize of nearly 2^64 once sent the reader back into bytes it had passed; a tfhd base
// offset near 2^64 put a sample "inside" the buffer). Each is refused with its byte offset.
TEST(Mp4File, SizesAndOffsetsNear2To64AreRefusedNotWrapped) {
  const auto bytes = Mp4Of(Pred());
  for (const char* type : {"mdat", "free"}) {
    std::vector<uint8_t> bad = bytes;
    const uint8_t box[16] = {0, 0, 0, 1, uint8_t(type[0]), uint8_t(type[1]), uint8_t(type[2]), uint8_t(type[3]),
                             0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xF0};
    bad.insert(bad.end(), box, box + 16);
    for (size_t chunk : {size_t{7}, bad.size()}) {
      auto r = DemuxChunked(bad, chunk);
      ASSERT_FALSE(r.ok()) << type;
      EXPECT_NE(r.error().message.find("byte " + std::to_string(bytes.size()) + ": box '" + type + "'"), std::string::npos) << r.error().message;
      EXPECT_NE(r.error().message.find("runs past byte 2^62"), std::string::npos) << r.error().message;
    }
  }
  // a fragment whose trun data offset points 2^31 bytes before its moof (the writer's tfhd says
  // default-base-is-moof and its trun carries a data offset)
  auto frag = Mp4Of(Pred(), {.fragment_seconds = 0.5});
  const size_t trun = Find(frag, "trun");
  ASSERT_NE(trun, std::string::npos);
  ASSERT_EQ(frag[trun + 7] & 0x01, 0x01);
  frag[trun + 12] = 0x80;  // type(4) version/flags(4) sample_count(4), then data_offset's top byte
  frag[trun + 13] = frag[trun + 14] = frag[trun + 15] = 0;
  auto r = DemuxChunked(frag, 64);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("data offset -2147483648 from byte " + std::to_string(Find(frag, "moof") - 4) + " lies outside the file"), std::string::npos)
      << r.error().message;
}

TEST(Mp4File, WriterRefusesStreamsItCannotPlace) {
  auto track = BbaTrackInfo(Pred());
  ASSERT_TRUE(track.ok());
  auto samples = BbaSamples(Pred(), 200);
  EXPECT_FALSE(WriteMp4(*track, {}).ok());
  auto no_intra = samples;
  no_intra.erase(no_intra.begin());
  track->first_frame = no_intra.front().frame_number;
  EXPECT_FALSE(WriteMp4(*track, no_intra).ok());  // starts with a predicted unit
}
