// FBA tracks in MP4 (conformance/SPEC-FBA.md §10): an .fba stream cut into one sample per
// plane, written as progressive and fragmented MP4, read back by the demuxer and the C API;
// the decoded frames must equal those the .fba itself decodes to.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "bonestream/bonestream.h"
#include "bonestream/codec/bap_text.hpp"
#include "bonestream/codec/bba_container.hpp"
#include "bonestream/codec/fba_mp4_track.hpp"
#include "bonestream/codec/fba_stream.hpp"
#include "bonestream/codec/file_io.hpp"
#include "bonestream/codec/mp4_demuxer.hpp"
#include "bonestream/codec/mp4_muxer.hpp"
#include "../tools/lib/fba_jobs.hpp"
#include "real_bap_files.hpp"

namespace {

using namespace bonestream;
using namespace bonestream::codec;

FbaEncoded Encode(const std::string& path, FbaEncodeOptions o = {}) {
  auto t = ReadBapFile(path, {}, nullptr);
  EXPECT_TRUE(t.ok()) << path;
  if (!t.ok() || t->frames.empty()) return {};
  auto e = FbaEncoder(o).Encode(t->ToSequence());
  EXPECT_TRUE(e.ok()) << path << ": " << e.error().ToString();
  return e.ok() ? *e : FbaEncoded{};
}

// The fba_object a track carries, through the demuxer (DSI + samples + end code).
std::vector<uint8_t> FbaOfMp4(const std::vector<uint8_t>& mp4, Mp4TrackSamples* out = nullptr) {
  auto t = ReadMp4Track(mp4.data(), mp4.size(), "test.mp4");
  EXPECT_TRUE(t.ok()) << t.error().ToString();
  if (!t.ok()) return {};
  EXPECT_EQ(t->track.kind, Mp4StreamKind::kFba);
  std::vector<std::vector<uint8_t>> samples;
  for (const auto& s : t->samples) samples.push_back(s.bytes);
  if (out) *out = *t;
  return JoinFbaSamples(t->track.decoder_specific_info, samples);
}

void ExpectSameDecode(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b, const std::string& what) {
  auto da = FbaDecoder().Decode(a);
  auto db = FbaDecoder().Decode(b);
  ASSERT_TRUE(da.ok()) << what << ": " << da.error().ToString();
  ASSERT_TRUE(db.ok()) << what << ": " << db.error().ToString();
  ASSERT_EQ(da->frames.size(), db->frames.size()) << what;
  for (size_t i = 0; i < da->frames.size(); ++i) ASSERT_TRUE(da->frames[i] == db->frames[i]) << what << ": frame " << i;
  ASSERT_EQ(da->face_frames.size(), db->face_frames.size()) << what;
  for (size_t i = 0; i < da->face_frames.size(); ++i) ASSERT_TRUE(da->face_frames[i] == db->face_frames[i]) << what << ": face frame " << i;
  EXPECT_EQ(da->fps, db->fps) << what;
  EXPECT_EQ(da->intra_frames, db->intra_frames) << what;
}

TEST(FbaMp4, EveryVrengFileRoundTrips) {
  int files = 0;
  std::vector<std::string> paths = RealBapFiles();
  paths.push_back(BONESTREAM_SOURCE_DIR "/data/cmu_01_01_walk.bap");
  for (const std::string& path : paths) {
    const FbaEncoded e = Encode(path);
    if (e.bytes.empty()) continue;  // reset.bap.old: no valid frame
    auto t = SplitFbaForMp4(e.bytes.data(), e.bytes.size());
    ASSERT_TRUE(t.ok()) << path << ": " << t.error().ToString();
    // one sample per plane, sync = intra, times from the frame numbers
    ASSERT_EQ(t->samples.size(), e.recon.size()) << path;
    size_t intra = 0;
    for (size_t i = 0; i < t->samples.size(); ++i) {
      EXPECT_EQ(t->samples[i].frame_number, static_cast<uint32_t>(e.recon[i].number)) << path;
      intra += t->samples[i].sync ? 1 : 0;
    }
    EXPECT_EQ(intra, static_cast<size_t>(e.stats.intra_frames)) << path;
    const Mp4WriteOptions layout = files % 2 == 0 ? Mp4WriteOptions{} : Mp4WriteOptions{.faststart = true, .fragment_seconds = 1};
    auto mp4 = WriteMp4(t->track, t->samples, layout);
    ASSERT_TRUE(mp4.ok()) << path << ": " << mp4.error().ToString();
    Mp4TrackSamples back;
    const std::vector<uint8_t> fba = FbaOfMp4(*mp4, &back);
    ExpectSameDecode(e.bytes, fba, path);
    ASSERT_EQ(back.samples.size(), t->samples.size());
    for (size_t i = 0; i < back.samples.size(); ++i) {
      EXPECT_EQ(back.samples[i].frame_number, t->samples[i].frame_number) << path << " " << i;
      EXPECT_EQ(back.samples[i].duration_frames, t->samples[i].duration_frames) << path << " " << i;
      EXPECT_EQ(back.samples[i].sync, t->samples[i].sync) << path << " " << i;
    }
    EXPECT_DOUBLE_EQ(back.track.frame_rate, t->track.frame_rate) << path;
    ++files;
  }
  EXPECT_GE(files, 170);
}

TEST(FbaMp4, DsiAndSampleBytesByHand) {
  const FbaEncoded e = Encode(kBapDir + "/hi.bap");
  ASSERT_FALSE(e.bytes.empty());
  auto t = SplitFbaForMp4(e.bytes.data(), e.bytes.size());
  ASSERT_TRUE(t.ok()) << t.error().ToString();
  EXPECT_EQ(t->track.decoder_specific_info, (std::vector<uint8_t>{0x00, 0x00, 0x01, 0xBA, 0x7F}));
  EXPECT_EQ(t->track.first_frame, 0u);
  for (const Mp4Sample& s : t->samples) {
    ASSERT_GE(s.bytes.size(), 5u);
    EXPECT_EQ(std::vector<uint8_t>(s.bytes.begin(), s.bytes.begin() + 4), (std::vector<uint8_t>{0x00, 0x00, 0x01, 0xBB}));
  }
  // the first plane is intra with the clip's rate in its header: bits 32.. = 1 (intra),
  // 10 (mask: BAPs), 1 (is_frame_rate), then 8 bits of rate
  const uint8_t b4 = t->samples[0].bytes[4];
  EXPECT_EQ(b4 >> 4, 0b1101);
  auto rate = ReadBapFile(kBapDir + "/hi.bap", {}, nullptr);
  ASSERT_TRUE(rate.ok());
  EXPECT_EQ(((b4 & 15) << 4) | (t->samples[0].bytes[5] >> 4), static_cast<int>(rate->header.fps));
  auto fps = FbaSampleFrameRate(t->samples[0].bytes.data(), t->samples[0].bytes.size());
  ASSERT_TRUE(fps.ok());
  EXPECT_DOUBLE_EQ(*fps, t->track.frame_rate);
  // a stream written with a start code before each plane is cut exactly at its bytes
  const std::vector<uint8_t> joined = JoinFbaSamples(t->track.decoder_specific_info, [&] {
    std::vector<std::vector<uint8_t>> s;
    for (const auto& x : t->samples) s.push_back(x.bytes);
    return s;
  }());
  auto again = SplitFbaForMp4(joined.data(), joined.size());
  ASSERT_TRUE(again.ok());
  ASSERT_EQ(again->samples.size(), t->samples.size());
  for (size_t i = 0; i < t->samples.size(); ++i) EXPECT_EQ(again->samples[i].bytes, t->samples[i].bytes) << i;
  // a P plane is not a sample a rate can be read from
  for (const Mp4Sample& s : t->samples) {
    if (!s.sync) {
      EXPECT_FALSE(FbaSampleFrameRate(s.bytes.data(), s.bytes.size()).ok());
      break;
    }
  }
}

TEST(FbaMp4, EveryConformanceFbaStreamRepacks) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(BONESTREAM_SOURCE_DIR "/conformance/streams")) {
    if (e.path().extension() != ".fba") continue;
    auto bytes = ReadFileBytes(e.path().string());
    ASSERT_TRUE(bytes.ok());
    auto t = SplitFbaForMp4(bytes->data(), bytes->size());
    ASSERT_TRUE(t.ok()) << e.path() << ": " << t.error().ToString();
    auto mp4 = WriteMp4(t->track, t->samples);
    ASSERT_TRUE(mp4.ok());
    ExpectSameDecode(*bytes, FbaOfMp4(*mp4), e.path().string());
    ++n;
  }
  EXPECT_GE(n, 10);
}

TEST(FbaMp4, CApiOneBytePushes) {
  const FbaEncoded e = Encode(BONESTREAM_SOURCE_DIR "/data/cmu_01_01_walk.bap", {.intra_period = 30});
  auto t = SplitFbaForMp4(e.bytes.data(), e.bytes.size());
  ASSERT_TRUE(t.ok());
  for (const Mp4WriteOptions layout : {Mp4WriteOptions{}, Mp4WriteOptions{.faststart = true, .fragment_seconds = 1}}) {
    auto mp4 = WriteMp4(t->track, t->samples, layout);
    ASSERT_TRUE(mp4.ok());
    for (int mode : {0, BS_DEMUX_MP4}) {
      bs_demuxer* d = nullptr;
      ASSERT_EQ(bs_demuxer_create(mode, &d), BS_OK);
      bs_fba_decoder* fd = nullptr;
      ASSERT_EQ(bs_fba_decoder_create(nullptr, &fd), BS_OK);
      EXPECT_EQ(bs_demuxer_track_kind(d), -1);
      std::vector<bs_fba_frame> frames;
      bool header = false, end = false;
      int units = 0;
      auto drain = [&] {
        bs_fba_frame f;
        while (bs_fba_decoder_receive(fd, &f) == BS_OK) frames.push_back(f);
      };
      auto pull = [&] {
        bs_event ev;
        bs_status s;
        while ((s = bs_demuxer_next(d, &ev)) == BS_OK) {
          if (ev.type == BS_EVENT_HEADER) {
            header = true;
            EXPECT_EQ(bs_demuxer_track_kind(d), BS_TRACK_FBA);
            bs_bba_decoder* bd = nullptr;
            EXPECT_EQ(bs_bba_decoder_create(d, nullptr, &bd), BS_ERR_INVALID_ARGUMENT);  // no BBA header
          } else if (ev.type == BS_EVENT_UNIT) {
            EXPECT_EQ(ev.frame_number, t->samples[static_cast<size_t>(units)].frame_number);
            EXPECT_EQ(ev.intra != 0, t->samples[static_cast<size_t>(units)].sync);
            ++units;
          } else if (ev.type == BS_EVENT_END) {
            end = true;
          }
          ASSERT_EQ(bs_fba_decoder_send(fd, ev.data, ev.data_size), BS_OK);
          drain();
        }
        ASSERT_TRUE(s == BS_AGAIN || s == BS_END) << bs_demuxer_last_error(d);
      };
      for (uint8_t b : *mp4) {
        ASSERT_EQ(bs_demuxer_push(d, &b, 1), BS_OK);
        pull();
      }
      ASSERT_EQ(bs_demuxer_push_end(d), BS_OK);
      pull();
      ASSERT_EQ(bs_fba_decoder_flush(fd), BS_OK);
      drain();
      EXPECT_TRUE(header);
      EXPECT_TRUE(end);
      EXPECT_EQ(units, static_cast<int>(t->samples.size()));
      ASSERT_EQ(frames.size(), e.recon.size());
      for (size_t i = 0; i < frames.size(); ++i) {
        ASSERT_EQ(frames[i].number, e.recon[i].number);
        for (size_t b = 0; b < kNumBaps; ++b) ASSERT_EQ(frames[i].value[b], e.recon[i].value[b]) << "frame " << i << " BAP " << b + 1;
      }
      bs_fba_decoder_destroy(fd);
      bs_demuxer_destroy(d);
    }
  }
}

TEST(FbaMp4, TracksOfTheOtherKindAreNamed) {
  const FbaEncoded e = Encode(kBapDir + "/hi.bap");
  auto t = SplitFbaForMp4(e.bytes.data(), e.bytes.size());
  ASSERT_TRUE(t.ok());
  auto mp4 = WriteMp4(t->track, t->samples);
  ASSERT_TRUE(mp4.ok());
  auto bba = ReadBbaFromMp4(mp4->data(), mp4->size(), "f.mp4");
  ASSERT_FALSE(bba.ok());
  EXPECT_NE(bba.error().message.find("f.mp4: track 1 is an FBA track"), std::string::npos) << bba.error().message;
  // MPEG-4 Part 2 video (a visual_object_sequence start code in the DSI) is not FBA
  Mp4TrackInfo video = t->track;
  video.decoder_specific_info = {0x00, 0x00, 0x01, 0xB0, 0x01};
  auto vmp4 = WriteMp4(video, t->samples);
  ASSERT_TRUE(vmp4.ok());
  auto r = ReadMp4Track(vmp4->data(), vmp4->size(), "v.mp4");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("no FBA track"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("track 1 (handler 'vide', sample entry 'mp4v', streamType 4, objectTypeIndication 32)"), std::string::npos)
      << r.error().message;
  // a stream whose first plane is cut off (a P plane first) is refused by the writer
  std::vector<Mp4Sample> tail(t->samples.begin() + 1, t->samples.end());
  if (!tail.empty() && !tail.front().sync) {
    Mp4TrackInfo late = t->track;
    late.first_frame = tail.front().frame_number;
    EXPECT_FALSE(WriteMp4(late, tail).ok());
  }
  // the track's first sample must carry a plane start code: a damaged one is an error naming it
  std::vector<uint8_t> bad = *mp4;
  const std::vector<uint8_t>& first = t->samples.front().bytes;
  auto at = std::search(bad.begin(), bad.end(), first.begin(), first.end());
  ASSERT_NE(at, bad.end());
  at[3] = 0xB6;
  auto rb = ReadMp4Track(bad.data(), bad.size(), "bad.mp4");
  ASSERT_FALSE(rb.ok());
  EXPECT_NE(rb.error().message.find("the FBA track's first sample"), std::string::npos) << rb.error().message;
}

// sb_pose --stream on an MP4 FBA track: the track's body animation as a clip of the default
// H-Anim body equals the .bap source's clip (LoadBapClip, no codec) within the quantizer step.
TEST(FbaMp4, TrackAsHanimClipMatchesTheSource) {
  const std::string bap = BONESTREAM_SOURCE_DIR "/data/cmu_01_01_walk.bap";
  const FbaEncoded e = Encode(bap);
  auto t = SplitFbaForMp4(e.bytes.data(), e.bytes.size());
  ASSERT_TRUE(t.ok());
  auto mp4 = WriteMp4(t->track, t->samples);
  ASSERT_TRUE(mp4.ok());
  auto clip = tools::DecodeFbaToClip(FbaOfMp4(*mp4), "walk.mp4");
  ASSERT_TRUE(clip.ok()) << clip.error().ToString();
  auto source = tools::LoadBapClip(bap, false, nullptr);
  ASSERT_TRUE(source.ok()) << source.error().ToString();
  ASSERT_EQ(clip->skeleton.bones.size(), source->skeleton.bones.size());
  for (size_t b = 0; b < clip->skeleton.bones.size(); ++b) EXPECT_EQ(clip->skeleton.bones[b].animated, source->skeleton.bones[b].animated) << b;
  ASSERT_EQ(clip->motion.frames.size(), source->motion.frames.size());
  EXPECT_DOUBLE_EQ(clip->motion.frame_time, source->motion.frame_time);
  double worst = 0;
  for (size_t f = 0; f < clip->motion.frames.size(); ++f)
    for (size_t b = 0; b < clip->motion.frames[f].size(); ++b)
      for (size_t c = 0; c < clip->motion.frames[f][b].size(); ++c)
        worst = std::max(worst, std::abs(clip->motion.frames[f][b][c] - source->motion.frames[f][b][c]));
  EXPECT_LT(worst, 0.01);  // bap_quant 1: steps of a few 1e-5 rad
  EXPECT_GT(worst, 0.0);   // (but not the source itself)
}

}  // namespace
