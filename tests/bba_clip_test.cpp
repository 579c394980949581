// The BBA jobs on the real CMU clip: error targets, lossless Q = 0, key frames, seeking,
// BVH round trip through the decoder.
#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "bba_jobs.hpp"
#include "cmu_clip.hpp"
#include "bonestream/codec/bba_container.hpp"
#include "bonestream/scene/bvh.hpp"

using namespace bonestream;
using namespace bonestream::tools;

namespace {

const SkeletalClip& Clip() { return test_data::CmuClip(); }

}  // namespace

TEST(BbaClip, Q1StaysUnderFiveHundredthsOfAPercentOfHeight) {
  BbaEncodeSettings s;
  s.quant = 1;
  auto r = EncodeClipToBba(Clip(), s);
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  EXPECT_EQ(r->frames, Clip().motion.frames.size());
  EXPECT_LT(r->error.err_pct_height, 0.05);
  EXPECT_GT(r->error.max_err, 0.0);
  EXPECT_LT(r->bytes, 2000000u / 4);  // far below the BVH text
  // an independent check of the error: decode the written bytes and compare world joints
  const auto bytes = codec::SerializeBbaFile(r->file);
  auto file = codec::ParseBbaFile(bytes.data(), bytes.size(), "mem.bba");
  ASSERT_TRUE(file.ok());
  auto decoded = DecodeBbaToClip(*file);
  ASSERT_TRUE(decoded.ok());
  double worst = 0;
  const auto& sk = Clip().skeleton;
  for (size_t f = 0; f < Clip().motion.frames.size(); f += 97) {
    const auto a = scene::JointPositions(sk, Clip().motion.frames[f]);
    const auto b = scene::JointPositions(decoded->skeleton, decoded->motion.frames[f]);
    for (size_t j = 0; j < a.size(); ++j) worst = std::max(worst, glm::distance(a[j], b[j]));
  }
  EXPECT_LE(worst, r->error.max_err + 1e-12);
  EXPECT_LT(worst / sk.Height(), 0.0005);
}

TEST(BbaClip, ErrorGrowsWithQAndRateFalls) {
  double last_err = -1, last_kbps = 1e9;
  for (int q : {1, 4, 16, 31}) {
    BbaEncodeSettings s;
    s.quant = q;
    auto r = EncodeClipToBba(Clip(), s);
    ASSERT_TRUE(r.ok());
    EXPECT_GT(r->error.max_err, last_err) << q;
    EXPECT_LT(r->kbps, last_kbps) << q;
    last_err = r->error.max_err;
    last_kbps = r->kbps;
  }
}

TEST(BbaClip, Q0IsLosslessAtTheSourcePrecision) {
  BbaEncodeSettings s;
  s.quant = 0;
  auto r = EncodeClipToBba(Clip(), s);
  ASSERT_TRUE(r.ok());
  auto decoded = DecodeBbaToClip(r->file);
  ASSERT_TRUE(decoded.ok());
  // the decoded BVH text holds the source's values at its 4 decimals (a "-0.0000" of the
  // source comes back as "0.0000": equal numbers, so compare the numbers)
  std::istringstream a(scene::FormatBvh(Clip().skeleton, Clip().motion, Clip().decimals));
  std::istringstream b(scene::FormatBvh(decoded->skeleton, decoded->motion, Clip().decimals));
  std::string ta, tb;
  size_t numbers = 0;
  while (a >> ta) {
    ASSERT_TRUE(static_cast<bool>(b >> tb));
    char* end = nullptr;
    const double x = std::strtod(ta.c_str(), &end);
    if (*end == '\0' && !ta.empty() && (std::isdigit(static_cast<unsigned char>(ta.back())))) {
      EXPECT_EQ(x, std::strtod(tb.c_str(), nullptr)) << ta << " vs " << tb;
      ++numbers;
    } else {
      EXPECT_EQ(ta, tb);
    }
  }
  EXPECT_FALSE(static_cast<bool>(b >> tb));
  EXPECT_GT(numbers, 600u * 96u);
}

TEST(BbaClip, KeyFramesStayWithinTheTolerance) {
  const double tol = 0.005 * Clip().skeleton.Height();
  BbaEncodeSettings s;
  s.quant = 1;
  s.keyframe_tolerance = tol;
  auto r = EncodeClipToBba(Clip(), s);
  ASSERT_TRUE(r.ok());
  EXPECT_LT(r->key_frames, r->frames / 2);
  BbaEncodeSettings dense;
  auto full = EncodeClipToBba(Clip(), dense);
  ASSERT_TRUE(full.ok());
  // tolerance plus the quantization error of the dense stream (with a small margin for the
  // interpolation of quantized key frames)
  EXPECT_LE(r->error.max_err, tol + 2 * full->error.max_err);
  EXPECT_LT(r->kbps, full->kbps / 2);
}

TEST(BbaClip, DecodedBvhKeepsTheHierarchy) {
  BbaEncodeSettings s;
  auto r = EncodeClipToBba(Clip(), s);
  ASSERT_TRUE(r.ok());
  auto decoded = DecodeBbaToClip(r->file);
  ASSERT_TRUE(decoded.ok());
  auto reparsed = scene::ParseBvh(scene::FormatBvh(decoded->skeleton, decoded->motion, 6), "decoded.bvh");
  ASSERT_TRUE(reparsed.ok()) << reparsed.error().ToString();
  const auto& a = Clip().skeleton.bones;
  const auto& b = reparsed->skeleton.bones;
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].name, b[i].name);
    EXPECT_EQ(a[i].parent, b[i].parent);
    EXPECT_EQ(a[i].channels, b[i].channels);
    EXPECT_EQ(a[i].end_site, b[i].end_site);
    EXPECT_NEAR(glm::distance(a[i].rest.translation, b[i].rest.translation), 0.0, 1e-9);
  }
  EXPECT_NEAR(reparsed->motion.frame_time, Clip().motion.frame_time, 1e-9);
  EXPECT_EQ(reparsed->motion.frames.size(), Clip().motion.frames.size());
}

TEST(BbaClip, SeekingDecodesTheSameFrames) {
  BbaEncodeSettings s;
  auto r = EncodeClipToBba(Clip(), s);
  ASSERT_TRUE(r.ok());
  auto all = DecodeBbaToClip(r->file);
  const uint32_t unit = r->file.SeekUnit(1000);
  ASSERT_GT(unit, 0u);
  auto tail = DecodeBbaToClip(r->file, unit);
  ASSERT_TRUE(all.ok() && tail.ok());
  const size_t first = r->file.units[unit].frame_number;
  ASSERT_EQ(tail->motion.frames.size(), all->motion.frames.size() - first);
  for (size_t f = 0; f < tail->motion.frames.size(); f += 50) EXPECT_EQ(tail->motion.frames[f], all->motion.frames[first + f]);
}
