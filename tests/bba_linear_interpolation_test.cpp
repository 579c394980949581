// Linear interpolation (header extension 6, SPEC.md §4.1 and §6.5): the extension's syntax
// written by hand here (independently of the codec's writer) and its errors; interpolated,
// extrapolated (concealment) and sampled values against hand-computed lerps, the sign of zero
// included; and the encoder end to end: bap_encode --interpolation linear --max-error E, then
// bba_decode, then the project's error metric on the decoded motion: at most E.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <numbers>
#include <sstream>

#include "../codec/src/bba_frame_interpolator.hpp"
#include "../codec/src/bba_syntax.hpp"
#include "bba_jobs.hpp"
#include "bonestream/codec/bba_container.hpp"
#include "bonestream/codec/bba_decoder.hpp"
#include "bonestream/codec/bba_stream.hpp"
#include "bonestream/codec/bit_writer.hpp"
#include "hand_bba_header.hpp"
#include "tool_test_support.hpp"

using namespace bonestream;
using namespace bonestream::codec;

namespace {

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

BbaHeader SmallHeader() {
  BbaHeader h;
  h.frame_rate = 30;
  h.quant = 1;
  h.intra_period = 10;
  h.step.fill(1e-3);
  h.bones = {{5, 0}, {9, 13}};
  return h;
}

using hand_header::HandHeader;

Result<BbaHeader> Parse(const std::vector<uint8_t>& bytes) { return ParseBbaHeader(bytes.data(), bytes.size()); }

TEST(LinearInterpolation, HeaderExtension6RoundTrips) {
  BbaHeader h = SmallHeader();
  // slerp (the default) is not written: version 1, as before the extension existed
  EXPECT_EQ(h.WrittenVersion(), 1u);
  EXPECT_EQ(SerializeBbaHeader(h), HandHeader(h, 1, {}));
  h.interpolation = BbaInterpolation::kLinear;
  EXPECT_EQ(h.WrittenVersion(), 2u);
  const auto bytes = SerializeBbaHeader(h);
  EXPECT_EQ(bytes, HandHeader(h, 2, {{6, {1}}}));  // type 6, 3 bits, ue(1) = 010
  auto p = Parse(bytes);
  ASSERT_TRUE(p.ok()) << p.error().ToString();
  EXPECT_EQ(p->interpolation, BbaInterpolation::kLinear);
  for (size_t n = 0; n < bytes.size(); ++n) EXPECT_FALSE(ParseBbaHeader(bytes.data(), n).ok()) << n;
  // beside the other extensions, in the writer's order (2, 4, 6)
  h.entropy_coder = BbaEntropyCoder::kRans;
  h.bone_step_shift = {0, 4};
  EXPECT_EQ(SerializeBbaHeader(h), HandHeader(h, 2, {{2, {0, 4}}, {4, {1}}, {6, {1}}}));
  p = Parse(HandHeader(h, 2, {{6, {1}}, {2, {0, 4}}, {4, {1}}}));  // any order reads the same
  ASSERT_TRUE(p.ok()) << p.error().ToString();
  EXPECT_EQ(p->interpolation, BbaInterpolation::kLinear);
  EXPECT_EQ(p->entropy_coder, BbaEntropyCoder::kRans);
  EXPECT_EQ(p->bone_step_shift, (std::vector<uint8_t>{0, 4}));
  // an explicit 0 (which writers omit) is slerp
  p = Parse(HandHeader(SmallHeader(), 2, {{6, {0}}}));
  ASSERT_TRUE(p.ok()) << p.error().ToString();
  EXPECT_EQ(p->interpolation, BbaInterpolation::kSlerp);
}

TEST(LinearInterpolation, HeaderExtension6Errors) {
  const BbaHeader h = SmallHeader();
  auto expect = [](const std::vector<uint8_t>& bytes, ErrorCode code, const std::string& text) {
    auto p = Parse(bytes);
    ASSERT_FALSE(p.ok());
    EXPECT_EQ(p.error().code, code) << p.error().ToString();
    EXPECT_NE(p.error().message.find(text), std::string::npos) << p.error().ToString();
  };
  expect(HandHeader(h, 2, {{6, {1}}, {6, {1}}}), ErrorCode::kCorrupt, "header extension 6 (interpolation) twice");
  expect(HandHeader(h, 2, {{6, {0}}, {6, {1}}}), ErrorCode::kCorrupt, "twice");
  expect(HandHeader(h, 2, {{6, {2}}}), ErrorCode::kUnsupported, "interpolation 2 (0 slerp, 1 linear)");
  expect(HandHeader(h, 2, {{6, {1}, 1}}), ErrorCode::kCorrupt, "interpolation shorter than their extension length");
  expect(HandHeader(h, 2, {{6, {1}, 0, 2}}), ErrorCode::kCorrupt, "interpolation longer than their extension length");
  // an even type nobody knows is still unsupported
  expect(HandHeader(h, 2, {{8, {0}}}), ErrorCode::kUnsupported, "header extension type 8");
}

// Hand-computed: every component is A + (B - A) t, with values whose lerps are exact.
struct LerpCase {
  int c;
  double a, b, want;
};
const double kT = 0.25;
const std::vector<LerpCase> kCases = {
    {kTx, 1.0, 3.0, 1.5},
    {kRa, 3.0, -3.0, 1.5},     // an Euler angle: the lerp, across 0, not the short way over pi
    {kRb, 0.5, 1.5, 0.75},
    {kRc, -0.0, -0.0, 0.0},    // -0 - -0 = +0; -0 + +0 = +0: the key frames' -0 is not kept
    {kSx, 0.0, -0.0, 0.0},     // -0 - +0 = -0, -0 * t = -0, +0 + -0 = +0
    {kSy, -0.0, 0.0, 0.0},     // +0 - -0 = +0, -0 + +0 = +0
    {kSoX, 1.0, 0.0, 0.75},    // the scaleOrientation axis lerped as numbers (not renormalized)
    {kSoY, 0.0, 1.0, 0.25},
    {kSoAngle, 0.5, 2.5, 1.0},
    {kCz, -2.0, 2.0, -1.0},
};

void ExpectHandLerps(const BoneValues& r, const std::string& what) {
  for (const auto& k : kCases) {
    EXPECT_TRUE(SameBits(r[k.c], k.want)) << what << " component " << k.c << ": " << r[k.c] << " (sign " << std::signbit(r[k.c])
                                          << "), expected " << k.want;
  }
}

TEST(LinearInterpolation, ValuesAreTheHandComputedLerps) {
  BoneValues a{}, b{};
  for (const auto& k : kCases) {
    a[k.c] = k.a;
    b[k.c] = k.b;
  }
  for (int order : {0, 13, 22}) ExpectHandLerps(InterpolateBoneValues(a, b, kT, order, BbaInterpolation::kLinear), "bone values");
  // the slerp of the same keys is another thing (the default path still runs)
  const BoneValues slerp = InterpolateBoneValues(a, b, kT, 0);
  EXPECT_NE(slerp[kRa], 1.5);
  // whole frames: bba::InterpolateFrame and the gap interpolator, on a linear header
  BbaHeader h = SmallHeader();
  h.interpolation = BbaInterpolation::kLinear;
  h.muscles = {{3}};
  BbaDecodedFrame fa, fb;
  fa.bones = {a, b};
  fb.bones = {b, a};
  fa.muscles = {MuscleValues{{0.0, 1.0, 2.0}, {1.0}, {0.5}}};
  fb.muscles = {MuscleValues{{4.0, 1.0, -2.0}, {0.0}, {1.5}}};
  BbaDecodedFrame out, gap;
  bba::InterpolateFrame(h, fa, fb, kT, &out);
  ExpectHandLerps(out.bones[0], "InterpolateFrame");
  EXPECT_TRUE(SameBits(out.bones[1][kTx], 2.5));  // 3 + (1 - 3) / 4
  EXPECT_EQ(out.muscles[0].control_points, (std::vector<double>{1.0, 1.0, 1.0}));
  EXPECT_EQ(out.muscles[0].weights, (std::vector<double>{0.75}));
  EXPECT_EQ(out.muscles[0].knots, (std::vector<double>{0.75}));
  bba::FrameInterpolator interp;
  interp.Prepare(h, fa, fb);
  gap.bones.resize(2);
  interp.Interpolate(kT, &gap);
  ExpectHandLerps(gap.bones[0], "FrameInterpolator");
  for (int c = 0; c < kBoneComponents; ++c) EXPECT_TRUE(SameBits(gap.bones[1][c], out.bones[1][c])) << c;
  EXPECT_EQ(gap.muscles[0].control_points, out.muscles[0].control_points);
  // t > 1 (concealment) extrapolates the same way: 1 + 2 * 1.5 = 4
  bba::InterpolateFrame(h, fa, fb, 1.5, &out);
  EXPECT_TRUE(SameBits(out.bones[0][kTx], 4.0));
  EXPECT_TRUE(SameBits(out.bones[0][kRa], -6.0));  // not wrapped into [-pi, pi]
}

// A stream of two bones with key frames 0, 1, 4, 6 (gaps of 2 and 1 frames), the first
// angle of bone 0 going 0.5, 1.0, 2.5, 3.5 (past pi, unwrapped by the encoder).
std::vector<BbaSourceFrame> GapFrames(const BbaHeader& h) {
  std::vector<BbaSourceFrame> frames;
  const std::vector<uint32_t> numbers = {0, 1, 4, 6};
  const std::vector<double> angle = {0.5, 1.0, 2.5, 3.5};
  for (size_t i = 0; i < numbers.size(); ++i) {
    BbaSourceFrame f;
    f.frame_number = numbers[i];
    f.bones.assign(h.bones.size(), BoneValues{});
    f.bones[0][kTx] = 0.25 * static_cast<double>(i);
    f.bones[0][kRa] = angle[i] > std::numbers::pi ? angle[i] - 2 * std::numbers::pi : angle[i];
    f.bones[0][kRb] = 0.125 * static_cast<double>(i);
    f.bones[1][kRc] = -0.5 * static_cast<double>(i);
    f.mask.bones = {{0, BoneMask{0x19}}, {1, BoneMask{0x20}}};
    frames.push_back(f);
  }
  return frames;
}

BbaFile EncodeGaps(BbaInterpolation interpolation) {
  BbaHeader h = SmallHeader();
  h.interpolation = interpolation;
  BbaEncoderOptions o;
  o.keep_masks = true;
  BbaEncoder enc(o);
  auto units = enc.Encode(&h, GapFrames(h));
  EXPECT_TRUE(units.ok()) << units.error().ToString();
  BbaFile file;
  file.header = h;
  if (units.ok()) file.units = *units;
  return file;
}

TEST(LinearInterpolation, DecoderFillsGapsConcealsAndSamplesWithTheLerp) {
  const BbaFile file = EncodeGaps(BbaInterpolation::kLinear);
  ASSERT_EQ(file.header.interpolation, BbaInterpolation::kLinear);
  // through the container and back
  auto parsed = ParseBbaFile(SerializeBbaFile(file).data(), SerializeBbaFile(file).size(), "linear.bba");
  ASSERT_TRUE(parsed.ok()) << parsed.error().ToString();
  auto out = DecodeBbaUnits(*parsed);
  ASSERT_TRUE(out.ok()) << out.error().ToString();
  ASSERT_EQ(out->size(), 7u);
  const auto& f = *out;
  EXPECT_TRUE(f[2].interpolated && f[3].interpolated && f[5].interpolated);
  EXPECT_GT(f[6].bones[0][kRa], std::numbers::pi);  // the key angle as unwrapped
  auto lerp = [&](size_t a, size_t b, size_t i, int bone, int c) {
    const double t = static_cast<double>(f[i].frame_number - f[a].frame_number) / static_cast<double>(f[b].frame_number - f[a].frame_number);
    return f[a].bones[bone][c] + (f[b].bones[bone][c] - f[a].bones[bone][c]) * t;
  };
  for (auto [a, b, i] : {std::array<size_t, 3>{1, 4, 2}, {1, 4, 3}, {4, 6, 5}}) {
    for (int bone = 0; bone < 2; ++bone) {
      for (int c = 0; c < kBoneComponents; ++c) EXPECT_TRUE(SameBits(f[i].bones[bone][c], lerp(a, b, i, bone, c))) << i << " " << c;
    }
  }
  // frame 5 lies halfway between keys 4 (2.5) and 6 (3.5): 3.0, where a slerp gives
  // another triple (two angles move; the slerp path is not the Euler lerp)
  auto slerped = DecodeBbaUnits(EncodeGaps(BbaInterpolation::kSlerp));
  ASSERT_TRUE(slerped.ok());
  EXPECT_NE((*slerped)[5].bones[0][kRa], f[5].bones[0][kRa]);
  EXPECT_TRUE(SameBits((*slerped)[6].bones[0][kRa], f[6].bones[0][kRa]));  // key frames equal

  // concealment by extrapolation: frames after the last decoded one continue the lerp from
  // the two frames before (t = 1 + k / (D - D'))
  BbaDecoderOptions options;
  options.concealment = BbaConcealment::kExtrapolate;
  options.keep_sample_history = true;
  BbaDecoder dec;
  ASSERT_TRUE(dec.Init(file.header, options).ok());
  std::vector<BbaDecodedFrame> got;
  for (size_t u = 0; u + 1 < file.units.size(); ++u) ASSERT_TRUE(DecodeUnitInto(dec, file.units[u], &got).ok());
  ASSERT_EQ(got.size(), 5u);  // frames 0..4
  // Sample between the last two received frames (3: interpolated, 4: key), halfway
  BbaDecodedFrame s;
  ASSERT_TRUE(dec.Sample(3.5, &s).ok());
  for (int c = 0; c < kBoneComponents; ++c) {
    EXPECT_TRUE(SameBits(s.bones[0][c], got[3].bones[0][c] + (got[4].bones[0][c] - got[3].bones[0][c]) * 0.5)) << c;
  }
  dec.SendLost();
  BbaAccessUnit last = file.units.back();  // frame 6, predicted: concealed, not decoded
  ASSERT_FALSE(last.intra);
  ASSERT_TRUE(DecodeUnitInto(dec, last, &got).ok());
  ASSERT_EQ(got.size(), 7u);
  for (size_t i = 5; i < 7; ++i) {
    EXPECT_TRUE(got[i].concealed);
    const double t = 1.0 + static_cast<double>(i - 4);  // D = 4, D' = 3
    for (int c = 0; c < kBoneComponents; ++c) {
      EXPECT_TRUE(SameBits(got[i].bones[0][c], got[3].bones[0][c] + (got[4].bones[0][c] - got[3].bones[0][c]) * t)) << i << " " << c;
    }
  }
}

// A bone turning about X at a constant 0.1 rad a frame from 2.9 to 3.6, its angle given
// wrapped into [-pi, pi] as a BVH would (2.9 3.0 3.1 then 3.2 - 2 pi ...), with a joint 1
// unit away. The encoder unwraps the track (SPEC.md §7), so the decoder's lerp from 2.9 to
// 3.6 is exact for a one-axis turn: the key-frame selection must see the same (only the
// first and last frames kept), not the long way from 2.9 to 3.6 - 2 pi.
TEST(LinearInterpolation, KeyFramesAreChosenOnTheUnwrappedAngles) {
  scene::Skeleton s;
  scene::Bone root;
  root.id = 0;
  root.animated = BoneMask{1u << kRa};
  s.bones.push_back(root);
  scene::Bone tip;
  tip.id = 1;
  tip.parent = 0;
  tip.end_site = true;
  tip.rest.translation = glm::dvec3(0.0, 1.0, 0.0);
  s.bones.push_back(tip);
  scene::Motion m;
  for (int f = 0; f < 8; ++f) {
    scene::Pose p(2);
    p[0].fill(0.0);
    p[1].fill(0.0);
    const double a = 2.9 + 0.1 * f;
    p[0][kRa] = a > std::numbers::pi ? a - 2 * std::numbers::pi : a;
    m.frames.push_back(p);
  }
  for (auto selection : {scene::KeyFrameSelection::kGreedy, scene::KeyFrameSelection::kFewest}) {
    EXPECT_EQ(scene::SelectKeyFrames(s, m, 1e-6, 30, selection, BbaInterpolation::kLinear), (std::vector<size_t>{0, 7}));
    EXPECT_EQ(scene::SelectKeyFrames(s, m, 1e-6, 30, selection, BbaInterpolation::kSlerp), (std::vector<size_t>{0, 7}));
  }
  // and the decoder does lerp the unwrapped angles: a stream of frames 0 and 7 gives frame 3
  // at 3.2 (up to the quantization), past pi
  BbaHeader h;
  h.frame_rate = 30;
  h.quant = 1;
  h.step.fill(1e-4);
  h.bones = {{0, 0}, {1, 0}};
  h.interpolation = BbaInterpolation::kLinear;
  std::vector<BbaSourceFrame> frames;
  for (size_t f : {size_t{0}, size_t{7}}) frames.push_back(scene::BbaSourceFrameOf(scene::AnimatedMask(s), m.frames[f], static_cast<uint32_t>(f)));
  BbaEncoder enc;
  auto units = enc.Encode(&h, frames);
  ASSERT_TRUE(units.ok()) << units.error().ToString();
  BbaFile file;
  file.header = h;
  file.units = *units;
  auto out = DecodeBbaUnits(file);
  ASSERT_TRUE(out.ok()) << out.error().ToString();
  ASSERT_EQ(out->size(), 8u);
  EXPECT_NEAR((*out)[3].bones[0][kRa], 3.2, 1e-4);
}

// Every 4th frame of the project's CMU 01_01 copy (150 frames at 30 fps), as BVH text.
std::string Decimated(const std::string& path) {
  std::ifstream in(path);
  std::string line, out;
  bool motion = false;
  std::vector<std::string> frames;
  double frame_time = 0;
  while (std::getline(in, line)) {
    if (!motion) {
      if (line.rfind("MOTION", 0) == 0) motion = true;
      out += line + "\n";
    } else if (line.rfind("Frames:", 0) == 0) {
    } else if (line.rfind("Frame Time:", 0) == 0) {
      frame_time = std::stod(line.substr(11));
    } else if (!line.empty()) {
      frames.push_back(line);
    }
  }
  std::ostringstream s;
  s << "Frames: " << (frames.size() + 3) / 4 << "\nFrame Time: " << frame_time * 4 << "\n";
  for (size_t i = 0; i < frames.size(); i += 4) s << frames[i] << "\n";
  return out + s.str();
}

class LinearInterpolationTool : public tool_test::ScratchTest {};

// (~2 s in release, ~75 s under ASan+UBSan in Debug: _slow, which the ASan run skips)
TEST_F(LinearInterpolationTool, MaxErrorHoldsOnWhatBbaDecodeOutputs_slow) {
  const std::string src = Path("c30.bvh");
  std::ofstream(src) << Decimated(BONESTREAM_SOURCE_DIR "/data/cmu_01_01.bvh");
  auto r = tool_test::RunToolCaptured("bap_encode " + src + " -o " + Path("lin.bba") +
                                      " --max-error 0.5% --entropy-coder rans --interpolation linear --stats " + Path("lin.json"));
  ASSERT_EQ(r.code, 0) << r.out;
  const std::string stats = tool_test::FileText(Path("lin.json"));
  EXPECT_NE(stats.find("\"interpolation\": \"linear\""), std::string::npos) << stats;
  r = tool_test::RunToolCaptured("bba_info " + Path("lin.bba") + " --json");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("\"interpolation\": \"linear\""), std::string::npos);
  ASSERT_EQ(tool_test::RunToolCaptured("bba_decode " + Path("lin.bba") + " -o " + Path("out.bvh") + " --precision 12").code, 0);
  auto source = tools::LoadSkeletalClip(src);
  auto decoded = tools::LoadSkeletalClip(Path("out.bvh"));
  ASSERT_TRUE(source.ok() && decoded.ok());
  ASSERT_EQ(decoded->motion.frames.size(), source->motion.frames.size());
  const double e = 0.005 * source->skeleton.Height();
  const scene::MotionError err = scene::CompareMotions(source->skeleton, source->motion, decoded->motion);
  EXPECT_LE(err.max_err, e);
  EXPECT_GT(err.max_err, 0.5 * e);  // the search spent the budget (not a trivially exact stream)
  // frames were dropped, and the stream says linear
  auto file = ReadBbaFile(Path("lin.bba"));
  ASSERT_TRUE(file.ok());
  EXPECT_EQ(file->header.interpolation, BbaInterpolation::kLinear);
  EXPECT_LT(file->units.size(), source->motion.frames.size() * 3 / 4);
  // refused where there is no BBA header
  r = tool_test::RunToolCaptured("bap_encode " BONESTREAM_SOURCE_DIR "/data/cmu_01_01.bvh -o " + Path("x.fba") + " --interpolation linear");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find("--interpolation"), std::string::npos) << r.out;
}

}  // namespace
