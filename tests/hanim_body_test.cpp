// The default H-Anim body and the BAP -> joint mapping: every standard BAP lands on its
// joint and axis, default joint centres against VREng's real body (../shared/data/
// vreng_body/man.body), hand-computed poses, and BAP <-> pose round trips.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <random>
#include <regex>

#include <glm/gtc/quaternion.hpp>

#include "bonestream/codec/bap_text.hpp"
#include "bonestream/scene/hanim_body.hpp"

using namespace bonestream;
using namespace bonestream::scene;

namespace {
glm::dvec3 Joint(const HanimBody& body, const Pose& pose, const char* name) {
  return JointPositions(body.skeleton, pose)[static_cast<size_t>(body.skeleton.IndexOfName(name))];
}
void ExpectNear(glm::dvec3 a, glm::dvec3 b, double tol, const std::string& what) {
  EXPECT_NEAR(a.x, b.x, tol) << what;
  EXPECT_NEAR(a.y, b.y, tol) << what;
  EXPECT_NEAR(a.z, b.z, tol) << what;
}
}  // namespace

TEST(HanimBody, EveryStandardBapHasAJointAndAxis) {
  const HanimBody body = MakeDefaultHanimBody();
  ASSERT_TRUE(body.skeleton.Validate().ok()) << body.skeleton.Validate().error().ToString();
  EXPECT_EQ(body.skeleton.bones.size(), DefaultHanimJoints().size());
  for (int n = 1; n <= codec::kNumStandardBaps; ++n) {
    const BapSlot& s = body.slots[static_cast<size_t>(n)];
    ASSERT_GE(s.bone, 0) << n;
    EXPECT_EQ(body.skeleton.bones[static_cast<size_t>(s.bone)].name, std::string(codec::Bap(n).joint)) << n;
    if (n >= 181 && n <= 183) {
      EXPECT_EQ(s.scale, 1e-3);
    } else {
      EXPECT_EQ(std::abs(s.scale), 1e-5) << n;
      EXPECT_EQ(s.scale < 0, codec::Bap(n).axis < 0) << n;
    }
  }
  for (int n = 187; n <= codec::kNumBaps; ++n) EXPECT_EQ(body.slots[static_cast<size_t>(n)].bone, -1);
  // no two BAPs share a slot
  std::map<std::pair<int, int>, int> used;
  for (int n = 1; n <= 186; ++n) {
    const BapSlot& s = body.slots[static_cast<size_t>(n)];
    EXPECT_TRUE(used.emplace(std::make_pair(s.bone, s.component), n).second) << n;
  }
}

TEST(HanimBody, DefaultCentresAgreeWithVrengMan) {
  std::ifstream in(std::string(BONESTREAM_SHARED_DATA) + "/vreng_body/man.body");
  ASSERT_TRUE(in.good());
  std::map<std::string, glm::dvec3> jp;
  std::string line;
  const std::regex re(R"(<([a-z\-]+)\s+jp=\"([-0-9.]+)\s+([-0-9.]+)\s+([-0-9.]+)\")");
  while (std::getline(in, line)) {
    std::smatch m;
    if (std::regex_search(line, m, re)) {
      // VREng: metres, Z up, +X on the man's left -> H-Anim (x, z, -y)
      jp[m[1]] = {std::stod(m[2]), std::stod(m[4]), -std::stod(m[3])};
    }
  }
  ASSERT_EQ(jp.size(), 16u);
  const HanimBody body = MakeDefaultHanimBody();
  const Pose rest = RestPose(body.skeleton);
  const std::pair<const char*, const char*> pairs[] = {
      {"thigh-l", "l_hip"},        {"shin-l", "l_knee"},     {"foot-l", "l_ankle"},   {"thigh-r", "r_hip"},
      {"shin-r", "r_knee"},        {"foot-r", "r_ankle"},    {"shoulder-l", "l_shoulder"}, {"forearm-l", "l_elbow"},
      {"hand-l", "l_wrist"},       {"shoulder-r", "r_shoulder"}, {"forearm-r", "r_elbow"}, {"hand-r", "r_wrist"},
      {"head", "skullbase"},       {"neck", "vc6"},          {"hip", "HumanoidRoot"}, {"chest", "vt10"}};
  double worst = 0;
  for (const auto& [v, h] : pairs) {
    const glm::dvec3 d = Joint(body, rest, h) - jp.at(v);
    worst = std::max(worst, glm::length(d));
    EXPECT_LT(glm::length(d), 0.05) << v << " vs " << h;
  }
  RecordProperty("worst_centre_distance_m", std::to_string(worst));
  // left/right symmetry as in the VREng body
  ExpectNear(Joint(body, rest, "l_elbow") * glm::dvec3(-1, 1, 1), Joint(body, rest, "r_elbow"), 1e-12, "mirror");
}

TEST(HanimBody, ElbowFlexionBringsTheForearmForward) {
  const HanimBody body = MakeDefaultHanimBody();
  const Pose rest = RestPose(body.skeleton);
  codec::BapFrame f;
  f.set(38, 157080);  // l_elbow_flexion, 1.5708 rad about -X
  const Pose pose = BapFrameToPose(body, f, rest);
  const glm::dvec3 e = Joint(body, rest, "l_elbow");
  const glm::dvec3 w0 = Joint(body, rest, "l_wrist") - e;
  const glm::dvec3 w1 = Joint(body, pose, "l_wrist") - e;
  // about -X by 90 deg: (x, y, z) -> (x, -z, y) rotated the other way: (x, z, -y)
  const double a = 1.57080;
  const glm::dvec3 expect(w0.x, w0.y * std::cos(a) + w0.z * std::sin(a), -w0.y * std::sin(a) + w0.z * std::cos(a));
  ExpectNear(w1, expect, 1e-9, "wrist");
  EXPECT_GT(w1.z, 0.2);  // forward
  ExpectNear(Joint(body, pose, "l_shoulder"), Joint(body, rest, "l_shoulder"), 1e-12, "shoulder unmoved");
}

TEST(HanimBody, JointBapsComposeInBapOrder) {
  const HanimBody body = MakeDefaultHanimBody();
  codec::BapFrame f;
  f.set(32, 30000);   // l_shoulder_flexion  -X
  f.set(34, -20000);  // l_shoulder_abduct   +Z
  f.set(36, 50000);   // l_shoulder_twisting -Y
  f.set(184, 10000);  // root turn +Y
  f.set(185, 20000);  // root roll +Z
  f.set(186, -5000);  // root tilt +X
  const Pose pose = BapFrameToPose(body, f, RestPose(body.skeleton));
  const auto rot = WorldRotations(body.skeleton, pose);
  using glm::angleAxis;
  const glm::dquat root = angleAxis(0.1, glm::dvec3(0, 1, 0)) * angleAxis(0.2, glm::dvec3(0, 0, 1)) *
                          angleAxis(-0.05, glm::dvec3(1, 0, 0));
  const glm::dquat shoulder_local = angleAxis(0.3, glm::dvec3(-1, 0, 0)) * angleAxis(-0.2, glm::dvec3(0, 0, 1)) *
                                    angleAxis(0.5, glm::dvec3(0, -1, 0));
  const glm::dquat expect = root * shoulder_local;  // the spine and clavicles are at rest
  const glm::dquat got = rot[static_cast<size_t>(body.skeleton.IndexOfName("l_shoulder"))];
  EXPECT_NEAR(std::abs(glm::dot(got, expect)), 1.0, 1e-12);
}

TEST(HanimBody, RootTranslationIsMillimetres) {
  const HanimBody body = MakeDefaultHanimBody();
  const Pose rest = RestPose(body.skeleton);
  codec::BapFrame f;
  f.set(181, 250);   // vertical
  f.set(182, -100);  // lateral
  f.set(183, 40);    // frontal
  const Pose pose = BapFrameToPose(body, f, rest);
  ExpectNear(Joint(body, pose, "HumanoidRoot") - Joint(body, rest, "HumanoidRoot"), {-0.1, 0.25, 0.04}, 1e-12, "root");
}

TEST(HanimBody, UnsetBapsHoldAndGapsRepeat) {
  const HanimBody body = MakeDefaultHanimBody();
  codec::BapSequence s;
  s.fps = 10;
  codec::BapFrame a, b;
  a.number = 1;
  a.set(38, 1000);
  a.set(39, 2000);
  b.number = 4;
  b.set(39, 3000);
  s.frames = {a, b};
  const Motion m = BapSequenceToMotion(body, s);
  ASSERT_EQ(m.frames.size(), 5u);
  EXPECT_DOUBLE_EQ(m.frame_time, 0.1);
  const size_t le = static_cast<size_t>(body.skeleton.IndexOfName("l_elbow"));
  const size_t re = static_cast<size_t>(body.skeleton.IndexOfName("r_elbow"));
  EXPECT_EQ(m.frames[0][le][codec::kRa], 0.0);
  EXPECT_DOUBLE_EQ(m.frames[1][le][codec::kRa], -0.01);
  EXPECT_DOUBLE_EQ(m.frames[3][le][codec::kRa], -0.01);  // repeated
  EXPECT_DOUBLE_EQ(m.frames[4][le][codec::kRa], -0.01);  // held: frame 4 does not set 38
  EXPECT_DOUBLE_EQ(m.frames[4][re][codec::kRa], -0.03);
}

TEST(HanimBody, PoseToBapRoundTrip) {
  const HanimBody body = MakeDefaultHanimBody();
  std::mt19937 rng(3);
  std::uniform_int_distribution<int32_t> v(-314159, 314159);
  for (int t = 0; t < 20; ++t) {
    codec::BapFrame f;
    f.number = t;
    for (int n = 1; n <= 186; ++n) f.set(n, v(rng));
    const Pose p = BapFrameToPose(body, f, RestPose(body.skeleton));
    EXPECT_EQ(PoseToBapFrame(body, p, t), f);
  }
}

TEST(HanimBody, RealFilePosesStayFinite) {
  auto t = codec::ReadBapFile(std::string(BONESTREAM_SHARED_DATA) + "/bap/vreng-2025/hi.bap", {}, nullptr);
  ASSERT_TRUE(t.ok());
  const HanimBody body = MakeDefaultHanimBody();
  const Motion m = BapSequenceToMotion(body, t->ToSequence());
  ASSERT_EQ(m.frames.size(), 49u);
  const double h = body.height();
  EXPECT_GT(h, 1.45);  // joint extent: metatarsal to skullbase
  EXPECT_LT(h, 1.65);
  bool moved = false;
  const Pose rest = RestPose(body.skeleton);
  for (const Pose& p : m.frames) {
    const auto j = JointPositions(body.skeleton, p);
    for (const auto& x : j) ASSERT_TRUE(std::isfinite(x.x) && std::isfinite(x.y) && std::isfinite(x.z));
    const size_t rw = static_cast<size_t>(body.skeleton.IndexOfName("r_wrist"));
    moved = moved || glm::length(j[rw] - JointPositions(body.skeleton, rest)[rw]) > 0.1;
  }
  EXPECT_TRUE(moved);  // "hello" waves the right hand
}
