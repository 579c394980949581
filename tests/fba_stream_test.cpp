// FBA bitstream (BAP part): decoder output equals the encoder's reconstruction exactly on
// every real file, |error| <= BQP*scale/2, the syntax byte for byte against a stream
// written here by hand from the fact sheet, skip_frames and the placeholder frame, forced
// intra frames, q = 0, the lost-last-frame and start-code-emulation decisions, and corrupt
// or truncated streams (errors, never crashes).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <random>

#include "bonestream/codec/arith_coder.hpp"
#include "bonestream/codec/bap_text.hpp"
#include "bonestream/codec/bit_writer.hpp"
#include "bonestream/codec/fba_stream.hpp"
#include "bonestream/codec/quantizer.hpp"

#include "real_bap_files.hpp"

namespace bs = bonestream;
using namespace bonestream::codec;

namespace {

// Checks decode(encode(seq)) == recon and the quantization error bound; returns the stream.
FbaEncoded RoundTrip(const BapSequence& seq, int q, const std::string& what) {
  FbaEncodeOptions o;
  o.quant = q;
  auto enc = FbaEncoder(o).Encode(seq);
  EXPECT_TRUE(enc.ok()) << what << ": " << enc.error().ToString();
  if (!enc.ok()) return {};
  auto dec = FbaDecoder().Decode(enc->bytes);
  EXPECT_TRUE(dec.ok()) << what << ": " << dec.error().ToString();
  if (!dec.ok()) return *enc;
  EXPECT_EQ(dec->frames.size(), enc->recon.size()) << what;
  EXPECT_TRUE(dec->frames == enc->recon) << what;
  EXPECT_EQ(dec->intra_frames, enc->stats.intra_frames) << what;
  // every source frame is in the reconstruction under its own number, same mask, value
  // within half a step
  size_t j = 0;
  for (const BapFrame& f : seq.frames) {
    while (j < enc->recon.size() && enc->recon[j].number < f.number) {
      EXPECT_EQ(enc->recon[j].CountSet(), 0) << what << ": only the placeholder frame may be extra";
      ++j;
    }
    EXPECT_LT(j, enc->recon.size());
    if (j >= enc->recon.size()) break;
    const BapFrame& r = enc->recon[j++];
    EXPECT_EQ(r.number, f.number) << what;
    EXPECT_EQ(r.mask, f.mask) << what << " frame " << f.number;
    for (int b = 1; b <= kNumBaps; ++b) {
      if (!f.has(b)) continue;
      const int64_t step = static_cast<int64_t>(Bap(b).bqp_active) * kBapPredScale[static_cast<size_t>(q)];
      const int64_t err = std::llabs(static_cast<int64_t>(r.at(b)) - f.at(b));
      EXPECT_LE(2 * err, step) << what << " frame " << f.number << " BAP " << b;
    }
  }
  return *enc;
}

BapSequence RandomSequence(std::mt19937& rng, int frames, int nbaps, int amplitude, bool gaps) {
  BapSequence s;
  s.fps = 10;
  std::uniform_int_distribution<int> bap(1, kNumBaps), delta(-amplitude, amplitude);
  std::vector<int> chosen;
  for (int i = 0; i < nbaps; ++i) chosen.push_back(bap(rng));
  std::vector<int32_t> v(chosen.size(), 0);
  int number = gaps ? static_cast<int>(rng() % 5) : 0;
  for (int f = 0; f < frames; ++f) {
    BapFrame fr;
    fr.number = number;
    for (size_t i = 0; i < chosen.size(); ++i) {
      v[i] = std::clamp(v[i] + delta(rng), -1800, 1800);
      fr.set(chosen[i], v[i]);
    }
    s.frames.push_back(fr);
    number += 1 + (gaps && rng() % 4 == 0 ? static_cast<int>(rng() % 40) : 0);
  }
  return s;
}

void Put(BitWriter* w, uint32_t v, int n) { w->WriteBits(v, n); }

}  // namespace

TEST(FbaStream, EveryRealFileRoundTripsAtQ1) {
  int files = 0, with_wrap_intra = 0;
  for (const std::string& path : RealBapFiles()) {
    auto t = ReadBapFile(path, {}, nullptr);
    ASSERT_TRUE(t.ok()) << t.error().ToString();
    if (t->frames.empty()) continue;  // reset.bap.old: its only frame is malformed
    const FbaEncoded e = RoundTrip(t->ToSequence(), 1, path);
    with_wrap_intra += e.stats.intra_forced_range > 0 ? 1 : 0;
    ++files;
  }
  EXPECT_GE(files, 170);
  EXPECT_GT(with_wrap_intra, 100);  // the ±π jumps need forced intra frames (§21.2)
}

TEST(FbaStream, RealFilesAtSeveralQ) {
  for (const char* name : {"hi.bap", "vreng-2025/nak.bap", "bof.bap", "clap.bap"}) {
    auto t = ReadBapFile(kBapDir + "/" + name, {}, nullptr);
    ASSERT_TRUE(t.ok());
    size_t prev_bytes = 1u << 30;
    for (int q : {1, 2, 4, 8, 16}) {
      const FbaEncoded e = RoundTrip(t->ToSequence(), q, std::string(name) + " q" + std::to_string(q));
      EXPECT_LE(e.bytes.size(), prev_bytes + 16) << name << " q" << q;  // coarser is not (much) bigger
      prev_bytes = e.bytes.size();
    }
  }
}

TEST(FbaStream, RandomSequencesRoundTripAtEveryQ) {
  std::mt19937 rng(5);
  int explicit_last = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int q = trial % 32;
    BapSequence s = RandomSequence(rng, 1 + trial % 23, 1 + trial % 7, (trial % 3 == 0) ? 0 : 40, trial % 2 == 0);
    if (trial % 5 == 0) {  // a mask change mid-sequence
      for (size_t f = s.frames.size() / 2; f < s.frames.size(); ++f) s.frames[f].mask[0] = 1;
    }
    const FbaEncoded e = RoundTrip(s, q, "trial " + std::to_string(trial));
    explicit_last += e.stats.explicit_last_skip;
  }
  EXPECT_GT(explicit_last, 0) << "the last-frame rule (§21.4) was never exercised";
}

TEST(FbaStream, QZeroIsLosslessOrRefused) {
  BapSequence s;
  s.fps = 15;
  for (int f = 0; f < 20; ++f) {
    BapFrame fr;
    fr.number = f;
    fr.set(33, 17 * f - 100);
    fr.set(181, 1860 - 3 * f);
    fr.set(200, -f);
    s.frames.push_back(fr);
  }
  const FbaEncoded e = RoundTrip(s, 0, "q0");
  for (size_t f = 0; f < s.frames.size(); ++f) EXPECT_EQ(e.recon[f], s.frames[f]);  // exact
  s.frames[7].set(33, 1861);  // a P difference of 1861 - 19 fits: still lossless
  const FbaEncoded e2 = RoundTrip(s, 0, "q0 big");
  EXPECT_EQ(e2.recon[7].at(33), 1861);
  s.frames[7].set(33, 5000);  // neither a P difference nor an intra value fits
  auto bad = FbaEncoder({.quant = 0}).Encode(s);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().code, bs::ErrorCode::kOutOfRange);
  EXPECT_NE(bad.error().message.find("frame 7: BAP 33 (r_shoulder_flexion) value 5000"), std::string::npos) << bad.error().message;
  EXPECT_NE(bad.error().message.find("bap_quant 0"), std::string::npos);
  // a real file with ±π values is refused at q = 0
  auto t = ReadBapFile(kBapDir + "/1.bap", {}, nullptr);
  ASSERT_TRUE(t.ok());
  EXPECT_FALSE(FbaEncoder({.quant = 0}).Encode(t->ToSequence()).ok());
}

TEST(FbaStream, SkipFramesAndPlaceholderKeepFrameNumbers) {
  BapSequence s;
  s.fps = 10;
  for (int n : {3, 4, 5, 9, 40, 41}) {
    BapFrame f;
    f.number = n;
    f.set(38, 1000 * n);
    s.frames.push_back(f);
  }
  const FbaEncoded e = RoundTrip(s, 1, "gaps");
  EXPECT_EQ(e.stats.placeholder_frames, 1);
  auto d = FbaDecoder().Decode(e.bytes);
  ASSERT_TRUE(d.ok());
  std::vector<int> numbers;
  for (const BapFrame& f : d->frames) numbers.push_back(f.number);
  EXPECT_EQ(numbers, (std::vector<int>{0, 3, 4, 5, 9, 40, 41}));
  EXPECT_EQ(d->frames[0].CountSet(), 0);
  EXPECT_EQ(d->fps, 10.0);
}

TEST(FbaStream, ForcedIntraOnMaskChangeAndWrap) {
  BapSequence s;
  s.fps = 5;
  const int32_t vals[] = {0, 100000, 200000, 296706, -314159, -296706, -200000};
  for (int f = 0; f < 7; ++f) {
    BapFrame fr;
    fr.number = f;
    fr.set(5, vals[f]);
    if (f >= 5) fr.set(6, 10);
    s.frames.push_back(fr);
  }
  const FbaEncoded e = RoundTrip(s, 1, "wrap");
  EXPECT_EQ(e.stats.intra_first, 1);
  EXPECT_EQ(e.stats.intra_forced_range, 1);  // 296706 -> -314159: beyond the widest P range
  EXPECT_EQ(e.stats.intra_mask_change, 1);
  EXPECT_GE(e.stats.intra_frames, 3);
}

// The syntax, written by hand from the fact sheet (§2-§10) for one intra + one P frame
// with BAP 39 (group 7, position 3) and BAP 184 (group 19, position 3) at q = 2.
TEST(FbaStream, BitExactAgainstAHandWrittenStream) {
  BapSequence s;
  s.fps = 15;
  BapFrame f0, f1;
  f0.number = 0;
  f0.set(39, 10000);
  f0.set(184, -5000);
  f1 = f0;
  f1.number = 1;
  f1.set(39, 11000);
  f1.set(184, -5000);
  s.frames = {f0, f1};
  auto e = FbaEncoder({.quant = 2}).Encode(s);
  ASSERT_TRUE(e.ok());

  const int step39 = 170 * 2, step184 = 170 * 2, scaler = 2;
  const int L39 = (10000 + 170) / step39;  // 29
  const int L184 = -((5000 + 170) / step184);  // -15
  const int D39 = (1000 - (L39 * step39 - 10000) + 170) / step39;  // diff 1140 -> 3
  BitWriter w;
  Put(&w, 0x1BA, 32);
  // intra header: is_intra, mask 2, is_frame_rate + 15/0/0, no time code, no skip
  Put(&w, 1, 1); Put(&w, 2, 2); Put(&w, 1, 1); Put(&w, 15, 8); Put(&w, 0, 4); Put(&w, 0, 1); Put(&w, 0, 1); Put(&w, 0, 1);
  Put(&w, 2, 5);  // bap_quant
  for (int g = 1; g <= 24; ++g) {
    Put(&w, 1, 1);
    if (g == 7) { Put(&w, 1, 2); Put(&w, 0b00010, 5); }        // 33 35 37 39 43
    else if (g == 19) { Put(&w, 1, 2); Put(&w, 0b000100, 6); }  // 181..186
    else Put(&w, 0, 2);
  }
  Put(&w, 0, 1); Put(&w, 0, 1); Put(&w, 0xF, 4);
  // fields: i_max 39: ceil(29*2/60) = 1; 184: 0. i_min 39: 0; 184: ceil(15*2/60)=1.
  // p_max 39: ceil(3*2/60) = 1, 184: 0; p_min both 0.
  const int fields[4][2] = {{1, 0}, {0, 1}, {1, 0}, {0, 0}};
  const int sizes[24] = {3, 4, 4, 6, 6, 5, 5, 7, 7, 12, 15, 18, 18, 12, 16, 16, 13, 13, 6, 22, 22, 22, 22, 22};
  for (int a = 0; a < 4; ++a) {
    for (int g = 1; g <= 24; ++g) {
      for (int j = 0; j < sizes[g - 1]; ++j) {
        if (j % 4 == 0) Put(&w, 1, 1);
        if (g == 7 && j == 3) Put(&w, static_cast<uint32_t>(fields[a][0]), 5);
        if (g == 19 && j == 3) Put(&w, static_cast<uint32_t>(fields[a][1]), 5);
      }
    }
  }
  {
    ArithEncoder ac(&w);
    const int imax39 = 60 / scaler, imin184 = -(60 / scaler);
    ac.EncodeUniform(static_cast<uint32_t>(L39 - 0), static_cast<uint32_t>(imax39 + 1));
    ac.EncodeUniform(static_cast<uint32_t>(L184 - imin184), static_cast<uint32_t>(-imin184 + 1));
    ac.Flush();
  }
  // P frame: is_intra 0, mask 2, skip 0 ... but it is the last frame: the end code
  // look-ahead rule may require the explicit skip; take it from the stream's stats.
  Put(&w, 0, 1); Put(&w, 2, 2);
  if (e->stats.explicit_last_skip) { Put(&w, 1, 1); Put(&w, 0, 4); } else { Put(&w, 0, 1); }
  {
    ArithEncoder ac(&w);
    FrequencyModel m39(60 / scaler + 1), m184(1);
    ac.EncodeSymbol(D39, m39);
    ac.EncodeSymbol(0, m184);
    ac.Flush();
  }
  // next_start_code stuffing + end code
  const int left = w.bits_to_boundary();
  if (left == 8) Put(&w, 0x7F, 8); else { Put(&w, 0, 1); for (int i = 1; i < left; ++i) Put(&w, 1, 1); }
  Put(&w, 0x1B1, 32);
  EXPECT_EQ(e->bytes, w.bytes());
  EXPECT_EQ(e->stats.plane_start_codes, 0);
  EXPECT_EQ(e->recon[1].at(39), (L39 + D39) * step39);
  EXPECT_EQ(e->recon[1].at(184), L184 * step184);
}

TEST(FbaStream, PlaceholderOnlyStreamSize) {
  // one frame numbered 0 with no BAP: 32 + 19 + 5 + 72 + 6 + 4 * 83 + 2 bits, stuffing, 32
  BapSequence s;
  s.fps = 25;
  s.frames.push_back(BapFrame{});
  auto e = FbaEncoder().Encode(s);
  ASSERT_TRUE(e.ok());
  const int bits = 32 + 19 + 5 + 72 + 6 + 4 * 83 + 2;  // 468: 4 bits left in the byte
  EXPECT_EQ(e->bytes.size(), static_cast<size_t>((bits + 4 + 32) / 8));
  auto d = FbaDecoder().Decode(e->bytes);
  ASSERT_TRUE(d.ok()) << d.error().ToString();
  ASSERT_EQ(d->frames.size(), 1u);
  EXPECT_EQ(d->fps, 25.0);
}

TEST(FbaStream, TruncatedAndCorruptStreamsErrorNeverCrash) {
  auto t = ReadBapFile(kBapDir + "/vreng-2025/hi.bap", {}, nullptr);
  ASSERT_TRUE(t.ok());
  auto e = FbaEncoder().Encode(t->ToSequence());
  ASSERT_TRUE(e.ok());
  for (size_t n = 0; n < e->bytes.size(); ++n) {
    auto d = FbaDecoder().Decode(e->bytes.data(), n);
    EXPECT_FALSE(d.ok()) << "truncated to " << n << " bytes";
  }
  std::mt19937 rng(11);
  int errors = 0;
  for (int trial = 0; trial < 400; ++trial) {
    std::vector<uint8_t> b = e->bytes;
    const int flips = 1 + trial % 4;
    for (int i = 0; i < flips; ++i) b[rng() % b.size()] ^= static_cast<uint8_t>(1u << (rng() % 8));
    auto d = FbaDecoder({.max_frames = 5000}).Decode(b);
    errors += d.ok() ? 0 : 1;
  }
  EXPECT_GT(errors, 0);
  // wrong start code, mask type 2
  std::vector<uint8_t> b = e->bytes;
  b[3] = 0xBB;
  auto d = FbaDecoder().Decode(b);
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.error().message.find("start code"), std::string::npos);
}

TEST(FbaStream, RejectsBadInput) {
  EXPECT_FALSE(FbaEncoder().Encode(BapSequence{}).ok());
  BapSequence s;
  s.frames.resize(2);
  s.frames[0].number = 3;
  s.frames[1].number = 3;
  EXPECT_FALSE(FbaEncoder().Encode(s).ok());
  s.frames[1].number = 4;
  EXPECT_FALSE(FbaEncoder({.quant = 32}).Encode(s).ok());
  s.fps = 300;
  EXPECT_FALSE(FbaEncoder().Encode(s).ok());
}

// A stream whose last segment ends in a zero run that the decoder's 14 look-ahead bits
// continue to 22 (fact sheet §21.6): found by a deterministic search (trial 2638 of this
// generator). The shared decoder rewinds 14 *decoded* bits and lands right.
TEST(FbaStream, RewindEdgeCaseAtTheSegmentEndDecodes) {
  std::mt19937 rng(1);
  for (int t = 0; t <= 2638; ++t) {
    BapSequence s;
    s.fps = 10;
    const int nb = 1 + static_cast<int>(rng() % 3);
    const int b[3] = {1 + static_cast<int>(rng() % 186), 1 + static_cast<int>(rng() % 186), 1 + static_cast<int>(rng() % 186)};
    int v[3] = {0, 0, 0};
    const int nf = 2 + static_cast<int>(rng() % 6);
    for (int f = 0; f < nf; ++f) {
      BapFrame fr;
      fr.number = f;
      for (int i = 0; i < nb; ++i) {
        fr.set(b[i], v[i]);
        v[i] += (rng() % 2 ? 1 : -1) * static_cast<int>(rng() % 300000);
        v[i] = std::clamp(v[i], -300000, 300000);
      }
      s.frames.push_back(fr);
    }
    const int q = static_cast<int>(rng() % 4) + 1;
    if (t < 2638) continue;
    const FbaEncoded e = RoundTrip(s, q, "rewind edge");
    EXPECT_EQ(e.stats.rewind_hazards_left, 1);
  }
}

// A plane start code (stuffing + 0x000001BB) before a plane is skipped by the decoder
// (fact sheet §3); the encoder writes one against start-code emulation (§21.5).
TEST(FbaStream, DecoderSkipsPlaneStartCodes) {
  BapSequence s;
  s.fps = 10;
  for (int f = 0; f < 3; ++f) {
    BapFrame fr;
    fr.number = f;
    fr.set(42, 5000 * f);
    s.frames.push_back(fr);
  }
  auto e = FbaEncoder().Encode(s);
  ASSERT_TRUE(e.ok());
  // Re-write the stream bit by bit with a plane start code before every plane: decode the
  // plane boundaries from the original with a second decoder pass over growing prefixes.
  auto ref = FbaDecoder().Decode(e->bytes);
  ASSERT_TRUE(ref.ok());
  // Build: start code, psc, then the original planes (bits 32 .. end-of-data), as one
  // prefix: a psc before the first plane is enough to exercise the path.
  BitWriter w;
  w.WriteBits(kFbaObjectStartCode, 32);
  w.WriteBits(0x7F, 8);  // stuffing at a byte boundary
  w.WriteBits(kFbaPlaneStartCode, 32);
  for (size_t i = 4; i < e->bytes.size(); ++i) w.WriteBits(e->bytes[i], 8);
  auto d = FbaDecoder().Decode(w.bytes());
  ASSERT_TRUE(d.ok()) << d.error().ToString();
  EXPECT_TRUE(d->frames == ref->frames);
}

// The union-mask option: one mask for the whole clip, unset BAPs hold their last value.
TEST(FbaStream, UnionMaskHoldsUnsetBapsAndSavesIntraFrames) {
  auto t = ReadBapFile(kBapDir + "/vreng-2025/nak.bap", {}, nullptr);
  ASSERT_TRUE(t.ok());
  const BapSequence seq = t->ToSequence();
  auto per_frame = FbaEncoder({.quant = 1}).Encode(seq);
  auto uni = FbaEncoder({.quant = 1, .union_mask = true}).Encode(seq);
  ASSERT_TRUE(per_frame.ok() && uni.ok());
  EXPECT_LT(uni->stats.intra_frames, per_frame->stats.intra_frames);
  EXPECT_LT(uni->bytes.size(), per_frame->bytes.size());
  auto d = FbaDecoder().Decode(uni->bytes);
  ASSERT_TRUE(d.ok());
  EXPECT_TRUE(d->frames == uni->recon);
  std::array<int32_t, kNumBaps> held{};
  std::array<uint8_t, kNumBaps> all{};
  for (const BapFrame& f : seq.frames) {
    for (size_t k = 0; k < all.size(); ++k) all[k] |= f.mask[k];
  }
  ASSERT_EQ(uni->recon.size(), seq.frames.size());
  for (size_t i = 0; i < seq.frames.size(); ++i) {
    const BapFrame& f = seq.frames[i];
    EXPECT_EQ(uni->recon[i].mask, all);
    for (int b = 1; b <= kNumBaps; ++b) {
      const size_t k = static_cast<size_t>(b - 1);
      if (f.has(b)) held[k] = f.at(b);
      if (!all[k]) continue;
      EXPECT_LE(2 * std::llabs(static_cast<int64_t>(uni->recon[i].at(b)) - held[k]), Bap(b).bqp_active) << i << " " << b;
    }
  }
}

// Start-code emulation (§21.5): two BAPs at the top of their P range open the segment with
// 22 zeros; with the header's skip bit that is 23 zeros at a byte boundary, and the next
// bits can spell 0x000001B1/BB/03. A deterministic search (trial 13 of this generator) finds
// one; the encoder must put a real plane start code before that plane, and the decoder
// must skip it.
TEST(FbaStream, StartCodeEmulationGetsAPlaneStartCode) {
  std::mt19937 rng(7);
  for (int t = 0; t <= 13; ++t) {
    BapFrame f0;
    f0.number = 0;
    const int v39 = static_cast<int>(rng() % 200000) - 100000;
    f0.set(33, 0);
    f0.set(35, 0);
    f0.set(37, 0);
    f0.set(39, v39);
    f0.set(48, static_cast<int>(rng() % 300000) - 150000);
    if (rng() % 2) f0.set(50, static_cast<int>(rng() % 300000) - 150000);
    BapFrame f1 = f0;
    f1.number = 1;
    f1.set(33, 1860 * 170);
    f1.set(35, 1860 * 170);
    f1.set(37, (1860 - static_cast<int>(rng() % 300)) * 256);
    f1.set(39, v39 + static_cast<int>(rng() % 20000) - 10000);
    f1.set(48, f0.at(48) + static_cast<int>(rng() % 2000) - 1000);
    if (t < 13) continue;
    BapSequence s;
    s.fps = 10;
    s.frames = {f0, f1};
    const FbaEncoded e = RoundTrip(s, 1, "emulation");
    EXPECT_EQ(e.stats.plane_start_codes, 1);
    auto d = FbaDecoder().Decode(e.bytes);
    ASSERT_TRUE(d.ok());
    ASSERT_EQ(d->plane_info.size(), 2u);
    EXPECT_FALSE(d->plane_info[0].start_code);
    EXPECT_TRUE(d->plane_info[1].start_code);
  }
}

// A stream another encoder could write, by hand from the fact sheet: time code, a fractional
// frame rate, skip chunks (15 + 5), mask type 3, and a second intra plane that sends no
// min/max arrays (the ranges of the first stay in force, §9).
TEST(FbaStream, DecodesAHandWrittenForeignStream) {
  BitWriter w;
  auto put = [&](uint32_t v, int n) { w.WriteBits(v, n); };
  const int q = 3, scale = 3;
  const int sizes[24] = {3, 4, 4, 6, 6, 5, 5, 7, 7, 12, 15, 18, 18, 12, 16, 16, 13, 13, 6, 22, 22, 22, 22, 22};
  put(0x1BA, 32);
  // plane 0: intra, 25 + 8/16 fps, time code 1:02:03, skip 20
  put(1, 1); put(2, 2); put(1, 1); put(25, 8); put(8, 4); put(0, 1);
  put(1, 1); put(1, 5); put(2, 6); put(1, 1); put(3, 6);
  put(1, 1); put(15, 4); put(5, 4);
  put(q, 5);
  for (int g = 1; g <= 24; ++g) { put(1, 1); put(g == 19 ? 3 : 0, 2); }
  put(0, 1); put(0, 1); put(0xF, 4);
  const int fields[4] = {31, 31, 2, 2};
  for (int a = 0; a < 4; ++a) {
    for (int g = 1; g <= 24; ++g) {
      for (int j = 0; j < sizes[g - 1]; ++j) {
        if (j % 4 == 0) put(1, 1);
        if (g == 19) put(static_cast<uint32_t>(fields[a]), 5);
      }
    }
  }
  const int I = 31 * 60 / scale, P = 2 * 60 / scale;  // 620, 40 levels
  const int L[6] = {100, -3, 0, 620, -620, 7};        // BAPs 181..186
  const int D[6] = {40, -40, 0, 1, -1, 0};
  {
    ArithEncoder ac(&w);
    for (int v : L) ac.EncodeUniform(static_cast<uint32_t>(v + I), static_cast<uint32_t>(2 * I + 1));
    ac.Flush();
  }
  // plane 1: P, skip 0
  put(0, 1); put(2, 2); put(0, 1);
  {
    ArithEncoder ac(&w);
    for (int v : D) {
      FrequencyModel m(2 * P + 1);  // first use of each model: uniform
      ac.EncodeSymbol(v + P, m);
    }
    ac.Flush();
  }
  // plane 2: intra, no frame rate, no time code, no skip; only 181 and 182; no new ranges
  put(1, 1); put(2, 2); put(0, 1); put(0, 1); put(0, 1);
  put(q, 5);
  for (int g = 1; g <= 24; ++g) {
    put(1, 1);
    put(g == 19 ? 1 : 0, 2);
    if (g == 19) put(0b110000, 6);
  }
  put(0, 1); put(0, 1); put(0, 4);
  {
    ArithEncoder ac(&w);
    ac.EncodeUniform(static_cast<uint32_t>(-5 + I), static_cast<uint32_t>(2 * I + 1));
    ac.EncodeUniform(static_cast<uint32_t>(9 + I), static_cast<uint32_t>(2 * I + 1));
    ac.Flush();
  }
  const int left = w.bits_to_boundary();
  if (left == 8) put(0x7F, 8); else { put(0, 1); for (int i = 1; i < left; ++i) put(1, 1); }
  put(0x1B1, 32);

  auto d = FbaDecoder().Decode(w.bytes());
  ASSERT_TRUE(d.ok()) << d.error().ToString();
  EXPECT_DOUBLE_EQ(d->fps, 25.5);
  ASSERT_EQ(d->frames.size(), 3u);
  EXPECT_EQ(d->frames[0].number, 0);
  EXPECT_EQ(d->frames[1].number, 21);
  EXPECT_EQ(d->frames[2].number, 22);
  for (int i = 0; i < 6; ++i) {
    const int b = 181 + i;
    const int step = Bap(b).bqp_active * scale;
    EXPECT_EQ(d->frames[0].at(b), L[i] * step) << b;
    EXPECT_EQ(d->frames[1].at(b), (L[i] + D[i]) * step) << b;
  }
  EXPECT_EQ(d->frames[2].CountSet(), 2);
  EXPECT_EQ(d->frames[2].at(181), -5 * 2 * scale);
  EXPECT_EQ(d->frames[2].at(182), 9 * 2 * scale);
  EXPECT_EQ(d->intra_frames, 2);
}
