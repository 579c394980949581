// The C API's demuxer on MP4 input: a progressive file (moov first and last), a fragmented
// file and DASH init + media segments from a later segment, pushed 1, 7 and 4096 bytes at a
// time, give the frames the C++ whole-file decode (DecodeBbaUnits) gives of the same units;
// the model comes as a MODEL event; a truncated file and a non-BBA track are negative
// statuses whose message names the byte and the box.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "bba_jobs.hpp"
#include "bonestream/bonestream.h"
#include "bonestream/codec/bba_container.hpp"
#include "bonestream/codec/mp4_muxer.hpp"

using namespace bonestream;
using namespace bonestream::codec;

namespace {

const BbaFile& Stream() {
  static const BbaFile file = [] {
    auto clip = tools::LoadSkeletalClip(BONESTREAM_SOURCE_DIR "/data/cmu_01_01.bvh");
    EXPECT_TRUE(clip.ok());
    clip->motion.frames.resize(150);
    tools::BbaEncodeSettings s;
    s.intra_period = 30;
    auto r = tools::EncodeClipToBba(*clip, s);
    EXPECT_TRUE(r.ok());
    return r->file;
  }();
  return file;
}

struct CDecode {
  std::vector<uint32_t> numbers;
  std::vector<std::vector<BoneValues>> bones;
  std::vector<uint8_t> model;
  bs_status status = BS_OK;
  std::string error;
};

CDecode DecodeC(const std::vector<uint8_t>& bytes, size_t chunk, int mode = 0) {
  CDecode out;
  bs_demuxer* dmx = nullptr;
  bs_bba_decoder* dec = nullptr;
  bs_bba_frame* frame = nullptr;
  EXPECT_EQ(bs_demuxer_create(mode, &dmx), BS_OK);
  EXPECT_EQ(bs_bba_frame_create(&frame), BS_OK);
  auto drain = [&] {
    while (dec && bs_bba_decoder_receive(dec, frame) == BS_OK) {
      out.numbers.push_back(bs_bba_frame_number(frame));
      std::vector<BoneValues> b;
      for (size_t i = 0; i < bs_bba_frame_bone_count(frame); ++i) {
        BoneValues v{};
        std::copy(bs_bba_frame_bone(frame, i), bs_bba_frame_bone(frame, i) + BS_BBA_BONE_COMPONENTS, v.begin());
        b.push_back(v);
      }
      out.bones.push_back(std::move(b));
    }
  };
  auto events = [&] {
    bs_event ev;
    bs_status s;
    while ((s = bs_demuxer_next(dmx, &ev)) == BS_OK) {
      if (ev.type == BS_EVENT_HEADER) {
        EXPECT_EQ(bs_bba_decoder_create(dmx, nullptr, &dec), BS_OK);
      }
      if (ev.type == BS_EVENT_MODEL) out.model.assign(ev.data, ev.data + ev.data_size);
      if (ev.type == BS_EVENT_UNIT) {
        EXPECT_EQ(bs_bba_decoder_send_unit(dec, &ev), BS_OK);
      }
      drain();
    }
    return s;
  };
  bs_status s = BS_AGAIN;
  for (size_t at = 0; at < bytes.size() && s == BS_AGAIN; at += chunk) {
    EXPECT_EQ(bs_demuxer_push(dmx, bytes.data() + at, std::min(chunk, bytes.size() - at)), BS_OK);
    s = events();
  }
  if (s == BS_AGAIN) {
    bs_demuxer_push_end(dmx);
    s = events();
  }
  out.status = s;
  out.error = bs_demuxer_last_error(dmx);
  if (dec && s == BS_END) {
    bs_bba_decoder_flush(dec);
    drain();
  }
  bs_bba_decoder_destroy(dec);
  bs_bba_frame_destroy(frame);
  bs_demuxer_destroy(dmx);
  return out;
}

void ExpectFrames(const CDecode& c, const BbaFile& f, size_t first_unit) {
  ASSERT_EQ(c.status, BS_END) << c.error;
  auto ref = DecodeBbaUnits(f, first_unit);
  ASSERT_TRUE(ref.ok());
  ASSERT_EQ(c.numbers.size(), ref->size());
  for (size_t i = 0; i < ref->size(); ++i) {
    EXPECT_EQ(c.numbers[i], (*ref)[i].frame_number);
    EXPECT_EQ(c.bones[i], (*ref)[i].bones) << "frame " << i;
  }
}

std::vector<uint8_t> Mp4(const Mp4WriteOptions& o) {
  auto t = BbaTrackInfo(Stream());
  EXPECT_TRUE(t.ok());
  auto b = WriteMp4(*t, BbaSamples(Stream(), 150), o);
  EXPECT_TRUE(b.ok());
  return *b;
}

}  // namespace

TEST(CApiMp4, ProgressiveAndFragmentedFilesAtAnyChunkSize) {
  for (const Mp4WriteOptions& o : {Mp4WriteOptions{}, Mp4WriteOptions{.faststart = false}, Mp4WriteOptions{.fragment_seconds = 0.25}}) {
    const auto bytes = Mp4(o);
    for (size_t chunk : {size_t{1}, size_t{7}, size_t{4096}}) {
      const CDecode c = DecodeC(bytes, chunk);
      ExpectFrames(c, Stream(), 0);
      EXPECT_EQ(c.model, Stream().model.bytes);
    }
    ExpectFrames(DecodeC(bytes, 100, BS_DEMUX_MP4), Stream(), 0);
  }
}

TEST(CApiMp4, DashSegmentsFromALaterSegment) {
  auto t = BbaTrackInfo(Stream());
  ASSERT_TRUE(t.ok());
  Mp4FragmentWriter w;
  std::vector<uint8_t> init, tail;
  ASSERT_TRUE(w.Start(*t, &init, true).ok());
  const auto groups = GroupSamples(BbaSamples(Stream(), 150), Stream().header.frame_rate, 0.0);
  ASSERT_EQ(groups.size(), 5u);  // intra every 30 frames
  for (size_t k = 0; k < groups.size(); ++k) {
    std::vector<uint8_t> seg;
    ASSERT_TRUE(w.WriteFragment(groups[k], true, &seg).ok());
    if (k >= 2) tail.insert(tail.end(), seg.begin(), seg.end());
  }
  std::vector<uint8_t> joined = init;
  joined.insert(joined.end(), tail.begin(), tail.end());
  ExpectFrames(DecodeC(joined, 7), Stream(), Stream().SeekUnit(60));
}

TEST(CApiMp4, ErrorsAreStatusesWithOffsetsAndBoxes) {
  auto bytes = Mp4({});
  bytes.resize(bytes.size() - 3);
  CDecode c = DecodeC(bytes, 512);
  EXPECT_EQ(c.status, BS_ERR_TRUNCATED);
  EXPECT_NE(c.error.find("byte "), std::string::npos) << c.error;
  EXPECT_NE(c.error.find("mdat"), std::string::npos) << c.error;
  // the .bba stream through BS_DEMUX_MP4: refused, named
  c = DecodeC(SerializeBbaFile(Stream()), 512, BS_DEMUX_MP4);
  EXPECT_LT(c.status, 0);
  EXPECT_NE(c.error.find("not an MP4 file"), std::string::npos) << c.error;
  bs_demuxer* d = nullptr;
  EXPECT_EQ(bs_demuxer_create(3, &d), BS_ERR_INVALID_ARGUMENT);
}
