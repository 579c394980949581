// BVH reader/writer: the CMU clip, round trips, channel layouts, and every malformed case.
#include "bonestream/scene/bvh.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <sstream>
#include <string>

#include "bonestream/codec/file_io.hpp"
#include "bonestream/scene/rotation.hpp"

namespace bonestream::scene {
namespace {

using namespace bonestream::codec;
constexpr double kPi = std::numbers::pi;
const std::string kCmu = std::string(BONESTREAM_SHARED_DATA) + "/bvh/01_01.bvh";

// Lines 1..20; line numbers are used in the expectations below.
const char* const kSmall =
    "HIERARCHY\n"                                                              // 1
    "ROOT Hips\n"                                                              // 2
    "{\n"                                                                      // 3
    "\tOFFSET 0 0 0\n"                                                         // 4
    "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n"  // 5
    "\tJOINT Chest\n"                                                          // 6
    "\t{\n"                                                                    // 7
    "\t\tOFFSET 0 5 0\n"                                                       // 8
    "\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n"                           // 9
    "\t\tEnd Site\n"                                                           // 10
    "\t\t{\n"                                                                  // 11
    "\t\t\tOFFSET 0 3 0\n"                                                     // 12
    "\t\t}\n"                                                                  // 13
    "\t}\n"                                                                    // 14
    "}\n"                                                                      // 15
    "MOTION\n"                                                                 // 16
    "Frames: 2\n"                                                              // 17
    "Frame Time: 0.04\n"                                                       // 18
    "1 2 3 10 20 30 40 50 60\n"                                                // 19
    "4 5 6 0 0 0 0.25 0 -0.5\n";                                               // 20

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  std::string l;
  while (std::getline(in, l)) out.push_back(l);
  return out;
}
std::string Join(const std::vector<std::string>& lines) {
  std::string s;
  for (const std::string& l : lines) s += l + "\n";
  return s;
}
// kSmall with line `n` (1-based) replaced; an empty replacement deletes the line.
std::string WithLine(int n, const std::string& replacement) {
  std::vector<std::string> l = Lines(kSmall);
  if (replacement.empty()) {
    l.erase(l.begin() + (n - 1));
  } else {
    l[static_cast<size_t>(n - 1)] = replacement;
  }
  return Join(l);
}

// The parse fails and the message names "t.bvh:LINE:".
void ExpectErrorAt(const std::string& text, int line, const std::string& also = "") {
  Result<BvhData> r = ParseBvh(text, "t.bvh");
  ASSERT_FALSE(r.ok()) << "expected an error at line " << line;
  EXPECT_EQ(r.error().code, ErrorCode::kParse);
  const std::string& m = r.error().message;
  EXPECT_NE(m.find("t.bvh:" + std::to_string(line) + ":"), std::string::npos) << m;
  if (!also.empty()) {
    EXPECT_NE(m.find(also), std::string::npos) << m;
  }
}

double Deg(double d) { return d * kPi / 180.0; }

TEST(BvhTest, SmallFileParses) {
  Result<BvhData> r = ParseBvh(kSmall, "t.bvh");
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  const Skeleton& s = r->skeleton;
  ASSERT_EQ(s.bones.size(), 3u);
  EXPECT_EQ(s.bones[0].name, "Hips");
  EXPECT_EQ(s.bones[1].name, "Chest");
  EXPECT_EQ(s.bones[2].name, "Chest_End");
  EXPECT_TRUE(s.bones[2].end_site);
  EXPECT_EQ(s.bones[2].parent, 1);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(s.bones[static_cast<size_t>(i)].id, i);
  EXPECT_EQ(s.bones[1].rest.translation, glm::dvec3(0, 5, 0));
  EXPECT_EQ(RotationOrderName(s.bones[0].rotation_order), "ZYXr");
  EXPECT_EQ(RotationOrderName(s.bones[1].rotation_order), "ZXYr");
  EXPECT_EQ(s.bones[0].animated, 0x3f);
  EXPECT_EQ(s.bones[1].animated, (1 << kRa) | (1 << kRb) | (1 << kRc));
  EXPECT_EQ(s.bones[2].animated, 0);
  EXPECT_TRUE(s.bones[2].channels.empty());
  EXPECT_EQ(s.bones[1].channels,
            (std::vector<BvhChannel>{BvhChannel::kZrotation, BvhChannel::kXrotation, BvhChannel::kYrotation}));
  ASSERT_EQ(r->motion.frames.size(), 2u);
  EXPECT_DOUBLE_EQ(r->motion.frame_time, 0.04);
  EXPECT_DOUBLE_EQ(r->motion.fps(), 25.0);
  const Pose& f0 = r->motion.frames[0];
  EXPECT_EQ(f0[0][kTx], 1.0);
  EXPECT_EQ(f0[0][kTz], 3.0);
  EXPECT_DOUBLE_EQ(f0[0][kRa], Deg(10));  // Z
  EXPECT_DOUBLE_EQ(f0[0][kRc], Deg(30));  // X
  EXPECT_DOUBLE_EQ(f0[1][kRa], Deg(40));  // Z
  EXPECT_DOUBLE_EQ(f0[1][kRb], Deg(50));  // X
  EXPECT_DOUBLE_EQ(f0[1][kRc], Deg(60));  // Y
  EXPECT_EQ(r->decimals, 2);
  EXPECT_TRUE(r->warnings.empty());
}

TEST(BvhTest, CrlfAndTabsParseTheSame) {
  std::string crlf;
  for (char c : std::string(kSmall)) {
    if (c == '\n') crlf += "\r\n";
    else if (c == ' ') crlf += " \t ";
    else crlf.push_back(c);
  }
  Result<BvhData> a = ParseBvh(kSmall, "a.bvh");
  Result<BvhData> b = ParseBvh(crlf, "b.bvh");
  ASSERT_TRUE(a.ok());
  ASSERT_TRUE(b.ok()) << b.error().ToString();
  ASSERT_EQ(a->motion.frames.size(), b->motion.frames.size());
  for (size_t f = 0; f < a->motion.frames.size(); ++f) EXPECT_EQ(a->motion.frames[f], b->motion.frames[f]);
  EXPECT_EQ(b->skeleton.bones[1].name, "Chest");
  // and an error still names the right line
  std::string bad = crlf;
  bad.replace(bad.find("0.25"), 4, "x.25");
  ExpectErrorAt(bad, 20);
}

TEST(BvhTest, MalformedInputsNameTheLine) {
  ExpectErrorAt(WithLine(5, "\tCHANNELS 3 Xposition Yposition Zposition Zrotation Yrotation Xrotation"), 5, "CHANNELS");
  ExpectErrorAt(WithLine(5, "\tCHANNELS 7 Xposition Yposition Zposition Zrotation Yrotation Xrotation"), 5);
  ExpectErrorAt(WithLine(5, "\tCHANNELS six Xposition Yposition Zposition Zrotation Yrotation Xrotation"), 5);
  ExpectErrorAt(WithLine(9, "\t\tCHANNELS 3 Zrotation Wrotation Yrotation"), 9, "Wrotation");
  ExpectErrorAt(WithLine(9, "\t\tCHANNELS 3 Zrotation Zrotation Yrotation"), 9);  // repeated channel
  ExpectErrorAt(WithLine(17, "Frame: 2"), 17, "Frames:");
  ExpectErrorAt(WithLine(17, "Frames: -2"), 17);
  ExpectErrorAt(WithLine(18, "Frame Tim: 0.04"), 18, "Frame Time");
  ExpectErrorAt(WithLine(18, "Frame Time: 0"), 18);
  ExpectErrorAt(WithLine(18, "Frame Time: fast"), 18);
  ExpectErrorAt(WithLine(20, "4 5 6 0 0 0 0.25 0"), 20, "8 values");
  ExpectErrorAt(WithLine(20, "4 5 6 0 0 0 0.25 0 -0.5 7"), 20, "10 values");
  ExpectErrorAt(WithLine(19, "1 2 abc 10 20 30 40 50 60"), 19, "abc");
  ExpectErrorAt(WithLine(19, "1 2 3 10 20 30 40 50 nan"), 19);
  ExpectErrorAt(WithLine(19, "1 2 3 10 20 30 40 50 6O"), 19);
  ExpectErrorAt(WithLine(19, "1 2 3 10 20 30 40 50 1e999"), 19);
  ExpectErrorAt(WithLine(8, "\t\tOFFSET 0 five 0"), 8, "OFFSET");
  // fewer rows than Frames: -> the end of the file, and the Frames: line
  ExpectErrorAt(WithLine(17, "Frames: 3"), 20, "line 17");
  ExpectErrorAt(WithLine(20, ""), 19, "found 1");
  // missing MOTION (the file ends after the hierarchy)
  {
    std::vector<std::string> l = Lines(kSmall);
    l.resize(15);
    ExpectErrorAt(Join(l), 15, "MOTION");
  }
  ExpectErrorAt(WithLine(16, "MOTON"), 16, "MOTION");
  // unbalanced braces: a missing '}' is found at MOTION, an extra one where it stands
  ExpectErrorAt(WithLine(14, ""), 15, "Hips");
  ExpectErrorAt(WithLine(15, "}}"), 15, "unbalanced");
  ExpectErrorAt(WithLine(7, ""), 7, "'{'");
  // "#" is not a comment in BVH
  ExpectErrorAt(WithLine(6, "\t# a comment"), 6, "#");
  ExpectErrorAt(WithLine(1, "HIERARCH"), 1, "HIERARCHY");
  ExpectErrorAt(WithLine(12, "\t\t\tOFFSET 0 3"), 13, "OFFSET");
  ExpectErrorAt(WithLine(12, "\t\t\tCHANNELS 0"), 12);  // End Sites have no channels
  ExpectErrorAt("", 1, "HIERARCHY");
}

TEST(BvhTest, ExtraRowsWarnAndLoadTheDeclaredFrames) {
  std::string text = std::string(kSmall) + "7 8 9 1 1 1 1 1 1\n" + "7 8 9 1 1 1 1 1 1\n";
  Result<BvhData> r = ParseBvh(text, "box.bvh");
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  EXPECT_EQ(r->motion.frames.size(), 2u);
  ASSERT_EQ(r->warnings.size(), 1u);
  EXPECT_NE(r->warnings[0].find("box.bvh:21:"), std::string::npos) << r->warnings[0];
  EXPECT_NE(r->warnings[0].find("2 data row"), std::string::npos) << r->warnings[0];
  EXPECT_EQ(r->motion.frames[1][0][kTx], 4.0);
}

// Joints with 0, 1, 2 and 3 rotation channels, positions mixed in, one named End Site.
const char* const kLayouts =
    "HIERARCHY\n"
    "ROOT root\n"
    "{\n"
    "  OFFSET 1 2 3\n"
    "  CHANNELS 4 Zrotation Xposition Yrotation Zposition\n"
    "  JOINT none\n"
    "  {\n"
    "    OFFSET 0 1 0\n"
    "    CHANNELS 0\n"
    "    JOINT one\n"
    "    {\n"
    "      OFFSET 0 1 0\n"
    "      CHANNELS 1 Yrotation\n"
    "      JOINT two\n"
    "      {\n"
    "        OFFSET 1 0 0\n"
    "        CHANNELS 2 Xrotation Zrotation\n"
    "        End Site tip\n"
    "        {\n"
    "          OFFSET 0 0 1\n"
    "        }\n"
    "      }\n"
    "    }\n"
    "  }\n"
    "  JOINT three\n"
    "  {\n"
    "    OFFSET -1 0 0\n"
    "    CHANNELS 3 Yrotation Xrotation Yrotation\n"
    "  }\n"
    "}\n"
    "MOTION\n"
    "Frames: 1\n"
    "Frame Time: .0083333\n"
    "90 0.5 0 -0.125 30 45 90 10 20 30\n";

TEST(BvhTest, AnyChannelLayout) {
  Result<BvhData> r = ParseBvh(kLayouts, "l.bvh");
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  const Skeleton& s = r->skeleton;
  ASSERT_EQ(s.bones.size(), 6u);
  const int root = s.IndexOfName("root"), none = s.IndexOfName("none"), one = s.IndexOfName("one"),
            two = s.IndexOfName("two"), tip = s.IndexOfName("tip"), three = s.IndexOfName("three");
  ASSERT_TRUE(root >= 0 && none >= 0 && one >= 0 && two >= 0 && tip >= 0 && three >= 0);
  EXPECT_EQ(s.bones[static_cast<size_t>(tip)].parent, two);
  EXPECT_EQ(s.bones[static_cast<size_t>(three)].parent, root);
  // rotation channels Z, Y -> ZYX; none -> the default ZYXr; Y -> YZX; X Z -> XZY; Y X Y
  EXPECT_EQ(RotationOrderName(s.bones[static_cast<size_t>(root)].rotation_order), "ZYXr");
  EXPECT_EQ(RotationOrderName(s.bones[static_cast<size_t>(none)].rotation_order), "ZYXr");
  EXPECT_EQ(RotationOrderName(s.bones[static_cast<size_t>(one)].rotation_order), "YZXr");
  EXPECT_EQ(RotationOrderName(s.bones[static_cast<size_t>(two)].rotation_order), "XZYr");
  EXPECT_EQ(RotationOrderName(s.bones[static_cast<size_t>(three)].rotation_order), "YXYr");
  EXPECT_EQ(s.bones[static_cast<size_t>(root)].animated, (1 << kTx) | (1 << kTz) | (1 << kRa) | (1 << kRb));
  EXPECT_EQ(s.bones[static_cast<size_t>(none)].animated, 0);
  EXPECT_EQ(s.bones[static_cast<size_t>(one)].animated, 1 << kRa);
  EXPECT_EQ(s.bones[static_cast<size_t>(two)].animated, (1 << kRa) | (1 << kRb));
  const Pose& p = r->motion.frames[0];
  EXPECT_DOUBLE_EQ(p[static_cast<size_t>(root)][kRa], Deg(90));
  EXPECT_EQ(p[static_cast<size_t>(root)][kTx], 0.5);
  EXPECT_DOUBLE_EQ(p[static_cast<size_t>(root)][kRb], 0.0);
  EXPECT_EQ(p[static_cast<size_t>(root)][kTz], -0.125);
  EXPECT_DOUBLE_EQ(p[static_cast<size_t>(one)][kRa], Deg(30));
  EXPECT_DOUBLE_EQ(p[static_cast<size_t>(two)][kRa], Deg(45));
  EXPECT_DOUBLE_EQ(p[static_cast<size_t>(two)][kRb], Deg(90));
  EXPECT_EQ(p[static_cast<size_t>(two)][kRc], 0.0);
  EXPECT_DOUBLE_EQ(r->motion.fps(), 1.0 / 0.0083333);

  // FK by hand: root at (1.5, 2, 2.875), rotated 90 deg about Z. "none" at +y local -> -x.
  const std::vector<glm::dvec3> j = JointPositions(s, p);
  EXPECT_NEAR(j[static_cast<size_t>(root)].x, 1.5, 1e-12);
  EXPECT_NEAR(j[static_cast<size_t>(root)].z, 2.875, 1e-12);
  EXPECT_NEAR(j[static_cast<size_t>(none)].x, 0.5, 1e-12);
  EXPECT_NEAR(j[static_cast<size_t>(none)].y, 2.0, 1e-12);
  EXPECT_NEAR(j[static_cast<size_t>(one)].x, -0.5, 1e-12);
  // "two" = one + Rz(90) Ry(30) (1,0,0) = one + Rz(90) (cos30, 0, -sin30) = one + (0, cos30, -sin30)
  EXPECT_NEAR(j[static_cast<size_t>(two)].x, -0.5, 1e-12);
  EXPECT_NEAR(j[static_cast<size_t>(two)].y, 2.0 + std::cos(Deg(30)), 1e-12);
  EXPECT_NEAR(j[static_cast<size_t>(two)].z, 2.875 - 0.5, 1e-12);
}

TEST(BvhTest, FormatKeepsTheLayoutAndRoundTrips) {
  for (const char* src : {kSmall, kLayouts}) {
    Result<BvhData> a = ParseBvh(src, "a.bvh");
    ASSERT_TRUE(a.ok());
    const std::string text = FormatBvh(a->skeleton, a->motion, a->decimals);
    // the CHANNELS lines are the same, in the same order
    std::vector<std::string> in_ch, out_ch;
    for (const std::string& l : Lines(src))
      if (l.find("CHANNELS") != std::string::npos) in_ch.push_back(l.substr(l.find("CHANNELS")));
    for (const std::string& l : Lines(text))
      if (l.find("CHANNELS") != std::string::npos) out_ch.push_back(l.substr(l.find("CHANNELS")));
    EXPECT_EQ(in_ch, out_ch);
    Result<BvhData> b = ParseBvh(text, "b.bvh");
    ASSERT_TRUE(b.ok()) << b.error().ToString() << "\n" << text;
    ASSERT_EQ(a->skeleton.bones.size(), b->skeleton.bones.size());
    for (size_t i = 0; i < a->skeleton.bones.size(); ++i) {
      const Bone &x = a->skeleton.bones[i], &y = b->skeleton.bones[i];
      EXPECT_EQ(x.parent, y.parent);
      EXPECT_EQ(x.rest.translation, y.rest.translation);
      EXPECT_EQ(x.rotation_order, y.rotation_order);
      EXPECT_EQ(x.channels, y.channels);
      EXPECT_EQ(x.end_site, y.end_site);
      if (!x.end_site) {
        EXPECT_EQ(x.name, y.name);
      }
    }
    EXPECT_EQ(a->motion.frame_time, b->motion.frame_time);
    ASSERT_EQ(a->motion.frames.size(), b->motion.frames.size());
    for (size_t f = 0; f < a->motion.frames.size(); ++f) EXPECT_EQ(a->motion.frames[f], b->motion.frames[f]);
  }
  // "%.7g" frame time: .0083333 is written as 0.0083333
  Result<BvhData> l = ParseBvh(kLayouts, "l.bvh");
  EXPECT_NE(FormatBvh(l->skeleton, l->motion, 4).find("Frame Time: 0.0083333\n"), std::string::npos);
  // values use the requested decimals
  EXPECT_NE(FormatBvh(l->skeleton, l->motion, 3).find("\n90.000 0.500 0.000 -0.125 "), std::string::npos);
}

TEST(BvhTest, FormatSynthesizesChannelsForSkeletonsWithoutThem) {
  // A skeleton that did not come from a BVH: static and rotating orders, a rest rotation.
  Skeleton s;
  for (int i = 0; i < 4; ++i) {
    Bone b;
    b.id = i;
    b.name = "j" + std::to_string(i);
    b.parent = i - 1;
    b.rest.translation = glm::dvec3(0.5 * i, 1.0, 0.25);
    b.rotation_order = (i * 7) % 24;  // XYZs, XZYr, ZYZs, ...
    b.end_site = (i == 3);
    s.bones.push_back(b);
  }
  s.bones[0].animated = 0x3f;
  s.bones[1].rest.rotation = AxisAngleToQuat(glm::dvec4(1, 1, 0, 0.7));
  Motion m;
  m.frame_time = 1.0 / 60;
  Pose pose = RestPose(s);
  for (int i = 0; i < 3; ++i) {
    pose[static_cast<size_t>(i)][kRa] = 0.4 - 0.1 * i;
    pose[static_cast<size_t>(i)][kRb] = 0.3 * i - 0.2;
    pose[static_cast<size_t>(i)][kRc] = 0.2 + 0.15 * i;
  }
  pose[0][kTx] = 0.75;
  m.frames.push_back(pose);
  const std::string text = FormatBvh(s, m, 9);
  Result<BvhData> r = ParseBvh(text, "syn.bvh");
  ASSERT_TRUE(r.ok()) << r.error().ToString() << "\n" << text;
  ASSERT_EQ(r->skeleton.bones.size(), 4u);
  const std::vector<glm::dvec3> want = JointPositions(s, pose);
  const std::vector<glm::dvec3> got = JointPositions(r->skeleton, r->motion.frames[0]);
  for (size_t i = 0; i < 4; ++i) EXPECT_LT(glm::distance(want[i], got[i]), 1e-8) << i;
}

TEST(BvhTest, ReadErrors) {
  Result<BvhData> r = ReadBvh("/nonexistent/dir/x.bvh");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kIo);
}

// ---- the CMU clip ----

class CmuClip : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    Result<BvhData> r = ReadBvh(kCmu);
    ASSERT_TRUE(r.ok()) << r.error().ToString();
    data_ = new BvhData(std::move(r).value());
  }
  static void TearDownTestSuite() {
    delete data_;
    data_ = nullptr;
  }
  static BvhData* data_;
};
BvhData* CmuClip::data_ = nullptr;

TEST_F(CmuClip, Shape) {
  ASSERT_NE(data_, nullptr);
  const Skeleton& s = data_->skeleton;
  EXPECT_EQ(s.bones.size(), 38u);
  int end_sites = 0;
  size_t channels = 0;
  for (const Bone& b : s.bones) {
    end_sites += b.end_site ? 1 : 0;
    channels += b.channels.size();
  }
  EXPECT_EQ(end_sites, 7);
  EXPECT_EQ(channels, 96u);
  EXPECT_EQ(data_->motion.frames.size(), 2752u);
  EXPECT_NEAR(data_->motion.fps(), 120.0, 1e-2);
  EXPECT_EQ(data_->decimals, 4);
  EXPECT_TRUE(data_->warnings.empty());
  EXPECT_TRUE(s.Validate().ok());
  EXPECT_EQ(s.bones[0].name, "Hips");
  EXPECT_EQ(s.bones[0].animated, 0x3f);
  EXPECT_EQ(s.IndexOfName("LeftToeBase_End"), s.IndexOfName("LeftToeBase") + 1);
  for (const Bone& b : s.bones) {
    if (!b.end_site) {
      EXPECT_EQ(RotationOrderName(b.rotation_order), "ZYXr") << b.name;
    }
  }
  EXPECT_GT(s.Height(), 10.0);
}

TEST_F(CmuClip, FormatThenParseIsExactAt4Decimals) {
  ASSERT_NE(data_, nullptr);
  const std::string text = FormatBvh(data_->skeleton, data_->motion, data_->decimals);
  Result<BvhData> b = ParseBvh(text, "out.bvh");
  ASSERT_TRUE(b.ok()) << b.error().ToString();
  ASSERT_EQ(b->motion.frames.size(), data_->motion.frames.size());
  size_t differ = 0;
  for (size_t f = 0; f < b->motion.frames.size(); ++f) differ += b->motion.frames[f] != data_->motion.frames[f] ? 1 : 0;
  EXPECT_EQ(differ, 0u);
  EXPECT_EQ(b->motion.frame_time, data_->motion.frame_time);
  // the data rows are the file's, apart from the first one (written there as integers)
  Result<std::string> original = ReadFileText(kCmu);
  ASSERT_TRUE(original.ok());
  const std::vector<std::string> in = Lines(*original), out = Lines(text);
  ASSERT_EQ(in.size(), out.size());
  auto trim = [](std::string s) {
    while (!s.empty() && (s.back() == ' ' || s.back() == '\r')) s.pop_back();
    return s;
  };
  for (size_t i = 188; i < in.size(); ++i) EXPECT_EQ(trim(in[i]), out[i]) << "line " << i + 1;
}

TEST_F(CmuClip, Frame0FkMatchesAHandWrittenChain) {
  ASSERT_NE(data_, nullptr);
  Result<std::string> text = ReadFileText(kCmu);
  ASSERT_TRUE(text.ok());
  // Frame 0 straight from the text: line 188. Hips has channels 0..5, LHipJoint 6..8,
  // LeftUpLeg 9..11, LeftLeg 12..14 (Z Y X rotations in degrees).
  std::istringstream row(Lines(*text)[187]);
  std::vector<double> v;
  double x;
  while (row >> x) v.push_back(x);
  ASSERT_EQ(v.size(), 96u);
  auto rz = [](double d) { const double a = Deg(d); return glm::dmat3(std::cos(a), std::sin(a), 0, -std::sin(a), std::cos(a), 0, 0, 0, 1); };
  auto ry = [](double d) { const double a = Deg(d); return glm::dmat3(std::cos(a), 0, -std::sin(a), 0, 1, 0, std::sin(a), 0, std::cos(a)); };
  auto rx = [](double d) { const double a = Deg(d); return glm::dmat3(1, 0, 0, 0, std::cos(a), std::sin(a), 0, -std::sin(a), std::cos(a)); };
  // OFFSETs from the file
  const glm::dvec3 off_lhip(0, 0, 0), off_upleg(1.36306, -1.79463, 0.83929), off_leg(2.44811, -6.72613, 0.0),
      off_foot(2.56220, -7.03959, 0.0);
  glm::dvec3 p(v[0], v[1], v[2]);
  glm::dmat3 r = rz(v[3]) * ry(v[4]) * rx(v[5]);
  const glm::dvec3 hips = p;
  p += r * off_lhip;
  r = r * rz(v[6]) * ry(v[7]) * rx(v[8]);
  const glm::dvec3 upleg = p + r * off_upleg;
  r = r * rz(v[9]) * ry(v[10]) * rx(v[11]);
  const glm::dvec3 leg = upleg + r * off_leg;
  r = r * rz(v[12]) * ry(v[13]) * rx(v[14]);
  const glm::dvec3 foot = leg + r * off_foot;

  const std::vector<glm::dvec3> j = JointPositions(data_->skeleton, data_->motion.frames[0]);
  const Skeleton& s = data_->skeleton;
  EXPECT_LT(glm::distance(j[static_cast<size_t>(s.IndexOfName("Hips"))], hips), 1e-12);
  EXPECT_LT(glm::distance(j[static_cast<size_t>(s.IndexOfName("LeftUpLeg"))], upleg), 1e-12);
  EXPECT_LT(glm::distance(j[static_cast<size_t>(s.IndexOfName("LeftLeg"))], leg), 1e-12);
  EXPECT_LT(glm::distance(j[static_cast<size_t>(s.IndexOfName("LeftFoot"))], foot), 1e-12);
}

}  // namespace
}  // namespace bonestream::scene

TEST(Bvh, FramesWithoutChannelsAreBounded) {
  // 500 joints without channels and a million declared frames: no data rows bound the
  // allocation, so the reader refuses instead of allocating 500 M bone poses.
  std::string text = "HIERARCHY\nROOT J0\n{\n OFFSET 0 0 0\n CHANNELS 0\n";
  for (int i = 1; i < 500; ++i) text += " JOINT J" + std::to_string(i) + "\n {\n OFFSET 0 1 0\n CHANNELS 0\n";
  text += " End Site\n {\n OFFSET 0 1 0\n }\n";
  for (int i = 1; i < 500; ++i) text += " }\n";
  text += "}\nMOTION\nFrames: 1000000\nFrame Time: 0.01\n";
  auto r = bonestream::scene::ParseBvh(text, "huge.bvh");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("without channels"), std::string::npos) << r.error().message;
  // a modest count still loads
  const auto pos = text.find("1000000");
  text.replace(pos, 7, "100");
  auto ok = bonestream::scene::ParseBvh(text, "small.bvh");
  ASSERT_TRUE(ok.ok()) << ok.error().ToString();
  EXPECT_EQ(ok->motion.frames.size(), 100u);
}
