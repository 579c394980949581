// .sbm: the lossless option round-trips every field exactly; the default (Draco) mode keeps
// every node field exactly and the skin within Draco's quantization bound; bad bytes are
// errors, never crashes.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <random>

#include "bonestream/scene/gltf_io.hpp"
#include "bonestream/scene/sbm_io.hpp"

namespace bonestream::scene {
namespace {

const std::string kData = BONESTREAM_SHARED_DATA "/gltf/";

// A model that uses every node kind and field the format carries.
SBSkinnedModel EveryField() {
  SBSkinnedModel m;
  m.name = "every field";
  m.center = {0.1, 0.2, 0.3};
  m.rotation = {0, 1, 0, 0.25};
  m.translation = {1, 2, 3};
  m.scale = {2, 2, 2};
  m.scale_orientation = {1, 0, 0, 0.5};
  for (int i = 0; i < 6; ++i) {
    m.skin_coord.push_back({i * 0.5, std::sin(i), 1.0 / 3.0 * i});
    m.skin_normal.push_back(glm::normalize(glm::dvec3(0.1 * i, 1.0, 0.2)));
    m.skin_texcoord.push_back({i / 6.0, 1.0 - i / 7.0});
  }
  m.weighs_computation_skin_coord = m.skin_coord;
  SBSkinShape a;
  a.name = "front";
  a.material.diffuse_color = {0.1, 0.2, 0.3};
  a.material.texture_url = "skin.png";
  a.indices = {0, 1, 2, 2, 1, 3};
  SBSkinShape b;
  b.name = "back";
  b.indices = {3, 4, 5, 5, 5, 4};  // a degenerate triangle (Draco drops those)
  m.skin = {a, b};
  SBBone root;
  root.name = "root";
  root.bone_id = 7;
  root.skin_coord_index = {0, 1, 2, 3};
  root.skin_coord_weight = {1.0, 0.5, 1.0, 0.25};
  root.endpoint = {0, 1, 0};
  root.falloff = kFalloffSine;
  root.section_position = {0, 0.5, 1};
  root.section_inner = {0.1, 0.2, 0.1};
  root.section_outer = {0.3, 0.4, 0.3};
  root.rotation_order = 13;
  root.translation = {0, 1, 0};
  root.rotation = {0, 0, 1, 0.3};
  root.center = {0.5, 0, 0};
  root.scale = {1, 2, 1};
  root.ik_chain_position = kIkChainRoot;
  root.ik_yaw_limit = {-1, 1};
  root.ik_tz_limit = {0, 2};
  root.inverse_registration = glm::dmat4(1.0);
  (*root.inverse_registration)[3][1] = -1.0;
  SBRigidShape hat;
  hat.name = "hat";
  hat.coord = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  hat.indices = {0, 1, 2};
  root.shapes = {hat};
  SBBone child;
  child.name = "child";
  child.parent = 0;
  child.bone_id = 3;
  child.skin_coord_index = {1, 3, 4, 5};
  child.skin_coord_weight = {0.5, 0.75, 1.0, 1.0};
  m.bones = {root, child};
  SBMuscle mu;
  mu.name = "biceps";
  mu.parent_bone = 1;
  mu.muscle_id = 2;
  mu.skin_coord_index = {4, 5};
  mu.skin_coord_weight = {0.5, 0.25};
  NurbsCurve c;
  c.order = 3;
  c.control_point = {{0, 0, 0, 1}, {1, 1, 0, 0.7}, {2, 0, 0, 1}};
  c.knot = {0, 0, 0, 1, 1, 1};
  c.tessellation = 8;
  mu.muscle_curve = c;
  mu.radius = 3;
  mu.falloff = kFalloffCubic;
  m.muscles = {mu, SBMuscle{}};
  m.muscles[1].muscle_id = 9;
  SBSegment seg;
  seg.parent_bone = 0;
  seg.name = "torso";
  seg.mass = 12.5;
  seg.center_of_mass = {0, 0.5, 0};
  seg.moments_of_inertia = {{1, 0, 0}, {0, 2, 0}, {0, 0, 3}};
  seg.shapes = {hat};
  m.segments = {seg};
  SBSite site;
  site.parent_bone = 1;
  site.segment = 0;
  site.name = "hand";
  site.translation = {0, 0.3, 0};
  site.scale = {1, 1, 2};
  m.sites = {site};
  return m;
}

std::vector<GltfAnimation> SomeAnimations() {
  GltfAnimation a;
  a.name = "wave";
  GltfTrack t;
  t.bone = 1;
  t.path = GltfPath::kRotation;
  t.interpolation = GltfInterpolation::kCubicSpline;
  t.times = {0.0, 0.5};
  t.values.assign(2 * 3 * 4, 0.125);
  a.tracks = {t};
  return {a, GltfAnimation{"empty", {}}};
}

TEST(SbmLossless, EveryFieldRoundTripsExactly) {
  const SBSkinnedModel m = EveryField();
  const auto anims = SomeAnimations();
  SbmOptions opt;
  opt.lossless = true;
  opt.animations = &anims;
  auto bytes = EncodeSbm(m, opt);
  ASSERT_TRUE(bytes.ok()) << bytes.error().ToString();
  std::vector<GltfAnimation> anims2;
  auto back = DecodeSbm(*bytes, &anims2);
  ASSERT_TRUE(back.ok()) << back.error().ToString();
  EXPECT_TRUE(*back == m);
  EXPECT_TRUE(anims2 == anims);
  // Re-encoding the decoded model gives the same bytes.
  auto again = EncodeSbm(*back, opt);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(*again, *bytes);
}

TEST(SbmLossless, SharedGltfModelsRoundTripExactly) {
  for (const char* f : {"simple_skin.gltf", "animation_with_skeleton.glb", "Testwuson.glb"}) {
    auto scene = ReadGltf(kData + f);
    ASSERT_TRUE(scene.ok());
    SbmOptions opt;
    opt.lossless = true;
    opt.animations = &scene->animations;
    auto bytes = EncodeSbm(scene->model, opt);
    ASSERT_TRUE(bytes.ok());
    std::vector<GltfAnimation> anims;
    auto back = DecodeSbm(*bytes, &anims);
    ASSERT_TRUE(back.ok()) << back.error().ToString();
    EXPECT_TRUE(*back == scene->model) << f;
    EXPECT_TRUE(anims == scene->animations) << f;
  }
}

// The model without the Draco-coded parts and the 16-bit weights, for exact comparison of
// everything else.
SBSkinnedModel WithoutMesh(SBSkinnedModel m) {
  m.skin_coord.clear();
  m.skin_normal.clear();
  m.skin_texcoord.clear();
  for (auto& s : m.skin) s.indices.clear();
  for (auto& b : m.bones) b.skin_coord_weight.clear();
  return m;
}

std::vector<std::array<int32_t, 3>> Triangles(const std::vector<int32_t>& idx) {
  std::vector<std::array<int32_t, 3>> t;
  for (size_t i = 0; i + 2 < idx.size(); i += 3) {
    std::array<int32_t, 3> a = {idx[i], idx[i + 1], idx[i + 2]};
    while (a[0] > a[1] || a[0] > a[2]) a = {a[1], a[2], a[0]};
    t.push_back(a);
  }
  std::sort(t.begin(), t.end());
  return t;
}

void ExpectWithinDracoBound(const SBSkinnedModel& m, const SBSkinnedModel& back, const SbmOptions& opt) {
  ASSERT_EQ(back.skin_coord.size(), m.skin_coord.size());
  glm::dvec3 lo(1e300), hi(-1e300);
  for (const auto& p : m.skin_coord) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  const double range = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z});
  // Draco's grid step is range / (2^bits - 1); rounding errs by half a step (+ float rounding).
  const double bound = 0.5 * range / ((1 << opt.position_bits) - 1) * 1.001 + 4e-7 * std::max(1.0, glm::length(hi) + glm::length(lo));
  double worst = 0;
  for (size_t v = 0; v < m.skin_coord.size(); ++v)
    for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(back.skin_coord[v][c] - m.skin_coord[v][c]));
  EXPECT_LE(worst, bound);
  EXPECT_GT(worst, 0.0);  // it really is quantized
  std::printf("  %zu vertices, range %.4g, %d bits: max position error %.3g (bound %.3g)\n", m.skin_coord.size(), range,
              opt.position_bits, worst, bound);
  ASSERT_EQ(back.skin_normal.size(), m.skin_normal.size());
  double worst_angle = 0;
  for (size_t v = 0; v < m.skin_normal.size(); ++v) {
    const double d = glm::dot(glm::normalize(back.skin_normal[v]), glm::normalize(m.skin_normal[v]));
    worst_angle = std::max(worst_angle, std::acos(std::min(1.0, d)));
  }
  // Octahedral normals with b bits: a cell is ~ pi / 2^(b-1) wide.
  EXPECT_LE(worst_angle, 3.2 / (1 << (opt.normal_bits - 1)));
  ASSERT_EQ(back.skin_texcoord.size(), m.skin_texcoord.size());
  ASSERT_EQ(back.skin.size(), m.skin.size());
  for (size_t s = 0; s < m.skin.size(); ++s) EXPECT_EQ(Triangles(back.skin[s].indices), Triangles(m.skin[s].indices));
  EXPECT_TRUE(WithoutMesh(back) == WithoutMesh(m));
  // Painted weights in [0, 1] travel as 16-bit fractions: within half a step of 1/65535.
  for (size_t b = 0; b < m.bones.size(); ++b) {
    ASSERT_EQ(back.bones[b].skin_coord_weight.size(), m.bones[b].skin_coord_weight.size());
    for (size_t k = 0; k < m.bones[b].skin_coord_weight.size(); ++k)
      EXPECT_NEAR(back.bones[b].skin_coord_weight[k], m.bones[b].skin_coord_weight[k], 0.5 / 65535 + 1e-15);
  }
}

TEST(SbmDraco, SharedModelsWithinQuantizationAndSmaller) {
  for (const char* f : {"animation_with_skeleton.glb", "Testwuson.glb"}) {
    auto scene = ReadGltf(kData + f);
    ASSERT_TRUE(scene.ok());
    const SBSkinnedModel& m = scene->model;
    SbmOptions lossless;
    lossless.lossless = true;
    const size_t raw_size = EncodeSbm(m, lossless)->size();
    for (int bits : {14, 10}) {
      SbmOptions opt;
      opt.position_bits = bits;
      auto bytes = EncodeSbm(m, opt);
      ASSERT_TRUE(bytes.ok()) << bytes.error().ToString();
      auto back = DecodeSbm(*bytes);
      ASSERT_TRUE(back.ok()) << back.error().ToString();
      std::printf("%s: lossless %zu bytes, Draco %d bits %zu bytes\n", f, raw_size, bits, bytes->size());
      EXPECT_LT(bytes->size(), raw_size / 2);
      ExpectWithinDracoBound(m, *back, opt);
    }
  }
}

TEST(SbmDraco, DegenerateTrianglesAndLooseVerticesSurvive) {
  SBSkinnedModel m = EveryField();
  m.skin_coord.push_back({9, 9, 9});  // used by no triangle
  m.skin_normal.push_back({0, 0, 1});
  m.skin_texcoord.push_back({0.5, 0.5});
  m.weighs_computation_skin_coord.push_back({9, 9, 9});
  SbmOptions opt;
  auto bytes = EncodeSbm(m, opt);
  ASSERT_TRUE(bytes.ok()) << bytes.error().ToString();
  auto back = DecodeSbm(*bytes);
  ASSERT_TRUE(back.ok()) << back.error().ToString();
  EXPECT_EQ(back->skin_coord.back(), glm::dvec3(9, 9, 9));  // raw, exact
  ExpectWithinDracoBound(m, *back, opt);
}

TEST(SbmErrors, BadOptionsAndModels) {
  SbmOptions opt;
  opt.position_bits = 31;
  EXPECT_FALSE(EncodeSbm(EveryField(), opt).ok());
  SBSkinnedModel m = EveryField();
  m.skin[0].indices.push_back(99);
  m.skin[0].indices.push_back(0);
  m.skin[0].indices.push_back(1);
  EXPECT_FALSE(EncodeSbm(m, {}).ok());
  m = EveryField();
  m.skin_normal.pop_back();
  EXPECT_FALSE(EncodeSbm(m, {}).ok());
}

TEST(SbmErrors, TruncatedAndCorruptFilesAreErrorsNotCrashes) {
  for (bool lossless : {true, false}) {
    SbmOptions opt;
    opt.lossless = lossless;
    const auto anims = SomeAnimations();
    opt.animations = &anims;
    auto bytes = EncodeSbm(EveryField(), opt);
    ASSERT_TRUE(bytes.ok());
    for (size_t n = 0; n < bytes->size(); ++n) {
      std::vector<uint8_t> cut(bytes->begin(), bytes->begin() + static_cast<long>(n));
      EXPECT_FALSE(DecodeSbm(cut).ok()) << n;
    }
    std::vector<uint8_t> longer = *bytes;
    longer.push_back(0);
    EXPECT_FALSE(DecodeSbm(longer).ok());
    std::mt19937 rng(42);
    for (int trial = 0; trial < 300; ++trial) {
      std::vector<uint8_t> bad = *bytes;
      const size_t at = rng() % bad.size();
      bad[at] ^= static_cast<uint8_t>(1u << (rng() % 8));
      (void)DecodeSbm(bad);  // any result; must not crash or read out of bounds
    }
  }
  const std::vector<uint8_t> huge = {'B', 'S', 'B', 'M', 1, 0, 0, 0, 0xff, 0xff, 0xff, 0x3f, 4, 0, 0, 0, 1, 2, 3, 4};
  auto r = DecodeSbm(huge);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("sbm"), std::string::npos);
  const std::vector<uint8_t> v2 = {'B', 'S', 'B', 'M', 2, 0, 0, 0};
  EXPECT_EQ(DecodeSbm(v2).error().code, ErrorCode::kUnsupported);
}

}  // namespace
}  // namespace bonestream::scene
