// glTF animation sampling (hand-computed LINEAR / STEP / CUBICSPLINE values), LoadGltfClip
// (frames and world matrices against the independent reference), and export -> import round
// trips of the shared models with and without a motion.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "bonestream/scene/gltf_io.hpp"
#include "bonestream/scene/rotation.hpp"
#include "bonestream/scene/sb_pose.hpp"
#include "gltf_reference.hpp"

namespace bonestream::scene {
namespace {

using gltf_reference::Extent;
using gltf_reference::LoadDoc;
using gltf_reference::MaxDiff;
using gltf_reference::ReferenceGlobals;

const std::string kData = BONESTREAM_SHARED_DATA "/gltf/";

GltfTrack Track(GltfPath path, GltfInterpolation interp, std::vector<double> times, std::vector<double> values) {
  GltfTrack t;
  t.path = path;
  t.interpolation = interp;
  t.times = std::move(times);
  t.values = std::move(values);
  return t;
}

TEST(GltfSampling, LinearStepAndClamping) {
  const GltfTrack lin = Track(GltfPath::kTranslation, GltfInterpolation::kLinear, {1.0, 3.0}, {0, 0, 0, 2, 4, -6});
  auto v = SampleGltfTrack(lin, 1.5);  // u = 0.25
  ASSERT_TRUE(v.ok());
  EXPECT_DOUBLE_EQ((*v)[0], 0.5);
  EXPECT_DOUBLE_EQ((*v)[1], 1.0);
  EXPECT_DOUBLE_EQ((*v)[2], -1.5);
  EXPECT_DOUBLE_EQ((*SampleGltfTrack(lin, 0.0))[0], 0.0);   // before the first key
  EXPECT_DOUBLE_EQ((*SampleGltfTrack(lin, 10.0))[2], -6.0); // after the last key
  const GltfTrack step = Track(GltfPath::kScale, GltfInterpolation::kStep, {0.0, 1.0, 2.0}, {1, 1, 1, 2, 2, 2, 3, 3, 3});
  EXPECT_DOUBLE_EQ((*SampleGltfTrack(step, 0.999))[0], 1.0);
  EXPECT_DOUBLE_EQ((*SampleGltfTrack(step, 1.0))[0], 2.0);
  EXPECT_DOUBLE_EQ((*SampleGltfTrack(step, 1.7))[1], 2.0);
  EXPECT_DOUBLE_EQ((*SampleGltfTrack(step, 2.5))[2], 3.0);
}

TEST(GltfSampling, RotationSlerpTakesTheShortArc) {
  const double h = std::sqrt(0.5);
  // identity -> 90 degrees about z, the second key stored with the opposite sign.
  const GltfTrack rot = Track(GltfPath::kRotation, GltfInterpolation::kLinear, {0.0, 1.0}, {0, 0, 0, 1, 0, 0, -h, -h});
  auto q = SampleGltfTrack(rot, 0.5);
  ASSERT_TRUE(q.ok());
  const double a = std::numbers::pi / 8;  // half of 45 degrees
  EXPECT_NEAR((*q)[0], 0.0, 1e-15);
  EXPECT_NEAR((*q)[1], 0.0, 1e-15);
  EXPECT_NEAR(std::abs((*q)[2]), std::sin(a), 1e-12);
  EXPECT_NEAR(std::abs((*q)[3]), std::cos(a), 1e-12);
  EXPECT_GT((*q)[2] * (*q)[3], 0.0);  // +45 degrees, not the long way round
}

TEST(GltfSampling, CubicSplineIsTheGltfHermite) {
  // One component shown, key 0 at t=0: in 9, value 1, out 2; key 1 at t=2: in 3, value 5, out 9.
  // p(u) = (2u^3-3u^2+1) p0 + (u^3-2u^2+u) dt b0 + (-2u^3+3u^2) p1 + (u^3-u^2) dt a1, dt = 2.
  const GltfTrack cub = Track(GltfPath::kTranslation, GltfInterpolation::kCubicSpline, {0.0, 2.0},
                              {9, 0, 0, 1, 0, 0, 2, 0, 0, 3, 0, 0, 5, 0, 0, 9, 0, 0});
  auto at = [&](double t) { return (*SampleGltfTrack(cub, t))[0]; };
  // u = 0.5: 0.5*1 + 0.125*2*2 + 0.5*5 - 0.125*2*3 = 0.5 + 0.5 + 2.5 - 0.75 = 2.75
  EXPECT_NEAR(at(1.0), 2.75, 1e-12);
  // u = 0.25: (0.03125-0.1875+1)=0.84375; (0.015625-0.125+0.25)=0.140625; (-0.03125+0.1875)=0.15625;
  // (0.015625-0.0625)=-0.046875 -> 0.84375 + 0.140625*4 + 0.15625*5 - 0.046875*6 = 1.90625
  EXPECT_NEAR(at(0.5), 1.90625, 1e-12);
  EXPECT_DOUBLE_EQ(at(0.0), 1.0);
  EXPECT_DOUBLE_EQ(at(7.0), 5.0);
  // Rotations come back normalized.
  const GltfTrack crot = Track(GltfPath::kRotation, GltfInterpolation::kCubicSpline, {0.0, 1.0},
                               {0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 0, 0, 0, 0});
  auto q = SampleGltfTrack(crot, 0.5);
  ASSERT_TRUE(q.ok());
  EXPECT_NEAR(std::hypot(std::hypot((*q)[0], (*q)[1]), std::hypot((*q)[2], (*q)[3])), 1.0, 1e-12);
}

TEST(GltfSampling, MalformedTracksAreErrors) {
  EXPECT_FALSE(SampleGltfTrack(Track(GltfPath::kTranslation, GltfInterpolation::kLinear, {}, {}), 0.0).ok());
  EXPECT_FALSE(SampleGltfTrack(Track(GltfPath::kTranslation, GltfInterpolation::kLinear, {0.0, 1.0}, {1, 2, 3}), 0.5).ok());
  EXPECT_FALSE(SampleGltfTrack(Track(GltfPath::kTranslation, GltfInterpolation::kLinear, {1.0, 1.0}, {1, 2, 3, 4, 5, 6}), 0.5).ok());
  EXPECT_FALSE(SampleGltfTrack(Track(GltfPath::kRotation, GltfInterpolation::kCubicSpline, {0.0}, {0, 0, 0, 1}), 0.5).ok());
}

TEST(GltfClip, FramesAndWorldMatricesMatchTheReference) {
  const std::string path = kData + "Testwuson.glb";
  auto clip = LoadGltfClip(path, 0, 30.0);
  ASSERT_TRUE(clip.ok()) << clip.error().ToString();
  EXPECT_EQ(clip->name, "Wuson_Run");
  // 0 .. 0.9667 s at 30 fps: frames 0..29.
  ASSERT_EQ(clip->motion.frames.size(), 30u);
  EXPECT_DOUBLE_EQ(clip->motion.frame_time, 1.0 / 30.0);
  EXPECT_TRUE(clip->skeleton.Validate().ok());
  auto scene = ReadGltf(path);
  ASSERT_TRUE(scene.ok());
  const tinygltf::Model doc = LoadDoc(path);
  // bone -> node by name (Testwuson's node names are unique)
  std::vector<size_t> node_of_bone;
  for (const Bone& b : clip->skeleton.bones) {
    size_t n = 0;
    while (n < doc.nodes.size() && doc.nodes[n].name != b.name) ++n;
    ASSERT_LT(n, doc.nodes.size()) << b.name;
    node_of_bone.push_back(n);
  }
  int animated = 0;
  for (const Bone& b : clip->skeleton.bones) animated += b.animated != 0;
  EXPECT_EQ(animated, 38);  // 37 joints + "Root"
  for (size_t f = 0; f < clip->motion.frames.size(); f += 7) {
    const auto world = WorldTransforms(clip->skeleton, clip->motion.frames[f]);
    const auto ref = ReferenceGlobals(doc, 0, static_cast<double>(f) / 30.0);
    for (size_t b = 0; b < world.size(); ++b)
      for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) EXPECT_NEAR(world[b][c][r], ref[node_of_bone[b]][c][r], 1e-9) << b;
  }
  // Continuous Euler angles: no jump of pi or more between frames.
  for (size_t f = 1; f < clip->motion.frames.size(); ++f)
    for (size_t b = 0; b < clip->skeleton.bones.size(); ++b)
      for (int c = codec::kRa; c <= codec::kRc; ++c)
        EXPECT_LT(std::abs(clip->motion.frames[f][b][static_cast<size_t>(c)] - clip->motion.frames[f - 1][b][static_cast<size_t>(c)]),
                  std::numbers::pi);
  EXPECT_FALSE(LoadGltfClip(path, 3).ok());
  EXPECT_FALSE(LoadGltfClip(path, 0, 0.0).ok());
}

class GltfRoundTrip : public ::testing::TestWithParam<const char*> {};

TEST_P(GltfRoundTrip, ExportThenImportKeepsModelAndMotion) {
  const std::string path = kData + GetParam();
  auto scene = ReadGltf(path);
  ASSERT_TRUE(scene.ok()) << scene.error().ToString();
  const SBSkinnedModel& m = scene->model;
  auto motion = SampleGltfMotion(m, scene->animations.at(0), 24.0);
  ASSERT_TRUE(motion.ok());
  for (bool binary : {true, false}) {
    GltfExportOptions opt;
    opt.binary = binary;
    std::vector<std::string> warnings;
    auto bytes = EncodeGltf(m, &*motion, opt, &warnings);
    ASSERT_TRUE(bytes.ok()) << bytes.error().ToString();
    auto back = ParseGltf(*bytes, "exported", "");
    ASSERT_TRUE(back.ok()) << back.error().ToString();
    const SBSkinnedModel& m2 = back->model;
    ASSERT_EQ(m2.bones.size(), m.bones.size());
    for (size_t b = 0; b < m.bones.size(); ++b) {
      EXPECT_EQ(m2.bones[b].name, m.bones[b].name);
      EXPECT_EQ(m2.bones[b].bone_id, m.bones[b].bone_id);
      EXPECT_EQ(m2.bones[b].parent, m.bones[b].parent);
      EXPECT_EQ(m2.bones[b].skin_coord_index, m.bones[b].skin_coord_index);
      ASSERT_EQ(m2.bones[b].skin_coord_weight.size(), m.bones[b].skin_coord_weight.size());
      for (size_t k = 0; k < m.bones[b].skin_coord_weight.size(); ++k)
        EXPECT_NEAR(m2.bones[b].skin_coord_weight[k], m.bones[b].skin_coord_weight[k], 1e-6);
    }
    ASSERT_EQ(m2.skin_coord.size(), m.skin_coord.size());
    EXPECT_EQ(m2.skin.size(), m.skin.size());
    EXPECT_EQ(m2.skin_normal.size(), m.skin_normal.size());
    EXPECT_EQ(m2.skin_texcoord.size(), m.skin_texcoord.size());
    // Positions are stored as float.
    EXPECT_LT(MaxDiff(m2.skin_coord, m.skin_coord), 1e-6 * std::max(1.0, Extent(m.skin_coord)));
    ASSERT_EQ(back->animations.size(), 1u);
    auto p1 = ModelPoser::Create(m);
    auto p2 = ModelPoser::Create(m2);
    ASSERT_TRUE(p1.ok() && p2.ok());
    for (size_t f = 0; f < motion->frames.size(); f += 5) {
      const double t = static_cast<double>(f) * motion->frame_time;
      auto a = p1->PoseDeltas(motion->frames[f]);
      auto pose2 = SampleGltfPose(m2, back->animations[0], t);
      ASSERT_TRUE(pose2.ok());
      auto b = p2->PoseDeltas(*pose2);
      ASSERT_TRUE(a.ok() && b.ok());
      EXPECT_LT(MaxDiff(a->positions, b->positions), 1e-5 * std::max(1.0, Extent(a->positions))) << f;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(SharedData, GltfRoundTrip,
                         ::testing::Values("simple_skin.gltf", "animation_with_skeleton.glb", "Testwuson.glb"));

TEST(GltfExport, PosedStaticMeshAndModelTransform) {
  auto scene = ReadGltf(kData + "simple_skin.gltf");
  ASSERT_TRUE(scene.ok());
  SBSkinnedModel m = scene->model;
  m.translation = {1.0, 2.0, 3.0};
  m.rotation = {0.0, 1.0, 0.0, 0.5};
  auto bytes = EncodeGltf(m, nullptr, {}, nullptr);
  ASSERT_TRUE(bytes.ok());
  auto back = ParseGltf(*bytes, "m.glb", "");
  ASSERT_TRUE(back.ok()) << back.error().ToString();
  // The model frame comes back as the model transform, not as an extra bone.
  EXPECT_EQ(back->model.bones.size(), m.bones.size());
  EXPECT_NEAR(back->model.translation.z, 3.0, 1e-12);
  auto p1 = ModelPoser::Create(m);
  auto p2 = ModelPoser::Create(back->model);
  ASSERT_TRUE(p1.ok() && p2.ok());
  auto a = p1->PoseDeltas(RestPose(SkeletonOf(m)));
  auto b = p2->PoseDeltas(RestPose(SkeletonOf(back->model)));
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_LT(MaxDiff(a->positions, b->positions), 1e-5);

  auto posed = EncodePosedGltf(m, a->positions, a->normals, true);
  ASSERT_TRUE(posed.ok());
  tinygltf::TinyGLTF loader;
  tinygltf::Model doc;
  std::string err, warn;
  ASSERT_TRUE(loader.LoadBinaryFromMemory(&doc, &err, &warn, posed->data(), static_cast<unsigned>(posed->size())));
  ASSERT_EQ(doc.meshes.size(), 1u);
  EXPECT_TRUE(doc.skins.empty());
  const auto pos = gltf_reference::Floats(doc, doc.meshes[0].primitives[0].attributes.at("POSITION"));
  ASSERT_EQ(pos.size(), 3 * a->positions.size());
  for (size_t v = 0; v < a->positions.size(); ++v) EXPECT_NEAR(pos[3 * v + 1], a->positions[v].y, 1e-6);
  EXPECT_FALSE(EncodePosedGltf(m, {}, {}, true).ok());
}

}  // namespace
}  // namespace bonestream::scene
