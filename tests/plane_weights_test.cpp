// Plane-based and painted weights: hand-computed falloffs and section interpolation.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "bonestream/scene/plane_weights.hpp"

namespace bs = bonestream::scene;

namespace {

TEST(Falloff, HandValuesAtHalf) {
  EXPECT_DOUBLE_EQ(bs::FalloffValue(-1, 0.5), 0.125);
  EXPECT_DOUBLE_EQ(bs::FalloffValue(0, 0.5), 0.25);
  EXPECT_DOUBLE_EQ(bs::FalloffValue(1, 0.5), 0.5);
  EXPECT_NEAR(bs::FalloffValue(2, 0.5), 0.70710678118654752, 1e-15);  // sin(pi/4)
  EXPECT_NEAR(bs::FalloffValue(3, 0.5), 0.70710678118654752, 1e-15);  // sqrt(1/2)
  EXPECT_NEAR(bs::FalloffValue(4, 0.5), 0.79370052598409974, 1e-15);  // cbrt(1/2)
  EXPECT_NEAR(bs::FalloffValue(4, 0.125), 0.5, 1e-15);
  EXPECT_NEAR(bs::FalloffValue(2, 1.0 / 3.0), 0.5, 1e-15);  // sin(pi/6)
  for (int f = -1; f <= 4; ++f) {
    EXPECT_DOUBLE_EQ(bs::FalloffValue(f, 0.0), 0.0) << f;
    EXPECT_DOUBLE_EQ(bs::FalloffValue(f, 1.0), 1.0) << f;
    EXPECT_DOUBLE_EQ(bs::FalloffValue(f, 2.0), 1.0) << f;   // clamped
    EXPECT_DOUBLE_EQ(bs::FalloffValue(f, -1.0), 0.0) << f;  // clamped
  }
}

// A bone along +z of length 2 with two sections: t=0 (r=1, R=3) and t=1 (r=2, R=4).
bs::SBBone TwoSectionBone(int falloff) {
  bs::SBBone b;
  b.center = {0, 0, 0};
  b.endpoint = {0, 0, 2};
  b.section_position = {0.0, 1.0};
  b.section_inner = {1.0, 2.0};
  b.section_outer = {3.0, 4.0};
  b.falloff = falloff;
  return b;
}

TEST(PlaneWeight, SectionInterpolationEveryFalloff) {
  // At z = 1, t = 0.5: r = 1.5, R = 3.5. rho = 2.5 -> x = (3.5 - 2.5) / 2 = 0.5.
  const double expected[6] = {0.125, 0.25, 0.5, std::sin(std::numbers::pi / 4), std::sqrt(0.5), std::cbrt(0.5)};
  for (int f = -1; f <= 4; ++f) {
    const bs::SBBone b = TwoSectionBone(f);
    EXPECT_NEAR(bs::PlaneWeight(b, {2.5, 0, 1}), expected[f + 1], 1e-14) << f;
    EXPECT_NEAR(bs::PlaneWeight(b, {0, -2.5, 1}), expected[f + 1], 1e-14) << f;  // any direction around the axis
  }
  const bs::SBBone b = TwoSectionBone(1);
  // At z = 0.5, t = 0.25: r = 1.25, R = 3.25; rho = 2.75 -> x = 0.5 / 2 = 0.25.
  EXPECT_NEAR(bs::PlaneWeight(b, {2.75, 0, 0.5}), 0.25, 1e-14);
  EXPECT_DOUBLE_EQ(bs::PlaneWeight(b, {1.5, 0, 1}), 1.0);   // rho = r
  EXPECT_DOUBLE_EQ(bs::PlaneWeight(b, {0.2, 0, 1}), 1.0);   // inside
  EXPECT_DOUBLE_EQ(bs::PlaneWeight(b, {3.5, 0, 1}), 0.0);   // rho = R
  EXPECT_DOUBLE_EQ(bs::PlaneWeight(b, {0, 0, -0.01}), 0.0);  // before the first section
  EXPECT_DOUBLE_EQ(bs::PlaneWeight(b, {0, 0, 2.01}), 0.0);   // after the last section
  EXPECT_DOUBLE_EQ(bs::PlaneWeight(b, {0, 0, 2.0}), 1.0);    // on the last section
}

TEST(PlaneWeight, UnsortedSectionsAndOutsideUnitRange) {
  bs::SBBone b;
  b.center = {0, 1, 0};
  b.endpoint = {0, 3, 0};  // along +y, length 2, starting at y = 1
  b.section_position = {1.5, -0.5, 0.5};
  b.section_inner = {0.0, 0.0, 1.0};
  b.section_outer = {2.0, 2.0, 3.0};
  // t = 1.0 (y = 3) lies between 0.5 (r 1, R 3) and 1.5 (r 0, R 2): r = 0.5, R = 2.5.
  EXPECT_NEAR(bs::PlaneWeight(b, {1.5, 3, 0}), 0.5, 1e-14);
  // t = -0.25 (y = 0.5) between -0.5 (0, 2) and 0.5 (1, 3): s = 0.25, r = 0.25, R = 2.25.
  EXPECT_NEAR(bs::PlaneWeight(b, {0, 0.5, 1.25}), 0.5, 1e-14);
  EXPECT_DOUBLE_EQ(bs::PlaneWeight(b, {0, -0.01, 0}), 0.0);  // t < -0.5
}

TEST(PlaneWeight, DegenerateBonesGiveZero) {
  bs::SBBone b = TwoSectionBone(1);
  b.section_inner.pop_back();
  EXPECT_EQ(bs::PlaneWeight(b, {0, 0, 1}), 0.0);
  b = TwoSectionBone(1);
  b.endpoint = b.center;
  EXPECT_EQ(bs::PlaneWeight(b, {0, 0, 0}), 0.0);
  EXPECT_EQ(bs::PlaneWeight(bs::SBBone{}, {0, 0, 0.5}), 0.0);
}

bs::SBSkinnedModel TwoBoneModel() {
  bs::SBSkinnedModel m;
  m.skin_coord = {{0, 0, 1}, {2.5, 0, 1}, {0, 0, 6}, {0, 0, 100}, {0.5, 0, 4.5}};
  bs::SBBone a = TwoSectionBone(1);
  a.bone_id = 7;
  bs::SBBone c = TwoSectionBone(0);
  c.bone_id = 9;
  c.parent = 0;
  c.translation = {0, 0, 4};  // this bone's frame starts at z = 4 in the model frame
  m.bones = {a, c};
  return m;
}

TEST(SkinWeights, PlaneWeightsInTheBoneRestFrame) {
  bs::SBSkinnedModel m = TwoBoneModel();
  auto w = bs::ComputeSkinWeights(m);
  ASSERT_TRUE(w.ok()) << w.error().ToString();
  ASSERT_EQ(w->size(), 5u);
  ASSERT_EQ((*w)[0].size(), 1u);
  EXPECT_EQ((*w)[0][0], (bs::VertexInfluence{0, 1.0}));
  ASSERT_EQ((*w)[1].size(), 1u);  // phi = 0.5 alone, normalized to 1
  EXPECT_EQ((*w)[1][0].bone, 0);
  EXPECT_DOUBLE_EQ((*w)[1][0].weight, 1.0);
  // (0,0,6) is z=2 in bone 1's frame: on its last section, inside r -> bone 1 only.
  ASSERT_EQ((*w)[2].size(), 1u);
  EXPECT_EQ((*w)[2][0].bone, 1);
  EXPECT_TRUE((*w)[3].empty());  // no influence: follows the model transform alone
  // (0.5, 0, 4.5): bone 0 t = 2.25 -> 0; bone 1 local (0.5, 0, 0.5): t = 0.25, r = 1.25 -> 1.
  ASSERT_EQ((*w)[4].size(), 1u);
  EXPECT_EQ((*w)[4][0].bone, 1);
}

TEST(SkinWeights, TwoBonesNormalized) {
  bs::SBSkinnedModel m;
  m.skin_coord = {{2.5, 0, 1}};
  bs::SBBone a = TwoSectionBone(1);  // phi = 0.5
  a.bone_id = 1;
  bs::SBBone c = TwoSectionBone(-1);  // phi = 0.125
  c.bone_id = 2;
  m.bones = {a, c};
  auto w = bs::ComputeSkinWeights(m);
  ASSERT_TRUE(w.ok());
  ASSERT_EQ((*w)[0].size(), 2u);
  EXPECT_NEAR((*w)[0][0].weight, 0.5 / 0.625, 1e-14);
  EXPECT_NEAR((*w)[0][1].weight, 0.125 / 0.625, 1e-14);
}

TEST(SkinWeights, PaintedTakePrecedenceAndAreNormalized) {
  bs::SBSkinnedModel m = TwoBoneModel();
  // Vertex 0 would be bone 0 by planes; paint it 0.3 / 0.3 on bones 1 and 0.
  m.bones[1].skin_coord_index = {0, 3};
  m.bones[1].skin_coord_weight = {0.3, 2.0};
  m.bones[0].skin_coord_index = {0};
  m.bones[0].skin_coord_weight = {0.3};
  auto w = bs::ComputeSkinWeights(m);
  ASSERT_TRUE(w.ok());
  ASSERT_EQ((*w)[0].size(), 2u);
  EXPECT_EQ((*w)[0][0].bone, 0);
  EXPECT_DOUBLE_EQ((*w)[0][0].weight, 0.5);
  EXPECT_DOUBLE_EQ((*w)[0][1].weight, 0.5);
  ASSERT_EQ((*w)[3].size(), 1u);
  EXPECT_EQ((*w)[3][0], (bs::VertexInfluence{1, 1.0}));
  // Unpainted vertices keep their plane weights.
  ASSERT_EQ((*w)[2].size(), 1u);
  EXPECT_EQ((*w)[2][0].bone, 1);
}

TEST(SkinWeights, WeighsComputationSkinCoordIsUsedForPlanesOnly) {
  bs::SBSkinnedModel m = TwoBoneModel();
  // The skin is posed elsewhere; the weights come from the computation posture.
  m.weighs_computation_skin_coord = m.skin_coord;
  for (auto& p : m.skin_coord) p += glm::dvec3(50, 50, 50);
  auto w = bs::ComputeSkinWeights(m);
  ASSERT_TRUE(w.ok());
  ASSERT_EQ((*w)[0].size(), 1u);
  EXPECT_EQ((*w)[0][0].bone, 0);
  m.weighs_computation_skin_coord.pop_back();
  EXPECT_FALSE(bs::ComputeSkinWeights(m).ok());
}

TEST(SkinWeights, ExplicitInverseRegistrationReplacesRestWorld) {
  bs::SBSkinnedModel m = TwoBoneModel();
  // Claim bone 0's rest frame starts at z = -10: (0,0,1) is then at local z = 11, outside.
  glm::dmat4 inv(1.0);
  inv[3] = glm::dvec4(0, 0, 10, 1);
  m.bones[0].inverse_registration = inv;
  auto w = bs::ComputeSkinWeights(m);
  ASSERT_TRUE(w.ok());
  EXPECT_TRUE((*w)[0].empty());
}

TEST(SkinWeights, BadIndicesAreErrors) {
  bs::SBSkinnedModel m = TwoBoneModel();
  m.bones[0].skin_coord_index = {5};
  m.bones[0].skin_coord_weight = {1.0};
  auto w = bs::ComputeSkinWeights(m);
  ASSERT_FALSE(w.ok());
  EXPECT_NE(w.error().message.find("skinCoordIndex[0] = 5"), std::string::npos) << w.error().message;
  m.bones[0].skin_coord_index = {1};
  m.bones[0].skin_coord_weight = {};
  EXPECT_FALSE(bs::ComputeSkinWeights(m).ok());
}

}  // namespace
