// NURBS evaluation: exact rational circles, clamped ends, a recursive Cox-de Boor evaluation
// written here as the independent expectation, closest points, validation.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "bonestream/scene/nurbs.hpp"

namespace bs = bonestream::scene;

namespace {

// The textbook recursive definition N_{i,0} = [u_i <= u < u_{i+1}],
// N_{i,p} = (u - u_i)/(u_{i+p} - u_i) N_{i,p-1} + (u_{i+p+1} - u)/(u_{i+p+1} - u_{i+1}) N_{i+1,p-1}.
double N(const std::vector<double>& U, int i, int p, double u, double end) {
  if (p == 0) {
    // at the end of the domain only the last non-empty span counts (closed on the right)
    if (u == end) return U[i] < U[i + 1] && U[i + 1] == end ? 1.0 : 0.0;
    return U[i] <= u && u < U[i + 1] ? 1.0 : 0.0;
  }
  double a = 0, b = 0;
  if (U[i + p] != U[i]) a = (u - U[i]) / (U[i + p] - U[i]) * N(U, i, p - 1, u, end);
  if (U[i + p + 1] != U[i + 1]) b = (U[i + p + 1] - u) / (U[i + p + 1] - U[i + 1]) * N(U, i + 1, p - 1, u, end);
  return a + b;
}

glm::dvec3 Reference(const bs::NurbsCurve& c, double u) {
  const int n = static_cast<int>(c.control_point.size());
  const int p = c.order - 1;
  const double end = c.knot[n];
  glm::dvec3 num(0);
  double den = 0;
  for (int i = 0; i < n; ++i) {
    const double b = N(c.knot, i, p, u, end) * c.control_point[i].w;
    num += b * glm::dvec3(c.control_point[i]);
    den += b;
  }
  return num / den;
}

bs::NurbsCurve QuarterCircle() {
  bs::NurbsCurve c;
  c.order = 3;
  c.knot = {0, 0, 0, 1, 1, 1};
  c.control_point = {{1, 0, 0, 1}, {1, 1, 0, std::sqrt(0.5)}, {0, 1, 0, 1}};
  return c;
}

bs::NurbsCurve FullCircle(double radius) {
  // 9 control points on the square, weights 1 / sqrt(2) at the corners.
  bs::NurbsCurve c;
  c.order = 3;
  c.knot = {0, 0, 0, 0.25, 0.25, 0.5, 0.5, 0.75, 0.75, 1, 1, 1};
  const double h = std::sqrt(0.5);
  const double pts[9][3] = {{1, 0, 1}, {1, 1, h}, {0, 1, 1}, {-1, 1, h}, {-1, 0, 1},
                            {-1, -1, h}, {0, -1, 1}, {1, -1, h}, {1, 0, 1}};
  for (const auto& p : pts) c.control_point.push_back({radius * p[0], radius * p[1], 2.0, p[2]});
  return c;
}

TEST(Nurbs, RationalQuadraticQuarterCircleIsExact) {
  const bs::NurbsCurve c = QuarterCircle();
  ASSERT_TRUE(bs::ValidateNurbs(c).ok());
  for (int i = 0; i <= 100; ++i) {
    const double u = i / 100.0;
    const glm::dvec3 p = bs::EvaluateNurbs(c, u);
    EXPECT_NEAR(glm::length(p), 1.0, 1e-15) << u;
    EXPECT_EQ(p.z, 0.0);
  }
  // Midpoint of the symmetric arc: (sqrt(1/2), sqrt(1/2)).
  const glm::dvec3 mid = bs::EvaluateNurbs(c, 0.5);
  EXPECT_NEAR(mid.x, std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(mid.y, std::sqrt(0.5), 1e-15);
}

TEST(Nurbs, NinePointFullCircleIsExact) {
  const bs::NurbsCurve c = FullCircle(3.0);
  ASSERT_TRUE(bs::ValidateNurbs(c).ok());
  for (int i = 0; i <= 400; ++i) {
    const double u = i / 400.0;
    const glm::dvec3 p = bs::EvaluateNurbs(c, u);
    EXPECT_NEAR(std::hypot(p.x, p.y), 3.0, 1e-14) << u;
    EXPECT_DOUBLE_EQ(p.z, 2.0);
  }
  // Knots at quarter turns hit the axis points.
  EXPECT_NEAR(bs::EvaluateNurbs(c, 0.25).y, 3.0, 1e-15);
  EXPECT_NEAR(bs::EvaluateNurbs(c, 0.5).x, -3.0, 1e-15);
  EXPECT_NEAR(bs::EvaluateNurbs(c, 0.75).y, -3.0, 1e-15);
}

TEST(Nurbs, ClampedKnotsInterpolateTheEndPoints) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> d(-5, 5), w(0.2, 3.0);
  for (int order = 2; order <= 6; ++order) {
    bs::NurbsCurve c;
    c.order = order;
    const int n = order + 4;
    for (int i = 0; i < n; ++i) c.control_point.push_back({d(rng), d(rng), d(rng), w(rng)});
    // clamped, non-uniform interior knots
    for (int i = 0; i < order; ++i) c.knot.push_back(-1.0);
    double k = -1.0;
    for (int i = 0; i < n - order; ++i) c.knot.push_back(k += 0.1 + (i % 3) * 0.7);
    for (int i = 0; i < order; ++i) c.knot.push_back(k + 1.3);
    ASSERT_TRUE(bs::ValidateNurbs(c).ok()) << order;
    const bs::NurbsDomain dom = bs::Domain(c);
    const glm::dvec3 a = bs::EvaluateNurbs(c, dom.lo), b = bs::EvaluateNurbs(c, dom.hi);
    EXPECT_NEAR(glm::length(a - glm::dvec3(c.control_point.front())), 0.0, 1e-12) << order;
    EXPECT_NEAR(glm::length(b - glm::dvec3(c.control_point.back())), 0.0, 1e-12) << order;
  }
}

TEST(Nurbs, MatchesRecursiveCoxDeBoorOnNonUniformKnots) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> d(-5, 5), w(0.2, 3.0), gap(0.0, 1.0);
  for (int trial = 0; trial < 40; ++trial) {
    bs::NurbsCurve c;
    c.order = 2 + trial % 5;
    const int n = c.order + trial % 6;
    for (int i = 0; i < n; ++i) c.control_point.push_back({d(rng), d(rng), d(rng), w(rng)});
    double k = 0.0;
    for (int i = 0; i < n + c.order; ++i) {
      c.knot.push_back(k);
      if (gap(rng) > 0.25) k += gap(rng);  // some repeated knots, unclamped ends too
    }
    if (!bs::ValidateNurbs(c).ok()) continue;  // an empty domain from repeated knots
    const bs::NurbsDomain dom = bs::Domain(c);
    for (int i = 0; i <= 50; ++i) {
      const double u = dom.lo + (dom.hi - dom.lo) * i / 50.0;
      const glm::dvec3 a = bs::EvaluateNurbs(c, u), b = Reference(c, u);
      EXPECT_NEAR(glm::length(a - b), 0.0, 1e-9 * (1 + glm::length(b))) << trial << " u=" << u;
    }
  }
}

TEST(Nurbs, BasisIsAPartitionOfUnity) {
  const std::vector<double> U = {0, 0, 0, 0, 0.2, 0.2, 0.7, 1, 1, 1, 1};
  const int n = 7, p = 3;
  for (int i = 0; i <= 100; ++i) {
    const double u = i / 100.0;
    const int s = bs::FindSpan(U, n, p, u);
    ASSERT_GE(s, p);
    ASSERT_LE(s, n - 1);
    const std::vector<double> B = bs::BasisFunctions(U, s, p, u);
    double sum = 0;
    for (double b : B) {
      EXPECT_GE(b, -1e-15);
      sum += b;
    }
    EXPECT_NEAR(sum, 1.0, 1e-14) << u;
  }
}

TEST(Nurbs, EmptyKnotVectorIsClampedUniform) {
  bs::NurbsCurve c;
  c.order = 3;
  c.control_point = {{0, 0, 0, 1}, {1, 2, 0, 1}, {3, 2, 0, 1}, {4, 0, 0, 1}};
  EXPECT_EQ(bs::EffectiveKnots(c), (std::vector<double>{0, 0, 0, 0.5, 1, 1, 1}));
  EXPECT_TRUE(bs::ValidateNurbs(c).ok());
  EXPECT_EQ(bs::EvaluateNurbs(c, 0.0), glm::dvec3(0, 0, 0));
  EXPECT_EQ(bs::EvaluateNurbs(c, 1.0), glm::dvec3(4, 0, 0));
}

TEST(Nurbs, ValidationErrors) {
  bs::NurbsCurve c = QuarterCircle();
  c.knot.push_back(1);
  auto s = bs::ValidateNurbs(c);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("7 knots, expected controlPoints + order = 3 + 3 = 6"), std::string::npos)
      << s.error().message;
  c = QuarterCircle();
  c.knot = {0, 0, 0.5, 0.4, 1, 1};
  EXPECT_FALSE(bs::ValidateNurbs(c).ok());
  c = QuarterCircle();
  c.control_point[1].w = 0;
  EXPECT_FALSE(bs::ValidateNurbs(c).ok());
  c = QuarterCircle();
  c.order = 4;  // more than the control points
  EXPECT_FALSE(bs::ValidateNurbs(c).ok());
  c = QuarterCircle();
  c.knot = {0, 0, 0, 0, 0, 0};
  EXPECT_FALSE(bs::ValidateNurbs(c).ok());  // empty domain
}

TEST(Nurbs, ClosestPoint) {
  const bs::NurbsCurve circle = FullCircle(1.0);
  const bs::ClosestPoint cp = bs::ClosestPointOnNurbs(circle, {2, 2, 2});
  EXPECT_NEAR(cp.point.x, std::sqrt(0.5), 1e-7);
  EXPECT_NEAR(cp.point.y, std::sqrt(0.5), 1e-7);
  EXPECT_NEAR(cp.distance, 2 * std::sqrt(2.0) - 1, 1e-9);
  EXPECT_NEAR(cp.u, 0.125, 1e-6);  // by symmetry of the first quarter
  // A straight segment (order 2) from (0,0,0) to (0,10,0): the foot of the perpendicular.
  bs::NurbsCurve line;
  line.order = 2;
  line.knot = {0, 0, 1, 1};
  line.control_point = {{0, 0, 0, 1}, {0, 10, 0, 1}};
  const bs::ClosestPoint f = bs::ClosestPointOnNurbs(line, {3, 4, 0});
  EXPECT_NEAR(f.u, 0.4, 1e-7);  // the squared distance is flat at the minimum: u to ~sqrt(eps)
  EXPECT_NEAR(f.distance, 3.0, 1e-12);
  const bs::ClosestPoint e = bs::ClosestPointOnNurbs(line, {0, -5, 0});
  EXPECT_NEAR(e.u, 0.0, 1e-12);
  EXPECT_NEAR(e.distance, 5.0, 1e-12);
}

}  // namespace
