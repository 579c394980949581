// ModelPoser's IK (SPEC.md §6.8): a BBA stream whose chain end carries its world position poses
// the same end effector as the forward-kinematics pose it was made from (within 1e-4), through
// the real encoder and decoder; the root's stream values are ignored; the limits hold; a model
// without a driven end poses as forward kinematics; PoseFields solves --set style targets.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "bba_jobs.hpp"
#include "bonestream/scene/rotation.hpp"
#include "bonestream/scene/sb_pose.hpp"

using namespace bonestream;
using namespace bonestream::scene;

namespace {

// base (ID 10, not in a chain) -> root (1) -> mid (3) -> mid (3) -> end (2) -> tip (0)
SBSkinnedModel ChainModel() {
  SBSkinnedModel m;
  m.name = "chain";
  const int n = 6;
  for (int i = 0; i < n; ++i) {
    SBBone b;
    b.bone_id = 10 + i;
    b.name = "b" + std::to_string(i);
    b.parent = i - 1;
    b.translation = i == 0 ? glm::dvec3(0.2, 1.0, 0.0) : glm::dvec3(0.0, 0.35, 0.05 * i);
    b.rotation_order = i % 2 == 0 ? 0 : 13;
    b.ik_chain_position = i == 1 ? 1 : (i == 2 || i == 3) ? 3 : i == 4 ? 2 : 0;
    if (i >= 1 && i <= 3) {
      b.ik_yaw_limit = {-1.2, 1.2};
      b.ik_pitch_limit = {-0.8, 0.9};
      b.ik_roll_limit = {-1.0, 1.0};
    }
    m.skin_coord.push_back(b.translation + glm::dvec3(0.01 * i, 0, 0));
    b.skin_coord_index = {i};
    b.skin_coord_weight = {1.0};
    m.bones.push_back(b);
  }
  m.skin.push_back({"s", {}, {0, 1, 2, 3, 4, 5}});
  return m;
}

codec::BoneMask Bits(std::initializer_list<int> components) {
  codec::BoneMask m = 0;
  for (int c : components) m = static_cast<codec::BoneMask>(m | (1u << c));
  return m;
}

}  // namespace

TEST(SbPoseIk, StreamDrivenEndPosesLikeTheForwardKinematicsItCameFrom) {
  using namespace codec;
  const SBSkinnedModel model = ChainModel();
  auto poser = ModelPoser::Create(model);
  ASSERT_TRUE(poser.ok()) << poser.error().ToString();
  ASSERT_EQ(poser->ik_chains().size(), 1u);
  EXPECT_TRUE(poser->ik_warnings().empty());
  const Skeleton& sk = poser->skeleton();
  // the FK motion: every rotation inside the limits
  Motion fk;
  for (int f = 0; f < 30; ++f) {
    Pose p = RestPose(sk);
    const double t = 0.2 * f;
    p[0][kRa] = 0.3 * std::sin(t), p[0][kRc] = 0.2 * std::cos(t);
    for (size_t i = 1; i <= 3; ++i) {
      p[i][kRa] = 0.9 * std::sin(t + static_cast<double>(i));
      p[i][kRb] = 0.6 * std::cos(1.3 * t + static_cast<double>(i));
      p[i][kRc] = 0.5 * std::sin(0.7 * t);
    }
    p[4][kRb] = 0.4 * std::sin(t);
    fk.frames.push_back(p);
  }
  // the stream: the end carries its world position; the root's values stay (they are ignored)
  tools::SkeletalClip clip;
  clip.skeleton = sk;
  for (auto& b : clip.skeleton.bones) b.animated = Bits({kRa, kRb, kRc});
  clip.skeleton.bones[4].animated = Bits({kTx, kTy, kTz, kRa, kRb, kRc});
  clip.motion = fk;
  WriteIkTargets(sk, poser->ik_chains(), &clip.motion);
  EXPECT_EQ(clip.motion.frames[7][4][kTy], JointPositions(sk, fk.frames[7])[4].y);
  tools::BbaEncodeSettings settings;
  settings.quant = 0;
  auto enc = tools::EncodeClipToBba(clip, settings);
  ASSERT_TRUE(enc.ok()) << enc.error().ToString();
  auto dec = tools::DecodeBbaToClip(enc->file);
  ASSERT_TRUE(dec.ok()) << dec.error().ToString();
  ASSERT_EQ(dec->motion.frames.size(), fk.frames.size());
  std::vector<BoneMask> mask;
  for (const auto& b : dec->skeleton.bones) mask.push_back(b.animated);
  for (size_t f = 0; f < fk.frames.size(); ++f) {
    auto posed = poser->PoseStream(dec->motion.frames[f], mask);
    ASSERT_TRUE(posed.ok()) << posed.error().ToString();
    ASSERT_EQ(posed->ik.size(), 1u);
    EXPECT_TRUE(posed->ik[0].second.reached) << f;
    const auto want = WorldTransforms(sk, fk.frames[f]);
    // end effector within 1e-4 of the FK pose
    EXPECT_LT(glm::distance(glm::dvec3(posed->bone_world[4][3]), glm::dvec3(want[4][3])), 1e-4) << "frame " << f;
    // the base bone (outside the chain) follows its values
    EXPECT_LT(glm::distance(glm::dvec3(posed->bone_world[0][3]), glm::dvec3(want[0][3])), 1e-5);
    // the limits hold: decompose every chain bone's solved rotation relative to rest
    for (size_t i = 1; i <= 3; ++i) {
      const glm::dmat4 parent = posed->bone_world[static_cast<size_t>(sk.bones[i].parent)];
      const glm::dquat local = glm::quat_cast(glm::dmat3(glm::inverse(parent) * posed->bone_world[i]));
      const glm::dvec3 e = QuatToEuler(glm::conjugate(sk.bones[i].rest.rotation) * local, sk.bones[i].rotation_order);
      const std::string order = RotationOrderName(sk.bones[i].rotation_order);
      for (int k = 0; k < 3; ++k) {
        const int axis = order[static_cast<size_t>(k)] - 'X';
        const glm::dvec2 lim = sk.bones[i].ik.rotation[static_cast<size_t>(axis)];
        EXPECT_GE(e[k], lim.x - 1e-6) << f << " bone " << i;
        EXPECT_LE(e[k], lim.y + 1e-6) << f << " bone " << i;
      }
    }
    // the skin follows the solved bones: vertex 4 is bound to the end with weight 1
    const glm::dvec3 v4 = glm::dvec3(posed->skinning[4] * glm::dvec4(model.skin_coord[4], 1.0));
    EXPECT_LT(glm::distance(posed->positions[4], v4), 1e-6);
  }
}

TEST(SbPoseIk, RootValuesAreIgnoredAndUndrivenChainsAreForwardKinematics) {
  using namespace codec;
  auto poser = ModelPoser::Create(ChainModel());
  ASSERT_TRUE(poser.ok());
  const Skeleton& sk = poser->skeleton();
  Pose p = RestPose(sk);
  p[2][kRa] = 0.5;
  p[4][kTx] = 0.3, p[4][kTy] = 1.9, p[4][kTz] = 0.2;
  std::vector<BoneMask> mask(sk.bones.size(), Bits({kRa, kRb, kRc}));
  mask[4] = Bits({kTx, kTy, kTz});
  auto a = poser->PoseStream(p, mask);
  Pose q = p;
  q[1][kRa] = 1.0, q[1][kRb] = -0.7, q[1][kTx] = 5.0;  // root values: ignored
  auto b = poser->PoseStream(q, mask);
  ASSERT_TRUE(a.ok() && b.ok());
  for (size_t i = 0; i < sk.bones.size(); ++i)
    EXPECT_LT(glm::distance(glm::dvec3(a->bone_world[i][3]), glm::dvec3(b->bone_world[i][3])), 1e-12) << i;
  EXPECT_LT(glm::distance(glm::dvec3(a->bone_world[4][3]), glm::dvec3(0.3, 1.9, 0.2)), 1e-6);
  // only Ty in the mask: X and Z come from the end's position before solving
  std::vector<BoneMask> ty = mask;
  ty[4] = Bits({kTy});
  Pose r = RestPose(sk);
  r[4][kTy] = 2.2;
  auto c = poser->PoseStream(r, ty);
  ASSERT_TRUE(c.ok());
  const glm::dvec3 before = JointPositions(sk, RestPose(sk))[4];
  EXPECT_LT(glm::distance(glm::dvec3(c->bone_world[4][3]), glm::dvec3(before.x, 2.2, before.z)), 1e-5);
  // no translation in the end's mask: plain FK, identical to PoseDeltas
  std::vector<BoneMask> none(sk.bones.size(), Bits({kRa, kRb, kRc}));
  auto d = poser->PoseStream(p, none);
  auto e = poser->PoseDeltas(p);
  ASSERT_TRUE(d.ok() && e.ok());
  EXPECT_TRUE(d->ik.empty());
  for (size_t i = 0; i < sk.bones.size(); ++i) EXPECT_EQ(d->bone_world[i], e->bone_world[i]);
}

TEST(SbPoseIk, SolveStreamPoseGivesFkValuesOfTheSolvedPose) {
  using namespace codec;
  auto poser = ModelPoser::Create(ChainModel());
  ASSERT_TRUE(poser.ok());
  const Skeleton& sk = poser->skeleton();
  Pose p = RestPose(sk);
  p[0][kRb] = 0.3;
  p[1][kRa] = 2.0;  // ignored root value
  p[3][kRc] = 0.2;
  p[4][kTx] = 0.4, p[4][kTy] = 2.0, p[4][kTz] = 0.3;
  p[5][kRa] = 0.7;  // below the end: follows it
  std::vector<BoneMask> mask(sk.bones.size(), Bits({kRa, kRb, kRc}));
  mask[4] = Bits({kTx, kTy, kTz});
  auto posed = poser->PoseStream(p, mask);
  auto values = poser->SolveStreamPose(p, mask);
  ASSERT_TRUE(posed.ok() && values.ok());
  const auto w = WorldTransforms(sk, *values);
  for (size_t i = 0; i < sk.bones.size(); ++i)
    EXPECT_LT(glm::distance(glm::dvec3(w[i][3]), glm::dvec3(posed->bone_world[i][3])), 1e-9) << i;
  EXPECT_LT(glm::distance(glm::dvec3(w[4][3]), glm::dvec3(0.4, 2.0, 0.3)), 1e-6);
  EXPECT_EQ((*values)[5], p[5]);
  EXPECT_EQ((*values)[0], p[0]);
}

TEST(SbPoseIk, PoseFieldsSolvesTargetsAndRejectsBonesThatAreNotChainEnds) {
  const SBSkinnedModel m = ChainModel();
  auto poser = ModelPoser::Create(m);
  ASSERT_TRUE(poser.ok());
  const glm::dvec3 target(0.5, 1.8, 0.3);
  auto posed = poser->PoseFields(m, {{4, target}});
  ASSERT_TRUE(posed.ok()) << posed.error().ToString();
  EXPECT_LT(glm::distance(glm::dvec3(posed->bone_world[4][3]), target), 1e-5);
  EXPECT_FALSE(poser->PoseFields(m, {{2, target}}).ok());
}

TEST(SbPoseIk, MalformedChainsAreReportedAndPosedWithoutIk) {
  SBSkinnedModel m = ChainModel();
  m.bones[1].ik_chain_position = 0;  // the end has no root any more
  auto poser = ModelPoser::Create(m);
  ASSERT_TRUE(poser.ok());
  EXPECT_TRUE(poser->ik_chains().empty());
  ASSERT_FALSE(poser->ik_warnings().empty());
  EXPECT_NE(poser->ik_warnings()[0].find("b4"), std::string::npos) << poser->ik_warnings()[0];
}
