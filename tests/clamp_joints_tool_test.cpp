// bap_encode --clamp-joints LIMITS.json: the encoded motion satisfies the joint models (a knee
// on the left leg and a yaw box on the right forearm) in every frame, while the unclamped
// encoding of the same clip does not; bad limit files fail with no output.
#include <gtest/gtest.h>

#include <fstream>

#include "bba_jobs.hpp"
#include "bonestream/codec/bba_container.hpp"
#include "bonestream/scene/joint_limits.hpp"
#include "bonestream/scene/rotation.hpp"
#include "tool_test_support.hpp"

using namespace bonestream;
using namespace bonestream::scene;

namespace {

class ClampJoints : public tool_test::ScratchTest {};

const char* kLimits = R"({"joints": [
  {"bone": "LeftLeg", "kind": "knee", "flexion": [0, 0.6], "twist": [[0, -0.05, 0.05], [0.6, -0.2, 0.2]]},
  {"bone": "RightForeArm", "kind": "euler_box", "yaw": [-0.05, 0.05]}
]})";

// The number of bone-frames of `bba` outside the models (the models' own test, 2e-3 rad slack).
int Violations(const std::string& bba, const JointModels& models, const Skeleton& sk) {
  auto file = codec::ReadBbaFile(bba);
  EXPECT_TRUE(file.ok());
  auto clip = tools::DecodeBbaToClip(*file);
  EXPECT_TRUE(clip.ok());
  int bad = 0;
  for (const Pose& p : clip->motion.frames) {
    for (size_t i = 0; i < sk.bones.size(); ++i) {
      for (const JointModel& m : models.per_bone[i]) {
        const glm::dquat q = EulerToQuat({p[i][codec::kRa], p[i][codec::kRb], p[i][codec::kRc]}, sk.bones[i].rotation_order);
        if (!m.Contains(q, 2e-3)) ++bad;  // quantization of the stream: well below 2e-3 rad
      }
    }
  }
  return bad;
}

}  // namespace

TEST_F(ClampJoints, EncodedFramesRespectTheLimits) {
  { std::ofstream(Path("limits.json")) << kLimits; }
  const std::string bvh = BONESTREAM_SOURCE_DIR "/data/cmu_01_01.bvh";
  auto clip = tools::LoadSkeletalClip(bvh);
  ASSERT_TRUE(clip.ok());
  auto models = ReadJointModels(Path("limits.json"), clip->skeleton);
  ASSERT_TRUE(models.ok()) << models.error().ToString();
  const auto r = tool_test::RunToolCaptured("bap_encode " + bvh + " -o " + Path("c.bba") + " --clamp-joints " + Path("limits.json"));
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("clamped"), std::string::npos) << r.out;
  ASSERT_EQ(tool_test::RunTool("bap_encode " + bvh + " -o " + Path("u.bba")), 0);
  EXPECT_EQ(Violations(Path("c.bba"), *models, clip->skeleton), 0);
  EXPECT_GT(Violations(Path("u.bba"), *models, clip->skeleton), 100);
}

TEST_F(ClampJoints, BadLimitsFailWithoutOutput) {
  const std::string bvh = BONESTREAM_SOURCE_DIR "/data/cmu_01_01.bvh";
  { std::ofstream(Path("bad.json")) << R"({"joints": [{"bone": "NoSuchBone", "kind": "hinge", "range": [0, 1]}]})"; }
  const auto r = tool_test::RunToolCaptured("bap_encode " + bvh + " -o " + Path("c.bba") + " --clamp-joints " + Path("bad.json"));
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find("NoSuchBone"), std::string::npos) << r.out;
  EXPECT_FALSE(std::ifstream(Path("c.bba")).good());
  EXPECT_NE(tool_test::RunTool("bap_encode " + bvh + " -o " + Path("c.bba") + " --clamp-joints " + Path("missing.json")), 0);
  EXPECT_FALSE(std::ifstream(Path("c.bba")).good());
}
