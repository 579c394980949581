// The reference FBA encoder (conformance/reference_fba/, written from the fact sheet and
// SPEC-FBA.md without codec/ code) against the codec: on every real VREng .bap file the codec's
// decoder must give exactly the reference's reconstruction; the two encoders' reconstructions
// agree wherever they made the same intra/P choices (same quantizer); sizes are compared. Plus
// the reference's parts on hand-computed values. conformance/README.md.
#include <gtest/gtest.h>

#include <cstdio>

#include "../conformance/fba_reference_check.hpp"
#include "bonestream/codec/bap_text.hpp"
#include "bonestream/codec/fba_stream.hpp"
#include "ref_arith_encoder.hpp"
#include "ref_bit_writer.hpp"
#include "ref_fba_encoder.hpp"
#include "real_bap_files.hpp"

namespace bonestream::conformance {
namespace {

using namespace reference_fba;

TEST(ReferenceFba, QuantizerFollowsTheSheetFormula) {
  // sheet §8.3 / §21.7: q/2 rounds toward zero, 3q/2 away from zero, odd steps to nearest
  EXPECT_EQ(RefQuant(85, 170), 0);
  EXPECT_EQ(RefQuant(86, 170), 1);
  EXPECT_EQ(RefQuant(255, 170), 2);
  EXPECT_EQ(RefQuant(-255, 170), -2);
  EXPECT_EQ(RefQuant(254, 170), 1);
  EXPECT_EQ(RefQuant(-7, 0), -7);
  EXPECT_EQ(RefDequant(-3, 170), -510);
  EXPECT_EQ(RefDequant(-3, 0), -3);
}

TEST(ReferenceFba, EmptySegmentIsTwoBitsAndStuffingIsTheSheetPattern) {
  RefBits bits;
  RefArithEncoder coder(&bits);
  coder.Flush();
  ASSERT_EQ(bits.size(), 2u);  // sheet §5.3: an empty segment is `01`
  EXPECT_FALSE(bits.at(0));
  EXPECT_TRUE(bits.at(1));
  bits.StartCodeStuffing();  // 2 bits in: 0 then five 1s
  ASSERT_EQ(bits.size(), 8u);
  EXPECT_EQ(bits.Bytes(), std::vector<uint8_t>{0x5F});
  bits.StartCodeStuffing();  // aligned: 0111 1111
  EXPECT_EQ(bits.Bytes(), (std::vector<uint8_t>{0x5F, 0x7F}));
}

TEST(ReferenceFba, ModelHalvesAt16383) {
  RefModel m(3);
  for (int i = 0; i < 16383 - 3; ++i) m.Update(0);
  EXPECT_EQ(m.cum[0], 16383);
  EXPECT_EQ(m.freq[0], 16381);
  m.Update(2);  // halving first: (16381+1)/2, (1+1)/2, (1+1)/2 = 8191, 1, 1; then +1 on symbol 2
  EXPECT_EQ(m.freq, (std::vector<int>{8191, 1, 2}));
  EXPECT_EQ(m.cum, (std::vector<int>{8194, 3, 2, 0}));
}

TEST(ReferenceFba, WorkedSizeExampleOfTheSheet) {
  // sheet §6: group 19 (mask type 3), bap_quant 1: header 19 + quant 5 + types 72 + 6 flag bits
  // + 4 x (83 + 30) range bits = 554 bits before the segment.
  RefFrame f;
  for (int b = 181; b <= 186; ++b) f.bap_mask[static_cast<size_t>(b - 1)] = 1;
  const RefOutput out = RefEncode({f}, RefOptions{});
  ASSERT_TRUE(out.error.empty()) << out.error;
  ASSERT_EQ(out.planes.size(), 1u);
  // 32 start code + 554 + segment (6 symbols of 3721: ~71 bits + flush) + stuffing + 32 end
  const size_t bits = out.bytes.size() * 8;
  EXPECT_GE(bits, 32u + 554u + 60u + 1u + 32u);
  EXPECT_LE(bits, 32u + 554u + 6u * 12u + 20u + 8u + 32u);
  auto d = codec::FbaDecoder().Decode(out.bytes);
  ASSERT_TRUE(d.ok()) << d.error().ToString();
  EXPECT_EQ(CompareWithReference(out, RefOptions{}, *d), "");
}

void SetRate(RefOptions& o, double fps) {
  o.frame_rate = static_cast<int>(fps);
  o.frame_rate_sixteenths = static_cast<int>(std::lround((fps - o.frame_rate) * 16));
}

// The planes where both encoders are in step: since the last plane both coded intra, both made
// the same intra/P choices (so the same quantizer gives the same reconstruction).
std::vector<size_t> InStepPlanes(const RefOutput& out, const std::vector<uint8_t>& codec_bytes) {
  auto codec_planes = codec::FbaDecoder().Decode(codec_bytes);
  EXPECT_TRUE(codec_planes.ok());
  std::vector<size_t> planes;
  if (!codec_planes.ok() || codec_planes->plane_info.size() != out.planes.size()) return planes;
  bool in_step = false;
  for (size_t k = 0; k < out.planes.size(); ++k) {
    const bool ref_intra = out.planes[k].intra, codec_intra = codec_planes->plane_info[k].intra;
    if (ref_intra && codec_intra) in_step = true;
    if (ref_intra != codec_intra) in_step = false;
    if (in_step) planes.push_back(k);
  }
  return planes;
}

struct FileResult {
  size_t ref_bytes = 0, codec_bytes = 0, frames = 0, compared = 0;
};

// One real file at bap_quant q: the codec decodes the reference stream to the reference
// reconstruction; the two encoders refuse the same files; reconstructions agree while in step.
void CrossCheck(const std::string& path, int q, FileResult* total, int* refused) {
  auto text = codec::ReadBapFile(path, {}, nullptr);
  ASSERT_TRUE(text.ok()) << text.error().ToString();
  const codec::BapSequence seq = text->ToSequence();
  if (seq.frames.empty()) return;
  RefOptions o;
  o.bap_quant = q;
  SetRate(o, seq.fps);
  const RefOutput out = RefEncode(ToRefFrames(seq), o);
  codec::FbaEncodeOptions co;
  co.quant = q;
  auto e = codec::FbaEncoder(co).Encode(seq);
  ASSERT_EQ(out.error.empty(), e.ok()) << path << " q " << q << ": reference '" << out.error << "', codec "
                                       << (e.ok() ? "ok" : e.error().ToString());
  if (!e.ok()) {
    ++*refused;
    return;
  }
  auto d = codec::FbaDecoder().Decode(out.bytes);
  ASSERT_TRUE(d.ok()) << path << ": " << d.error().ToString();
  ASSERT_EQ(CompareWithReference(out, o, *d), "") << path << " q " << q;
  ASSERT_EQ(e->recon.size(), out.recon.size()) << path;
  for (size_t k : InStepPlanes(out, e->bytes)) {
    ++total->compared;
    const RefFrame theirs = ToRefFrame(&e->recon[k], nullptr);
    EXPECT_TRUE(theirs.bap == out.recon[k].bap && theirs.bap_mask == out.recon[k].bap_mask)
        << path << " q " << q << " frame " << out.recon[k].number;
  }
  total->frames += out.recon.size();
  total->ref_bytes += out.bytes.size();
  total->codec_bytes += e->bytes.size();
}

TEST(ReferenceFba, RealVrengFilesDecodeToTheReferenceReconstruction) {
  const auto files = RealBapFiles();
  if (files.empty()) GTEST_SKIP() << "no .bap files under " << kBapDir;
  for (int q : {1, 8, 31}) {
    FileResult total;
    int refused = 0;
    for (const auto& path : files) {
      CrossCheck(path, q, &total, &refused);
      if (HasFatalFailure()) return;
    }
    EXPECT_GT(total.frames, 0u);
    EXPECT_GT(total.compared, total.frames * 9 / 10) << "the encoders' intra choices diverge too often";
    std::printf("bap_quant %d: %zu files (%d refused by both), %zu planes, %zu compared, reference %zu bytes, codec %zu bytes (%.2fx)\n", q,
                files.size(), refused, total.frames, total.compared, total.ref_bytes, total.codec_bytes,
                static_cast<double>(total.ref_bytes) / static_cast<double>(total.codec_bytes));
  }
}

// The same on every real VREng .fap file (FAPs only; FAP 1 and 2 where the files set them) at
// fap_quant 1 and 4.
TEST(ReferenceFba, RealVrengFapFilesDecodeToTheReferenceReconstruction) {
  const auto files = RealFapFiles();
  if (files.empty()) GTEST_SKIP() << "no .fap files under " << BONESTREAM_SHARED_DATA;
  for (int q : {1, 4}) {
    size_t planes = 0, compared = 0, ref_bytes = 0, codec_bytes = 0;
    int refused = 0;
    for (const auto& path : files) {
      auto text = codec::ReadFapFile(path, {}, nullptr);
      ASSERT_TRUE(text.ok()) << text.error().ToString();
      if (text->frames.empty()) continue;
      codec::FapSequence seq{text->header.fps, text->frames};
      std::vector<RefFrame> frames;
      for (const auto& f : seq.frames) frames.push_back(ToRefFrame(nullptr, &f));
      RefOptions o;
      o.object_mask = 1;
      o.fap_quant = q;
      SetRate(o, seq.fps);
      const RefOutput out = RefEncode(frames, o);
      codec::FbaEncodeOptions co;
      co.fap_quant = q;
      auto e = codec::FbaEncoder(co).Encode(seq);
      ASSERT_EQ(out.error.empty(), e.ok()) << path << " q " << q << ": reference '" << out.error << "', codec "
                                           << (e.ok() ? "ok" : e.error().ToString());
      if (!e.ok()) {
        ++refused;
        continue;
      }
      auto d = codec::FbaDecoder().Decode(out.bytes);
      ASSERT_TRUE(d.ok()) << path << ": " << d.error().ToString();
      ASSERT_EQ(CompareWithReference(out, o, *d), "") << path << " q " << q;
      ASSERT_EQ(e->face_recon.size(), out.recon.size()) << path;
      for (size_t k : InStepPlanes(out, e->bytes)) {
        ++compared;
        const RefFrame theirs = ToRefFrame(nullptr, &e->face_recon[k]);
        EXPECT_TRUE(theirs.fap == out.recon[k].fap && theirs.fap_mask == out.recon[k].fap_mask && theirs.viseme == out.recon[k].viseme &&
                    theirs.expression == out.recon[k].expression)
            << path << " q " << q << " frame " << out.recon[k].number;
      }
      planes += out.recon.size();
      ref_bytes += out.bytes.size();
      codec_bytes += e->bytes.size();
    }
    EXPECT_GT(planes, 0u);
    EXPECT_GT(compared, planes * 9 / 10);
    std::printf("fap_quant %d: %zu files (%d refused by both), %zu planes, %zu compared, reference %zu bytes, codec %zu bytes (%.2fx)\n", q,
                files.size(), refused, planes, compared, ref_bytes, codec_bytes, static_cast<double>(ref_bytes) / static_cast<double>(codec_bytes));
  }
}

}  // namespace
}  // namespace bonestream::conformance
