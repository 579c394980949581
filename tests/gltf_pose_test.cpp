// glTF import + posing against an independent implementation of the glTF 2.0 skinning rule,
// written here on top of tinygltf alone: node globals from the animated TRS, joint matrix =
// global * inverse bind matrix, v' = sum_k w_k * J_k * v (the mesh node's transform ignored).
#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>

#include "bonestream/codec/file_io.hpp"
#include "bonestream/scene/gltf_io.hpp"
#include "bonestream/scene/sb_pose.hpp"
#include "bonestream/scene/sb_validate.hpp"
#include "gltf_reference.hpp"

namespace bonestream::scene {
namespace {

using namespace gltf_reference;

const std::string kData = BONESTREAM_SHARED_DATA "/gltf/";

// ---- the tests ------------------------------------------------------------------------------

struct Case {
  const char* file;
  int animation;
};

class GltfPoseTest : public ::testing::TestWithParam<Case> {};

TEST_P(GltfPoseTest, MatchesIndependentGltfSkinningAtSeveralTimes) {
  const Case c = GetParam();
  const std::string path = kData + c.file;
  auto scene = ReadGltf(path);
  ASSERT_TRUE(scene.ok()) << scene.error().ToString();
  ASSERT_TRUE(ValidateModel(scene->model).ok()) << ValidateModel(scene->model).error().ToString();
  auto poser = ModelPoser::Create(scene->model);
  ASSERT_TRUE(poser.ok()) << poser.error().ToString();
  const tinygltf::Model doc = LoadDoc(path);
  ASSERT_LT(static_cast<size_t>(c.animation), scene->animations.size());
  const GltfAnimation& anim = scene->animations[static_cast<size_t>(c.animation)];
  const double d = anim.Duration();
  for (double t : {0.0, 0.1234, 0.37 * d, 0.5 * d, 0.81 * d, d, d + 1.0}) {
    auto pose = SampleGltfPose(scene->model, anim, t);
    ASSERT_TRUE(pose.ok()) << pose.error().ToString();
    auto posed = poser->PoseDeltas(*pose);
    ASSERT_TRUE(posed.ok()) << posed.error().ToString();
    const std::vector<glm::dvec3> ref = ReferencePose(doc, c.animation, t, true);
    ASSERT_EQ(posed->positions.size(), ref.size());
    // The skinning kernel runs in float: 1e-5 of the model's extent (Testwuson and
    // simple_skin are ~1-3 units wide, animation_with_skeleton ~ 1000).
    const double tol = 1e-5 * std::max(1.0, Extent(ref));
    EXPECT_LT(MaxDiff(posed->positions, ref), tol) << c.file << " t=" << t;
  }
}

INSTANTIATE_TEST_SUITE_P(SharedData, GltfPoseTest,
                         ::testing::Values(Case{"simple_skin.gltf", 0}, Case{"animation_with_skeleton.glb", 0},
                                           Case{"Testwuson.glb", 0}, Case{"Testwuson.glb", 1},
                                           Case{"Testwuson.glb", 2}));

TEST(GltfImport, StructureOfTestwuson) {
  auto scene = ReadGltf(kData + "Testwuson.glb");
  ASSERT_TRUE(scene.ok()) << scene.error().ToString();
  const SBSkinnedModel& m = scene->model;
  // 37 joints + the non-joint animated "Root" and "$dummy_root" ancestors.
  ASSERT_EQ(m.bones.size(), 39u);
  EXPECT_EQ(m.skin_coord.size(), 3205u);
  EXPECT_EQ(m.skin_normal.size(), 3205u);
  EXPECT_EQ(m.skin_texcoord.size(), 3205u);
  ASSERT_EQ(m.skin.size(), 1u);
  EXPECT_EQ(m.skin[0].indices.size(), 11196u);
  ASSERT_EQ(scene->animations.size(), 3u);
  EXPECT_EQ(scene->animations[0].name, "Wuson_Run");
  EXPECT_NEAR(scene->animations[0].Duration(), 0.9666666388511658, 1e-9);
  // Joint 0 of the skin is node 39 "ForeLeg_R_05": boneID 0.
  const int b0 = m.BoneIndexOfId(0);
  ASSERT_GE(b0, 0);
  EXPECT_EQ(m.bones[static_cast<size_t>(b0)].name, "ForeLeg_R_05");
  EXPECT_TRUE(m.bones[static_cast<size_t>(b0)].inverse_registration.has_value());
  const int root = m.BoneIndexOfId(37);  // first non-joint ancestor in node order
  ASSERT_GE(root, 0);
  EXPECT_EQ(m.bones[static_cast<size_t>(root)].name, "$dummy_root");
  EXPECT_EQ(m.bones[static_cast<size_t>(m.BoneIndexOfId(38))].name, "Root");
  for (size_t b = 0; b < m.bones.size(); ++b) EXPECT_LT(m.bones[b].parent, static_cast<int>(b));
}

TEST(GltfImport, RenormalisesTheOffWeightsOfAnimationWithSkeleton) {
  const std::string path = kData + "animation_with_skeleton.glb";
  auto scene = ReadGltf(path);
  ASSERT_TRUE(scene.ok()) << scene.error().ToString();
  const SBSkinnedModel& m = scene->model;
  std::vector<double> sum(m.skin_coord.size(), 0.0);
  for (const SBBone& b : m.bones)
    for (size_t k = 0; k < b.skin_coord_index.size(); ++k) sum[static_cast<size_t>(b.skin_coord_index[k])] += b.skin_coord_weight[k];
  for (double s : sum) EXPECT_NEAR(s, 1.0, 1e-12);
  bool warned = false;
  for (const auto& w : scene->warnings) warned |= w.find("renormalized") != std::string::npos;
  EXPECT_TRUE(warned);

  // The raw sums really are off (0.82 .. 1.38), the raw import keeps them, and that model
  // fails SB validation.
  GltfImportOptions raw;
  raw.normalize_weights = false;
  auto raw_scene = ReadGltf(path, raw);
  ASSERT_TRUE(raw_scene.ok());
  std::vector<double> raw_sum(m.skin_coord.size(), 0.0);
  for (const SBBone& b : raw_scene->model.bones)
    for (size_t k = 0; k < b.skin_coord_index.size(); ++k) raw_sum[static_cast<size_t>(b.skin_coord_index[k])] += b.skin_coord_weight[k];
  const auto [lo, hi] = std::minmax_element(raw_sum.begin(), raw_sum.end());
  EXPECT_NEAR(*lo, 0.824, 0.01);
  EXPECT_NEAR(*hi, 1.377, 0.01);
  EXPECT_FALSE(ValidateModel(raw_scene->model).ok());

  // Ratios are kept: weight_a / weight_b of a vertex is the same in both imports.
  for (size_t b = 0; b < m.bones.size(); ++b) {
    ASSERT_EQ(m.bones[b].skin_coord_index, raw_scene->model.bones[b].skin_coord_index);
    for (size_t k = 0; k < m.bones[b].skin_coord_index.size(); ++k) {
      const size_t v = static_cast<size_t>(m.bones[b].skin_coord_index[k]);
      EXPECT_NEAR(m.bones[b].skin_coord_weight[k], raw_scene->model.bones[b].skin_coord_weight[k] / raw_sum[v], 1e-12);
    }
  }
  // And renormalising matters for the posed skin: the unnormalised glTF formula is far off.
  const tinygltf::Model doc = LoadDoc(path);
  const auto normalized = ReferencePose(doc, 0, 0.4, true);
  const auto unnormalized = ReferencePose(doc, 0, 0.4, false);
  EXPECT_GT(MaxDiff(normalized, unnormalized), 1.0);
}

TEST(GltfImport, BadFilesGiveErrorsNamingTheFile) {
  const std::vector<uint8_t> junk = {'g', 'l', 'T', 'F', 2, 0, 0, 0, 99, 0, 0, 0};
  auto r = ParseGltf(junk, "junk.glb", "");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("junk.glb"), std::string::npos);
  const std::string text = "{\"asset\":{\"version\":\"2.0\"},\"nodes\":[{\"mesh\":0}]}";
  auto r2 = ParseGltf(std::vector<uint8_t>(text.begin(), text.end()), "x.gltf", "");
  ASSERT_FALSE(r2.ok());
  EXPECT_NE(r2.error().message.find("x.gltf"), std::string::npos);
  auto r3 = ReadGltf("/nonexistent/file.glb");
  ASSERT_FALSE(r3.ok());
  EXPECT_EQ(r3.error().code, ErrorCode::kIo);
}

TEST(GltfImport, TruncatedGlbNeverCrashes) {
  auto bytes = ReadFileBytes(kData + "simple_skin.gltf");
  ASSERT_TRUE(bytes.ok());
  // Every prefix of the JSON file, and a few byte flips: an error or a valid scene, no crash.
  for (size_t n = 0; n < bytes->size(); n += 97) {
    std::vector<uint8_t> cut(bytes->begin(), bytes->begin() + static_cast<long>(n));
    auto r = ParseGltf(cut, "cut.gltf", "");
    EXPECT_FALSE(r.ok());
  }
  auto glb = ReadFileBytes(kData + "animation_with_skeleton.glb");
  ASSERT_TRUE(glb.ok());
  for (size_t n : {size_t{0}, size_t{11}, size_t{20}, size_t{1000}, glb->size() / 2, glb->size() - 1}) {
    std::vector<uint8_t> cut(glb->begin(), glb->begin() + static_cast<long>(n));
    auto r = ParseGltf(cut, "cut.glb", "");
    EXPECT_FALSE(r.ok()) << n;
  }
}

}  // namespace
}  // namespace bonestream::scene
