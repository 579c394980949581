// The streaming core on a real stream (the CMU clip): container v3 records, the incremental
// demuxer (any chunk size, damage, truncation, resynchronization), the send/receive decoder
// (loss, concealment, copies, seek, sampling) and the live encoder.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "bba_jobs.hpp"
#include "cmu_clip.hpp"
#include "bonestream/codec/bba_container.hpp"
#include "bonestream/codec/bba_decoder.hpp"
#include "bonestream/codec/bba_demuxer.hpp"
#include "bonestream/codec/bba_mode_codec.hpp"
#include "bonestream/codec/file_io.hpp"

using namespace bonestream;
using namespace bonestream::codec;

namespace {

const tools::SkeletalClip& Clip() { return test_data::CmuClip200(); }

BbaFile Encode(BbaCodingMode mode, double keyframe_tolerance = 0.0) { return test_data::EncodeCmuPeriods(mode, keyframe_tolerance); }

const std::vector<uint8_t>& Stream(BbaCodingMode mode) {
  static const std::vector<uint8_t> pred = SerializeBbaFile(Encode(BbaCodingMode::kPredictive));
  static const std::vector<uint8_t> dct = SerializeBbaFile(Encode(BbaCodingMode::kDct));
  return mode == BbaCodingMode::kDct ? dct : pred;
}

struct Decoded {
  std::vector<BbaDecodedFrame> frames;
  std::vector<BbaDemuxEvent> damage;  // kDamage events
  size_t lost_events = 0;
  size_t unit_errors = 0;
  bool truncated = false;
  std::vector<uint64_t> unit_offsets;  // of the units delivered
};

// Demuxer + decoder over `bytes` fed `chunk` bytes at a time: what a player does.
Decoded DecodeStream(const std::vector<uint8_t>& bytes, size_t chunk, BbaDecoderOptions options = {}) {
  Decoded out;
  BbaDemuxer demux;
  BbaDecoder dec;
  BbaDecodedFrame frame;
  auto drain = [&] {
    BbaDemuxEvent ev;
    while (demux.Next(&ev) == BbaDemuxStatus::kEvent) {
      switch (ev.type) {
        case BbaDemuxEventType::kHeader:
          EXPECT_TRUE(dec.Init(demux.header(), options).ok());
          break;
        case BbaDemuxEventType::kUnit:
          out.unit_offsets.push_back(ev.offset);
          if (!dec.SendUnit(ev.unit).ok()) ++out.unit_errors;
          break;
        case BbaDemuxEventType::kUnitsLost:
          ++out.lost_events;
          dec.SendLost();
          break;
        case BbaDemuxEventType::kDamage:
          out.damage.push_back(ev);
          break;
        default:
          break;
      }
      while (dec.ReceiveFrame(&frame) == BbaReceiveStatus::kFrame) out.frames.push_back(frame);
    }
  };
  for (size_t pos = 0; pos < bytes.size(); pos += chunk) {
    demux.Push(bytes.data() + pos, std::min(chunk, bytes.size() - pos));
    drain();
  }
  demux.PushEnd();
  drain();
  dec.Flush();
  while (dec.ReceiveFrame(&frame) == BbaReceiveStatus::kFrame) out.frames.push_back(frame);
  out.truncated = demux.truncated();
  return out;
}

bool SameFrame(const BbaDecodedFrame& a, const BbaDecodedFrame& b) {
  return a.frame_number == b.frame_number && a.interpolated == b.interpolated && a.concealed == b.concealed && a.bones == b.bones;
}

void ExpectSameFrames(const std::vector<BbaDecodedFrame>& a, const std::vector<BbaDecodedFrame>& b, const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (size_t i = 0; i < a.size(); ++i) ASSERT_TRUE(SameFrame(a[i], b[i])) << what << ": frame " << i;
}

// The clip's frame f as the encoder takes it.
BbaSourceFrame SourceFrame(size_t f) {
  static const BbaFrameMask mask = scene::AnimatedMask(Clip().skeleton);
  return scene::BbaSourceFrameOf(mask, Clip().motion.frames[f], static_cast<uint32_t>(f));
}

// A parsed copy of one of the streams.
BbaFile Parsed(BbaCodingMode mode) {
  auto file = ParseBbaFile(Stream(mode).data(), Stream(mode).size(), "clip.bba");
  EXPECT_TRUE(file.ok());
  return file.ok() ? *file : BbaFile{};
}

class Streaming : public ::testing::TestWithParam<BbaCodingMode> {};

}  // namespace

TEST_P(Streaming, DemuxerFedInAnyChunkSizeGivesTheSameFrames) {
  const auto& bytes = Stream(GetParam());
  auto file = ParseBbaFile(bytes.data(), bytes.size(), "clip.bba");
  ASSERT_TRUE(file.ok()) << file.error().ToString();
  auto reference = DecodeBbaUnits(*file);
  ASSERT_TRUE(reference.ok());
  ASSERT_EQ(reference->size(), Clip().motion.frames.size());
  for (size_t chunk : {size_t{1}, size_t{7}, size_t{4096}}) {
    const Decoded d = DecodeStream(bytes, chunk);
    EXPECT_TRUE(d.damage.empty());
    EXPECT_EQ(d.lost_events, 0u);
    EXPECT_FALSE(d.truncated);
    ExpectSameFrames(d.frames, *reference, "chunk " + std::to_string(chunk));
  }
}

TEST_P(Streaming, TruncatedStreamDecodesEveryCompleteUnit) {
  const auto& bytes = Stream(GetParam());
  const Decoded clean = DecodeStream(bytes, bytes.size());
  const auto offsets = clean.unit_offsets;
  ASSERT_GE(offsets.size(), 4u);
  // frames each unit completes: the clean frames up to the next unit's first frame
  auto expected_for_cut = [&](size_t cut) {
    // complete units: those whose record ends at or before the cut (record end = next record start)
    std::vector<uint64_t> ends(offsets.begin() + 1, offsets.end());
    ends.push_back(bytes.size() - kBbaEndRecordSize);  // INDEX record start or END: approximated below
    size_t complete = 0;
    while (complete < offsets.size() && ends[complete] <= cut) ++complete;
    return complete;
  };
  std::vector<size_t> cuts;
  for (uint64_t c = offsets[offsets.size() - 3]; c < bytes.size(); ++c) cuts.push_back(static_cast<size_t>(c));
  std::mt19937 rng(9);
  for (int i = 0; i < 20; ++i) cuts.push_back(std::uniform_int_distribution<size_t>(13, bytes.size() - 1)(rng));
  for (size_t cut : cuts) {
    const std::vector<uint8_t> part(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(cut));
    const Decoded d = DecodeStream(part, 4096);
    EXPECT_TRUE(d.truncated) << "cut " << cut;
    const size_t units = d.unit_offsets.size();
    EXPECT_GE(units + 1, expected_for_cut(cut)) << "cut " << cut;  // the last unit may end inside the INDEX estimate
    ASSERT_LE(d.frames.size(), clean.frames.size());
    for (size_t i = 0; i < d.frames.size(); ++i) ASSERT_TRUE(SameFrame(d.frames[i], clean.frames[i])) << "cut " << cut << " frame " << i;
    // every unit that is complete in the prefix was delivered
    size_t complete = 0;
    while (complete < offsets.size() && (complete + 1 < offsets.size() ? offsets[complete + 1] : bytes.size()) <= cut) ++complete;
    EXPECT_GE(units, complete) << "cut " << cut;
    if (units > 0 && units < clean.unit_offsets.size()) {
      // the frames of the delivered units: up to the first frame of the next unit
      const uint32_t next_first = [&] {
        auto file = ParseBbaFile(bytes.data(), bytes.size(), "x");
        return file->units[units].frame_number;
      }();
      size_t want = 0;
      while (want < clean.frames.size() && clean.frames[want].frame_number < next_first) ++want;
      EXPECT_EQ(d.frames.size(), want) << "cut " << cut;
    }
  }
}

TEST_P(Streaming, FlippedByteLosesOneUnitAndConcealsToTheNextIntra) {
  const auto& bytes = Stream(GetParam());
  auto file = ParseBbaFile(bytes.data(), bytes.size(), "clip.bba");
  ASSERT_TRUE(file.ok());
  const Decoded clean = DecodeStream(bytes, bytes.size());
  const auto& offsets = clean.unit_offsets;
  for (size_t k : {size_t{1}, size_t{2}, offsets.size() / 2, offsets.size() - 2}) {
    if (file->units[k].intra) ++k;
    for (size_t where : {size_t{0}, size_t{1}, size_t{4}}) {  // the sync byte, the kind byte, the payload
      std::vector<uint8_t> bad = bytes;
      bad[static_cast<size_t>(offsets[k]) + where] ^= 0x5A;
      const Decoded d = DecodeStream(bad, 7);
      ASSERT_FALSE(d.damage.empty()) << "unit " << k;
      EXPECT_EQ(d.damage.front().offset, offsets[k]) << d.damage.front().message;
      EXPECT_EQ(d.lost_events, 1u);
      // the frames before unit k and from the next intra unit on are those of the clean decode
      const uint32_t lost_first = file->units[k].frame_number;
      size_t next_intra = k + 1;
      while (next_intra < file->units.size() && !file->units[next_intra].intra) ++next_intra;
      const uint32_t resume = next_intra < file->units.size() ? file->units[next_intra].frame_number : UINT32_MAX;
      // frames of a KeyFrameIndex gap before unit k belong to unit k
      const uint32_t first_missing = k > 0 ? file->units[k - 1].frame_number + (GetParam() == BbaCodingMode::kDct ? 16 : 1) : 0;
      ASSERT_LE(first_missing, lost_first);
      size_t concealed = 0;
      for (const auto& f : d.frames) {
        const BbaDecodedFrame& c = clean.frames[f.frame_number];
        ASSERT_EQ(c.frame_number, f.frame_number);
        if (f.frame_number < first_missing || f.frame_number >= resume) {
          EXPECT_TRUE(SameFrame(f, c)) << "frame " << f.frame_number;
        } else {
          EXPECT_TRUE(f.concealed) << "frame " << f.frame_number;
          ++concealed;
        }
      }
      if (resume != UINT32_MAX) {
        EXPECT_EQ(d.frames.size(), clean.frames.size());
        EXPECT_EQ(concealed, resume - first_missing);
      }
    }
  }
}

TEST_P(Streaming, SeekToEveryIntraUnitThroughTheIndexEqualsDecodingFromTheStart) {
  const auto& bytes = Stream(GetParam());
  const Decoded clean = DecodeStream(bytes, bytes.size());
  BbaDemuxer demux;
  demux.Push(bytes.data(), bytes.size());
  demux.PushEnd();
  BbaDemuxEvent ev;
  while (demux.Next(&ev) == BbaDemuxStatus::kEvent) {
  }
  ASSERT_GE(demux.index().entries.size(), 5u);
  BbaDecoder dec;
  ASSERT_TRUE(dec.Init(demux.header()).ok());
  const BbaIndex index = demux.index();
  for (const auto& entry : index.entries) {
    for (uint32_t target : {entry.frame_number, entry.frame_number + 3}) {
      const BbaIndexEntry* e = index.Lookup(target);
      ASSERT_NE(e, nullptr);
      ASSERT_EQ(e->frame_number, entry.frame_number);
      demux.Reset(e->byte_offset);
      dec.Seek(target);
      demux.Push(bytes.data() + e->byte_offset, bytes.size() - e->byte_offset);
      demux.PushEnd();
      std::vector<BbaDecodedFrame> got;
      BbaDecodedFrame f;
      while (demux.Next(&ev) == BbaDemuxStatus::kEvent) {
        if (ev.type == BbaDemuxEventType::kUnit) {
        ASSERT_TRUE(dec.SendUnit(ev.unit).ok());
      }
        EXPECT_NE(ev.type, BbaDemuxEventType::kDamage) << ev.message;
        while (dec.ReceiveFrame(&f) == BbaReceiveStatus::kFrame) got.push_back(f);
      }
      dec.Flush();
      while (dec.ReceiveFrame(&f) == BbaReceiveStatus::kFrame) got.push_back(f);
      const std::vector<BbaDecodedFrame> want(clean.frames.begin() + target, clean.frames.end());
      ExpectSameFrames(got, want, "seek to " + std::to_string(target));
    }
  }
}

TEST_P(Streaming, SeekWithoutIndexResynchronizesOnTheNextIntraUnit) {
  const auto& bytes = Stream(GetParam());
  const Decoded clean = DecodeStream(bytes, bytes.size());
  const size_t middle = bytes.size() / 2;  // somewhere inside a record
  BbaDemuxer demux;
  demux.Push(bytes.data(), 4000);  // the header and model
  BbaDemuxEvent ev;
  while (demux.Next(&ev) == BbaDemuxStatus::kEvent) {
  }
  ASSERT_TRUE(demux.have_header());
  demux.Reset(middle);
  demux.Push(bytes.data() + middle, bytes.size() - middle);
  demux.PushEnd();
  BbaDecoder dec;
  ASSERT_TRUE(dec.Init(demux.header()).ok());
  std::vector<BbaDecodedFrame> got;
  BbaDecodedFrame f;
  while (demux.Next(&ev) == BbaDemuxStatus::kEvent) {
    EXPECT_NE(ev.type, BbaDemuxEventType::kDamage) << "bytes skipped after a seek are not damage: " << ev.message;
    if (ev.type == BbaDemuxEventType::kUnit) {
        ASSERT_TRUE(dec.SendUnit(ev.unit).ok());
      }
    while (dec.ReceiveFrame(&f) == BbaReceiveStatus::kFrame) got.push_back(f);
  }
  ASSERT_FALSE(got.empty());
  const std::vector<BbaDecodedFrame> want(clean.frames.begin() + got.front().frame_number, clean.frames.end());
  ExpectSameFrames(got, want, "resync");
  auto file = ParseBbaFile(bytes.data(), bytes.size(), "clip.bba");
  ASSERT_TRUE(file.ok());
  EXPECT_TRUE(file->units[file->SeekUnit(got.front().frame_number)].frame_number == got.front().frame_number);  // an intra unit
}

TEST_P(Streaming, CopiedDecoderDecodesIndependently) {
  const auto& bytes = Stream(GetParam());
  auto file = ParseBbaFile(bytes.data(), bytes.size(), "clip.bba");
  ASSERT_TRUE(file.ok());
  auto reference = DecodeBbaUnits(*file);
  ASSERT_TRUE(reference.ok());
  BbaDecoder a;
  ASSERT_TRUE(a.Init(file->header).ok());
  std::vector<BbaDecodedFrame> fa, fb;
  const size_t half = file->units.size() / 2 + 1;  // a predicted unit follows
  for (size_t i = 0; i < half; ++i) ASSERT_TRUE(DecodeUnitInto(a, file->units[i], &fa).ok());
  BbaDecoder b = a;  // copy in the middle of an intra period
  fb = fa;
  // the original is disturbed: a lost unit and a reset; the copy must not notice
  a.SendLost();
  a.Reset();
  for (size_t i = half; i < file->units.size(); ++i) ASSERT_TRUE(DecodeUnitInto(b, file->units[i], &fb).ok());
  ExpectSameFrames(fb, *reference, "copy");
  // and the copy assignment: a fresh decoder overwritten by b's state at its end
  BbaDecoder c;
  c = b;
  EXPECT_EQ(c.header().bones.size(), file->header.bones.size());
}

TEST_P(Streaming, PipeAndFileMakeTheSameBytesWithoutTheIndex) {
  BbaMuxerOptions pipe;
  pipe.write_index = false;
  const auto piped = SerializeBbaFile(Parsed(GetParam()), pipe);
  const Decoded a = DecodeStream(piped, 1);
  const Decoded b = DecodeStream(Stream(GetParam()), 4096);
  ExpectSameFrames(a.frames, b.frames, "pipe vs file");
  EXPECT_LT(piped.size(), Stream(GetParam()).size());
}

TEST_P(Streaming, RepeatedModelLetsAReceiverJoinMidStream) {
  const BbaFile parsed = Parsed(GetParam());
  const BbaFile* file = &parsed;
  BbaMuxerOptions o;
  o.repeat_model = true;
  const auto bytes = SerializeBbaFile(*file, o);
  const Decoded full = DecodeStream(bytes, 4096);
  ExpectSameFrames(full.frames, DecodeStream(Stream(GetParam()), 4096).frames, "repeat-model");
  BbaDemuxerOptions join;
  join.expect_preamble = false;
  BbaDemuxer demux(join);
  const size_t from = bytes.size() / 3;
  demux.Push(bytes.data() + from, bytes.size() - from);
  demux.PushEnd();
  BbaDemuxEvent ev;
  BbaDecoder dec;
  bool have_model = false;
  std::vector<BbaDecodedFrame> got;
  BbaDecodedFrame f;
  while (demux.Next(&ev) == BbaDemuxStatus::kEvent) {
    EXPECT_NE(ev.type, BbaDemuxEventType::kDamage) << ev.message;
    if (ev.type == BbaDemuxEventType::kHeader) {
        ASSERT_TRUE(dec.Init(demux.header()).ok());
      }
    if (ev.type == BbaDemuxEventType::kModel) have_model = ev.model_type == file->model.type && ev.data_size == file->model.bytes.size();
    if (ev.type == BbaDemuxEventType::kUnit) {
      ASSERT_TRUE(have_model);  // the model comes before the first unit the joiner sees
      ASSERT_TRUE(dec.SendUnit(ev.unit).ok());
    }
    while (dec.ReceiveFrame(&f) == BbaReceiveStatus::kFrame) got.push_back(f);
  }
  ASSERT_FALSE(got.empty());
  const std::vector<BbaDecodedFrame> want(full.frames.begin() + got.front().frame_number, full.frames.end());
  ExpectSameFrames(got, want, "joined");
}

INSTANTIATE_TEST_SUITE_P(Modes, Streaming, ::testing::Values(BbaCodingMode::kPredictive, BbaCodingMode::kDct),
                         [](const auto& info) { return info.param == BbaCodingMode::kDct ? std::string("Dct") : std::string("Predictive"); });

TEST(StreamingDecoder, KeyFrameGapsAndLossWithExtrapolation) {
  const BbaFile file = Encode(BbaCodingMode::kPredictive, 0.5);
  const auto bytes = SerializeBbaFile(file);
  const Decoded clean = DecodeStream(bytes, 4096);
  ASSERT_EQ(clean.frames.size(), Clip().motion.frames.size());
  ASSERT_LT(file.units.size(), clean.frames.size());  // key frames were dropped
  // lose a predicted unit
  size_t k = 3;
  while (file.units[k].intra) ++k;
  const auto offsets = clean.unit_offsets;
  std::vector<uint8_t> bad = bytes;
  bad[static_cast<size_t>(offsets[k]) + 3] ^= 1;
  BbaDecoderOptions hold, extra;
  extra.concealment = BbaConcealment::kExtrapolate;
  extra.max_extrapolation = 4;
  const Decoded h = DecodeStream(bad, 4096, hold);
  const Decoded x = DecodeStream(bad, 4096, extra);
  ASSERT_EQ(h.frames.size(), clean.frames.size());
  ASSERT_EQ(x.frames.size(), clean.frames.size());
  size_t first = SIZE_MAX;
  for (size_t i = 0; i < h.frames.size(); ++i) {
    if (!h.frames[i].concealed) continue;
    if (first == SIZE_MAX) first = i;
    EXPECT_TRUE(x.frames[i].concealed);
    EXPECT_TRUE(h.frames[i].bones == h.frames[first - 1].bones) << "frame " << i << " first " << first;  // hold: the last decoded pose
  }
  ASSERT_NE(first, SIZE_MAX);
  // extrapolation continues the motion of the last two frames: linear for the root translation
  const auto& a = x.frames[first - 2].bones[0];
  const auto& b = x.frames[first - 1].bones[0];
  const auto& c = x.frames[first].bones[0];
  EXPECT_NEAR(c[kTx], b[kTx] + (b[kTx] - a[kTx]), 1e-9);
  EXPECT_NE(c[kTx], b[kTx]);
  // after max_extrapolation frames it holds
  if (x.frames[first + 6].concealed) {
    EXPECT_EQ(x.frames[first + 6].bones, x.frames[first + 5].bones);
  }
}

TEST(StreamingDecoder, SampleInterpolatesBetweenTheLastTwoFrames) {
  const BbaFile file = Encode(BbaCodingMode::kPredictive);
  BbaDecoderOptions o;
  o.keep_sample_history = true;
  BbaDecoder dec;
  ASSERT_TRUE(dec.Init(file.header, o).ok());
  BbaDecodedFrame f, s;
  EXPECT_FALSE(dec.Sample(0.0, &s).ok());
  std::vector<BbaDecodedFrame> got;
  for (size_t i = 0; i < 3; ++i) {
    ASSERT_TRUE(dec.SendUnit(file.units[i]).ok());
    while (dec.ReceiveFrame(&f) == BbaReceiveStatus::kFrame) got.push_back(f);
  }
  ASSERT_EQ(got.size(), 3u);
  ASSERT_TRUE(dec.Sample(1.5, &s).ok());
  EXPECT_TRUE(s.interpolated);
  EXPECT_NEAR(s.bones[0][kTx], (got[1].bones[0][kTx] + got[2].bones[0][kTx]) / 2, 1e-9);
  ASSERT_TRUE(dec.Sample(2.0, &s).ok());
  EXPECT_EQ(s.bones, got[2].bones);
  ASSERT_TRUE(dec.Sample(4.0, &s).ok());  // ahead of the stream: held, marked
  EXPECT_TRUE(s.concealed);
  EXPECT_EQ(s.bones, got[2].bones);
  EXPECT_FALSE(dec.Sample(0.5, &s).ok());  // older than the last two frames
}

TEST(StreamingDecoder, SteadyStateReusesTheCallersBuffers) {
  const BbaFile file = Encode(BbaCodingMode::kPredictive);
  BbaDecoder dec;
  ASSERT_TRUE(dec.Init(file.header).ok());
  BbaDecodedFrame f;
  std::vector<const void*> buffers;
  for (const auto& u : file.units) {
    ASSERT_TRUE(dec.SendUnit(u).ok());
    while (dec.ReceiveFrame(&f) == BbaReceiveStatus::kFrame) buffers.push_back(f.bones.data());
  }
  // the frames cycle through a fixed set of buffers: no allocation per frame
  std::sort(buffers.begin(), buffers.end());
  buffers.erase(std::unique(buffers.begin(), buffers.end()), buffers.end());
  EXPECT_LE(buffers.size(), 4u);
}

TEST(LiveEncoder, NormalLatencyOnePeriodLowLatencyEveryFrame) {
  const BbaFile whole = Encode(BbaCodingMode::kPredictive);
  const auto& clip = Clip();
  auto reference = DecodeBbaUnits(whole);
  ASSERT_TRUE(reference.ok());
  for (BbaLatency latency : {BbaLatency::kNormal, BbaLatency::kLow}) {
    BbaEncoderOptions o;
    o.latency = latency;
    BbaEncoder enc(o);
    BbaHeader h = whole.header;
    ASSERT_TRUE(enc.Start(h).ok());
    std::vector<BbaAccessUnit> units;
    for (size_t f = 0; f < clip.motion.frames.size(); ++f) {
      const size_t before = units.size();
      ASSERT_TRUE(enc.PushFrame(SourceFrame(f), &units).ok());
      if (latency == BbaLatency::kLow) {
        ASSERT_EQ(units.size(), before + 1) << "latency low: one unit per frame, at once";
      } else {
        // latency normal: a period's units come out when the next period starts
        EXPECT_EQ(units.size(), f - f % 40) << f;
      }
    }
    ASSERT_TRUE(enc.Finish(&units).ok());
    ASSERT_EQ(units.size(), clip.motion.frames.size());
    BbaFile live;
    live.header = enc.header();
    live.units = units;
    auto frames = DecodeBbaUnits(live);
    ASSERT_TRUE(frames.ok()) << frames.error().ToString();
    ASSERT_EQ(frames->size(), reference->size());
    // same quantizer: every value within one step of the whole-clip decode
    for (size_t f = 0; f < frames->size(); ++f) {
      for (size_t b = 0; b < (*frames)[f].bones.size(); ++b) {
        for (int c = 0; c < kBoneComponents; ++c) {
          ASSERT_NEAR((*frames)[f].bones[b][c], (*reference)[f].bones[b][c], 2 * whole.header.QStep(ClassOfBoneComponent(c)) + 1e-9);
        }
      }
    }
  }
}

TEST(LiveEncoder, DctUnitsEverySixteenFramesAndLowLatencyRefused) {
  const BbaFile whole = Encode(BbaCodingMode::kDct);
  BbaEncoderOptions low;
  low.latency = BbaLatency::kLow;
  BbaEncoder refused(low);
  EXPECT_FALSE(refused.Start(whole.header).ok());
  BbaEncoder enc;
  ASSERT_TRUE(enc.Start(whole.header).ok());
  std::vector<BbaAccessUnit> units;
  for (size_t f = 0; f < Clip().motion.frames.size(); ++f) {
    ASSERT_TRUE(enc.PushFrame(SourceFrame(f), &units).ok());
    EXPECT_EQ(units.size(), f / 16);  // a segment is out when the frame after it arrives
  }
  ASSERT_TRUE(enc.Finish(&units).ok());
  // the live DCT stream is the whole-clip stream, unit for unit
  ASSERT_EQ(units.size(), whole.units.size());
  for (size_t i = 0; i < units.size(); ++i) EXPECT_EQ(units[i].bytes, whole.units[i].bytes) << i;
}

TEST(Container, ReadsVersionOne) {
  auto bytes = ReadFileBytes(BONESTREAM_SOURCE_DIR "/tests/data/legacy_v1.bba");
  ASSERT_TRUE(bytes.ok()) << bytes.error().ToString();
  ASSERT_EQ((*bytes)[8], 1);
  auto file = ParseBbaFile(bytes->data(), bytes->size(), "legacy_v1.bba");
  ASSERT_TRUE(file.ok()) << file.error().ToString();
  auto frames = DecodeBbaUnits(*file);
  ASSERT_TRUE(frames.ok());
  EXPECT_FALSE(frames->empty());
  // the demuxer streams version 3 only, and says so
  BbaDemuxer demux;
  demux.Push(bytes->data(), bytes->size());
  BbaDemuxEvent ev;
  ASSERT_EQ(demux.Next(&ev), BbaDemuxStatus::kEvent);
  EXPECT_EQ(ev.type, BbaDemuxEventType::kDamage);
  EXPECT_EQ(ev.error, ErrorCode::kUnsupported);
  // rewritten, it is version 3 and decodes to the same frames
  const auto v3 = SerializeBbaFile(*file);
  EXPECT_EQ(v3[8], 3);
  ExpectSameFrames(DecodeStream(v3, 7).frames, *frames, "v1 -> v3");
}

TEST(Container, VersionTwoIsRefusedWithAReason) {
  auto bytes = Stream(BbaCodingMode::kPredictive);
  bytes[8] = 2;
  BbaDemuxer demux;
  demux.Push(bytes.data(), bytes.size());
  BbaDemuxEvent ev;
  ASSERT_EQ(demux.Next(&ev), BbaDemuxStatus::kEvent);
  EXPECT_EQ(ev.type, BbaDemuxEventType::kDamage);
  EXPECT_EQ(ev.error, ErrorCode::kUnsupported);
  EXPECT_NE(ev.message.find("development format"), std::string::npos) << ev.message;
  auto file = ParseBbaFile(bytes.data(), bytes.size(), "v2.bba");
  ASSERT_FALSE(file.ok());
  EXPECT_EQ(file.error().code, ErrorCode::kUnsupported);
}

// The CRCs against their published check values (the ASCII bytes "123456789").
TEST(Container, CrcCheckValues) {
  const uint8_t digits[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(Crc8(digits, 9), 0xB4);     // CRC-8/HITAG: poly 0x1D, init 0xFF
  EXPECT_EQ(Crc16(digits, 9), 0x29B1);  // CRC-16/CCITT-FALSE
}

// Record sizes of SPEC.md §2.2, counted on the bytes the muxer writes.
TEST(Container, UnitRecordCostsThreeBytesWhenShort) {
  BbaFile file = Parsed(BbaCodingMode::kPredictive);
  const uint32_t first = file.units[0].frame_number;
  auto cost = [&](std::vector<BbaAccessUnit> units) {
    BbaFile f = file;
    f.units = std::move(units);
    BbaMuxer mux(BbaMuxerOptions{false, false});
    std::vector<uint8_t> out;
    EXPECT_TRUE(mux.Start(f.header, f.model, &out).ok());
    for (const auto& u : f.units) EXPECT_TRUE(mux.WriteUnit(u, &out).ok());
    return mux.unit_overhead_bytes();
  };
  const BbaAccessUnit intra = file.units[0];
  auto predicted = [&](uint32_t delta, size_t size) {
    BbaAccessUnit p{first + delta, false, std::vector<uint8_t>(size, 0x11)};
    return cost({intra, p}) - cost({intra});
  };
  EXPECT_EQ(predicted(1, 0), 3u);
  EXPECT_EQ(predicted(1, 28), 3u);    // 30 bytes before the CRC: CRC-8
  EXPECT_EQ(predicted(1, 29), 4u);    // CRC-16
  EXPECT_EQ(predicted(1, 127), 4u);
  EXPECT_EQ(predicted(1, 128), 6u);   // form 0x80, a length varint of 2 bytes, CRC-16
  EXPECT_EQ(predicted(2, 27), 3u + 1u);  // form 0x81, length 1 byte, CRC-8
  EXPECT_EQ(predicted(63, 100), 5u);
  EXPECT_EQ(predicted(64, 100), 6u);  // form 0xBF, delta varint
}

// A damaged short record fails its CRC-8, a longer one its CRC-16; both are skipped and
// counted as a loss.
TEST(Container, DamagedShortRecordFailsItsCrc8) {
  BbaFile file = Parsed(BbaCodingMode::kPredictive);
  for (size_t size : {size_t{20}, size_t{60}}) {
    BbaFile f = file;
    f.units.resize(3);
    f.units[1].bytes.assign(size, 0);  // payload content is not looked at by the demuxer
    f.units[1].frame_number = f.units[0].frame_number + 1;
    f.units[2] = f.units[0];
    f.units[2].frame_number = f.units[1].frame_number + 1;
    auto bytes = SerializeBbaFile(f);
    // the predicted record follows the intra one: find it by demuxing
    BbaDemuxer demux;
    demux.Push(bytes.data(), bytes.size());
    demux.PushEnd();
    BbaDemuxEvent ev;
    std::vector<uint64_t> at;
    while (demux.Next(&ev) == BbaDemuxStatus::kEvent) {
      if (ev.type == BbaDemuxEventType::kUnit) at.push_back(ev.offset);
    }
    ASSERT_EQ(at.size(), 3u);
    bytes[static_cast<size_t>(at[1]) + 5] ^= 0x01;  // one payload bit
    auto parsed = ParseBbaFile(bytes.data(), bytes.size(), "x.bba");
    ASSERT_FALSE(parsed.ok());
    EXPECT_NE(parsed.error().message.find(size <= 28 ? "CRC-8" : "CRC-16"), std::string::npos) << parsed.error().message;
    const Decoded d = DecodeStream(bytes, 1);
    ASSERT_EQ(d.damage.size(), 1u);
    EXPECT_EQ(d.damage[0].offset, at[1]);
    EXPECT_EQ(d.lost_events, 1u);
  }
}

// SPEC.md §6.8: after a loss, each predicted unit that arrives gives its frame number, and the
// frames up to it come out concealed at once (a live player is not stalled until the intra
// unit); from the intra unit on the frames are exact again.
TEST(StreamingDecoder, ConcealedFramesComeOutWithEachPredictedUnitAfterALoss) {
  const auto& bytes = Stream(BbaCodingMode::kPredictive);
  BbaFile file = Parsed(BbaCodingMode::kPredictive);
  const Decoded clean = DecodeStream(bytes, bytes.size());
  const auto& offsets = clean.unit_offsets;
  for (size_t lost_count : {size_t{1}, size_t{3}}) {
    const size_t k = 5;  // predicted units k .. k + lost_count - 1 removed
    ASSERT_FALSE(file.units[k].intra);
    std::vector<uint8_t> cut(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(offsets[k]));
    cut.insert(cut.end(), bytes.begin() + static_cast<std::ptrdiff_t>(offsets[k + lost_count]), bytes.end());
    BbaDemuxer demux;
    BbaDecoder dec;
    BbaDecodedFrame frame;
    std::vector<BbaDecodedFrame> frames;
    size_t after_loss_units = 0;
    bool intra_seen_after = false;
    for (size_t pos = 0; pos < cut.size(); pos += 7) {
      demux.Push(cut.data() + pos, std::min<size_t>(7, cut.size() - pos));
      BbaDemuxEvent ev;
      while (demux.Next(&ev) == BbaDemuxStatus::kEvent) {
        if (ev.type == BbaDemuxEventType::kHeader) {
          ASSERT_TRUE(dec.Init(demux.header()).ok());
        }
        if (ev.type != BbaDemuxEventType::kUnit) continue;  // kUnitsLost not told: the unit says it
        (void)dec.SendUnit(ev.unit);
        while (dec.ReceiveFrame(&frame) == BbaReceiveStatus::kFrame) frames.push_back(frame);
        if (ev.unit.after_loss) {
          ++after_loss_units;
          // the frames up to this unit are out now, concealed, numbered as in the clean stream
          ASSERT_FALSE(frames.empty());
          EXPECT_EQ(frames.back().frame_number, ev.unit.frame_number);
          EXPECT_TRUE(frames.back().concealed);
        }
        if (ev.unit.intra && after_loss_units > 0 && !intra_seen_after) {
          intra_seen_after = true;
          EXPECT_FALSE(frames.back().concealed);
        }
      }
    }
    ASSERT_TRUE(intra_seen_after);
    EXPECT_GT(after_loss_units, 0u);
    const uint32_t lost_first = file.units[k - 1].frame_number + 1;
    size_t resume_unit = k;
    while (!file.units[resume_unit].intra) ++resume_unit;
    const uint32_t resume = file.units[resume_unit].frame_number;
    ASSERT_GE(frames.size(), resume + 1u);
    for (const auto& f : frames) {
      ASSERT_LT(f.frame_number, clean.frames.size());
      const BbaDecodedFrame& c = clean.frames[f.frame_number];
      if (f.frame_number < lost_first || f.frame_number >= resume) {
        EXPECT_TRUE(SameFrame(f, c)) << "lost " << lost_count << " frame " << f.frame_number;
      } else {
        EXPECT_TRUE(f.concealed) << "frame " << f.frame_number;
        EXPECT_EQ(f.bones, clean.frames[lost_first - 1].bones) << "held pose, frame " << f.frame_number;
      }
    }
    for (size_t i = 1; i < frames.size(); ++i) ASSERT_EQ(frames[i].frame_number, frames[i - 1].frame_number + 1);
  }
}
