// Posing a model: skeleton through scene::WorldTransforms, skin, muscles (displacement =
// curve displacement x weight), segments, sites, model transform.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>

#include "bonestream/scene/nurbs.hpp"
#include "bonestream/scene/rotation.hpp"
#include "bonestream/scene/sb_pose.hpp"

namespace bs = bonestream::scene;
namespace codec = bonestream::codec;

namespace {

constexpr double kPi = std::numbers::pi;

// Two bones along +y: bone 0 (ID 4) at the origin, bone 1 (ID 8) at y = 2, child of bone 0.
bs::SBSkinnedModel Arm() {
  bs::SBSkinnedModel m;
  m.skin_coord = {{1, 1, 0}, {1, 3, 0}, {0, 5, 0}, {1, 2, 0}};
  m.skin_normal = {{1, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 0, 0}};
  bs::SBBone a;
  a.bone_id = 4;
  a.name = "upper";
  a.skin_coord_index = {0, 3};
  a.skin_coord_weight = {1.0, 0.5};
  bs::SBBone b;
  b.bone_id = 8;
  b.name = "lower";
  b.parent = 0;
  b.translation = {0, 2, 0};
  b.skin_coord_index = {1, 3};
  b.skin_coord_weight = {1.0, 0.5};
  m.bones = {a, b};
  m.skin.push_back({"s", {}, {0, 1, 3}});
  return m;
}

TEST(SbPose, SkeletonOfCopiesTheRestFields) {
  bs::SBSkinnedModel m = Arm();
  m.bones[1].rotation_order = 17;
  m.bones[1].rotation = {0, 0, 1, 0.3};
  const bs::Skeleton s = bs::SkeletonOf(m);
  ASSERT_EQ(s.bones.size(), 2u);
  EXPECT_EQ(s.bones[1].id, 8);
  EXPECT_EQ(s.bones[1].parent, 0);
  EXPECT_EQ(s.bones[1].name, "lower");
  EXPECT_EQ(s.bones[1].rotation_order, 17);
  EXPECT_EQ(s.bones[1].rest.translation, glm::dvec3(0, 2, 0));
  EXPECT_NEAR(glm::angle(s.bones[1].rest.rotation), 0.3, 1e-12);
  EXPECT_EQ(m.BoneIndexOfId(8), 1);
  EXPECT_EQ(m.BoneIndexOfId(5), -1);
}

TEST(SbPose, RestPoseIsTheSkin) {
  auto p = bs::ModelPoser::Create(Arm());
  ASSERT_TRUE(p.ok()) << p.error().ToString();
  auto r = p->PoseDeltas(bs::RestPose(p->skeleton()));
  ASSERT_TRUE(r.ok());
  for (size_t v = 0; v < 4; ++v) EXPECT_NEAR(glm::length(r->positions[v] - Arm().skin_coord[v]), 0.0, 1e-6);
}

TEST(SbPose, ElbowTurnMovesTheLowerSkin) {
  auto p = bs::ModelPoser::Create(Arm());
  ASSERT_TRUE(p.ok());
  bs::Pose pose = bs::RestPose(p->skeleton());
  // Rotation order 0 is XYZs: the first angle is about X. Turn bone 1 by 90 degrees about z:
  // with order 0 (static XYZ) the third angle is about Z.
  pose[1][codec::kRc] = kPi / 2;
  auto r = p->PoseDeltas(pose);
  ASSERT_TRUE(r.ok());
  // The lower bone pivots at (0,2,0): (1,3,0) -> local (1,1,0) -> rotated (-1,1,0) -> (-1,3,0).
  EXPECT_NEAR(r->positions[1].x, -1, 1e-6);
  EXPECT_NEAR(r->positions[1].y, 3, 1e-6);
  EXPECT_NEAR(r->normals[1].y, 1, 1e-6);  // the normal (1,0,0) turned to (0,1,0)
  EXPECT_NEAR(glm::length(r->positions[0] - glm::dvec3(1, 1, 0)), 0.0, 1e-6);  // upper: unchanged
  EXPECT_NEAR(glm::length(r->positions[2] - glm::dvec3(0, 5, 0)), 0.0, 1e-6);  // unweighted: unchanged
  // Half / half vertex (1,2,0): bone 1 maps it to (0,3,0)... local (1,0,0) -> (0,1,0) -> (0,3,0).
  EXPECT_NEAR(glm::length(r->positions[3] - glm::dvec3(0.5, 2.5, 0)), 0.0, 1e-6);
  // Skinning matrices follow WorldTransforms.
  const auto world = bs::WorldTransforms(p->skeleton(), pose);
  const auto rest = bs::WorldTransforms(p->skeleton(), bs::RestPose(p->skeleton()));
  for (size_t j = 0; j < 2; ++j) {
    const glm::dmat4 K = world[j] * glm::inverse(rest[j]);
    for (int c = 0; c < 4; ++c) EXPECT_NEAR(glm::length(r->skinning[j][c] - K[c]), 0.0, 1e-12);
  }
}

TEST(SbPose, ModelTransformAppliesToEverything) {
  bs::SBSkinnedModel m = Arm();
  m.translation = {10, 0, 0};
  m.rotation = {0, 1, 0, kPi};  // (x, y, z) -> (-x, y, -z)
  auto p = bs::ModelPoser::Create(m);
  ASSERT_TRUE(p.ok());
  auto r = p->PoseDeltas({});
  ASSERT_TRUE(r.ok());
  EXPECT_NEAR(glm::length(r->positions[2] - glm::dvec3(10, 5, 0)), 0.0, 1e-6);
  EXPECT_NEAR(glm::length(r->positions[0] - glm::dvec3(9, 1, 0)), 0.0, 1e-6);
  EXPECT_NEAR(r->normals[0].x, -1, 1e-6);
  bs::PoseOptions no_model;
  no_model.apply_model_transform = false;
  auto q = bs::ModelPoser::Create(m, no_model);
  ASSERT_TRUE(q.ok());
  EXPECT_NEAR(glm::length(q->PoseDeltas({})->positions[0] - glm::dvec3(1, 1, 0)), 0.0, 1e-6);
}

TEST(SbPose, PoseFieldsEqualsPoseDeltas) {
  bs::SBSkinnedModel m = Arm();
  m.bones[1].rotation_order = 0;
  auto p = bs::ModelPoser::Create(m);
  ASSERT_TRUE(p.ok());
  bs::Pose pose = bs::RestPose(p->skeleton());
  pose[1][codec::kRa] = 0.3;
  pose[1][codec::kRb] = -0.2;
  pose[0][codec::kTx] = 0.5;
  auto a = p->PoseDeltas(pose);
  bs::SBSkinnedModel animated = m;
  animated.bones[1].rotation = bs::QuatToAxisAngle(bs::EulerToQuat({0.3, -0.2, 0.0}, 0));
  animated.bones[0].translation.x += 0.5;
  auto b = p->PoseFields(animated);
  ASSERT_TRUE(a.ok());
  ASSERT_TRUE(b.ok());
  for (size_t v = 0; v < 4; ++v) EXPECT_NEAR(glm::length(a->positions[v] - b->positions[v]), 0.0, 1e-6);
  animated.bones.pop_back();
  EXPECT_FALSE(p->PoseFields(animated).ok());
}

TEST(SbPose, DualQuaternionOption) {
  bs::PoseOptions o;
  o.method = bs::SkinningMethod::kDualQuaternion;
  auto p = bs::ModelPoser::Create(Arm(), o);
  ASSERT_TRUE(p.ok());
  bs::Pose pose = bs::RestPose(p->skeleton());
  pose[1][codec::kRc] = kPi / 2;
  auto r = p->PoseDeltas(pose);
  ASSERT_TRUE(r.ok());
  EXPECT_NEAR(r->positions[1].x, -1, 1e-5);  // single influence: same as LBS
  EXPECT_NEAR(r->positions[1].y, 3, 1e-5);
}

// A straight muscle along y from (0,0,0) to (0,10,0) (order 2), in bone 0's frame.
bs::SBMuscle StraightMuscle() {
  bs::SBMuscle mu;
  mu.muscle_id = 3;
  bs::NurbsCurve c;
  c.order = 2;
  c.knot = {0, 0, 1, 1};
  c.control_point = {{0, 0, 0, 1}, {0, 10, 0, 1}};
  mu.muscle_curve = c;
  return mu;
}

TEST(SbMuscle, PaintedWeightTimesCurveDisplacement) {
  bs::SBSkinnedModel m;
  m.skin_coord = {{0, 5, 0}, {2, 8, 0}};
  bs::SBBone b;
  b.bone_id = 0;
  b.translation = {0, 0, 1};  // the muscle's frame: z shifted by 1
  m.bones = {b};
  bs::SBMuscle mu = StraightMuscle();
  mu.parent_bone = 0;
  mu.skin_coord_index = {0, 1};
  mu.skin_coord_weight = {0.5, 0.25};
  m.muscles = {mu};
  m.skin_coord[0].z = 1;  // on the curve: local (0,5,0), u = 0.5
  m.skin_coord[1].z = 1;  // local (2,8,0): closest u = 0.8
  auto p = bs::ModelPoser::Create(m);
  ASSERT_TRUE(p.ok()) << p.error().ToString();
  ASSERT_EQ(p->muscle_bindings().size(), 1u);
  EXPECT_NEAR(p->muscle_bindings()[0].u[0], 0.5, 1e-7);
  EXPECT_NEAR(p->muscle_bindings()[0].u[1], 0.8, 1e-7);
  // Move the second control point by (2, 0, 4): C'(u) - C(u) = u * (2, 0, 4).
  codec::MuscleValues d;
  d.control_points = {0, 0, 0, 2, 0, 4};
  auto r = p->PoseDeltas({}, {d});
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  EXPECT_NEAR(glm::length(r->positions[0] - (m.skin_coord[0] + 0.5 * 0.5 * glm::dvec3(2, 0, 4))), 0.0, 1e-5);
  EXPECT_NEAR(glm::length(r->positions[1] - (m.skin_coord[1] + 0.25 * 0.8 * glm::dvec3(2, 0, 4))), 0.0, 1e-5);
  // A weight change of a rational curve: the independent evaluation of the new curve.
  codec::MuscleValues dw;
  dw.weights = {0.0, 1.0};  // w1 = 2: C(u) = 2u P1 / (1 - u + 2u)
  auto s = p->PoseDeltas({}, {dw});
  ASSERT_TRUE(s.ok());
  const double u = 0.5, expected_y = 2 * u * 10 / (1 + u);
  EXPECT_NEAR(s->positions[0].y, 5 + 0.5 * (expected_y - 5), 1e-5);
  // Too many deltas / decreasing knots are errors.
  codec::MuscleValues bad;
  bad.control_points = {0, 0, 0, 0, 0, 0, 1, 1, 1};
  EXPECT_FALSE(p->PoseDeltas({}, {bad}).ok());
  codec::MuscleValues bad_knots;
  bad_knots.knots = {0, 2, 0, 0};
  EXPECT_FALSE(p->PoseDeltas({}, {bad_knots}).ok());
}

TEST(SbMuscle, RadiusAndFalloffWithoutPaintedWeights) {
  bs::SBSkinnedModel m;
  // distances 1, 3, 0.5 from the curve (the y axis, y in [0, 10])
  m.skin_coord = {{1, 5, 0}, {3, 5, 0}, {0, 2, 0.5}};
  bs::SBMuscle mu = StraightMuscle();
  mu.radius = 2;
  mu.falloff = 0;  // x^2
  m.muscles = {mu};
  auto p = bs::ModelPoser::Create(m);
  ASSERT_TRUE(p.ok()) << p.error().ToString();
  const bs::MuscleBinding& mb = p->muscle_bindings()[0];
  ASSERT_EQ(mb.vertex, (std::vector<int32_t>{0, 2}));  // vertex 1 is outside the radius
  EXPECT_NEAR(mb.weight[0], 0.25, 1e-9);     // (1 - 1/2)^2
  EXPECT_NEAR(mb.weight[1], 0.5625, 1e-9);   // (1 - 0.5/2)^2
  codec::MuscleValues d;
  d.control_points = {1, 0, 0, 1, 0, 0};  // translate the whole curve by x + 1
  auto r = p->PoseDeltas({}, {d});
  ASSERT_TRUE(r.ok());
  EXPECT_NEAR(r->positions[0].x, 1.25, 1e-5);
  EXPECT_NEAR(r->positions[1].x, 3.0, 1e-6);
  EXPECT_NEAR(r->positions[2].x, 0.5625, 1e-5);
}

TEST(SbPose, SitesAndSegmentsFollowTheirBones) {
  bs::SBSkinnedModel m = Arm();
  bs::SBSegment seg;
  seg.name = "hand";
  seg.parent_bone = 1;
  bs::SBRigidShape box;
  box.coord = {{0, 1, 0}, {1, 1, 0}, {0, 2, 0}};
  box.normal = {{1, 0, 0}, {1, 0, 0}, {1, 0, 0}};
  box.indices = {0, 1, 2};
  seg.shapes = {box};
  m.segments = {seg};
  bs::SBSite site;
  site.name = "fingertip";
  site.parent_bone = 1;
  site.segment = 0;
  site.translation = {0, 3, 0};
  m.sites = {site};
  m.translation = {0, 0, 7};
  auto p = bs::ModelPoser::Create(m);
  ASSERT_TRUE(p.ok()) << p.error().ToString();
  bs::Pose pose = bs::RestPose(p->skeleton());
  pose[1][codec::kRc] = kPi / 2;
  auto r = p->PoseDeltas(pose);
  ASSERT_TRUE(r.ok());
  auto tip = r->SiteWorld("fingertip");
  ASSERT_TRUE(tip.ok());
  // bone 1 frame origin (0,2,7), turned 90 degrees about z: local (0,3,0) -> (-3, 2, 7)
  EXPECT_NEAR(glm::length(glm::dvec3((*tip)[3]) - glm::dvec3(-3, 2, 7)), 0.0, 1e-12);
  EXPECT_FALSE(r->SiteWorld("nose").ok());
  ASSERT_EQ(r->rigid.size(), 1u);
  EXPECT_EQ(r->rigid[0].segment, 0);
  // (1,1,0) local -> rotated (-1,1,0) -> + (0,2,7)
  EXPECT_NEAR(glm::length(r->rigid[0].positions[1] - glm::dvec3(-1, 3, 7)), 0.0, 1e-12);
  EXPECT_NEAR(r->rigid[0].normals[0].y, 1, 1e-12);
}

TEST(SbPose, PaintedWeightsAreNormalizedWithinTheLooseTolerance) {
  bs::SBSkinnedModel m = Arm();
  m.bones[0].skin_coord_weight = {254.0 / 255.0, 0.5};  // vertex 0 sums to 0.996
  m.bones[0].translation = {1, 0, 0};
  auto p = bs::ModelPoser::Create(m);
  ASSERT_TRUE(p.ok()) << p.error().ToString();
  EXPECT_EQ(p->weights()[0].size(), 1u);
  EXPECT_DOUBLE_EQ(p->weights()[0][0].weight, 1.0);
  bs::PoseOptions strict;
  strict.validation.weight_sum_tolerance = 1e-3;
  EXPECT_FALSE(bs::ModelPoser::Create(m, strict).ok());
}

TEST(SbPose, CreateValidates) {
  bs::SBSkinnedModel m = Arm();
  m.bones[1].bone_id = 4;
  auto p = bs::ModelPoser::Create(m);
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.error().message.find("duplicate boneID 4"), std::string::npos) << p.error().message;
}

}  // namespace
