// Error-driven allocation (SPEC.md §4.1, §7.2): the version-2 header with per-bone step
// shifts (syntax written by hand here, independently of the codec's writer), decoding with
// the shifted steps in both coding modes, the lever rule on a hand-measured skeleton, the
// rate search on a known function, and on the real CMU clip: lever allocation is cheaper
// than uniform steps at the same max joint error.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numbers>

#include "bba_jobs.hpp"
#include "bonestream/codec/bba_decoder.hpp"
#include "bonestream/codec/bba_stream.hpp"
#include "bonestream/codec/bit_writer.hpp"
#include "hand_bba_header.hpp"
#include "bonestream/scene/bba_rate_control.hpp"
#include "rate_search.hpp"

using namespace bonestream;
using namespace bonestream::codec;

namespace {

BbaHeader SmallHeader() {
  BbaHeader h;
  h.frame_rate = 30;
  h.quant = 1;
  h.intra_period = 10;
  h.step.fill(1e-3);
  h.bones = {{5, 0}, {9, 3}, {12, 7}};
  return h;
}

using hand_header::HandHeader;

}  // namespace

TEST(BbaHeaderV2, WriterMatchesTheSyntaxWrittenByHand) {
  BbaHeader h = SmallHeader();
  EXPECT_EQ(SerializeBbaHeader(h), HandHeader(h, 1, {}));  // no shifts: still version 1
  h.bone_step_shift = {0, 3, 20};
  EXPECT_EQ(h.WrittenVersion(), 2u);
  const auto bytes = SerializeBbaHeader(h);
  EXPECT_EQ(bytes, HandHeader(h, 2, {{2, {0, 3, 20}}}));
  auto p = ParseBbaHeader(bytes.data(), bytes.size());
  ASSERT_TRUE(p.ok()) << p.error().ToString();
  EXPECT_EQ(p->version, 2u);
  EXPECT_EQ(p->bone_step_shift, (std::vector<uint8_t>{0, 3, 20}));
  // every truncation fails cleanly
  for (size_t n = 0; n < bytes.size(); ++n) EXPECT_FALSE(ParseBbaHeader(bytes.data(), n).ok()) << n;
}

TEST(BbaHeaderV2, ExtensionRules) {
  const BbaHeader h = SmallHeader();
  // an informative (odd) extension of unknown type is skipped
  auto skip = HandHeader(h, 2, {{7, {4, 4}}, {2, {1, 1, 1}}});
  auto p = ParseBbaHeader(skip.data(), skip.size());
  ASSERT_TRUE(p.ok()) << p.error().ToString();
  EXPECT_EQ(p->bone_step_shift, (std::vector<uint8_t>{1, 1, 1}));
  // an unknown even type changes decoding: unsupported
  auto even = HandHeader(h, 2, {{8, {0}}});  // (6 is interpolation, bba_linear_interpolation_test)
  p = ParseBbaHeader(even.data(), even.size());
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.error().code, ErrorCode::kUnsupported);
  // a length that disagrees with the shifts: corrupt
  auto longer = HandHeader(h, 2, {{2, {1, 1, 1}, 3}});
  p = ParseBbaHeader(longer.data(), longer.size());
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.error().code, ErrorCode::kCorrupt);
  // a shift over 20: out of range
  auto big = HandHeader(h, 2, {{2, {0, 21, 0}}});
  p = ParseBbaHeader(big.data(), big.size());
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.error().code, ErrorCode::kOutOfRange);
  // twice: corrupt
  auto twice = HandHeader(h, 2, {{2, {0, 0, 0}}, {2, {0, 0, 0}}});
  p = ParseBbaHeader(twice.data(), twice.size());
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.error().code, ErrorCode::kCorrupt);
  // type 4 is the entropy coder: 1 = rANS
  auto rans = HandHeader(h, 2, {{4, {1}}});
  p = ParseBbaHeader(rans.data(), rans.size());
  ASSERT_TRUE(p.ok()) << p.error().ToString();
  EXPECT_EQ(p->entropy_coder, BbaEntropyCoder::kRans);
  // version 3: unsupported
  auto v3 = HandHeader(h, 3, {});
  p = ParseBbaHeader(v3.data(), v3.size());
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.error().code, ErrorCode::kUnsupported);
}

TEST(BbaHeaderV2, BoneLevelStepShiftsTheLeverClassesOnly) {
  BbaHeader h = SmallHeader();
  h.quant = 4;  // s(4) = 5
  h.bone_step_shift = {0, 3, 0};
  EXPECT_EQ(h.BoneLevelStep(1, kRb), 1e-3 * 5 * 8);
  EXPECT_EQ(h.BoneLevelStep(1, kSz), 1e-3 * 5 * 8);
  EXPECT_EQ(h.BoneLevelStep(1, kSoAngle), 1e-3 * 5 * 8);
  EXPECT_EQ(h.BoneLevelStep(1, kTx), 1e-3 * 5);   // translation: no lever
  EXPECT_EQ(h.BoneLevelStep(1, kSoX), 1e-3 * 5);  // axis: no shift
  EXPECT_EQ(h.BoneLevelStep(0, kRb), 1e-3 * 5);
}

TEST(BbaHeaderV2, BothModesDecodeWithTheShiftedSteps) {
  for (BbaCodingMode mode : {BbaCodingMode::kPredictive, BbaCodingMode::kDct}) {
    BbaHeader h = SmallHeader();
    h.mode = mode;
    h.bone_step_shift = {0, 4, 9};
    std::vector<BbaSourceFrame> frames(40);
    for (size_t f = 0; f < frames.size(); ++f) {
      frames[f].frame_number = static_cast<uint32_t>(f);
      frames[f].bones.resize(3);
      for (size_t b = 0; b < 3; ++b) {
        frames[f].bones[b][kTx] = 0.3 * std::sin(0.1 * static_cast<double>(f) + static_cast<double>(b));
        frames[f].bones[b][kRa] = 1.1 * std::cos(0.07 * static_cast<double>(f) * static_cast<double>(b + 1));
        frames[f].mask.bones.push_back({static_cast<uint16_t>(b), BoneMask{(1u << kTx) | (1u << kRa)}});
      }
    }
    BbaEncoder enc;
    auto units = enc.Encode(&h, frames);
    ASSERT_TRUE(units.ok()) << units.error().ToString();
    const auto bytes = SerializeBbaHeader(h);
    auto parsed = ParseBbaHeader(bytes.data(), bytes.size());
    ASSERT_TRUE(parsed.ok());
    BbaDecoder d;
    ASSERT_TRUE(d.Init(*parsed).ok());
    std::vector<BbaDecodedFrame> out;
    for (const auto& u : *units) ASSERT_TRUE(DecodeUnitInto(d, u, &out).ok());
    ASSERT_EQ(out.size(), frames.size());
    double worst_coarse = 0;
    for (size_t f = 0; f < out.size(); ++f) {
      for (size_t b = 0; b < 3; ++b) {
        const double rstep = 1e-3 * std::ldexp(1.0, h.bone_step_shift[b]);
        const double tol = mode == BbaCodingMode::kPredictive ? rstep / 2 + 1e-12 : 2 * rstep;
        EXPECT_LE(std::fabs(out[f].bones[b][kRa] - frames[f].bones[b][kRa]), tol) << f << " " << b;
        EXPECT_LE(std::fabs(out[f].bones[b][kTx] - frames[f].bones[b][kTx]), mode == BbaCodingMode::kPredictive ? 5e-4 + 1e-12 : 2e-3);
        if (mode == BbaCodingMode::kPredictive) {
          // on the bone's own grid
          const double level = out[f].bones[b][kRa] / rstep;
          EXPECT_NEAR(level, std::round(level), 1e-6);
        }
        if (b == 2) worst_coarse = std::max(worst_coarse, std::fabs(out[f].bones[b][kRa] - frames[f].bones[b][kRa]));
      }
    }
    // the coarse bone really is coarse: its error is far above the unshifted step
    EXPECT_GT(worst_coarse, 1e-2);
  }
}

TEST(LeverAllocation, HandMeasuredChain) {
  // root at the origin, a child 1 up, a grandchild 2 further up, and a leaf (End Site) 0.5
  // to the side of the grandchild; height 3 (y extent), floor lever 3/64.
  scene::Skeleton s;
  auto add = [&](int id, int parent, glm::dvec3 offset, bool end_site) {
    scene::Bone b;
    b.id = id;
    b.parent = parent;
    b.rest.translation = offset;
    b.end_site = end_site;
    if (!end_site) b.animated = BoneMask{(1u << kRa) | (1u << kRb) | (1u << kRc)};
    s.bones.push_back(b);
  };
  add(0, -1, {0, 0, 0}, false);
  add(1, 0, {0, 1, 0}, false);
  add(2, 1, {0, 2, 0}, false);
  add(3, 2, {0.5, 0, 0}, true);
  const auto lever = scene::BoneLevers(s);
  EXPECT_NEAR(lever[0], std::sqrt(9.25), 1e-12);  // to the leaf at (0.5, 3, 0)
  EXPECT_NEAR(lever[1], std::sqrt(4.25), 1e-12);
  EXPECT_NEAR(lever[2], 0.5, 1e-12);
  EXPECT_EQ(lever[3], 0.0);
  // shifts: round(log2(3.041 / L)): 0, round(log2(1.475) = 0.56) = 1, round(log2(6.08) = 2.6) = 3;
  // the End Site is not animated
  EXPECT_EQ(scene::LeverStepShifts(s), (std::vector<uint8_t>{0, 1, 3, 0}));
}

TEST(RateSearch, FindsTheBoundaryOfAKnownFunction) {
  // error = 0.01 * scale, rate = 100 / (1 + log2(1 + scale)): the largest scale with error
  // <= 0.05 is 5, and the cheapest feasible point is there.
  scene::BbaRateSearchJob job;
  job.target.max_error = 0.05;
  job.target.search_key_frames = false;
  job.target.search_prediction_order = false;
  job.iterations = 20;
  job.evaluate = [](const scene::BbaEncodeSettings& s) -> Result<scene::BbaRatePoint> {
    return scene::BbaRatePoint{100.0 / (1.0 + std::log2(1.0 + s.step_scale)), 0.01 * s.step_scale};
  };
  auto r = job.Run();
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  EXPECT_TRUE(r->met);
  EXPECT_NEAR(r->settings.step_scale, 5.0, 5.0 * 1e-4);
  EXPECT_LE(r->point.max_error, 0.05);
  EXPECT_EQ(r->evaluations, 21u);
  // the converse: the most exact point within 30 kbit/s: 1 + log2(1 + s) = 100/30
  job.target = {};
  job.target.kbps = 30.0;
  job.target.search_key_frames = false;
  job.target.search_prediction_order = false;
  r = job.Run();
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r->met);
  const double expect = std::exp2(100.0 / 30.0 - 1.0) - 1.0;
  EXPECT_NEAR(r->settings.step_scale, expect, expect * 1e-4);
  EXPECT_LE(r->point.kbps, 30.0);
  // unreachable: not met, and says what it reached
  job.target = {};
  job.target.max_error = 1e-9;
  job.target.search_prediction_order = false;
  job.target.search_key_frames = false;
  r = job.Run();
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r->met);
  EXPECT_GT(r->point.max_error, 1e-9);
  // both targets or none: invalid
  job.target.kbps = 3;
  EXPECT_FALSE(job.Validate().ok());
}

TEST(RateSearch, ALaterCandidateWhoseBoundaryIsOutsideTheBracketGetsTheWholeInterval) {
  // Two candidates (prediction order 1, then 2): order 1's error is 0.01 * scale (boundary 5),
  // order 2's 0.001 * scale (boundary 50, log2 50 - log2 5 = 3.3 far beyond the bracket of
  // +-32 grid steps of 20 / 2^20). Order 2 is searched in the bracket first; its far end meets
  // the target, so the whole interval is searched: 21 + (1 + 21) evaluations, scale 50.
  scene::BbaRateSearchJob job;
  job.target.max_error = 0.05;
  job.target.search_key_frames = false;
  job.iterations = 20;
  job.evaluate = [](const scene::BbaEncodeSettings& s) -> Result<scene::BbaRatePoint> {
    const double k = s.prediction_order == 1 ? 0.01 : 0.001;
    return scene::BbaRatePoint{100.0 / (1.0 + std::log2(1.0 + s.step_scale)), k * s.step_scale};
  };
  auto r = job.Run();
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  EXPECT_EQ(r->settings.prediction_order, 2);
  EXPECT_NEAR(r->settings.step_scale, 50.0, 50.0 * 1e-4);
  EXPECT_LE(r->point.max_error, 0.05);
  EXPECT_EQ(r->evaluations, 21u + 22u);
  // the same boundary for both (order 2 no better): order 2 stays in the bracket, 1 + 1 + 6
  job.evaluate = [](const scene::BbaEncodeSettings& s) -> Result<scene::BbaRatePoint> {
    return scene::BbaRatePoint{100.0 / (1.0 + std::log2(1.0 + s.step_scale)), 0.01 * s.step_scale};
  };
  r = job.Run();
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->settings.prediction_order, 1);
  EXPECT_NEAR(r->settings.step_scale, 5.0, 5.0 * 1e-4);
  EXPECT_EQ(r->evaluations, 21u + 8u);
}

TEST(RateSearch, LeverAllocationIsCheaperAtTheSameErrorOnCmu) {
  auto clip = tools::LoadSkeletalClip(BONESTREAM_SOURCE_DIR "/data/cmu_01_01.bvh");
  ASSERT_TRUE(clip.ok()) << clip.error().ToString();
  const double target = 0.0005 * clip->skeleton.Height();  // 0.05 % of the height
  double kbps[2] = {0, 0};
  for (int lever = 0; lever < 2; ++lever) {
    tools::BbaEncodeSettings base;
    base.allocation = lever ? scene::BbaAllocation::kLever : scene::BbaAllocation::kUniform;
    tools::RateSearchRequest req;
    req.max_error = std::to_string(target);
    req.search_key_frames = false;
    req.search_prediction_order = false;
    auto r = tools::SearchEncodeSettings(*clip, base, req);
    ASSERT_TRUE(r.ok()) << r.error().ToString();
    ASSERT_TRUE(r->result.met);
    EXPECT_LE(r->result.point.max_error, target);
    // the reported point is what an encode with the chosen settings gives
    auto again = tools::EncodeClipToBba(*clip, r->result.settings);
    ASSERT_TRUE(again.ok());
    EXPECT_EQ(again->error.max_err, r->result.point.max_error);
    EXPECT_EQ(again->file.header.WrittenVersion(), lever ? 2u : 1u);
    kbps[lever] = r->result.point.kbps;
  }
  // measured 2026-12-16: see bench/RESULTS.md; the lever allocation must save at least 10 %
  EXPECT_LT(kbps[1], 0.9 * kbps[0]) << "uniform " << kbps[0] << " lever " << kbps[1];
}

TEST(RateSearch, AutoIntraPeriodByHand) {
  scene::BbaIntraRefresh r{.enabled = true, .frame_rate = 30, .max_seconds = 4, .intra_share = 0.02};
  // 1 + ceil(2000 * 0.98 / (0.02 * 270)) = 1 + ceil(362.96) = 364 frames, capped at 4 s = 120
  EXPECT_EQ(scene::AutoIntraPeriod(r, 2000, 270), 120);
  r.max_seconds = 20;
  EXPECT_EQ(scene::AutoIntraPeriod(r, 2000, 270), 364);
  // 1 + ceil(100 * 0.98 / 5.4) = 1 + 19 = 20 frames: below one second, so 30
  EXPECT_EQ(scene::AutoIntraPeriod(r, 100, 270), 30);
  // no predicted units: the cap
  EXPECT_EQ(scene::AutoIntraPeriod(r, 100, 0), 600);
  r.intra_share = 0.5;  // 1 + ceil(1000 * 0.5 / (0.5 * 10)) = 101
  EXPECT_EQ(scene::AutoIntraPeriod(r, 1000, 10), 101);
  // the defaults (SPEC.md §7.2): 2 %, capped at 10 s: 364 frames at 30 fps stay 300
  const scene::BbaIntraRefresh d{.enabled = true, .frame_rate = 30};
  EXPECT_EQ(scene::AutoIntraPeriod(d, 2000, 270), 300);
  // 1 + ceil(2000 * 0.98 / (0.02 * 500)) = 1 + 196 = 197 frames (6.6 s: the old 4 s cap gave 120)
  EXPECT_EQ(scene::AutoIntraPeriod(d, 2000, 500), 197);
}

// A model of a stream: N frames, one intra unit of I bits per period, predicted units of p
// bits; error 0.01 * scale plus 0.004 per shift step of bone 0 (bone 1's shifts cost no error
// and save 1 %: bone 1 moves no joint that matters).
struct ModelStream {
  int frames = 300;
  double fps = 30, intra_bits = 3000, predicted_bits = 100;
  scene::BbaRatePoint operator()(const scene::BbaEncodeSettings& s) const {
    const int period = s.intra_period < 0 ? static_cast<int>(fps) : s.intra_period;
    const int intra = (frames + period - 1) / period;
    double bits = intra * intra_bits + (frames - intra) * predicted_bits / (1.0 + std::log2(1.0 + s.step_scale));
    double err = 0.01 * s.step_scale;
    if (!s.bone_step_shift_delta.empty()) {
      err += 0.004 * s.bone_step_shift_delta[0];
      bits *= std::pow(0.99, s.bone_step_shift_delta[1]);
    }
    const double p = bits / (frames / fps) / 1000.0;
    return {p, err, intra_bits, predicted_bits};
  }
};

TEST(RateSearch, IntraRefreshAndBoneRefinementOnAModel) {
  const ModelStream model;
  scene::BbaRateSearchJob job;
  job.target.max_error = 0.05;
  job.target.search_key_frames = false;
  job.target.search_prediction_order = false;
  job.iterations = 20;
  job.evaluate = [&](const scene::BbaEncodeSettings& s) -> Result<scene::BbaRatePoint> { return model(s); };
  auto plain = job.Run();
  ASSERT_TRUE(plain.ok()) << plain.error().ToString();
  EXPECT_EQ(plain->settings.intra_period, -1);
  EXPECT_EQ(plain->evaluations, 21u);
  // intra refresh: 1 + ceil(3000 * 0.98 / 2) = 1471 frames, capped at 4 s = 120; one more
  // search, in the bracket of +-32 grid steps (grid 20 / 2^20) around the best scale: its far
  // end (scale 5 * 2^(32 grid) > 5: error over 0.05) measured first, then 1 + 6 halvings
  job.intra_refresh = {.enabled = true, .frame_rate = 30, .max_seconds = 4, .intra_share = 0.02};
  auto refreshed = job.Run();
  ASSERT_TRUE(refreshed.ok());
  EXPECT_EQ(refreshed->settings.intra_period, 120);
  EXPECT_EQ(refreshed->evaluations, 21u + 8u);
  // the bracket reaches the same grid resolution: the scale within one grid step of 5
  EXPECT_NEAR(std::log2(refreshed->settings.step_scale), std::log2(5.0), 20.0 / std::exp2(20));
  EXPECT_LT(refreshed->point.kbps, plain->point.kbps);
  EXPECT_LE(refreshed->point.max_error, 0.05);
  // refinement: bone 0 costs error (rejected: the scale sits at the target), bone 1 is free
  // (taken once per pass); pass 1 tries both bones, pass 2 only bone 1 (taken in pass 1)
  job.refine_bones = {0, 1};
  job.bone_count = 3;
  job.refine_passes = 2;
  auto refined = job.Run();
  ASSERT_TRUE(refined.ok());
  EXPECT_EQ(refined->settings.bone_step_shift_delta, (std::vector<int>{0, 2, 0}));
  EXPECT_EQ(refined->evaluations, 29u + 2u + 1u);
  EXPECT_NEAR(refined->point.kbps, refreshed->point.kbps * 0.99 * 0.99, 1e-9);
  EXPECT_LE(refined->point.max_error, 0.05);
  // a bone beyond the count is refused
  job.refine_bones = {3};
  EXPECT_FALSE(job.Validate().ok());
}

TEST(RateSearch, KeepsTheChosenEncodeAndTheNewLeversPayOnCmu_slow) {
  auto clip = tools::LoadSkeletalClip(BONESTREAM_SOURCE_DIR "/data/cmu_01_01.bvh");
  ASSERT_TRUE(clip.ok()) << clip.error().ToString();
  clip->motion.frames.resize(240);  // 2 s (a bounded test: ~70 encodes)
  const double target = 0.005 * clip->skeleton.Height();  // 0.5 % of the height
  tools::BbaEncodeSettings base;
  base.allocation = scene::BbaAllocation::kLever;
  base.prediction_order = 1;
  base.keyframe_tolerance = 0.5 * target;
  tools::RateSearchRequest req;
  req.max_error = "0.5%";
  req.search_key_frames = false;
  req.search_prediction_order = false;
  auto plain = tools::SearchEncodeSettings(*clip, base, req);
  ASSERT_TRUE(plain.ok()) << plain.error().ToString();
  req.auto_intra_period = true;
  req.refine_bones = true;
  auto tuned = tools::SearchEncodeSettings(*clip, base, req);
  ASSERT_TRUE(tuned.ok()) << tuned.error().ToString();
  for (const auto* r : {&*plain, &*tuned}) {
    ASSERT_TRUE(r->result.met);
    EXPECT_LE(r->result.point.max_error, target);
    // the kept encode is the chosen one: a fresh encode of its settings gives the same bytes
    ASSERT_TRUE(r->report.has_value());
    auto again = tools::EncodeClipToBba(*clip, r->result.settings);
    ASSERT_TRUE(again.ok());
    EXPECT_EQ(codec::SerializeBbaFile(again->file), codec::SerializeBbaFile(r->report->file));
    EXPECT_EQ(again->error.max_err, r->result.point.max_error);
  }
  // 240 frames at 120 fps: the period grows past one second, and the tuned stream is smaller
  EXPECT_GT(tuned->result.settings.intra_period, 120);
  EXPECT_LT(tuned->result.point.kbps, plain->result.point.kbps);
}

TEST(KeyFrames, OnTheDecodedMotionTheToleranceBoundsTheFinalError) {
  // Key frames chosen on the decoded motion: every interpolated frame of the stream is within
  // the tolerance of the source (quantization included), every kept frame has the dense
  // encode's error; so the stream's max error is at most max(tolerance, dense max error).
  auto clip = tools::LoadSkeletalClip(BONESTREAM_SOURCE_DIR "/data/cmu_01_01.bvh");
  ASSERT_TRUE(clip.ok()) << clip.error().ToString();
  clip->motion.frames.resize(200);
  tools::BbaEncodeSettings s;
  s.quant = 1;
  s.step_scale = 16;  // a coarse stream: quantization error of the same order as the tolerance
  s.allocation = scene::BbaAllocation::kLever;
  auto dense = tools::EncodeClipToBba(*clip, s);
  ASSERT_TRUE(dense.ok()) << dense.error().ToString();
  const double tolerance = dense->error.max_err;  // the quantization error itself
  s.keyframe_tolerance = tolerance;
  s.keyframes_on_decoded = true;
  auto joint = tools::EncodeClipToBba(*clip, s);
  ASSERT_TRUE(joint.ok()) << joint.error().ToString();
  EXPECT_LT(joint->key_frames, 200u);
  EXPECT_LE(joint->error.max_err, tolerance);
  // the same tolerance on the source motion gives no such bound (interpolation and
  // quantization errors add up): it is at least as large
  s.keyframes_on_decoded = false;
  auto source = tools::EncodeClipToBba(*clip, s);
  ASSERT_TRUE(source.ok());
  EXPECT_GE(source->error.max_err, joint->error.max_err);
}

TEST(RateSearch, ParseMaxError) {
  EXPECT_EQ(*tools::ParseMaxError("0.25", 10), 0.25);
  EXPECT_EQ(*tools::ParseMaxError("5%", 10), 0.5);
  for (const char* bad : {"", "%", "abc", "-1", "0", "1e999", "2%%"}) EXPECT_FALSE(tools::ParseMaxError(bad, 10).ok()) << bad;
}

namespace {

// One root bone animated in x: its joint position is (x, 0, 0).
scene::Skeleton OneTranslatedBone() {
  scene::Skeleton s;
  scene::Bone b;
  b.id = 0;
  b.animated = BoneMask{1u << kTx};
  s.bones.push_back(b);
  return s;
}

scene::Motion XMotion(const std::vector<double>& xs) {
  scene::Motion m;
  for (double x : xs) {
    scene::Pose p(1);
    p[0].fill(0.0);
    p[0][kTx] = x;
    m.frames.push_back(p);
  }
  return m;
}

// The worst joint error over every frame when only `keys` are kept from `keys_from` and the
// rest are interpolated linearly (x only), worked out here without the library's FK.
double WorstXError(const scene::Motion& truth, const scene::Motion& keys_from, const std::vector<size_t>& keys) {
  double worst = 0.0;
  for (size_t k = 0; k + 1 < keys.size(); ++k) {
    const size_t a = keys[k], b = keys[k + 1];
    for (size_t f = a; f <= b; ++f) {
      const double t = static_cast<double>(f - a) / static_cast<double>(b - a);
      const double x = keys_from.frames[a][0][kTx] * (1 - t) + keys_from.frames[b][0][kTx] * t;
      worst = std::max(worst, std::abs(x - truth.frames[f][0][kTx]));
    }
  }
  return worst;
}

}  // namespace

TEST(KeyFrames, FewestSkipsAFrameWhoseQuantizedPoseIsBeyondTheTolerance) {
  // Source x = 0 1 2 2 2 (a kink at frame 2); decoded frame 2 is off by 0.8 > tolerance 0.6.
  // Greedy from 0: (0, 3) fails (frame 2 interpolates to 1.33), so frame 2 becomes a key and
  // the stream's error is 0.8. Fewest: frame 2 is not a key when a path around it exists:
  // 0, 1, 3, 4 (frame 2 interpolated between 1 and 3: 1.5, error 0.5).
  const scene::Skeleton s = OneTranslatedBone();
  const scene::Motion truth = XMotion({0, 1, 2, 2, 2});
  const scene::Motion decoded = XMotion({0, 1, 2.8, 2, 2});
  const auto greedy = scene::SelectKeyFrames(s, truth, decoded, 0.6, 16, scene::KeyFrameSelection::kGreedy);
  const auto fewest = scene::SelectKeyFrames(s, truth, decoded, 0.6, 16, scene::KeyFrameSelection::kFewest);
  EXPECT_EQ(greedy, (std::vector<size_t>{0, 2, 4}));
  EXPECT_NEAR(WorstXError(truth, decoded, greedy), 0.8, 1e-12);
  EXPECT_EQ(fewest, (std::vector<size_t>{0, 1, 3, 4}));
  EXPECT_NEAR(WorstXError(truth, decoded, fewest), 0.5, 1e-12);
}

TEST(KeyFrames, FewestNeverKeepsMoreThanGreedyOnTheSource) {
  // On the source motion every frame's own pose is exact, so the greedy chain is one of the
  // paths the dynamic programming chooses from: at every tolerance it keeps no more frames,
  // and its gaps (checked here by hand-coded interpolation) meet the tolerance and the
  // maximum gap. The motion has ramps, a plateau and a drop.
  const scene::Skeleton s = OneTranslatedBone();
  const scene::Motion m = XMotion({0, 1, 2, 3, 3, 3, 3, 3, 0, 0, 0, 0.5, 1, 1.5, 2});
  for (double tol : {0.05, 0.3, 1.0, 2.0}) {
    const auto greedy = scene::SelectKeyFrames(s, m, tol, 8, scene::KeyFrameSelection::kGreedy);
    const auto fewest = scene::SelectKeyFrames(s, m, tol, 8, scene::KeyFrameSelection::kFewest);
    EXPECT_LE(fewest.size(), greedy.size()) << tol;
    EXPECT_LE(WorstXError(m, m, fewest), tol + 1e-12) << tol;
    EXPECT_EQ(fewest.front(), 0u);
    EXPECT_EQ(fewest.back(), m.frames.size() - 1);
    for (size_t k = 1; k < fewest.size(); ++k) EXPECT_LE(fewest[k] - fewest[k - 1], 8u);
  }
}

TEST(KeyFrames, FewestOnTheDecodedCmuMotionNeverCostsMoreThanGreedy) {
  // Real data (CMU 01_01, 30 fps, 240 frames), a coarse lever stream: key frames chosen on
  // the decoded motion with the stream's own quantization error as the tolerance. The
  // dynamic programming keeps no more frames and no more bytes than greedy, and the real
  // decoder's output is within the tolerance (the project's error metric, DESIGN.md §4).
  auto clip = tools::LoadSkeletalClip(BONESTREAM_SOURCE_DIR "/data/cmu_01_01.bvh");
  ASSERT_TRUE(clip.ok()) << clip.error().ToString();
  scene::Motion every4;
  every4.frame_time = 4 * clip->motion.frame_time;
  for (size_t f = 0; f < clip->motion.frames.size() && every4.frames.size() < 240; f += 4) every4.frames.push_back(clip->motion.frames[f]);
  clip->motion = every4;
  tools::BbaEncodeSettings s;
  s.quant = 1;
  s.step_scale = 16;
  s.allocation = scene::BbaAllocation::kLever;
  auto dense = tools::EncodeClipToBba(*clip, s);
  ASSERT_TRUE(dense.ok()) << dense.error().ToString();
  for (double factor : {1.0, 2.0}) {
    const double tolerance = factor * dense->error.max_err;
    s.keyframe_tolerance = tolerance;
    s.keyframes_on_decoded = true;
    s.keyframe_selection = scene::KeyFrameSelection::kGreedy;
    auto greedy = tools::EncodeClipToBba(*clip, s);
    s.keyframe_selection = scene::KeyFrameSelection::kFewest;
    auto fewest = tools::EncodeClipToBba(*clip, s);
    ASSERT_TRUE(greedy.ok() && fewest.ok());
    EXPECT_LT(fewest->key_frames, 240u);
    EXPECT_LE(fewest->key_frames, greedy->key_frames) << factor;
    EXPECT_LE(fewest->bytes, greedy->bytes) << factor;
    EXPECT_LE(fewest->error.max_err, tolerance) << factor;
  }
}
