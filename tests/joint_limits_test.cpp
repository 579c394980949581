// The anatomical joint models (hinge, pivot, knee, ellipsoidal swing, saddle, ball-and-socket)
// and the SBBone box: hand-computed clamps, containment, the flexion-dependent knee twist, the
// swing-dependent twist of the ball-and-socket, ClampMotion and the JSON form.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "bonestream/scene/joint_limits.hpp"
#include "bonestream/scene/rotation.hpp"

using namespace bonestream;
using namespace bonestream::scene;

namespace {

constexpr double kPi = std::numbers::pi;
const glm::dvec3 kX(1, 0, 0), kY(0, 1, 0), kZ(0, 0, 1);

glm::dquat Rot(double a, const glm::dvec3& axis) { return glm::angleAxis(a, axis); }

void ExpectSameRotation(const glm::dquat& a, const glm::dquat& b, double tol, const std::string& what) {
  EXPECT_NEAR(std::abs(glm::dot(a, b)), 1.0, tol) << what;
}

JointModel Knee() {
  JointModel m;
  m.kind = JointKind::kKnee;
  m.range = {0.0, 2.4};
  m.knee_twist = {{0.0, -0.1, 0.1}, {kPi / 2, -0.6, 0.6}, {2.4, -0.4, 0.4}};
  return m;
}

JointModel Shoulder() {
  // swing polygon: four vertices 0.8 rad from +Z at azimuths 0, 90, 180, 270 degrees with
  // twist ranges of their own; centre twist [-1, 1]
  JointModel m;
  m.kind = JointKind::kBallSocket;
  m.centre_twist = {-1.0, 1.0};
  const double twist[4][2] = {{-0.2, 0.2}, {-0.4, 0.0}, {-0.2, 0.2}, {0.0, 0.4}};
  for (int k = 0; k < 4; ++k) {
    const double az = kPi / 2 * k;
    m.polygon.push_back({glm::dvec3(std::sin(0.8) * std::cos(az), std::sin(0.8) * std::sin(az), std::cos(0.8)), twist[k][0], twist[k][1]});
  }
  return m;
}

}  // namespace

TEST(JointLimits, HingeKeepsOnlyTheFlexionAndClampsIt) {
  JointModel h;
  h.kind = JointKind::kHinge;
  h.range = {0.0, 2.5};
  ASSERT_TRUE(h.Validate().ok());
  EXPECT_TRUE(h.Contains(Rot(1.0, kX)));
  EXPECT_FALSE(h.Contains(Rot(2.6, kX)));
  EXPECT_FALSE(h.Contains(Rot(1.0, kX) * Rot(0.1, kY)));  // off-axis
  ExpectSameRotation(h.Clamp(Rot(2.6, kX)), Rot(2.5, kX), 1e-12, "upper");
  ExpectSameRotation(h.Clamp(Rot(-0.3, kX)), Rot(0.0, kX), 1e-12, "lower");
  // a swing component is dropped: the twist about X of R_x(1) R_z(0.2) is 1 rad exactly
  // only for the swing-twist split; check containment and the angle range instead
  const glm::dquat c = h.Clamp(Rot(1.0, kX) * Rot(0.2, kZ));
  EXPECT_TRUE(h.Contains(c));
  EXPECT_NEAR(std::abs(c.y) + std::abs(c.z), 0.0, 1e-12);
  // the frame turns the hinge axis: joint X = bone Y
  JointModel f = h;
  f.frame = Rot(kPi / 2, kZ);
  EXPECT_TRUE(f.Contains(Rot(1.0, kY)));
  EXPECT_FALSE(f.Contains(Rot(1.0, kX)));
}

TEST(JointLimits, PivotTwistsAboutTheBoneAxis) {
  JointModel p;
  p.kind = JointKind::kPivot;
  p.range = {-1.4, 1.4};
  EXPECT_TRUE(p.Contains(Rot(-1.0, kZ)));
  EXPECT_FALSE(p.Contains(Rot(0.5, kX)));
  ExpectSameRotation(p.Clamp(Rot(2.0, kZ)), Rot(1.4, kZ), 1e-12, "pivot");
}

TEST(JointLimits, KneeTwistRangeDependsOnFlexion) {
  const JointModel k = Knee();
  ASSERT_TRUE(k.Validate().ok());
  // at flexion pi/4 the twist range is halfway between the first two keys: +-0.35
  const double a = kPi / 4;
  EXPECT_TRUE(k.Contains(Rot(0.34, kZ) * Rot(a, kX)));
  EXPECT_FALSE(k.Contains(Rot(0.36, kZ) * Rot(a, kX)));
  ExpectSameRotation(k.Clamp(Rot(0.5, kZ) * Rot(a, kX)), Rot(0.35, kZ) * Rot(a, kX), 1e-12, "twist clamp");
  // extended knee: twist +-0.1 only
  ExpectSameRotation(k.Clamp(Rot(-0.5, kZ) * Rot(0.0, kX)), Rot(-0.1, kZ), 1e-12, "extended");
  // hyper-extension clamps the flexion to 0, and the twist follows the flexion's range
  ExpectSameRotation(k.Clamp(Rot(0.05, kZ) * Rot(-0.4, kX)), Rot(0.05, kZ), 1e-12, "hyperextension");
  // a sideways (Y) component is removed
  EXPECT_TRUE(k.Contains(k.Clamp(Rot(0.2, kZ) * Rot(1.0, kX) * Rot(0.3, kY))));
  // beyond the last key the range holds
  EXPECT_FALSE(k.Contains(Rot(0.45, kZ) * Rot(2.4, kX)));
}

TEST(JointLimits, EllipticalSwingScalesTheSwingVectorOntoTheEllipse) {
  JointModel m;
  m.kind = JointKind::kSwingEllipse;
  m.ellipse_x = 0.4, m.ellipse_y = 0.2;
  ASSERT_TRUE(m.Validate().ok());
  EXPECT_TRUE(m.Contains(Rot(0.39, kX)));
  EXPECT_FALSE(m.Contains(Rot(0.21, kY)));
  EXPECT_FALSE(m.Contains(Rot(0.1, kZ)));  // twist is not allowed
  ExpectSameRotation(m.Clamp(Rot(0.5, kX)), Rot(0.4, kX), 1e-12, "x");
  // swing vector (0.3, 0.3): k = hypot(0.75, 1.5) -> (0.3, 0.3) / k
  const glm::dvec3 axis = glm::normalize(glm::dvec3(1, 1, 0));
  const double angle = std::sqrt(0.18);
  const double k = std::hypot(0.75, 1.5);
  ExpectSameRotation(m.Clamp(Rot(angle, axis)), Rot(angle / k, axis), 1e-12, "diagonal");
  // twist removed, swing kept
  ExpectSameRotation(m.Clamp(Rot(0.1, kX) * Rot(0.3, kZ)), Rot(0.1, kX), 1e-9, "twist dropped");
}

TEST(JointLimits, SaddleBoundsTwoSuccessiveAngles) {
  JointModel m;
  m.kind = JointKind::kSaddle;
  m.range = {-0.2, 0.8};
  m.range2 = {-0.5, 0.5};
  EXPECT_TRUE(m.Contains(Rot(0.7, kX) * Rot(-0.4, kY)));
  EXPECT_FALSE(m.Contains(Rot(0.9, kX) * Rot(-0.4, kY)));
  EXPECT_FALSE(m.Contains(Rot(0.1, kZ)));
  ExpectSameRotation(m.Clamp(Rot(0.9, kX) * Rot(-0.7, kY)), Rot(0.8, kX) * Rot(-0.5, kY), 1e-12, "corner");
}

TEST(JointLimits, BallSocketSwingPolygonAndSwingDependentTwist) {
  const JointModel m = Shoulder();
  ASSERT_TRUE(m.Validate().ok()) << m.Validate().error().ToString();
  // centre: twist range [-1, 1]
  const glm::dvec2 c = m.TwistRangeAt(kZ);
  EXPECT_EQ(c, glm::dvec2(-1, 1));
  // at vertex 1 (azimuth 90 degrees): its own range
  const glm::dvec3 v1 = glm::normalize(m.polygon[1].direction);
  EXPECT_NEAR(m.TwistRangeAt(v1).x, -0.4, 1e-9);
  EXPECT_NEAR(m.TwistRangeAt(v1).y, 0.0, 1e-9);
  // halfway (in angle) from the centre to vertex 1: the average of centre and vertex
  const glm::dvec3 half(0, std::sin(0.4), std::cos(0.4));
  EXPECT_NEAR(m.TwistRangeAt(half).x, -0.7, 1e-9);
  EXPECT_NEAR(m.TwistRangeAt(half).y, 0.5, 1e-9);
  // swing inside / outside: along azimuth 45 degrees the edge is closer than 0.8 rad
  EXPECT_TRUE(m.SwingInside(glm::dvec3(std::sin(0.5) * 0.7071067811865476, std::sin(0.5) * 0.7071067811865476, std::cos(0.5))));
  EXPECT_FALSE(m.SwingInside(glm::dvec3(std::sin(0.79) * 0.7071067811865476, std::sin(0.79) * 0.7071067811865476, std::cos(0.79))));
  // a swing of 1.2 rad toward azimuth 0 lands on vertex 0 (the closest boundary point)
  const glm::dquat out = m.Clamp(Rot(1.2, kY) /* carries +Z toward +X */);
  EXPECT_TRUE(m.Contains(out));
  const glm::dvec3 dir = out * kZ;
  EXPECT_LT(glm::distance(dir, glm::normalize(m.polygon[0].direction)), 1e-9);
  // an outside swing toward azimuth 45 degrees lands on the edge's midpoint
  const glm::dvec3 diag = glm::normalize(glm::dvec3(1, 1, 0));
  const glm::dvec3 d2 = m.Clamp(Rot(1.0, glm::cross(kZ, diag))) * kZ;
  const glm::dvec3 mid = glm::normalize(glm::normalize(m.polygon[0].direction) + glm::normalize(m.polygon[1].direction));
  EXPECT_LT(glm::distance(d2, mid), 1e-9);
  // twist beyond the local range is clamped; swing kept
  const glm::dquat twisted = Rot(0.3, kX) * Rot(2.0, kZ);
  const glm::dquat ct = m.Clamp(twisted);
  EXPECT_TRUE(m.Contains(ct));
  EXPECT_LT(glm::distance(ct * kZ, twisted * kZ), 1e-12);
  // invalid polygons
  JointModel bad = m;
  std::swap(bad.polygon[1], bad.polygon[3]);  // clockwise
  EXPECT_FALSE(bad.Validate().ok());
  bad = m;
  bad.polygon.resize(2);
  EXPECT_FALSE(bad.Validate().ok());
}

TEST(JointLimits, EulerBoxIsTheSbBoneLimitAboutEachAxis) {
  Bone b;
  b.rotation_order = 1;  // ZYXr: angles are about Z, then Y, then X
  b.ik.has_rotation = {true, false, true};
  b.ik.rotation[0] = {-0.1, 0.1};  // yaw, about X
  b.ik.rotation[2] = {0.0, 0.5};   // roll, about Z
  const JointModel m = EulerBoxOf(b);
  const glm::dquat in = EulerToQuat({0.4, 2.0, 0.05}, 1);
  EXPECT_TRUE(m.Contains(in));
  const glm::dquat out = m.Clamp(EulerToQuat({0.7, 0.3, -0.2}, 1));
  const glm::dvec3 e = QuatToEuler(out, 1);
  EXPECT_NEAR(e[0], 0.5, 1e-12);   // Z clamped to roll max
  EXPECT_NEAR(e[1], 0.3, 1e-12);   // Y free
  EXPECT_NEAR(e[2], -0.1, 1e-12);  // X clamped to yaw min
}

TEST(JointLimits, ClampMotionAppliesBoxesTranslationsAndModels) {
  Skeleton s;
  Bone a;
  a.name = "elbow";
  a.ik.has_rotation[0] = true;
  a.ik.rotation[0] = {0.0, 2.0};
  a.ik.has_translation[1] = true;
  a.ik.translation[1] = {-0.1, 0.1};
  s.bones.push_back(a);
  Bone k;
  k.id = 1;
  k.name = "knee";
  k.parent = 0;
  k.rotation_order = 0;
  s.bones.push_back(k);
  JointModels models;
  models.per_bone.resize(2);
  models.per_bone[1].push_back(Knee());
  Motion m;
  Pose p = RestPose(s);
  p[0][codec::kRa] = 2.5;
  p[0][codec::kTy] = 0.3;
  p[1][codec::kRa] = 1.0;   // flexion about X
  p[1][codec::kRc] = 0.9;   // twist beyond the knee's range at this flexion
  m.frames.push_back(p);
  m.frames.push_back(RestPose(s));
  EXPECT_EQ(ClampMotion(s, models, &m), 2u);
  EXPECT_EQ(m.frames[0][0][codec::kRa], 2.0);
  EXPECT_EQ(m.frames[0][0][codec::kTy], 0.1);
  const glm::dquat q = EulerToQuat({m.frames[0][1][codec::kRa], m.frames[0][1][codec::kRb], m.frames[0][1][codec::kRc]}, 0);
  EXPECT_TRUE(Knee().Contains(q, 1e-9));
  EXPECT_EQ(m.frames[1], RestPose(s));
}

TEST(JointLimits, JsonFormReadsEveryKindAndNamesErrors) {
  Skeleton s;
  for (int i = 0; i < 3; ++i) {
    Bone b;
    b.id = 10 + i;
    b.name = "j" + std::to_string(i);
    b.parent = i - 1;
    s.bones.push_back(b);
  }
  const std::string text = R"({"joints": [
    {"bone": "j0", "kind": "ball_socket", "twist": [-1, 1],
     "polygon": [[1, 0, 1, -0.2, 0.2], [0, 1, 1, -0.2, 0.2], [-1, 0, 1, -0.2, 0.2], [0, -1, 1, -0.2, 0.2]]},
    {"bone": 11, "kind": "knee", "flexion": [0, 2.4], "twist": [[0, -0.1, 0.1], [1.5, -0.6, 0.6]]},
    {"bone": "j2", "kind": "hinge", "range": [0, 2.5], "frame": [0, 0, 1, 1.5707963]},
    {"bone": "j2", "kind": "euler_box", "yaw": [-1, 1]},
    {"bone": "j1", "kind": "saddle", "x": [0, 1], "y": [-1, 0]},
    {"bone": "j0", "kind": "swing_ellipse", "ellipse": [0.5, 0.3]},
    {"bone": "j1", "kind": "pivot", "range": [-1, 1]}
  ]})";
  auto m = ParseJointModels(text, s, "limits.json");
  ASSERT_TRUE(m.ok()) << m.error().ToString();
  ASSERT_EQ(m->per_bone.size(), 3u);
  EXPECT_EQ(m->per_bone[0].size(), 2u);
  EXPECT_EQ(m->per_bone[1][0].kind, JointKind::kKnee);
  EXPECT_EQ(m->per_bone[2][0].kind, JointKind::kHinge);
  EXPECT_TRUE(m->per_bone[2][0].Contains(Rot(1.0, kY), 1e-6));
  auto bad = ParseJointModels(R"({"joints": [{"bone": "j0", "kind": "elbow"}]})", s, "b.json");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("b.json: joints[0]"), std::string::npos) << bad.error().message;
  EXPECT_FALSE(ParseJointModels(R"({"joints": [{"bone": "nope", "kind": "hinge", "range": [0, 1]}]})", s, "c.json").ok());
  EXPECT_FALSE(ParseJointModels(R"({"joints": [{"bone": "j0", "kind": "hinge", "range": [1, 0]}]})", s, "d.json").ok());
  EXPECT_FALSE(ParseJointModels("{", s, "e.json").ok());
}
