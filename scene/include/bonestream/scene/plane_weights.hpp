// Skin weights of an SBSkinnedModel: painted weights (SBBone.skinCoordIndex/skinCoordWeight)
// and plane-based weights (SBBone endpoint/sectionPosition/sectionInner/sectionOuter/falloff),
// painted taking precedence, normalized to sum 1. DESIGN.md §3 "Plane-based weights".
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "bonestream/codec/status.hpp"
#include "bonestream/scene/sb_nodes.hpp"

namespace bonestream::scene {

// f(x) for x in [0, 1] and a falloff code (-1 x^3, 0 x^2, 1 x, 2 sin(pi x / 2), 3 x^(1/2),
// 4 x^(1/3)). x is clamped to [0, 1]; an unknown code behaves as 1 (linear).
double FalloffValue(int32_t falloff, double x);

// The plane-based weight phi of a point given in the bone's local frame (rest registration):
// t = projection on the axis center -> endpoint as a fraction of its length, rho = distance
// from the axis; r and R are interpolated linearly between the two sections that bracket t;
// 0 outside [first, last] section position; 1 for rho <= r, 0 for rho >= R, else
// f((R - rho) / (R - r)). Sections are taken in sectionPosition order (sorted by position).
// A bone without sections (or with unequal section arrays, or a zero-length axis) gives 0.
double PlaneWeight(const SBBone& bone, const glm::dvec3& p_local);

struct VertexInfluence {
  int bone = 0;        // index into SBSkinnedModel::bones
  double weight = 0.0;
  bool operator==(const VertexInfluence&) const = default;
};

// Per vertex (skinCoord order) its influences, sorted by bone index, weights > 0 summing to 1.
// A vertex with no influence has an empty list (it follows the model transform alone).
using SkinWeights = std::vector<std::vector<VertexInfluence>>;

// The final weights:
//  1. painted: every (index, weight) pair of every bone; a vertex named by at least one bone
//     takes its painted weights only (repeated pairs of one bone add up; weights <= 0 dropped);
//  2. every other vertex gets plane-based weights from every bone with sections, computed on
//     weighsComputationSkinCoord when the model has it (else skinCoord), in the bone's rest
//     local frame (World_rest^-1, or the bone's inverse_registration when present);
//  3. each vertex's weights are divided by their sum.
// Errors: an index past skinCoord, a weight count that differs from the index count,
// weighsComputationSkinCoord with a different point count than skinCoord.
Result<SkinWeights> ComputeSkinWeights(const SBSkinnedModel& model);

// The rest "registration" matrices World_j(rest)^-1 of every bone (model frame -> bone
// frame), the explicit inverse_registration where a bone has one.
std::vector<glm::dmat4> InverseRegistrations(const SBSkinnedModel& model);

}  // namespace bonestream::scene
