#include "bonestream/scene/nurbs.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace bonestream::scene {

Status ValidateNurbs(const NurbsCurve& c) {
  const size_t n = c.control_point.size();
  if (c.order < 2) {
    return MakeError(ErrorCode::kInvalidArgument, "NurbsCurve: order " + std::to_string(c.order) + ", expected >= 2");
  }
  if (n < static_cast<size_t>(c.order)) {
    return MakeError(ErrorCode::kInvalidArgument, "NurbsCurve: " + std::to_string(n) +
                                                      " control points, expected at least order = " +
                                                      std::to_string(c.order));
  }
  if (!c.knot.empty() && c.knot.size() != n + static_cast<size_t>(c.order)) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "NurbsCurve: " + std::to_string(c.knot.size()) + " knots, expected controlPoints + order = " +
                         std::to_string(n) + " + " + std::to_string(c.order) + " = " +
                         std::to_string(n + static_cast<size_t>(c.order)));
  }
  for (size_t i = 0; i < c.knot.size(); ++i) {
    if (!std::isfinite(c.knot[i])) {
      return MakeError(ErrorCode::kInvalidArgument, "NurbsCurve: knot[" + std::to_string(i) + "] is not finite");
    }
    if (i > 0 && c.knot[i] < c.knot[i - 1]) {
      return MakeError(ErrorCode::kInvalidArgument, "NurbsCurve: knot[" + std::to_string(i) + "] = " +
                                                        std::to_string(c.knot[i]) + " < knot[" +
                                                        std::to_string(i - 1) + "]: expected non-decreasing knots");
    }
  }
  for (size_t i = 0; i < n; ++i) {
    const glm::dvec4& q = c.control_point[i];
    if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z) || !(q.w > 0.0) || !std::isfinite(q.w)) {
      return MakeError(ErrorCode::kInvalidArgument,
                       "NurbsCurve: controlPoint[" + std::to_string(i) + "]: expected finite x y z and a weight w > 0");
    }
  }
  const NurbsDomain d = Domain(c);
  if (!(d.hi > d.lo)) {
    return MakeError(ErrorCode::kInvalidArgument, "NurbsCurve: empty parameter domain (knot[p] = knot[n])");
  }
  return Status::Ok();
}

std::vector<double> EffectiveKnots(const NurbsCurve& c) {
  if (!c.knot.empty()) return c.knot;
  const int n = static_cast<int>(c.control_point.size());
  const int k = c.order;
  std::vector<double> u;
  if (k < 1 || n < k) return u;
  const int interior = n - k;  // number of interior knots
  for (int i = 0; i < k; ++i) u.push_back(0.0);
  for (int i = 1; i <= interior; ++i) u.push_back(static_cast<double>(i) / (interior + 1));
  for (int i = 0; i < k; ++i) u.push_back(1.0);
  return u;
}

NurbsDomain Domain(const NurbsCurve& c) {
  const std::vector<double> u = EffectiveKnots(c);
  const int n = static_cast<int>(c.control_point.size());
  const int p = c.order - 1;
  if (p < 0 || u.size() != static_cast<size_t>(n + c.order) || n <= p) return {0.0, 0.0};
  return {u[static_cast<size_t>(p)], u[static_cast<size_t>(n)]};
}

int FindSpan(const std::vector<double>& knots, int num_control_points, int degree, double u) {
  const int n = num_control_points;
  // Last non-empty span ending at knots[n].
  if (u >= knots[static_cast<size_t>(n)]) {
    int s = n - 1;
    while (s > degree && knots[static_cast<size_t>(s)] >= knots[static_cast<size_t>(n)]) --s;
    return s;
  }
  if (u <= knots[static_cast<size_t>(degree)]) {
    int s = degree;
    while (s + 1 < n && knots[static_cast<size_t>(s + 1)] <= u) ++s;
    return s;
  }
  // knots[s] <= u < knots[s+1], s in [degree, n-1]
  auto it = std::upper_bound(knots.begin() + degree, knots.begin() + n + 1, u);
  return static_cast<int>(it - knots.begin()) - 1;
}

std::vector<double> BasisFunctions(const std::vector<double>& knots, int span, int degree, double u) {
  // The triangular Cox-de Boor scheme (left/right differences), with 0/0 = 0.
  std::vector<double> N(static_cast<size_t>(degree) + 1, 0.0);
  std::vector<double> left(static_cast<size_t>(degree) + 1, 0.0), right(static_cast<size_t>(degree) + 1, 0.0);
  N[0] = 1.0;
  for (int j = 1; j <= degree; ++j) {
    left[static_cast<size_t>(j)] = u - knots[static_cast<size_t>(span + 1 - j)];
    right[static_cast<size_t>(j)] = knots[static_cast<size_t>(span + j)] - u;
    double saved = 0.0;
    for (int r = 0; r < j; ++r) {
      const double denom = right[static_cast<size_t>(r + 1)] + left[static_cast<size_t>(j - r)];
      const double temp = denom != 0.0 ? N[static_cast<size_t>(r)] / denom : 0.0;
      N[static_cast<size_t>(r)] = saved + right[static_cast<size_t>(r + 1)] * temp;
      saved = left[static_cast<size_t>(j - r)] * temp;
    }
    N[static_cast<size_t>(j)] = saved;
  }
  return N;
}

glm::dvec3 EvaluateNurbs(const NurbsCurve& c, double u) {
  const std::vector<double> knots = EffectiveKnots(c);
  const int n = static_cast<int>(c.control_point.size());
  const int p = c.order - 1;
  if (p < 1 || n <= p || knots.size() != static_cast<size_t>(n + c.order)) return glm::dvec3(0.0);
  const NurbsDomain d{knots[static_cast<size_t>(p)], knots[static_cast<size_t>(n)]};
  if (!(d.hi > d.lo)) return glm::dvec3(0.0);
  u = std::clamp(u, d.lo, d.hi);
  const int span = FindSpan(knots, n, p, u);
  const std::vector<double> N = BasisFunctions(knots, span, p, u);
  glm::dvec3 num(0.0);
  double den = 0.0;
  for (int i = 0; i <= p; ++i) {
    const glm::dvec4& q = c.control_point[static_cast<size_t>(span - p + i)];
    const double nw = N[static_cast<size_t>(i)] * q.w;
    num += nw * glm::dvec3(q);
    den += nw;
  }
  return den != 0.0 ? num / den : glm::dvec3(0.0);
}

ClosestPoint ClosestPointOnNurbs(const NurbsCurve& c, const glm::dvec3& p) {
  const NurbsDomain d = Domain(c);
  ClosestPoint best;
  if (!(d.hi > d.lo)) return best;
  const int samples = std::max(64, 16 * static_cast<int>(c.control_point.size()));
  auto dist2 = [&](double u) {
    const glm::dvec3 q = EvaluateNurbs(c, u);
    return glm::dot(q - p, q - p);
  };
  double best_d = std::numeric_limits<double>::infinity();
  int best_i = 0;
  for (int i = 0; i <= samples; ++i) {
    const double u = d.lo + (d.hi - d.lo) * i / samples;
    const double e = dist2(u);
    if (e < best_d) {
      best_d = e;
      best_i = i;
    }
  }
  // Golden-section search on the bracket around the best sample.
  double a = d.lo + (d.hi - d.lo) * std::max(0, best_i - 1) / samples;
  double b = d.lo + (d.hi - d.lo) * std::min(samples, best_i + 1) / samples;
  const double g = (std::sqrt(5.0) - 1.0) / 2.0;
  double x1 = b - g * (b - a), x2 = a + g * (b - a);
  double f1 = dist2(x1), f2 = dist2(x2);
  for (int it = 0; it < 100 && b - a > 1e-14 * (1.0 + std::abs(a)); ++it) {
    if (f1 < f2) {
      b = x2;
      x2 = x1;
      f2 = f1;
      x1 = b - g * (b - a);
      f1 = dist2(x1);
    } else {
      a = x1;
      x1 = x2;
      f1 = f2;
      x2 = a + g * (b - a);
      f2 = dist2(x2);
    }
  }
  double u = (a + b) / 2.0;
  double e = dist2(u);
  const double u0 = d.lo + (d.hi - d.lo) * best_i / samples;
  if (best_d < e) {
    u = u0;
    e = best_d;
  }
  best.u = u;
  best.point = EvaluateNurbs(c, u);
  best.distance = std::sqrt(e);
  return best;
}

}  // namespace bonestream::scene
