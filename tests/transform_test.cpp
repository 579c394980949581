// ComposeTransform (VRML97 Transform) against hand-computed points and a step-by-step
// application of the composition written in the test.
#include "bonestream/scene/transform.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace bonestream::scene {
namespace {

constexpr double kPi = std::numbers::pi;

glm::dvec3 Apply(const glm::dmat4& m, const glm::dvec3& p) { return glm::dvec3(m * glm::dvec4(p, 1.0)); }

glm::dquat AboutZ(double a) { return glm::dquat(std::cos(a / 2), 0, 0, std::sin(a / 2)); }

void ExpectNear(const glm::dvec3& a, const glm::dvec3& b, double tol = 1e-12) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

TEST(TransformTest, IdentityByDefault) {
  const glm::dmat4 m = ComposeTransform(TransformFields{});
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) EXPECT_EQ(m[c][r], c == r ? 1.0 : 0.0);
}

TEST(TransformTest, HandComputedPoints) {
  TransformFields t;
  t.translation = {1, 2, 3};
  t.rotation = AboutZ(kPi / 2);
  // (1,0,0) -> rotated to (0,1,0) -> + (1,2,3)
  ExpectNear(Apply(ComposeTransform(t), {1, 0, 0}), {1, 3, 3});

  TransformFields c;
  c.center = {1, 0, 0};
  c.rotation = AboutZ(kPi / 2);
  // rotation about the center: (2,0,0) -> c + R (p - c) = (1,1,0); the center stays
  ExpectNear(Apply(ComposeTransform(c), {2, 0, 0}), {1, 1, 0});
  ExpectNear(Apply(ComposeTransform(c), {1, 0, 0}), {1, 0, 0});

  TransformFields s;
  s.scale = {2, 1, 1};
  s.scale_orientation = AboutZ(kPi / 2);
  // scale 2 along the scale-orientation x axis, which is the world y axis
  ExpectNear(Apply(ComposeTransform(s), {0, 1, 0}), {0, 2, 0});
  ExpectNear(Apply(ComposeTransform(s), {1, 0, 0}), {1, 0, 0});

  TransformFields sc;
  sc.scale = {3, 3, 3};
  sc.center = {1, 1, 0};
  // uniform scale about the center
  ExpectNear(Apply(ComposeTransform(sc), {2, 1, 0}), {4, 1, 0});
}

TEST(TransformTest, MatchesStepByStepComposition) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-2, 2);
  std::normal_distribution<double> n(0, 1);
  auto unit_quat = [&]() { return glm::normalize(glm::dquat(n(rng), n(rng), n(rng), n(rng))); };
  for (int i = 0; i < 200; ++i) {
    TransformFields t;
    t.translation = {u(rng), u(rng), u(rng)};
    t.center = {u(rng), u(rng), u(rng)};
    t.rotation = unit_quat();
    t.scale = {0.5 + std::abs(u(rng)), 0.5 + std::abs(u(rng)), 0.5 + std::abs(u(rng))};
    t.scale_orientation = unit_quat();
    const glm::dvec3 p(u(rng), u(rng), u(rng));
    // M p = T C R SR S SR^-1 C^-1 p, applied right to left
    glm::dvec3 q = p - t.center;
    q = glm::conjugate(t.scale_orientation) * q;
    q = t.scale * q;
    q = t.scale_orientation * q;
    q = t.rotation * q;
    q = q + t.center + t.translation;
    ExpectNear(Apply(ComposeTransform(t), p), q, 1e-12);
  }
}

}  // namespace
}  // namespace bonestream::scene
