// Skeleton queries, validation and forward kinematics against hand-computed positions.
#include "bonestream/scene/skeleton.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "bonestream/scene/rotation.hpp"

namespace bonestream::scene {
namespace {

using namespace bonestream::codec;
constexpr double kPi = std::numbers::pi;

void ExpectNear(const glm::dvec3& a, const glm::dvec3& b, double tol = 1e-12) {
  EXPECT_NEAR(a.x, b.x, tol) << "y=" << a.y << " z=" << a.z;
  EXPECT_NEAR(a.y, b.y, tol) << "x=" << a.x << " z=" << a.z;
  EXPECT_NEAR(a.z, b.z, tol) << "x=" << a.x << " y=" << a.y;
}

Bone MakeBone(int id, const std::string& name, int parent, glm::dvec3 offset) {
  Bone b;
  b.id = id;
  b.name = name;
  b.parent = parent;
  b.rest.translation = offset;
  b.rotation_order = 1;  // ZYXr: a = Z, b = Y, c = X
  return b;
}

// root at the origin, then two unit bones up the y axis and an end site.
Skeleton Chain() {
  Skeleton s;
  s.bones.push_back(MakeBone(10, "root", -1, {0, 0, 0}));
  s.bones.push_back(MakeBone(11, "upper", 0, {0, 1, 0}));
  s.bones.push_back(MakeBone(12, "lower", 1, {0, 1, 0}));
  s.bones.push_back(MakeBone(13, "tip", 2, {0, 1, 0}));
  s.bones.back().end_site = true;
  return s;
}

TEST(SkeletonTest, RestPoseFk) {
  const Skeleton s = Chain();
  const Pose rest = RestPose(s);
  ASSERT_EQ(rest.size(), 4u);
  for (const BoneValues& v : rest)
    for (double x : v) EXPECT_EQ(x, 0.0);
  const std::vector<glm::dvec3> p = JointPositions(s, rest);
  ExpectNear(p[0], {0, 0, 0});
  ExpectNear(p[1], {0, 1, 0});
  ExpectNear(p[2], {0, 2, 0});
  ExpectNear(p[3], {0, 3, 0});
  EXPECT_DOUBLE_EQ(s.Height(), 3.0);
}

TEST(SkeletonTest, ChainRotated90Degrees) {
  const Skeleton s = Chain();
  Pose pose = RestPose(s);
  pose[0][kRa] = kPi / 2;  // root: 90 degrees about Z
  std::vector<glm::dvec3> p = JointPositions(s, pose);
  // Rz(90) takes +y to -x
  ExpectNear(p[1], {-1, 0, 0});
  ExpectNear(p[2], {-2, 0, 0});
  ExpectNear(p[3], {-3, 0, 0});
  // and the middle bone another 90 degrees: its child offset points along -y in the world
  pose[1][kRa] = kPi / 2;
  p = JointPositions(s, pose);
  ExpectNear(p[1], {-1, 0, 0});
  ExpectNear(p[2], {-1, -1, 0});
  ExpectNear(p[3], {-1, -2, 0});
  // X rotation (the third ZYX angle) of the lower bone: the tip leaves the xy plane
  pose[2][kRc] = kPi / 2;  // world frame of "lower" is Rz(180): its y is world -y, its z world z
  p = JointPositions(s, pose);
  ExpectNear(p[3], {-1, -1, 1});
}

TEST(SkeletonTest, TranslationDeltasMoveTheSubtree) {
  const Skeleton s = Chain();
  Pose pose = RestPose(s);
  pose[0][kTx] = 1;
  pose[0][kTy] = 2;
  pose[0][kTz] = 3;
  pose[2][kTx] = 0.5;  // the lower joint slides along x
  const std::vector<glm::dvec3> p = JointPositions(s, pose);
  ExpectNear(p[0], {1, 2, 3});
  ExpectNear(p[1], {1, 3, 3});
  ExpectNear(p[2], {1.5, 4, 3});
  ExpectNear(p[3], {1.5, 5, 3});
}

TEST(SkeletonTest, CenterRotatesAboutThePivot) {
  Skeleton s;
  s.bones.push_back(MakeBone(0, "root", -1, {0, 0, 0}));
  s.bones.push_back(MakeBone(1, "child", 0, {2, 0, 0}));
  Pose pose = RestPose(s);
  pose[0][kCx] = 1;           // pivot at (1, 0, 0)
  pose[0][kRa] = kPi / 2;     // 90 degrees about Z around it
  const std::vector<glm::dvec3> p = JointPositions(s, pose);
  // the root frame's origin: c - R c = (1,0,0) - (0,1,0)
  ExpectNear(p[0], {1, -1, 0});
  // the child at (2,0,0): c + R (p - c) = (1,0,0) + (0,1,0)
  ExpectNear(p[1], {1, 1, 0});
}

TEST(SkeletonTest, ScaleAndScaleOrientation) {
  Skeleton s;
  s.bones.push_back(MakeBone(0, "root", -1, {0, 0, 0}));
  s.bones.push_back(MakeBone(1, "up", 0, {0, 1, 0}));
  s.bones.push_back(MakeBone(2, "side", 0, {1, 0, 0}));
  Pose pose = RestPose(s);
  pose[0][kSx] = 1;  // scale 2 1 1 (rest scale 1 + delta)
  std::vector<glm::dvec3> p = JointPositions(s, pose);
  ExpectNear(p[1], {0, 1, 0});
  ExpectNear(p[2], {2, 0, 0});
  // the same scale along a scale orientation of 90 degrees about z: it acts on world y
  pose[0][kSoZ] = 1;
  pose[0][kSoAngle] = kPi / 2;
  p = JointPositions(s, pose);
  ExpectNear(p[1], {0, 2, 0});
  ExpectNear(p[2], {1, 0, 0});
  // a zero angle with an axis (or an axis of zeros with an angle) is the identity
  pose[0][kSoAngle] = 0;
  p = JointPositions(s, pose);
  ExpectNear(p[2], {2, 0, 0});
  pose[0][kSoZ] = 0;
  pose[0][kSoAngle] = 1.0;
  p = JointPositions(s, pose);
  ExpectNear(p[2], {2, 0, 0});
}

TEST(SkeletonTest, ScaleOrientationComposesAfterTheRestOne) {
  Bone b = MakeBone(0, "b", -1, {0, 0, 0});
  b.rest.scale_orientation = AxisAngleToQuat(glm::dvec4(0, 0, 1, kPi / 4));
  BoneValues v{};
  v[kSoZ] = 1;
  v[kSoAngle] = kPi / 4;
  const TransformFields f = AnimatedFields(b, v);
  const glm::dvec4 aa = QuatToAxisAngle(f.scale_orientation);
  EXPECT_NEAR(aa.z, 1.0, 1e-12);
  EXPECT_NEAR(aa.w, kPi / 2, 1e-12);
}

TEST(SkeletonTest, RotationComposesAfterTheRestRotation) {
  Skeleton s;
  s.bones.push_back(MakeBone(0, "root", -1, {0, 0, 0}));
  s.bones.push_back(MakeBone(1, "child", 0, {0, 1, 0}));
  s.bones[0].rest.rotation = AxisAngleToQuat(glm::dvec4(0, 0, 1, kPi / 2));
  Pose pose = RestPose(s);
  pose[0][kRc] = kPi / 2;  // X angle of ZYX
  // R = R_rest * Rx(90): (0,1,0) -> Rx -> (0,0,1) -> Rz -> (0,0,1).
  // (The other order, Rx * Rz, would give (-1,0,0).)
  const std::vector<glm::dvec3> p = JointPositions(s, pose);
  ExpectNear(p[1], {0, 0, 1});
  // zero values leave every field exactly at rest
  const TransformFields f = AnimatedFields(s.bones[1], BoneValues{});
  EXPECT_EQ(f.translation, s.bones[1].rest.translation);
  EXPECT_EQ(f.rotation, s.bones[1].rest.rotation);
  EXPECT_EQ(f.scale, s.bones[1].rest.scale);
  EXPECT_EQ(f.scale_orientation, s.bones[1].rest.scale_orientation);
  EXPECT_EQ(f.center, s.bones[1].rest.center);
}

TEST(SkeletonTest, WorldTransformsToleratesAShortPose) {
  const Skeleton s = Chain();
  Pose pose(1, BoneValues{});
  pose[0][kTx] = 1;
  const std::vector<glm::dvec3> p = JointPositions(s, pose);
  ASSERT_EQ(p.size(), 4u);
  ExpectNear(p[3], {1, 3, 0});
  EXPECT_EQ(WorldTransforms(s, pose).size(), 4u);
}

TEST(SkeletonTest, LookupsAndHeight) {
  Skeleton s = Chain();
  EXPECT_EQ(s.IndexOfId(12), 2);
  EXPECT_EQ(s.IndexOfId(3), -1);
  EXPECT_EQ(s.IndexOfName("tip"), 3);
  EXPECT_EQ(s.IndexOfName("nope"), -1);
  s.bones.push_back(MakeBone(14, "side", 0, {-4, 0.5, 1}));
  // box x -4..0, y 0..3, z 0..1 -> the largest extent is 4
  EXPECT_DOUBLE_EQ(s.Height(), 4.0);
  EXPECT_EQ(Skeleton{}.Height(), 0.0);
}

TEST(SkeletonTest, Validate) {
  EXPECT_TRUE(Chain().Validate().ok());
  EXPECT_TRUE(Skeleton{}.Validate().ok());
  {
    Skeleton s = Chain();
    s.bones[1].parent = 2;  // child before parent
    EXPECT_FALSE(s.Validate().ok());
  }
  {
    Skeleton s = Chain();
    s.bones[1].parent = 1;  // its own parent
    EXPECT_FALSE(s.Validate().ok());
  }
  {
    Skeleton s = Chain();
    s.bones[2].parent = -2;
    EXPECT_FALSE(s.Validate().ok());
  }
  {
    Skeleton s = Chain();
    s.bones[3].id = 10;  // duplicate
    const Status st = s.Validate();
    ASSERT_FALSE(st.ok());
    EXPECT_NE(st.error().message.find("10"), std::string::npos);
  }
  {
    Skeleton s = Chain();
    s.bones[3].id = 1024;
    EXPECT_FALSE(s.Validate().ok());
    s.bones[3].id = 1023;
    EXPECT_TRUE(s.Validate().ok());
    s.bones[3].id = -1;
    EXPECT_FALSE(s.Validate().ok());
  }
  {
    Skeleton s = Chain();
    s.bones[0].rotation_order = 24;
    EXPECT_FALSE(s.Validate().ok());
    s.bones[0].rotation_order = 23;
    EXPECT_TRUE(s.Validate().ok());
    s.bones[0].rotation_order = -1;
    EXPECT_FALSE(s.Validate().ok());
  }
}

TEST(SkeletonTest, FkMatchesASecondImplementation) {
  // Random 5-bone tree, every order, compared with matrices built here from Euler products.
  Skeleton s;
  const int parents[5] = {-1, 0, 1, 0, 3};
  for (int i = 0; i < 5; ++i) {
    s.bones.push_back(MakeBone(i, "b" + std::to_string(i), parents[i], {0.1 * i, 1.0, -0.2 * i}));
    s.bones.back().rotation_order = (i * 5 + 3) % 24;
  }
  Pose pose = RestPose(s);
  for (int i = 0; i < 5; ++i) {
    pose[static_cast<size_t>(i)][kRa] = 0.3 * (i + 1);
    pose[static_cast<size_t>(i)][kRb] = -0.2 * i;
    pose[static_cast<size_t>(i)][kRc] = 0.1 + 0.05 * i;
    pose[static_cast<size_t>(i)][kTy] = 0.01 * i;
  }
  std::vector<glm::dmat4> world(5);
  for (int i = 0; i < 5; ++i) {
    const BoneValues& v = pose[static_cast<size_t>(i)];
    glm::dmat4 local(EulerToMatrix(glm::dvec3(v[kRa], v[kRb], v[kRc]), s.bones[static_cast<size_t>(i)].rotation_order));
    local[3] = glm::dvec4(s.bones[static_cast<size_t>(i)].rest.translation + glm::dvec3(v[kTx], v[kTy], v[kTz]), 1.0);
    world[static_cast<size_t>(i)] = parents[i] < 0 ? local : world[static_cast<size_t>(parents[i])] * local;
  }
  const std::vector<glm::dvec3> p = JointPositions(s, pose);
  for (int i = 0; i < 5; ++i) ExpectNear(p[static_cast<size_t>(i)], glm::dvec3(world[static_cast<size_t>(i)][3]), 1e-12);
}

}  // namespace
}  // namespace bonestream::scene
