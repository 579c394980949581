#include "bonestream/scene/plane_weights.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <string>

namespace bonestream::scene {

double FalloffValue(int32_t falloff, double x) {
  x = std::clamp(x, 0.0, 1.0);
  switch (falloff) {
    case kFalloffCubic: return x * x * x;
    case kFalloffSquare: return x * x;
    case kFalloffSine: return std::sin(std::numbers::pi * x / 2.0);
    case kFalloffSqrt: return std::sqrt(x);
    case kFalloffCubeRoot: return std::cbrt(x);
    case kFalloffLinear:
    default: return x;
  }
}

double PlaneWeight(const SBBone& bone, const glm::dvec3& p_local) {
  const size_t n = bone.section_position.size();
  if (n == 0 || bone.section_inner.size() != n || bone.section_outer.size() != n) return 0.0;
  const glm::dvec3 axis = bone.endpoint - bone.center;
  const double len2 = glm::dot(axis, axis);
  if (!(len2 > 0.0)) return 0.0;
  const glm::dvec3 d = p_local - bone.center;
  const double t = glm::dot(d, axis) / len2;
  const glm::dvec3 radial = d - t * axis;
  const double rho = glm::length(radial);

  // Sections sorted by position (stable, so equal positions keep their order).
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return bone.section_position[a] < bone.section_position[b]; });
  const double first = bone.section_position[order.front()];
  const double last = bone.section_position[order.back()];
  if (t < first || t > last) return 0.0;
  double r = bone.section_inner[order.front()];
  double R = bone.section_outer[order.front()];
  for (size_t k = 0; k + 1 < n; ++k) {
    const size_t a = order[k], b = order[k + 1];
    const double ta = bone.section_position[a], tb = bone.section_position[b];
    if (t >= ta && t <= tb) {
      const double s = tb > ta ? (t - ta) / (tb - ta) : 0.0;
      r = bone.section_inner[a] + s * (bone.section_inner[b] - bone.section_inner[a]);
      R = bone.section_outer[a] + s * (bone.section_outer[b] - bone.section_outer[a]);
      break;
    }
  }
  if (rho <= r) return 1.0;
  if (rho >= R) return 0.0;
  return FalloffValue(bone.falloff, (R - rho) / (R - r));
}

std::vector<glm::dmat4> InverseRegistrations(const SBSkinnedModel& model) {
  const std::vector<glm::dmat4> world = WorldTransforms(SkeletonOf(model), Pose{});
  std::vector<glm::dmat4> inv(world.size());
  for (size_t j = 0; j < world.size(); ++j) {
    const auto& explicit_inv = model.bones[j].inverse_registration;
    inv[j] = explicit_inv ? *explicit_inv : glm::inverse(world[j]);
  }
  return inv;
}

Result<SkinWeights> ComputeSkinWeights(const SBSkinnedModel& model) {
  const size_t nv = model.skin_coord.size();
  const bool use_wcsc = !model.weighs_computation_skin_coord.empty();
  if (use_wcsc && model.weighs_computation_skin_coord.size() != nv) {
    return MakeError(ErrorCode::kCorrupt,  // model content: bad input, as in ValidateModel
                     "SBSkinnedModel.weighsComputationSkinCoord: " +
                         std::to_string(model.weighs_computation_skin_coord.size()) + " points, expected " +
                         std::to_string(nv) + " (one per skinCoord point)");
  }
  SkinWeights w(nv);
  std::vector<char> painted(nv, 0);
  for (size_t j = 0; j < model.bones.size(); ++j) {
    const SBBone& b = model.bones[j];
    if (b.skin_coord_weight.size() != b.skin_coord_index.size()) {
      return MakeError(ErrorCode::kCorrupt,
                       "SBBone boneID " + std::to_string(b.bone_id) + ": " +
                           std::to_string(b.skin_coord_weight.size()) + " skinCoordWeight values for " +
                           std::to_string(b.skin_coord_index.size()) + " skinCoordIndex values (expected equal counts)");
    }
    for (size_t k = 0; k < b.skin_coord_index.size(); ++k) {
      const int32_t v = b.skin_coord_index[k];
      if (v < 0 || static_cast<size_t>(v) >= nv) {
        return MakeError(ErrorCode::kOutOfRange, "SBBone boneID " + std::to_string(b.bone_id) + ": skinCoordIndex[" +
                                                     std::to_string(k) + "] = " + std::to_string(v) +
                                                     " is past skinCoord (" + std::to_string(nv) + " points)");
      }
      painted[static_cast<size_t>(v)] = 1;
      const double weight = b.skin_coord_weight[k];
      if (!(weight > 0.0)) continue;
      auto& list = w[static_cast<size_t>(v)];
      auto it = std::find_if(list.begin(), list.end(), [&](const VertexInfluence& i) { return i.bone == static_cast<int>(j); });
      if (it != list.end()) {
        it->weight += weight;
      } else {
        list.push_back({static_cast<int>(j), weight});
      }
    }
  }
  bool any_sections = false;
  for (const SBBone& b : model.bones) any_sections |= !b.section_position.empty();
  if (any_sections) {
    const std::vector<glm::dmat4> inv = InverseRegistrations(model);
    const std::vector<glm::dvec3>& pts = use_wcsc ? model.weighs_computation_skin_coord : model.skin_coord;
    for (size_t v = 0; v < nv; ++v) {
      if (painted[v]) continue;
      for (size_t j = 0; j < model.bones.size(); ++j) {
        if (model.bones[j].section_position.empty()) continue;
        const glm::dvec3 local = glm::dvec3(inv[j] * glm::dvec4(pts[v], 1.0));
        const double phi = PlaneWeight(model.bones[j], local);
        if (phi > 0.0) w[v].push_back({static_cast<int>(j), phi});
      }
    }
  }
  for (auto& list : w) {
    std::sort(list.begin(), list.end(), [](const VertexInfluence& a, const VertexInfluence& b) { return a.bone < b.bone; });
    double sum = 0.0;
    for (const auto& i : list) sum += i.weight;
    if (sum > 0.0) {
      for (auto& i : list) i.weight /= sum;
    }
  }
  return w;
}

}  // namespace bonestream::scene
