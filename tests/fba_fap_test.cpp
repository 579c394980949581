// FAP face animation in FBA streams (SPEC-FBA §9): every VREng .fap file under
// ../shared/data round-trips through the encoder and the decoder within half a quantization
// step (decoder output = the encoder's reconstruction); FAP+BAP streams; the push decoder
// fed 1/7/4096 bytes equals the whole-buffer decode; corrupted FAP data gives errors with
// the bit offset; hand-computed field positions, steps and the default ranges.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <optional>

#include "bonestream/codec/arith_coder.hpp"
#include "bonestream/codec/bap_text.hpp"
#include "bonestream/codec/bit_reader.hpp"
#include "bonestream/codec/bit_writer.hpp"
#include "bonestream/codec/fap_table.hpp"
#include "bonestream/codec/fba_stream.hpp"
#include "bonestream/codec/fba_stream_decoder.hpp"

#include "real_bap_files.hpp"

using namespace bonestream;
using namespace bonestream::codec;

namespace {


FapSequence ReadFaps(const std::string& path) {
  auto t = ReadFapFile(path, {}, nullptr);
  EXPECT_TRUE(t.ok()) << path << ": " << t.error().ToString();
  if (!t.ok()) return {};
  return FapSequence{t->header.fps, t->frames};
}

// Every coded field of `got` within half a step of `want` (FAP_QP[i] * q; blend/intensity q).
void ExpectWithinHalfStep(const FapFrame& want, const FapFrame& got, int q, const std::string& what) {
  ASSERT_EQ(want.number, got.number) << what;
  ASSERT_TRUE(want.mask == got.mask) << what << " frame " << want.number;
  for (int k = 2; k < kNumFaps; ++k) {
    if (!want.mask[static_cast<size_t>(k)]) continue;
    const int64_t err = std::llabs(int64_t{want.value[static_cast<size_t>(k)]} - got.value[static_cast<size_t>(k)]);
    EXPECT_LE(2 * err, FapStep(k, q)) << what << " frame " << want.number << " FAP " << k + 1;
  }
  if (want.mask[0]) {
    EXPECT_EQ(want.viseme[0], got.viseme[0]);
    EXPECT_EQ(want.viseme[1], got.viseme[1]);
    EXPECT_LE(2 * std::abs(want.viseme[2] - got.viseme[2]), FapHighStep(q));
    EXPECT_EQ(want.viseme[3], got.viseme[3]);
  }
  if (want.mask[1]) {
    EXPECT_EQ(want.expression[0], got.expression[0]);
    EXPECT_EQ(want.expression[2], got.expression[2]);
    EXPECT_LE(2 * std::abs(want.expression[1] - got.expression[1]), FapHighStep(q));
    EXPECT_LE(2 * std::abs(want.expression[3] - got.expression[3]), FapHighStep(q));
    EXPECT_EQ(want.expression[4], got.expression[4]);
    EXPECT_EQ(want.expression[5], got.expression[5]);
  }
}

struct PushResult {
  std::vector<BapFrame> frames;
  std::vector<FapFrame> faces;
  std::optional<Error> error;
};

PushResult Push(const std::vector<uint8_t>& bytes, size_t chunk) {
  PushResult p;
  FbaStreamDecoder d;
  BapFrame f;
  FapFrame face;
  auto drain = [&] {
    for (;;) {
      auto r = d.Receive(&f, &face);
      if (!r.ok()) {
        p.error = r.error();
        return false;
      }
      if (*r != FbaReceive::kFrame) return true;
      p.frames.push_back(f);
      p.faces.push_back(face);
    }
  };
  for (size_t at = 0; at < bytes.size(); at += chunk) {
    EXPECT_TRUE(d.Send(bytes.data() + at, std::min(chunk, bytes.size() - at)).ok());
    if (!drain()) return p;
  }
  d.Flush();
  drain();
  EXPECT_TRUE(d.ended());
  return p;
}

void ExpectPushEqualsWhole(const std::vector<uint8_t>& bytes, const std::string& what) {
  auto whole = FbaDecoder().Decode(bytes);
  ASSERT_TRUE(whole.ok()) << what << ": " << whole.error().ToString();
  ASSERT_FALSE(whole->face_frames.empty()) << what;
  for (size_t chunk : {size_t{1}, size_t{7}, size_t{4096}}) {
    PushResult p = Push(bytes, chunk);
    ASSERT_FALSE(p.error) << what << " chunk " << chunk << ": " << p.error->ToString();
    EXPECT_TRUE(p.frames == whole->frames) << what << " chunk " << chunk;
    EXPECT_TRUE(p.faces == whole->face_frames) << what << " chunk " << chunk;
  }
}

FapFrame LowLevel(int number, std::initializer_list<std::pair<int, int32_t>> values) {
  FapFrame f;
  f.number = number;
  for (auto [fap, v] : values) {
    f.mask[static_cast<size_t>(fap - 1)] = 1;
    f.value[static_cast<size_t>(fap - 1)] = v;
  }
  return f;
}

uint32_t BitsAt(const std::vector<uint8_t>& bytes, uint64_t pos, int n) {
  BitReader r(bytes.data(), bytes.size());
  EXPECT_TRUE(r.Skip(pos).ok());
  auto v = r.ReadBits(n);
  EXPECT_TRUE(v.ok());
  return v.ok() ? *v : 0xFFFFFFFF;
}

}  // namespace

TEST(FbaFap, EveryVrengFapFileRoundTripsWithinHalfAStep) {
  const auto files = RealFapFiles();
  ASSERT_GE(files.size(), 20u) << "the VREng .fap files under ../shared/data are required";
  for (const std::string& path : files) {
    const FapSequence seq = ReadFaps(path);
    ASSERT_FALSE(seq.frames.empty()) << path;
    for (int q : {1, 2, 5}) {
      FbaEncodeOptions o;
      o.fap_quant = q;
      auto enc = FbaEncoder(o).Encode(seq);
      ASSERT_TRUE(enc.ok()) << path << " q " << q << ": " << enc.error().ToString();
      auto dec = FbaDecoder().Decode(enc->bytes);
      ASSERT_TRUE(dec.ok()) << path << " q " << q << ": " << dec.error().ToString();
      EXPECT_EQ(dec->object_mask, 1);
      EXPECT_EQ(dec->fap_quant, q);
      EXPECT_NEAR(dec->fps, seq.fps, 1.0 / 16);
      ASSERT_EQ(dec->face_frames.size(), enc->face_recon.size()) << path;
      EXPECT_TRUE(dec->face_frames == enc->face_recon) << path << " q " << q;
      // the decoded frames carry the file's frames (plus a placeholder frame 0 if it starts later)
      size_t k = dec->face_frames.size() - seq.frames.size();
      EXPECT_LE(k, 1u);
      for (const FapFrame& f : seq.frames) ExpectWithinHalfStep(f, dec->face_frames[k++], q, path);
      for (const BapFrame& b : dec->frames) EXPECT_EQ(b.CountSet(), 0);
    }
  }
}

TEST(FbaFap, FapAndBapStreamCarriesBoth) {
  const FapSequence face = ReadFaps(std::string(BONESTREAM_SHARED_DATA) + "/fap/jag.fap");
  const auto bap_files = RealBapFiles();
  ASSERT_FALSE(bap_files.empty());
  for (const std::string& bap_path : {bap_files.front(), bap_files.back()}) {
    auto body = ReadBapFile(bap_path, {}, nullptr);
    ASSERT_TRUE(body.ok()) << body.error().ToString();
    const BapSequence seq = body->ToSequence();
    FbaEncodeOptions o;
    o.quant = 2;
    o.frame_rate = 12.5;
    auto enc = FbaEncoder(o).Encode(face, seq);
    ASSERT_TRUE(enc.ok()) << enc.error().ToString();
    auto dec = FbaDecoder().Decode(enc->bytes);
    ASSERT_TRUE(dec.ok()) << dec.error().ToString();
    EXPECT_EQ(dec->object_mask, 3);
    EXPECT_DOUBLE_EQ(dec->fps, 12.5);  // the temporal fields, sent once on the FAP side
    EXPECT_TRUE(dec->frames == enc->recon);
    EXPECT_TRUE(dec->face_frames == enc->face_recon);
    // every input frame of either sequence is a plane with its data
    for (const FapFrame& f : face.frames) {
      auto it = std::find_if(dec->face_frames.begin(), dec->face_frames.end(), [&](const FapFrame& g) { return g.number == f.number; });
      ASSERT_NE(it, dec->face_frames.end());
      ExpectWithinHalfStep(f, *it, 1, "jag.fap + " + bap_path);
    }
    for (const BapFrame& b : seq.frames) {
      auto it = std::find_if(dec->frames.begin(), dec->frames.end(), [&](const BapFrame& g) { return g.number == b.number; });
      ASSERT_NE(it, dec->frames.end());
      EXPECT_TRUE(it->mask == b.mask) << bap_path << " frame " << b.number;
    }
    for (const FbaPlaneInfo& p : dec->plane_info) EXPECT_EQ(p.object_mask, 3);
    ExpectPushEqualsWhole(enc->bytes, "jag.fap + " + bap_path);
  }
}

TEST(FbaFap, PushDecoderEqualsWholeDecodeOnFapStreams) {
  for (const std::string& path : RealFapFiles()) {
    auto enc = FbaEncoder().Encode(ReadFaps(path));
    ASSERT_TRUE(enc.ok()) << path;
    ExpectPushEqualsWhole(enc->bytes, path);
  }
}

TEST(FbaFap, OneLowLevelFapHandComputed) {
  // FAP 3 (open_jaw, FAP_QP 4): value 10 at fap_quant 1 -> level round(10/4) = 3 -> 12;
  // frame 1 value 20: difference 8 -> 2 levels -> 20. At fap_quant 2 (step 8): 10 -> 1 -> 8.
  FapSequence seq{25.0, {LowLevel(0, {{3, 10}}), LowLevel(1, {{3, 20}})}};
  auto enc = FbaEncoder().Encode(seq);
  ASSERT_TRUE(enc.ok()) << enc.error().ToString();
  auto dec = FbaDecoder().Decode(enc->bytes);
  ASSERT_TRUE(dec.ok()) << dec.error().ToString();
  ASSERT_EQ(dec->face_frames.size(), 2u);
  EXPECT_EQ(dec->face_frames[0].value[2], 12);
  EXPECT_EQ(dec->face_frames[1].value[2], 20);
  EXPECT_EQ(dec->intra_frames, 1);
  // Layout: start code 32, intra header 19 (1 + 2 + 1 + 13 + 1 + 1), fap_quant 5 at bit 51,
  // group 1 '1 00', group 2 '1 01' + 16 mask bits (FAP 3 first), groups 3..10 '1 00' x 8,
  // gender, coding_type, flags '1111' -> the i_max array at bit 108: marker + 5-bit field.
  EXPECT_EQ(BitsAt(enc->bytes, 33, 2), 1u);  // fba_object_mask 1: FAPs only
  EXPECT_EQ(BitsAt(enc->bytes, 51, 5), 1u);  // fap_quant
  EXPECT_EQ(BitsAt(enc->bytes, 56, 3), 0b100u);
  EXPECT_EQ(BitsAt(enc->bytes, 59, 3 + 16), (0b101u << 16) | 0x8000u);
  EXPECT_EQ(BitsAt(enc->bytes, 102, 6), 0b001111u);  // gender 0, coding_type 0, four flags
  EXPECT_EQ(BitsAt(enc->bytes, 108, 6), 0b100001u);  // marker, i_max field 1 (60 >= 3 levels)
  // i_min / p_max / p_min arrays: 18 markers each (groups 2..10) and the 5-bit field (0 / 1 / 0)
  EXPECT_EQ(BitsAt(enc->bytes, 108 + 23, 6), 0b100000u);
  EXPECT_EQ(BitsAt(enc->bytes, 108 + 46, 6), 0b100001u);
  EXPECT_EQ(BitsAt(enc->bytes, 108 + 69, 6), 0b100000u);

  FbaEncodeOptions o;
  o.fap_quant = 2;
  auto enc2 = FbaEncoder(o).Encode(FapSequence{25.0, {LowLevel(0, {{3, 10}})}});
  ASSERT_TRUE(enc2.ok());
  auto dec2 = FbaDecoder().Decode(enc2->bytes);
  ASSERT_TRUE(dec2.ok());
  EXPECT_EQ(dec2->face_frames[0].value[2], 8);
}

TEST(FbaFap, VisemeAndExpressionFields) {
  FapFrame a;
  a.number = 0;
  a.mask[0] = a.mask[1] = 1;
  a.viseme = {3, 14, 63, 1};
  a.expression = {6, 40, 2, 17, 1, 0};
  FapFrame b = a;
  b.number = 3;  // two skipped frames
  b.viseme = {0, 7, 10, 0};
  b.expression = {1, 0, 6, 63, 0, 1};
  for (int q : {1, 2, 7}) {
    FbaEncodeOptions o;
    o.fap_quant = q;
    auto enc = FbaEncoder(o).Encode(FapSequence{30.0, {a, b}});
    ASSERT_TRUE(enc.ok()) << enc.error().ToString();
    auto dec = FbaDecoder().Decode(enc->bytes);
    ASSERT_TRUE(dec.ok()) << dec.error().ToString();
    ASSERT_EQ(dec->face_frames.size(), 2u);
    EXPECT_EQ(dec->face_frames[1].number, 3);
    EXPECT_TRUE(dec->face_frames == enc->face_recon);
    ExpectWithinHalfStep(a, dec->face_frames[0], q, "a");
    ExpectWithinHalfStep(b, dec->face_frames[1], q, "b");
    if (q == 1) {
      EXPECT_TRUE(dec->face_frames[0] == a);
      EXPECT_TRUE(dec->face_frames[1] == b);
    }
  }
  FapFrame bad = a;
  bad.viseme[0] = 15;
  auto r = FbaEncoder().Encode(FapSequence{30.0, {bad}});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kOutOfRange);
  EXPECT_NE(r.error().message.find("viseme_select1 is 15, expected 0..14"), std::string::npos) << r.error().message;
}

TEST(FbaFap, DefaultRangesWhenNoArraysAreSent) {
  // A hand-made intra frame without min/max arrays: FAP 3 uses the default ±1080 (18 x 60
  // levels at fap_quant 1); the symbol 1080 + 5 is level 5, i.e. 5 x FAP_QP 4 = 20.
  BitWriter w;
  w.WriteBits(kFbaObjectStartCode, 32);
  w.WriteBits(0b1'01'1, 4);           // intra, mask 1, is_frame_rate
  w.WriteBits(25, 8);
  w.WriteBits(0, 4 + 1);
  w.WriteBits(0, 1);                  // is_time_code
  w.WriteBits(0, 1);                  // skip_frames
  w.WriteBits(1, 5);                  // fap_quant
  w.WriteBits(0b100, 3);              // group 1: none
  w.WriteBits(0b101, 3);              // group 2: per-FAP bits
  w.WriteBits(0x8000, 16);            //   FAP 3 only
  for (int g = 3; g <= 10; ++g) w.WriteBits(0b100, 3);
  w.WriteBits(0, 2);                  // gender, coding_type
  w.WriteBits(0, 4);                  // no is_*_new_* flag
  {
    ArithEncoder e(&w);
    e.EncodeUniform(1080 + 5, 2161);
    e.Flush();
  }
  const int k = w.bits_to_boundary();  // stuffing, then the end code
  w.WriteBits(k == 8 ? 0x7Fu : (1u << (k - 1)) - 1, k == 8 ? 8 : k);
  w.WriteBits(kFbaEndCode, 32);
  auto dec = FbaDecoder().Decode(w.bytes());
  ASSERT_TRUE(dec.ok()) << dec.error().ToString();
  ASSERT_EQ(dec->face_frames.size(), 1u);
  EXPECT_EQ(dec->face_frames[0].value[2], 20);
}

TEST(FbaFap, CorruptedFapDataGivesBitOffsets) {
  auto enc = FbaEncoder().Encode(FapSequence{25.0, {LowLevel(0, {{3, 10}, {20, -7}}), LowLevel(1, {{3, 20}, {20, 3}})}});
  ASSERT_TRUE(enc.ok());
  // the marker before group 1's mask type (bit 56) cleared
  std::vector<uint8_t> bad = enc->bytes;
  bad[56 / 8] = static_cast<uint8_t>(bad[56 / 8] & ~(0x80u >> (56 % 8)));
  auto r = FbaDecoder().Decode(bad);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kCorrupt);
  EXPECT_EQ(r.error().message.rfind("bit 56: frame 0: marker bit before the mask type of FAP group 1", 0), 0u) << r.error().message;
  // the first min/max marker (groups 2 and 3 carry 16 and 12 mask bits)
  bad = enc->bytes;
  const uint64_t marker = 56 + 3 + (3 + 16) + (3 + 12) + 7 * 3 + 2 + 4;  // groups 1..10, gender, coding_type, flags
  EXPECT_EQ(BitsAt(bad, marker, 1), 1u);
  bad[marker / 8] = static_cast<uint8_t>(bad[marker / 8] & ~(0x80u >> (marker % 8)));
  r = FbaDecoder().Decode(bad);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message.rfind("bit " + std::to_string(marker) + ": frame 0: marker bit in a FAP min/max array (before FAP 3)", 0), 0u)
      << r.error().message;
  // FAP coding_type 1 is refused where it stands
  bad = enc->bytes;
  const uint64_t coding_type = marker - 5;
  bad[coding_type / 8] = static_cast<uint8_t>(bad[coding_type / 8] | (0x80u >> (coding_type % 8)));
  r = FbaDecoder().Decode(bad);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kUnsupported);
  EXPECT_EQ(r.error().message.rfind("bit " + std::to_string(coding_type) + ": frame 0: FAP coding_type 1", 0), 0u) << r.error().message;
  // truncated inside the FAP part
  std::vector<uint8_t> cut(enc->bytes.begin(), enc->bytes.begin() + 14);
  r = FbaDecoder().Decode(cut);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kTruncated);
  EXPECT_EQ(r.error().message.rfind("bit ", 0), 0u) << r.error().message;
}

TEST(FbaFap, FapTextWritesWhatItReads) {
  for (const std::string& path : RealFapFiles()) {
    auto t = ReadFapFile(path, {}, nullptr);
    ASSERT_TRUE(t.ok());
    auto back = ParseFapText(FormatFapText(*t), "formatted", {}, nullptr);
    ASSERT_TRUE(back.ok()) << path << ": " << back.error().ToString();
    EXPECT_TRUE(back->frames == t->frames) << path;
    EXPECT_DOUBLE_EQ(back->header.fps, t->header.fps);
  }
}

TEST(FbaFap, EveryFlippedBitDecodesOrFailsWithABitOffset) {
  auto enc = FbaEncoder().Encode(ReadFaps(std::string(BONESTREAM_SHARED_DATA) + "/fap/S102_sad.fap"));
  ASSERT_TRUE(enc.ok());
  int errors = 0;
  for (size_t bit = 32; bit < enc->bytes.size() * 8; ++bit) {
    std::vector<uint8_t> bad = enc->bytes;
    bad[bit / 8] = static_cast<uint8_t>(bad[bit / 8] ^ (0x80u >> (bit % 8)));
    auto r = FbaDecoder().Decode(bad);
    if (r.ok()) continue;
    ++errors;
    EXPECT_EQ(r.error().message.rfind("bit ", 0), 0u) << "flip " << bit << ": " << r.error().message;
  }
  EXPECT_GT(errors, 0);
}
