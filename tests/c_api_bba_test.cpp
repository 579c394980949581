// The C API's .bba side (bs_demuxer, bs_bba_decoder, bs_bba_frame) against the C++ API it
// wraps: every conformance stream pushed 1, 7 and 4096 bytes at a time gives the frames of
// DecodeBbaUnits (the C++ whole-file decode); a flipped byte is a DAMAGE event, the frames
// after it until the next intra unit come out marked concealed and the others equal the
// clean decode; seeking through the index equals decoding from the start; sampling halfway
// between two frames interpolates; a clone decodes independently; misuse is a status.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "bonestream/bonestream.h"
#include "bonestream/codec/bba_container.hpp"

using namespace bonestream::codec;

namespace {

const std::string kStreams = std::string(BONESTREAM_SOURCE_DIR) + "/conformance/streams";

struct CFrame {
  uint32_t number = 0;
  uint32_t flags = 0;
  std::vector<BoneValues> bones;
};

struct CDecode {
  std::vector<CFrame> frames;
  int damage_events = 0;
  int lost_events = 0;
  bs_status end = BS_OK;
};

CFrame Copy(const bs_bba_frame* f) {
  CFrame c;
  c.number = bs_bba_frame_number(f);
  c.flags = bs_bba_frame_flags(f);
  for (size_t i = 0; i < bs_bba_frame_bone_count(f); ++i) {
    BoneValues v{};
    std::copy(bs_bba_frame_bone(f, i), bs_bba_frame_bone(f, i) + BS_BBA_BONE_COMPONENTS, v.begin());
    c.bones.push_back(v);
  }
  return c;
}

// Pushes `bytes` in chunks through a demuxer and a decoder made at the header event.
CDecode DecodeC(const std::vector<uint8_t>& bytes, size_t chunk, bs_bba_decoder** keep = nullptr) {
  CDecode out;
  bs_demuxer* dmx = nullptr;
  bs_bba_decoder* dec = nullptr;
  bs_bba_frame* frame = nullptr;
  EXPECT_EQ(bs_demuxer_create(0, &dmx), BS_OK);
  EXPECT_EQ(bs_bba_frame_create(&frame), BS_OK);
  auto drain = [&] {
    while (dec && bs_bba_decoder_receive(dec, frame) == BS_OK) out.frames.push_back(Copy(frame));
  };
  auto events = [&] {
    bs_event ev;
    bs_status s;
    while ((s = bs_demuxer_next(dmx, &ev)) == BS_OK) {
      if (ev.type == BS_EVENT_HEADER && !dec) {
        EXPECT_EQ(bs_bba_decoder_create(dmx, nullptr, &dec), BS_OK);
      }
      if (ev.type == BS_EVENT_DAMAGE) {
        ++out.damage_events;
        EXPECT_LT(ev.error, 0);
        EXPECT_EQ(std::string(ev.message).rfind("byte ", 0), 0u) << ev.message;
      }
      if (ev.type == BS_EVENT_UNITS_LOST) {
        ++out.lost_events;
        bs_bba_decoder_send_lost(dec);
      }
      if (ev.type == BS_EVENT_UNIT) bs_bba_decoder_send_unit(dec, &ev);
      drain();
    }
    return s;
  };
  for (size_t at = 0; at < bytes.size(); at += chunk) {
    EXPECT_EQ(bs_demuxer_push(dmx, bytes.data() + at, std::min(chunk, bytes.size() - at)), BS_OK);
    const bs_status s = events();  // BS_END once the END record is read
    EXPECT_TRUE(s == BS_AGAIN || s == BS_END) << s;
  }
  EXPECT_EQ(bs_demuxer_push_end(dmx), BS_OK);
  out.end = events();
  if (dec) {
    EXPECT_EQ(bs_bba_decoder_flush(dec), BS_OK);
    drain();
    EXPECT_EQ(bs_bba_decoder_receive(dec, frame), BS_END);
  }
  if (keep) *keep = dec; else bs_bba_decoder_destroy(dec);
  bs_bba_frame_destroy(frame);
  bs_demuxer_destroy(dmx);
  return out;
}

std::vector<uint8_t> V2Bytes(const std::string& path, BbaFile* file) {
  auto f = ReadBbaFile(path);
  EXPECT_TRUE(f.ok()) << path << ": " << f.error().ToString();
  *file = *f;
  return SerializeBbaFile(*f);  // version 2, with the index
}

void ExpectFramesEqual(const std::vector<CFrame>& got, const std::vector<BbaDecodedFrame>& want, const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].number, want[i].frame_number) << what << " #" << i;
    EXPECT_EQ((got[i].flags & BS_FRAME_INTERPOLATED) != 0, want[i].interpolated) << what << " #" << i;
    EXPECT_EQ((got[i].flags & BS_FRAME_CONCEALED) != 0, want[i].concealed) << what << " #" << i;
    EXPECT_TRUE(got[i].bones == want[i].bones) << what << " #" << i;
  }
}

}  // namespace

TEST(CApiBba, EveryConformanceStreamInAnyChunksEqualsTheCppDecode) {
  int streams = 0;
  for (const auto& e : std::filesystem::directory_iterator(kStreams)) {
    if (e.path().extension() != ".bba") continue;
    BbaFile file;
    const auto bytes = V2Bytes(e.path().string(), &file);
    auto want = DecodeBbaUnits(file);
    ASSERT_TRUE(want.ok()) << e.path() << ": " << want.error().ToString();
    for (size_t chunk : {size_t{1}, size_t{7}, size_t{4096}}) {
      CDecode got = DecodeC(bytes, chunk);
      EXPECT_EQ(got.end, BS_END);
      EXPECT_EQ(got.damage_events, 0);
      ExpectFramesEqual(got.frames, *want, e.path().filename().string() + " chunk " + std::to_string(chunk));
    }
    ++streams;
  }
  EXPECT_GE(streams, 20);
}

static void ExpectDamagedUnitConcealedUntilTheNextIntraUnit(const std::string& stream) {
  SCOPED_TRACE(stream);
  BbaFile file;
  const auto clean = V2Bytes(kStreams + "/" + stream, &file);
  auto want = DecodeBbaUnits(file);
  ASSERT_TRUE(want.ok());
  const auto intra = file.IntraUnits();
  ASSERT_GE(intra.size(), 2u);
  // a byte in the middle of the second unit (a predicted one, or intra: either way lost)
  bs_demuxer* dmx = nullptr;
  ASSERT_EQ(bs_demuxer_create(0, &dmx), BS_OK);
  ASSERT_EQ(bs_demuxer_push(dmx, clean.data(), clean.size()), BS_OK);
  ASSERT_EQ(bs_demuxer_push_end(dmx), BS_OK);
  bs_event ev;
  uint64_t unit_offset = 0, unit_size = 0;
  uint32_t unit_frame = 0;
  int units = 0;
  while (bs_demuxer_next(dmx, &ev) == BS_OK) {
    if (ev.type == BS_EVENT_UNIT && ++units == 2) {
      unit_offset = ev.offset;
      unit_size = ev.size;
      unit_frame = ev.frame_number;
    }
  }
  bs_demuxer_destroy(dmx);
  ASSERT_GT(unit_size, 4u);
  auto bad = clean;
  bad[unit_offset + unit_size / 2] ^= 0x40;
  CDecode got = DecodeC(bad, 7);
  EXPECT_GE(got.damage_events, 1);
  // the next intra unit after the damaged one
  uint32_t next_intra = UINT32_MAX;
  for (const auto& iu : intra) {
    if (iu.frame_number > unit_frame) {
      next_intra = iu.frame_number;
      break;
    }
  }
  ASSERT_NE(next_intra, UINT32_MAX);
  size_t concealed = 0;
  for (const CFrame& f : got.frames) {
    const BbaDecodedFrame* w = nullptr;
    for (const auto& x : *want) {
      if (x.frame_number == f.number) w = &x;
    }
    ASSERT_NE(w, nullptr) << "frame " << f.number;
    if (f.number < unit_frame || f.number >= next_intra) {
      EXPECT_EQ(f.flags & BS_FRAME_CONCEALED, 0u) << f.number;
      EXPECT_TRUE(f.bones == w->bones) << "frame " << f.number;
    } else {
      EXPECT_NE(f.flags & BS_FRAME_CONCEALED, 0u) << f.number;
      ++concealed;
    }
  }
  EXPECT_EQ(concealed, next_intra - unit_frame);
  EXPECT_EQ(got.frames.size(), want->size());
}

// rans_chained.bba: the damaged unit is in the middle of a chain of rANS states (SPEC.md
// §10.2); the units after it in its chain are not decoded either.
TEST(CApiBba, DamagedUnitIsConcealedUntilTheNextIntraUnit) {
  ExpectDamagedUnitConcealedUntilTheNextIntraUnit("intra_refresh.bba");
  ExpectDamagedUnitConcealedUntilTheNextIntraUnit("rans_chained.bba");
}

static void ExpectSeekEqualsDecodingFromTheStart(const std::string& stream) {
  SCOPED_TRACE(stream);
  BbaFile file;
  const auto bytes = V2Bytes(kStreams + "/" + stream, &file);
  auto want = DecodeBbaUnits(file);
  ASSERT_TRUE(want.ok());
  // read the whole stream once (index record at the end)
  bs_demuxer* dmx = nullptr;
  bs_bba_decoder* dec = nullptr;
  ASSERT_EQ(bs_demuxer_create(0, &dmx), BS_OK);
  ASSERT_EQ(bs_demuxer_push(dmx, bytes.data(), bytes.size()), BS_OK);
  ASSERT_EQ(bs_demuxer_push_end(dmx), BS_OK);
  bs_event ev;
  while (bs_demuxer_next(dmx, &ev) == BS_OK) {
    if (ev.type == BS_EVENT_HEADER && !dec) {
      ASSERT_EQ(bs_bba_decoder_create(dmx, nullptr, &dec), BS_OK);
    }
  }
  ASSERT_NE(dec, nullptr);
  bs_bba_frame* frame = nullptr;
  ASSERT_EQ(bs_bba_frame_create(&frame), BS_OK);
  const uint32_t target = want->back().frame_number - 2;
  uint64_t offset = 0;
  uint32_t unit_frame = 0;
  ASSERT_EQ(bs_demuxer_seek_offset(dmx, target, &offset, &unit_frame), BS_OK);
  EXPECT_LE(unit_frame, target);
  ASSERT_EQ(bs_bba_decoder_seek(dec, target), BS_OK);
  ASSERT_EQ(bs_demuxer_reset(dmx, offset), BS_OK);
  ASSERT_EQ(bs_demuxer_push(dmx, bytes.data() + offset, bytes.size() - offset), BS_OK);
  ASSERT_EQ(bs_demuxer_push_end(dmx), BS_OK);
  std::vector<CFrame> got;
  while (bs_demuxer_next(dmx, &ev) == BS_OK) {
    if (ev.type == BS_EVENT_UNIT) bs_bba_decoder_send_unit(dec, &ev);
    while (bs_bba_decoder_receive(dec, frame) == BS_OK) got.push_back(Copy(frame));
  }
  bs_bba_decoder_flush(dec);
  while (bs_bba_decoder_receive(dec, frame) == BS_OK) got.push_back(Copy(frame));
  std::vector<BbaDecodedFrame> tail;
  for (const auto& f : *want) {
    if (f.frame_number >= target) tail.push_back(f);
  }
  ExpectFramesEqual(got, tail, "after seek");
  bs_bba_frame_destroy(frame);
  bs_bba_decoder_destroy(dec);
  bs_demuxer_destroy(dmx);
}

TEST(CApiBba, SeekThroughTheIndexEqualsDecodingFromTheStart) {
  ExpectSeekEqualsDecodingFromTheStart("intra_refresh.bba");
  ExpectSeekEqualsDecodingFromTheStart("rans_chained.bba");  // lands on an intra unit: explicit states
}

TEST(CApiBba, SampleCloneAndMisuse) {
  BbaFile file;
  const auto bytes = V2Bytes(kStreams + "/q1.bba", &file);
  auto want = DecodeBbaUnits(file);
  ASSERT_TRUE(want.ok());
  ASSERT_GE(want->size(), 3u);
  bs_demuxer* dmx = nullptr;
  ASSERT_EQ(bs_demuxer_create(0, &dmx), BS_OK);
  bs_bba_decoder* dec = nullptr;
  EXPECT_EQ(bs_bba_decoder_create(dmx, nullptr, &dec), BS_ERR_INVALID_ARGUMENT);  // no header yet
  EXPECT_EQ(dec, nullptr);
  ASSERT_EQ(bs_demuxer_push(dmx, bytes.data(), bytes.size()), BS_OK);
  bs_event ev;
  std::vector<bs_event> units;
  std::vector<std::vector<uint8_t>> payloads;
  bs_bba_decoder_options o{};
  o.keep_sample_history = 1;
  while (bs_demuxer_next(dmx, &ev) == BS_OK) {
    if (ev.type == BS_EVENT_HEADER) {
      ASSERT_EQ(bs_bba_decoder_create(dmx, &o, &dec), BS_OK);
    }
    if (ev.type == BS_EVENT_UNIT) {
      payloads.emplace_back(ev.data, ev.data + ev.data_size);
      units.push_back(ev);
    }
  }
  ASSERT_NE(dec, nullptr);
  EXPECT_EQ(bs_bba_decoder_bone_count(dec), file.header.bones.size());
  EXPECT_EQ(bs_bba_decoder_bone_id(dec, 0), file.header.bones[0].id);
  EXPECT_EQ(bs_bba_decoder_bone_id(dec, 100000), -1);
  EXPECT_EQ(bs_bba_decoder_frame_rate(dec), file.header.frame_rate);
  bs_bba_frame* frame = nullptr;
  ASSERT_EQ(bs_bba_frame_create(&frame), BS_OK);
  EXPECT_LT(bs_bba_decoder_sample(dec, 0.5, frame), 0);  // nothing received yet
  // first two units, then sample halfway between frames 0 and 1
  std::vector<CFrame> got;
  for (size_t i = 0; i < 2; ++i) {
    units[i].data = payloads[i].data();
    ASSERT_EQ(bs_bba_decoder_send_unit(dec, &units[i]), BS_OK);
    while (bs_bba_decoder_receive(dec, frame) == BS_OK) got.push_back(Copy(frame));
  }
  ASSERT_GE(got.size(), 2u);
  const uint32_t f0 = got[got.size() - 2].number, f1 = got.back().number;
  ASSERT_EQ(bs_bba_decoder_sample(dec, (f0 + f1) / 2.0, frame), BS_OK) << bs_bba_decoder_last_error(dec);
  const double* s = bs_bba_frame_bone(frame, 0);
  ASSERT_NE(s, nullptr);
  for (int c = 0; c < 3; ++c) {  // translation: linear
    EXPECT_NEAR(s[c], (got[got.size() - 2].bones[0][c] + got.back().bones[0][c]) / 2, 1e-12);
  }
  // a clone continues independently
  bs_bba_decoder* copy = nullptr;
  ASSERT_EQ(bs_bba_decoder_clone(dec, &copy), BS_OK);
  std::vector<CFrame> got_copy = got;
  for (size_t i = 2; i < units.size(); ++i) {
    units[i].data = payloads[i].data();
    ASSERT_EQ(bs_bba_decoder_send_unit(copy, &units[i]), BS_OK);
    while (bs_bba_decoder_receive(copy, frame) == BS_OK) got_copy.push_back(Copy(frame));
  }
  bs_bba_decoder_send_lost(dec);  // the original goes another way
  bs_bba_decoder_flush(copy);
  while (bs_bba_decoder_receive(copy, frame) == BS_OK) got_copy.push_back(Copy(frame));
  ExpectFramesEqual(got_copy, *want, "clone");
  // misuse
  EXPECT_EQ(bs_bba_decoder_send_unit(dec, nullptr), BS_ERR_INVALID_ARGUMENT);
  bs_event not_unit{};
  not_unit.type = BS_EVENT_HEADER;
  EXPECT_EQ(bs_bba_decoder_send_unit(dec, &not_unit), BS_ERR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(bs_bba_decoder_last_error(dec)), "");
  EXPECT_EQ(bs_bba_decoder_receive(dec, nullptr), BS_ERR_INVALID_ARGUMENT);
  EXPECT_EQ(bs_demuxer_next(dmx, nullptr), BS_ERR_INVALID_ARGUMENT);
  EXPECT_EQ(bs_bba_frame_bone(frame, 100000), nullptr);
  EXPECT_EQ(bs_bba_frame_bone(nullptr, 0), nullptr);
  size_t n = 7;
  EXPECT_EQ(bs_bba_frame_muscle_values(frame, 0, 5, &n), nullptr);
  EXPECT_EQ(n, 0u);
  bs_bba_frame_destroy(frame);
  bs_bba_decoder_destroy(copy);
  bs_bba_decoder_destroy(dec);
  bs_demuxer_destroy(dmx);
}
