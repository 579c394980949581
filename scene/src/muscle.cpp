#include "bonestream/scene/muscle.hpp"

#include <limits>
#include <string>

#include "bonestream/scene/nurbs.hpp"
#include "bonestream/scene/plane_weights.hpp"

namespace bonestream::scene {

Result<MuscleBinding> BindMuscle(const SBMuscle& muscle, const std::vector<glm::dvec3>& points) {
  const std::string where = "SBMuscle muscleID " + std::to_string(muscle.muscle_id) + ": ";
  if (!muscle.muscle_curve) return MakeError(ErrorCode::kInvalidArgument, where + "no muscleCurve");
  const NurbsCurve& c = *muscle.muscle_curve;
  BS_RETURN_IF_ERROR(ValidateNurbs(c).WithContext(where + "muscleCurve: "));
  const bool painted = !muscle.skin_coord_weight.empty();
  if (painted && muscle.skin_coord_weight.size() != muscle.skin_coord_index.size()) {
    return MakeError(ErrorCode::kInvalidArgument,
                     where + std::to_string(muscle.skin_coord_weight.size()) + " skinCoordWeight values for " +
                         std::to_string(muscle.skin_coord_index.size()) + " skinCoordIndex values");
  }
  std::vector<int32_t> candidates = muscle.skin_coord_index;
  if (candidates.empty()) {
    for (size_t v = 0; v < points.size(); ++v) candidates.push_back(static_cast<int32_t>(v));
  }
  // The curve lies in the convex hull of its control points (weights > 0): a vertex farther
  // than `radius` from their bounding box cannot be bound by distance.
  glm::dvec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
  for (const auto& q : c.control_point) {
    lo = glm::min(lo, glm::dvec3(q));
    hi = glm::max(hi, glm::dvec3(q));
  }
  MuscleBinding b;
  for (size_t k = 0; k < candidates.size(); ++k) {
    const int32_t v = candidates[k];
    if (v < 0 || static_cast<size_t>(v) >= points.size()) {
      return MakeError(ErrorCode::kOutOfRange, where + "skinCoordIndex[" + std::to_string(k) + "] = " +
                                                   std::to_string(v) + " is past skinCoord (" +
                                                   std::to_string(points.size()) + " points)");
    }
    const glm::dvec3& p = points[static_cast<size_t>(v)];
    if (!painted) {
      const glm::dvec3 out = glm::max(lo - p, glm::max(p - hi, glm::dvec3(0.0)));
      if (muscle.radius <= 0 || !(glm::length(out) < muscle.radius)) continue;
    }
    const ClosestPoint cp = ClosestPointOnNurbs(c, p);
    double w = 0.0;
    if (painted) {
      w = muscle.skin_coord_weight[k];
    } else {
      if (muscle.radius <= 0 || !(cp.distance < muscle.radius)) continue;
      w = FalloffValue(muscle.falloff, 1.0 - cp.distance / muscle.radius);
    }
    if (w == 0.0) continue;
    b.vertex.push_back(v);
    b.u.push_back(cp.u);
    b.weight.push_back(w);
  }
  return b;
}

Result<NurbsCurve> AnimatedCurve(const NurbsCurve& rest, const codec::MuscleValues& d) {
  NurbsCurve c = rest;
  if (d.control_points.size() % 3 != 0 || d.control_points.size() / 3 > c.control_point.size()) {
    return MakeError(ErrorCode::kOutOfRange, "muscle frame: " + std::to_string(d.control_points.size()) +
                                                 " control-point deltas for a curve of " +
                                                 std::to_string(c.control_point.size()) + " control points");
  }
  if (d.weights.size() > c.control_point.size()) {
    return MakeError(ErrorCode::kOutOfRange, "muscle frame: " + std::to_string(d.weights.size()) +
                                                 " weight deltas for a curve of " +
                                                 std::to_string(c.control_point.size()) + " control points");
  }
  if (!d.knots.empty() && c.knot.empty()) c.knot = EffectiveKnots(rest);
  if (d.knots.size() > c.knot.size()) {
    return MakeError(ErrorCode::kOutOfRange, "muscle frame: " + std::to_string(d.knots.size()) +
                                                 " knot deltas for a curve of " + std::to_string(c.knot.size()) + " knots");
  }
  for (size_t i = 0; i < d.control_points.size() / 3; ++i) {
    c.control_point[i].x += d.control_points[3 * i];
    c.control_point[i].y += d.control_points[3 * i + 1];
    c.control_point[i].z += d.control_points[3 * i + 2];
  }
  for (size_t i = 0; i < d.weights.size(); ++i) c.control_point[i].w += d.weights[i];
  for (size_t i = 0; i < d.knots.size(); ++i) c.knot[i] += d.knots[i];
  BS_RETURN_IF_ERROR(ValidateNurbs(c).WithContext("muscle frame: animated curve: "));
  return c;
}

std::vector<glm::dvec3> MuscleDisplacements(const MuscleBinding& binding, const NurbsCurve& rest,
                                            const NurbsCurve& animated) {
  std::vector<glm::dvec3> out(binding.vertex.size());
  for (size_t i = 0; i < binding.vertex.size(); ++i) {
    out[i] = binding.weight[i] * (EvaluateNurbs(animated, binding.u[i]) - EvaluateNurbs(rest, binding.u[i]));
  }
  return out;
}

}  // namespace bonestream::scene
