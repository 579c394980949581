// SBMuscle deformation: vertices bound to their closest point on the muscle's NURBS curve;
// when the curve changes (control points, weights, knots), a bound vertex moves by the
// curve's displacement at its parameter times its weight. DESIGN.md §3 "Muscles".
//
// A muscle lives in the frame of its parent bone (the model frame for a muscle outside the
// skeleton): its curve is in that frame, the binding is made with the rest skin expressed in
// that frame, and displacements come out in that frame.
// Influenced vertices: the muscle's skinCoordIndex, or every skin vertex when it has none.
// Weight: the painted skinCoordWeight (one per index) when given; else f(1 - d/radius) for
// a rest distance d < radius to the curve (f from falloff), vertices at d >= radius unbound.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "bonestream/codec/bba_values.hpp"
#include "bonestream/codec/status.hpp"
#include "bonestream/scene/sb_nodes.hpp"

namespace bonestream::scene {

struct MuscleBinding {
  std::vector<int32_t> vertex;  // skinCoord indices
  std::vector<double> u;        // the closest curve parameter of each, at rest
  std::vector<double> weight;   // its weight
};

// `points` are the skin's rest positions in the muscle's frame. Errors: no curve, an invalid
// curve, an index past the points, a weight count different from the index count.
Result<MuscleBinding> BindMuscle(const SBMuscle& muscle, const std::vector<glm::dvec3>& points);

// The curve of a BBA frame: the rest curve plus the frame's deltas (the first
// control_points.size() / 3 control points get x y z deltas, the first weights.size()
// weights and the first knots.size() knots get theirs). Errors when a delta list is longer
// than the curve or the result is not a valid curve (e.g. decreasing knots).
Result<NurbsCurve> AnimatedCurve(const NurbsCurve& rest, const codec::MuscleValues& deltas);

// weight_i * (C'(u_i) - C(u_i)) for every bound vertex, in the muscle's frame.
std::vector<glm::dvec3> MuscleDisplacements(const MuscleBinding& binding, const NurbsCurve& rest,
                                            const NurbsCurve& animated);

}  // namespace bonestream::scene
