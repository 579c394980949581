// NURBS curve evaluation (rational, any order, non-uniform knots) for SBMuscle.muscleCurve.
// DESIGN.md §3 "Muscles".
//
// A curve of order k (degree p = k - 1) with n control points P_i = (x, y, z) and weights
// w_i (controlPoint x y z w) and m = n + k knots u_0 <= ... <= u_{m-1}:
//   C(u) = sum_i N_{i,p}(u) w_i P_i / sum_i N_{i,p}(u) w_i,  u in [u_p, u_n].
// An empty knot vector means the clamped uniform one (k zeros, uniform interior, k ones).
#pragma once

#include <vector>

#include <glm/glm.hpp>

#include "bonestream/codec/status.hpp"
#include "bonestream/scene/sb_nodes.hpp"

namespace bonestream::scene {

// order >= 2, at least `order` control points, knot count = control points + order (or 0),
// knots non-decreasing and finite, a non-empty domain, weights > 0.
Status ValidateNurbs(const NurbsCurve& c);

// The knots in use (the curve's, or the clamped uniform default when it has none).
std::vector<double> EffectiveKnots(const NurbsCurve& c);

// The parameter domain [u_p, u_n].
struct NurbsDomain {
  double lo = 0.0;
  double hi = 1.0;
};
NurbsDomain Domain(const NurbsCurve& c);

// C(u), u clamped to the domain. The curve must be valid (ValidateNurbs); an invalid curve
// gives (0, 0, 0).
glm::dvec3 EvaluateNurbs(const NurbsCurve& c, double u);

// The B-spline basis functions N_{i,p}(u) of the span that holds u (Cox-de Boor). `span` is
// the knot span index s (u_s <= u < u_{s+1}, the last non-empty span at u = u_n); the values
// are N_{s-p..s,p}(u). Exposed for tests.
int FindSpan(const std::vector<double>& knots, int num_control_points, int degree, double u);
std::vector<double> BasisFunctions(const std::vector<double>& knots, int span, int degree, double u);

// The parameter of the curve point closest to p (dense sampling, then golden-section
// refinement of the best bracket) and its distance.
struct ClosestPoint {
  double u = 0.0;
  double distance = 0.0;
  glm::dvec3 point{0.0};
};
ClosestPoint ClosestPointOnNurbs(const NurbsCurve& c, const glm::dvec3& p);

}  // namespace bonestream::scene
