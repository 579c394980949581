// Retargeting the CMU clip onto the H-Anim body: the H-Anim bones point where the CMU bones
// point, and data/cmu_01_01_walk.bap (the project's own BAP sample) is exactly what this
// retargeting produces (set BONESTREAM_WRITE_SAMPLES=1 to rewrite it).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "bonestream/codec/bap_text.hpp"
#include "bonestream/codec/file_io.hpp"
#include "bonestream/scene/bvh.hpp"
#include "bonestream/scene/hanim_retarget.hpp"

using namespace bonestream;
using namespace bonestream::scene;

namespace {

struct ClipSetup {
  BvhData bvh;
  HanimBody body = MakeDefaultHanimBody();
  RetargetOptions options;
};

const ClipSetup& TheSetup() {
  static const ClipSetup s = [] {
    ClipSetup s;
    auto b = ReadBvh(std::string(BONESTREAM_SHARED_DATA) + "/bvh/01_01.bvh");
    if (!b.ok()) return s;
    s.bvh = std::move(b).value();
    // metres per CMU unit: the leg (hip -> ankle) lengths of both skeletons
    const auto hp = JointPositions(s.body.skeleton, RestPose(s.body.skeleton));
    const auto sp = JointPositions(s.bvh.skeleton, RestPose(s.bvh.skeleton));
    auto at = [](const Skeleton& k, const std::vector<glm::dvec3>& p, const char* n) { return p[static_cast<size_t>(k.IndexOfName(n))]; };
    const double h = glm::length(at(s.body.skeleton, hp, "l_knee") - at(s.body.skeleton, hp, "l_hip")) +
                     glm::length(at(s.body.skeleton, hp, "l_ankle") - at(s.body.skeleton, hp, "l_knee"));
    const double c = glm::length(at(s.bvh.skeleton, sp, "LeftLeg") - at(s.bvh.skeleton, sp, "LeftUpLeg")) +
                     glm::length(at(s.bvh.skeleton, sp, "LeftFoot") - at(s.bvh.skeleton, sp, "LeftLeg"));
    s.options.unit_scale = std::round(h / c * 1e4) / 1e4;
    s.options.first_frame = 0;
    s.options.frame_count = 120;  // 4 s
    s.options.frame_step = 4;     // 120 -> 30 fps
    return s;
  }();
  return s;
}

}  // namespace

TEST(HanimRetarget, BonesPointLikeTheCmuBones) {
  const ClipSetup& s = TheSetup();
  ASSERT_FALSE(s.bvh.skeleton.bones.empty());
  const auto pairs = CmuToHanimPairs();
  auto seq = RetargetToHanim(s.body, s.bvh.skeleton, s.bvh.motion, pairs, s.options);
  ASSERT_TRUE(seq.ok()) << seq.error().ToString();
  ASSERT_EQ(seq->frames.size(), 120u);
  EXPECT_DOUBLE_EQ(seq->fps, 30.0);
  const Motion m = BapSequenceToMotion(s.body, *seq);
  double worst_leg = 0, worst_arm = 0;
  for (size_t f = 0; f < seq->frames.size(); ++f) {
    const auto hp = JointPositions(s.body.skeleton, m.frames[f]);
    const auto sp = JointPositions(s.bvh.skeleton, s.bvh.motion.frames[f * 4]);
    for (const RetargetPair& p : pairs) {
      if (p.hanim_child.empty()) continue;
      const auto dh = glm::normalize(hp[static_cast<size_t>(s.body.skeleton.IndexOfName(p.hanim_child))] -
                                     hp[static_cast<size_t>(s.body.skeleton.IndexOfName(p.hanim))]);
      const auto ds = glm::normalize(sp[static_cast<size_t>(s.bvh.skeleton.IndexOfName(p.source_child))] -
                                     sp[static_cast<size_t>(s.bvh.skeleton.IndexOfName(p.source))]);
      const double angle = std::acos(std::clamp(glm::dot(dh, ds), -1.0, 1.0));
      const bool leg = p.hanim.find("hip") != std::string::npos || p.hanim.find("knee") != std::string::npos;
      const bool arm = p.hanim.find("shoulder") != std::string::npos || p.hanim.find("elbow") != std::string::npos;
      if (leg) worst_leg = std::max(worst_leg, angle);
      if (arm) worst_arm = std::max(worst_arm, angle);
      if (std::getenv("BS_DEBUG") && angle > 0.1) std::printf("frame %zu %s %.3f\n", f, p.hanim.c_str(), angle);
    }
  }
  RecordProperty("worst_leg_rad", std::to_string(worst_leg));
  RecordProperty("worst_arm_rad", std::to_string(worst_arm));
  EXPECT_LT(worst_leg, 0.10);
  EXPECT_LT(worst_arm, 0.15);  // the elbows bend about X only
}

TEST(HanimRetarget, SampleFileIsThisRetargeting) {
  const ClipSetup& s = TheSetup();
  ASSERT_FALSE(s.bvh.skeleton.bones.empty());
  auto seq = RetargetToHanim(s.body, s.bvh.skeleton, s.bvh.motion, CmuToHanimPairs(), s.options);
  ASSERT_TRUE(seq.ok());
  codec::BapText t;
  t.header.version = "3.1";
  t.header.name = "cmu_01_01_walk";
  t.header.fps = seq->fps;
  t.frames = seq->frames;
  const std::string text = "# CMU mocap subject 01 trial 01 (mocap.cs.cmu.edu), frames 0-476 every 4th, retargeted\n"
                           "# onto the bonestream default H-Anim body (scene/hanim_retarget.hpp); 1e-5 rad, mm\n" +
                           codec::FormatBapText(t);
  const std::string path = std::string(BONESTREAM_SOURCE_DIR) + "/data/cmu_01_01_walk.bap";
  if (std::getenv("BONESTREAM_WRITE_SAMPLES")) {
    ASSERT_TRUE(WriteFileAtomic(path, text).ok());
  }
  auto stored = ReadFileText(path);
  ASSERT_TRUE(stored.ok()) << stored.error().ToString();
  EXPECT_EQ(*stored, text);
  auto parsed = codec::ParseBapText(*stored, path, {.strict = true}, nullptr);
  ASSERT_TRUE(parsed.ok());
  EXPECT_EQ(parsed->frames.size(), 120u);
}
