// FBA DCT mode (coding_type 1, conformance/SPEC-FBA.md §7): real .bap files round-trip (the
// decoder's frames equal the encoder's reconstruction exactly, and every value is within a
// bound derived here from the DCT basis and the quantizer steps), the segment structure
// (16-frame segments, a partial last segment, a mask change starting an intra segment, gaps
// carried by skip_frames), q = 0, and truncated / corrupted streams (errors, never crashes).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "bonestream/codec/bap_text.hpp"
#include "bonestream/codec/dct.hpp"
#include "bonestream/codec/fba_stream.hpp"
#include "bonestream/codec/file_io.hpp"
#include "bonestream/codec/quantizer.hpp"
#include "fba_jobs.hpp"

using namespace bonestream::codec;
using bonestream::ErrorCode;
using bonestream::ReadFileBytes;
using bonestream::ReadFileText;
namespace fs = std::filesystem;

namespace {

const std::string kBapDir = std::string(BONESTREAM_SHARED_DATA) + "/bap";

// An upper bound of |decoded - source| for one sample of BAP b at quant q, derived from
// the transform: each coefficient is off by at most step_k/2 (quantizer) + 1 (forward
// rounding and basis rounding, in 1/16 units, generous); an orthonormal inverse spreads a
// coefficient error e_k onto sample n as |B[k][n]|/2^24 * e_k / 16; +1 for the inverse rounding.
double DctBound(int b, int q) {
  const DctSteps s = FbaDctSteps(b, q, BqpTable::kActive);
  double worst = 0;
  for (int n = 0; n < kDctSegmentLength; ++n) {
    double sum = 0;
    for (int k = 0; k < kDctSegmentLength; ++k) {
      const double step = static_cast<double>(k == 0 ? s.dc : s.ac);
      sum += std::abs(static_cast<double>(kDctBasis[static_cast<size_t>(k)][static_cast<size_t>(n)])) / 16777216.0 *
             (step / 2 + 1) / 16;
    }
    worst = std::max(worst, sum);
  }
  return worst + 1;
}

struct Checked {
  FbaEncoded enc;
  FbaDecoded dec;
  double max_err = 0;       // BAP units
  double max_ratio = 0;     // max |err| / (BQP * bap_pred_scale)
};

Checked RoundTrip(const BapSequence& seq, int q, const std::string& what, int intra_period = 0) {
  Checked c;
  FbaEncodeOptions o;
  o.quant = q;
  o.dct = true;
  o.intra_period = intra_period;
  auto enc = FbaEncoder(o).Encode(seq);
  EXPECT_TRUE(enc.ok()) << what << ": " << enc.error().ToString();
  if (!enc.ok()) return c;
  c.enc = *enc;
  auto dec = FbaDecoder().Decode(enc->bytes);
  EXPECT_TRUE(dec.ok()) << what << ": " << dec.error().ToString();
  if (!dec.ok()) return c;
  c.dec = *dec;
  EXPECT_EQ(dec->coding_type, 1) << what;
  EXPECT_TRUE(dec->frames == enc->recon) << what;
  EXPECT_EQ(dec->intra_frames, enc->stats.intra_frames) << what;
  EXPECT_EQ(dec->dct_segments, enc->stats.dct_segments) << what;
  size_t j = 0;
  for (const BapFrame& f : seq.frames) {
    while (j < enc->recon.size() && enc->recon[j].number < f.number) {
      EXPECT_EQ(enc->recon[j].CountSet(), 0) << what << ": only the placeholder frame may be extra";
      ++j;
    }
    EXPECT_LT(j, enc->recon.size()) << what;
    if (j >= enc->recon.size()) break;
    const BapFrame& r = enc->recon[j++];
    EXPECT_EQ(r.number, f.number) << what;
    EXPECT_EQ(r.mask, f.mask) << what << " frame " << f.number;
    for (int b = 1; b <= kNumBaps; ++b) {
      if (!f.has(b)) continue;
      const double err = std::abs(static_cast<double>(r.at(b)) - f.at(b));
      EXPECT_LE(err, DctBound(b, q)) << what << " frame " << f.number << " BAP " << b;
      c.max_err = std::max(c.max_err, err);
      if (q > 0) c.max_ratio = std::max(c.max_ratio, err / (static_cast<double>(Bap(b).bqp_active) * kBapPredScale[static_cast<size_t>(q)]));
    }
  }
  EXPECT_EQ(j, enc->recon.size()) << what;
  return c;
}

BapSequence Smooth(int frames, std::vector<int> baps, int first_number = 0) {
  BapSequence s;
  s.fps = 25;
  for (int f = 0; f < frames; ++f) {
    BapFrame fr;
    fr.number = first_number + f;
    for (size_t i = 0; i < baps.size(); ++i) {
      fr.set(baps[i], static_cast<int32_t>(std::lround(20000.0 * std::sin(0.15 * f + static_cast<double>(i)))));
    }
    s.frames.push_back(fr);
  }
  return s;
}

}  // namespace

TEST(FbaDct, RealFilesRoundTripWithinTheDctBound) {
  int files = 0;
  for (const char* name : {"hi.bap", "vreng-2025/nak.bap", "bof.bap", "clap.bap", "1.bap", "10.bap"}) {
    auto t = ReadBapFile(kBapDir + "/" + name, {}, nullptr);
    ASSERT_TRUE(t.ok()) << t.error().ToString();
    ASSERT_FALSE(t->frames.empty()) << name;
    for (int q : {1, 4, 16}) {
      const Checked c = RoundTrip(t->ToSequence(), q, std::string(name) + " q" + std::to_string(q));
      // at least one segment per 16 frames, and planes = frames (+ the placeholder)
      EXPECT_GE(static_cast<size_t>(c.enc.stats.dct_segments) * 16, c.enc.recon.size()) << name;
      EXPECT_EQ(static_cast<size_t>(c.dec.planes), c.enc.recon.size()) << name;
      EXPECT_LE(c.max_ratio, 1.1) << name << " q" << q;  // within ~one predictive step
      std::printf("%s q%d: %zu bytes, max |err| %.0f units = %.2f x BQP*scale\n", name, q, c.enc.bytes.size(), c.max_err,
                  c.max_ratio);
    }
    ++files;
  }
  EXPECT_EQ(files, 6);
}

TEST(FbaDct, SegmentsOfSixteenAndAPartialLastSegment) {
  const BapSequence s = Smooth(37, {3, 50, 181});  // 16 + 16 + 5
  const Checked c = RoundTrip(s, 2, "smooth37");
  ASSERT_EQ(c.dec.plane_info.size(), 37u);
  EXPECT_EQ(c.enc.stats.dct_segments, 3);
  EXPECT_EQ(c.enc.stats.intra_frames, 1);  // one mask: later segments are inter (DC predicted)
  for (size_t p = 0; p < 37; ++p) {
    EXPECT_EQ(c.dec.plane_info[p].dct_segment, p % 16 == 0) << p;
    EXPECT_EQ(c.dec.plane_info[p].intra, p == 0) << p;
  }
  // every length of a partial last segment
  for (int n = 1; n <= 33; ++n) RoundTrip(Smooth(n, {7}), 1, "len " + std::to_string(n));
}

TEST(FbaDct, MaskChangeStartsAnIntraSegmentAndGapsKeepFrameNumbers) {
  BapSequence s = Smooth(40, {3, 50});
  for (size_t f = 20; f < s.frames.size(); ++f) s.frames[f].set(51, static_cast<int32_t>(100 * f));  // mask change at 20
  // gaps: drop frames 5..9 and 30, start at frame 3 (a placeholder frame 0 carries the gap)
  BapSequence g;
  g.fps = s.fps;
  for (const BapFrame& f : s.frames) {
    if (f.number < 3 || (f.number >= 5 && f.number <= 9) || f.number == 30) continue;
    g.frames.push_back(f);
  }
  const Checked c = RoundTrip(g, 3, "mask change + gaps");
  EXPECT_EQ(c.enc.stats.placeholder_frames, 1);
  EXPECT_EQ(c.enc.stats.intra_mask_change, 2);  // placeholder -> first frame, then frame 20
  ASSERT_FALSE(c.dec.frames.empty());
  EXPECT_EQ(c.dec.frames.back().number, 39);
  for (size_t p = 0; p < c.dec.frames.size(); ++p) {
    if (c.dec.frames[p].number == 20) {
      EXPECT_TRUE(c.dec.plane_info[p].intra && c.dec.plane_info[p].dct_segment);
    }
  }
  // the intra period caps segments too
  const Checked ip = RoundTrip(Smooth(30, {3}), 1, "intra period 10", 10);
  EXPECT_EQ(ip.enc.stats.intra_frames, 3);
  EXPECT_EQ(ip.enc.stats.dct_segments, 3);
}

TEST(FbaDct, QZeroIsExactOrRefused) {
  const Checked c = RoundTrip(Smooth(20, {3, 50}), 0, "q0");  // |values| <= 20000 < 2^16
  EXPECT_EQ(c.max_err, 0.0);
  // Large, noisy values: exactness is not promised; the encoder either reproduces them
  // exactly or refuses with kOutOfRange (never a silently lossy q = 0 stream).
  std::mt19937 rng(7);
  std::uniform_int_distribution<int32_t> big(-4000000, 4000000);
  BapSequence s;
  s.fps = 10;
  for (int f = 0; f < 16; ++f) {
    BapFrame fr;
    fr.number = f;
    fr.set(3, big(rng));
    s.frames.push_back(fr);
  }
  FbaEncodeOptions o;
  o.quant = 0;
  o.dct = true;
  auto enc = FbaEncoder(o).Encode(s);
  if (enc.ok()) {
    for (size_t f = 0; f < 16; ++f) EXPECT_EQ(enc->recon[f].at(3), s.frames[f].at(3));
  } else {
    EXPECT_EQ(enc.error().code, ErrorCode::kOutOfRange);
    EXPECT_NE(enc.error().message.find("bap_quant 0"), std::string::npos) << enc.error().message;
  }
}

TEST(FbaDct, SegmentLengthBeyondTheStreamIsAnError) {
  // 5 frames with no BAP: object start code (32) + intra header (1+2+1+8+4+1+1+1 = 19) +
  // bap_quant (5) + 24 mask types (72) + suggested_gender + coding_type = bit 130.
  BapSequence s;
  s.fps = 10;
  for (int f = 0; f < 5; ++f) {
    BapFrame fr;
    fr.number = f;
    s.frames.push_back(fr);
  }
  FbaEncodeOptions o;
  o.dct = true;
  auto enc = FbaEncoder(o).Encode(s);
  ASSERT_TRUE(enc.ok()) << enc.error().ToString();
  std::vector<uint8_t> b = enc->bytes;
  auto bit = [&](size_t i) { return (b[i / 8] >> (7 - i % 8)) & 1; };
  ASSERT_EQ(bit(129), 1);  // coding_type 1
  uint32_t len = 0;
  for (size_t i = 130; i < 134; ++i) len = len << 1 | bit(i);
  ASSERT_EQ(len, 4u);  // dct_segment_length_minus1 = 5 - 1
  for (size_t i = 130; i < 134; ++i) b[i / 8] = static_cast<uint8_t>(b[i / 8] | (1u << (7 - i % 8)));  // 16 frames
  auto dec = FbaDecoder().Decode(b);
  ASSERT_FALSE(dec.ok());
  EXPECT_EQ(dec.error().code, ErrorCode::kCorrupt);
  EXPECT_NE(dec.error().message.find("inside a DCT segment"), std::string::npos) << dec.error().message;
}

TEST(FbaDct, TruncatedAndCorruptedStreamsGiveErrorsNotCrashes) {
  auto t = ReadBapFile(kBapDir + "/vreng-2025/nak.bap", {}, nullptr);
  ASSERT_TRUE(t.ok());
  FbaEncodeOptions o;
  o.quant = 2;
  o.dct = true;
  auto enc = FbaEncoder(o).Encode(t->ToSequence());
  ASSERT_TRUE(enc.ok()) << enc.error().ToString();
  const std::vector<uint8_t>& full = enc->bytes;
  const size_t stride = std::max<size_t>(1, full.size() / 300);
  for (size_t n = 0; n < full.size(); n += stride) {
    auto dec = FbaDecoder().Decode(full.data(), n);
    EXPECT_FALSE(dec.ok()) << "truncated to " << n << " of " << full.size() << " bytes";
  }
  std::mt19937 rng(11);
  int errors = 0;
  for (int i = 0; i < 300; ++i) {
    std::vector<uint8_t> b = full;
    const size_t pos = 4 + rng() % (b.size() - 4);  // keep the object start code
    b[pos] = static_cast<uint8_t>(b[pos] ^ (1u << (rng() % 8)));
    auto dec = FbaDecoder().Decode(b);
    if (!dec.ok()) {
      ++errors;
      EXPECT_FALSE(dec.error().message.empty());
    }
  }
  EXPECT_GT(errors, 0);
}

TEST(FbaDct, ToolJobAndCommandLinePassTheMode) {
  bonestream::tools::FbaEncodeOptions o;
  o.input = kBapDir + "/vreng-2025/hi.bap";
  o.quant = 2;
  o.dct = true;
  auto r = bonestream::tools::EncodeBapToFba(o);
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  EXPECT_EQ(r->stats["mode"], "dct");
  EXPECT_GT(r->stats["dct_segments"].get<int>(), 0);
  auto dec = FbaDecoder().Decode(r->encoded.bytes);
  ASSERT_TRUE(dec.ok()) << dec.error().ToString();
  EXPECT_EQ(dec->coding_type, 1);

  const fs::path dir = fs::temp_directory_path() / ("fba_dct_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string out = (dir / "hi.fba").string();
  const std::string cmd = std::string(BONESTREAM_BIN_DIR) + "/bap_encode " + o.input + " -o " + out + " --q 2 --mode dct 2>/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  auto bytes = ReadFileBytes(out);
  ASSERT_TRUE(bytes.ok());
  EXPECT_EQ(*bytes, r->encoded.bytes);
  const std::string info = (dir / "info.json").string();
  ASSERT_EQ(std::system((std::string(BONESTREAM_BIN_DIR) + "/bba_info " + out + " --json > " + info).c_str()), 0);
  auto text = ReadFileText(info);
  ASSERT_TRUE(text.ok());
  const nlohmann::json j = nlohmann::json::parse(*text);
  EXPECT_EQ(j["coding"], "dct");
  EXPECT_EQ(j["dct_segments"], dec->dct_segments);
  fs::remove_all(dir);
}
