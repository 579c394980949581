// sb_pose --joints and --set "bone:ID.position=X Y Z" (IK end positions), and sb_pose --stream
// solving an IK chain whose end the stream drives by world position.
#include <gtest/gtest.h>

#include <fstream>

#include <nlohmann/json.hpp>

#include "bba_jobs.hpp"
#include "bonestream/codec/bba_container.hpp"
#include "bonestream/scene/ik_job.hpp"
#include "bonestream/scene/sb_pose.hpp"
#include "bonestream/scene/sb_text.hpp"
#include "tool_test_support.hpp"

using namespace bonestream;
using namespace bonestream::scene;

namespace {

class SbPoseJoints : public tool_test::ScratchTest {};

// base (ID 10) -> root (11, ikChainPosition 1) -> middle (12, 3) -> end (13, 2) -> tip (14)
SBSkinnedModel Model() {
  SBSkinnedModel m;
  m.name = "arm";
  for (int i = 0; i < 5; ++i) {
    SBBone b;
    b.bone_id = 10 + i;
    b.name = "j" + std::to_string(i);
    b.parent = i - 1;
    b.translation = i == 0 ? glm::dvec3(0, 1, 0) : glm::dvec3(0, 0.5, 0);
    b.ik_chain_position = i == 1 ? 1 : i == 2 ? 3 : i == 3 ? 2 : 0;
    if (i == 2) b.ik_yaw_limit = {0.0, 2.5};
    m.skin_coord.push_back(glm::dvec3(0.1, 1.0 + 0.5 * i, 0));
    b.skin_coord_index = {i};
    b.skin_coord_weight = {1.0};
    m.bones.push_back(b);
  }
  m.skin.push_back({"s", {}, {0, 1, 2, 2, 3, 4}});
  return m;
}

nlohmann::json ReadJson(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

glm::dvec3 PositionOf(const nlohmann::json& j, int id) {
  for (const auto& b : j["bones"])
    if (b["boneID"] == id) return {b["position"][0], b["position"][1], b["position"][2]};
  ADD_FAILURE() << "no bone " << id;
  return {};
}

}  // namespace

TEST_F(SbPoseJoints, RestJointsAreTheForwardKinematics) {
  const SBSkinnedModel m = Model();
  ASSERT_TRUE(WriteSBText(Path("arm.bt"), m).ok());
  ASSERT_EQ(tool_test::RunTool("sb_pose " + Path("arm.bt") + " --joints " + Path("j.json")), 0);
  const nlohmann::json j = ReadJson(Path("j.json"));
  ASSERT_EQ(j["bones"].size(), 5u);
  const auto p = JointPositions(SkeletonOf(m), RestPose(SkeletonOf(m)));
  for (int i = 0; i < 5; ++i) EXPECT_LT(glm::distance(PositionOf(j, 10 + i), p[static_cast<size_t>(i)]), 1e-12);
  EXPECT_EQ(j["bones"][2]["rotation"][3], 0.0);
}

TEST_F(SbPoseJoints, SetPositionSolvesTheChain) {
  ASSERT_TRUE(WriteSBText(Path("arm.bt"), Model()).ok());
  const auto r = tool_test::RunToolCaptured("sb_pose " + Path("arm.bt") + " --set \"bone:13.position=0.4 1.9 0.3\" --joints " +
                                            Path("j.json") + " -o " + Path("p.obj"));
  ASSERT_EQ(r.code, 0) << r.out;
  const nlohmann::json j = ReadJson(Path("j.json"));
  EXPECT_LT(glm::distance(PositionOf(j, 13), glm::dvec3(0.4, 1.9, 0.3)), 1e-5);
  ASSERT_EQ(j["ik"].size(), 1u);
  EXPECT_EQ(j["ik"][0]["end"], 13);
  EXPECT_TRUE(j["ik"][0]["reached"].get<bool>());
  // the base stays, the chain's segment lengths stay
  EXPECT_LT(glm::distance(PositionOf(j, 10), glm::dvec3(0, 1, 0)), 1e-12);
  EXPECT_NEAR(glm::distance(PositionOf(j, 12), PositionOf(j, 11)), 0.5, 1e-9);
  EXPECT_TRUE(std::ifstream(Path("p.obj")).good());
  // a bone that is not a chain end: usage error, no output
  EXPECT_NE(tool_test::RunTool("sb_pose " + Path("arm.bt") + " --set \"bone:12.position=0 1 0\" --joints " + Path("k.json")), 0);
  EXPECT_FALSE(std::ifstream(Path("k.json")).good());
}

TEST_F(SbPoseJoints, JointLimitsFileBindsTheSolver) {
  ASSERT_TRUE(WriteSBText(Path("arm.bt"), Model()).ok());
  // the middle bone may not bend at all: the chain stays straight and points at the target
  { std::ofstream(Path("limits.json")) << R"({"joints": [{"bone": "j2", "kind": "hinge", "range": [0, 0]}]})"; }
  const auto r = tool_test::RunToolCaptured("sb_pose " + Path("arm.bt") + " --set \"bone:13.position=0.4 1.9 0.3\" --joints " +
                                            Path("j.json") + " --joint-limits " + Path("limits.json"));
  ASSERT_EQ(r.code, 0) << r.out;
  const nlohmann::json j = ReadJson(Path("j.json"));
  EXPECT_NEAR(glm::distance(PositionOf(j, 13), PositionOf(j, 11)), 1.0, 1e-9);
  EXPECT_FALSE(j["ik"][0]["reached"].get<bool>());
  const glm::dvec3 dir = glm::normalize(glm::dvec3(0.4, 1.9, 0.3) - PositionOf(j, 11));
  EXPECT_LT(glm::distance(PositionOf(j, 13), PositionOf(j, 11) + dir), 1e-5);
  // a bad limits file: error naming it, no output
  { std::ofstream(Path("bad.json")) << R"({"joints": [{"bone": "j2", "kind": "hinge"}]})"; }
  const auto b = tool_test::RunToolCaptured("sb_pose " + Path("arm.bt") + " --joints " + Path("k.json") + " --joint-limits " + Path("bad.json"));
  EXPECT_NE(b.code, 0);
  EXPECT_NE(b.out.find("bad.json"), std::string::npos) << b.out;
  EXPECT_FALSE(std::ifstream(Path("k.json")).good());
}

TEST_F(SbPoseJoints, StreamDrivenEndIsSolved) {
  using namespace codec;
  const SBSkinnedModel m = Model();
  ASSERT_TRUE(WriteSBText(Path("arm.bt"), m).ok());
  const Skeleton sk = SkeletonOf(m);
  tools::SkeletalClip clip;
  clip.skeleton = sk;
  for (auto& b : clip.skeleton.bones) b.animated = static_cast<BoneMask>((1u << kRa) | (1u << kRb) | (1u << kRc));
  clip.skeleton.bones[3].animated = static_cast<BoneMask>(clip.skeleton.bones[3].animated | (1u << kTx) | (1u << kTy) | (1u << kTz));
  Motion fk;
  for (int f = 0; f < 6; ++f) {
    Pose p = RestPose(sk);
    p[1][kRc] = 0.1 * f;
    p[2][kRa] = 0.2 + 0.15 * f;  // inside the yaw limit [0, 2.5]
    fk.frames.push_back(p);
  }
  clip.motion = fk;
  WriteIkTargets(sk, FindIkChains(sk).value(), &clip.motion);
  tools::BbaEncodeSettings s;
  s.quant = 0;
  auto enc = tools::EncodeClipToBba(clip, s);
  ASSERT_TRUE(enc.ok()) << enc.error().ToString();
  ASSERT_TRUE(WriteBbaFile(Path("s.bba"), enc->file).ok());
  const auto r = tool_test::RunToolCaptured("sb_pose " + Path("arm.bt") + " --stream " + Path("s.bba") + " --frame 4 --joints " + Path("j.json"));
  ASSERT_EQ(r.code, 0) << r.out;
  const nlohmann::json j = ReadJson(Path("j.json"));
  EXPECT_LT(glm::distance(PositionOf(j, 13), JointPositions(sk, fk.frames[4])[3]), 1e-4);
  EXPECT_TRUE(j["ik"][0]["reached"].get<bool>());
}
