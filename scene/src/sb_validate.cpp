#include "bonestream/scene/sb_validate.hpp"

#include <cmath>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include "bonestream/codec/bba_values.hpp"
#include "bonestream/scene/nurbs.hpp"

namespace bonestream::scene {
namespace {

std::string BoneName(const SBBone& b, size_t i) {
  std::string s = "SBBone boneID " + std::to_string(b.bone_id) + " (bone " + std::to_string(i);
  if (!b.name.empty()) s += ", \"" + b.name + "\"";
  return s + "): ";
}

// A model refused for a bad value is bad input (tools exit 1), not bad usage.
Error Invalid(const std::string& msg) { return MakeError(ErrorCode::kCorrupt, msg); }
Error Range(const std::string& msg) { return MakeError(ErrorCode::kOutOfRange, msg); }

bool Finite(const glm::dvec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

Status CheckLimit(const std::vector<double>& l, const std::string& where, const char* field) {
  if (l.empty()) return Status::Ok();
  if (l.size() != 2) {
    return Invalid(where + field + ": " + std::to_string(l.size()) + " values, expected none or 2 (min max)");
  }
  if (!(l[0] <= l[1])) return Invalid(where + field + ": min " + std::to_string(l[0]) + " > max " + std::to_string(l[1]));
  return Status::Ok();
}

Status CheckTriangles(const std::vector<int32_t>& idx, size_t points, const std::string& where) {
  if (idx.size() % 3 != 0) {
    return Invalid(where + std::to_string(idx.size()) + " indices, expected whole triangles (a multiple of 3)");
  }
  for (size_t k = 0; k < idx.size(); ++k) {
    if (idx[k] < 0 || static_cast<size_t>(idx[k]) >= points) {
      return Range(where + "index[" + std::to_string(k) + "] = " + std::to_string(idx[k]) + " is past the " +
                   std::to_string(points) + " coordinates");
    }
  }
  return Status::Ok();
}

Status CheckRigid(const SBRigidShape& s, const std::string& where) {
  if (!s.normal.empty() && s.normal.size() != s.coord.size()) {
    return Invalid(where + std::to_string(s.normal.size()) + " normals for " + std::to_string(s.coord.size()) + " points");
  }
  if (!s.texcoord.empty() && s.texcoord.size() != s.coord.size()) {
    return Invalid(where + std::to_string(s.texcoord.size()) + " texture coordinates for " +
                   std::to_string(s.coord.size()) + " points");
  }
  for (const auto& p : s.coord) {
    if (!Finite(p)) return Invalid(where + "a coordinate is not finite");
  }
  return CheckTriangles(s.indices, s.coord.size(), where);
}

}  // namespace

Status ValidateModel(const SBSkinnedModel& m, const ValidateOptions& options) {
  const size_t nv = m.skin_coord.size();
  for (size_t v = 0; v < nv; ++v) {
    if (!Finite(m.skin_coord[v])) return Invalid("SBSkinnedModel.skinCoord: point " + std::to_string(v) + " is not finite");
  }
  if (!m.skin_normal.empty() && m.skin_normal.size() != nv) {
    return Invalid("SBSkinnedModel.skinNormal: " + std::to_string(m.skin_normal.size()) + " normals for " +
                   std::to_string(nv) + " skinCoord points (expected one per point)");
  }
  if (!m.skin_texcoord.empty() && m.skin_texcoord.size() != nv) {
    return Invalid("SBSkinnedModel skin texture coordinates: " + std::to_string(m.skin_texcoord.size()) + " for " +
                   std::to_string(nv) + " skinCoord points (expected one per point)");
  }
  if (!m.weighs_computation_skin_coord.empty() && m.weighs_computation_skin_coord.size() != nv) {
    return Invalid("SBSkinnedModel.weighsComputationSkinCoord: " +
                   std::to_string(m.weighs_computation_skin_coord.size()) + " points for " + std::to_string(nv) +
                   " skinCoord points (expected one per point)");
  }
  for (size_t s = 0; s < m.skin.size(); ++s) {
    BS_RETURN_IF_ERROR(CheckTriangles(m.skin[s].indices, nv, "SBSkinnedModel.skin[" + std::to_string(s) + "]: "));
  }

  std::map<int32_t, size_t> ids;
  std::vector<double> painted_sum(nv, 0.0);
  std::vector<char> painted(nv, 0);
  for (size_t i = 0; i < m.bones.size(); ++i) {
    const SBBone& b = m.bones[i];
    const std::string where = BoneName(b, i);
    if (b.bone_id < 0 || b.bone_id > codec::kMaxBoneId) {
      return Range(where + "boneID " + std::to_string(b.bone_id) + " outside 0..1023");
    }
    if (auto [it, fresh] = ids.emplace(b.bone_id, i); !fresh) {
      return Invalid(where + "duplicate boneID " + std::to_string(b.bone_id) + " (also bone " +
                     std::to_string(it->second) + ")");
    }
    if (b.parent < -1 || b.parent >= static_cast<int>(i)) {
      return Invalid(where + "parent " + std::to_string(b.parent) + ": expected -1 or an earlier bone (parents first)");
    }
    if (b.falloff < -1 || b.falloff > 4) return Range(where + "falloff " + std::to_string(b.falloff) + " outside -1..4");
    if (b.rotation_order < 0 || b.rotation_order > 23) {
      return Range(where + "rotationOrder " + std::to_string(b.rotation_order) + " outside 0..23");
    }
    if (b.ik_chain_position < 0 || b.ik_chain_position > 3) {
      return Range(where + "ikChainPosition " + std::to_string(b.ik_chain_position) + " outside 0..3");
    }
    BS_RETURN_IF_ERROR(CheckLimit(b.ik_yaw_limit, where, "ikYawLimit"));
    BS_RETURN_IF_ERROR(CheckLimit(b.ik_pitch_limit, where, "ikPitchLimit"));
    BS_RETURN_IF_ERROR(CheckLimit(b.ik_roll_limit, where, "ikRollLimit"));
    BS_RETURN_IF_ERROR(CheckLimit(b.ik_tx_limit, where, "ikTxLimit"));
    BS_RETURN_IF_ERROR(CheckLimit(b.ik_ty_limit, where, "ikTyLimit"));
    BS_RETURN_IF_ERROR(CheckLimit(b.ik_tz_limit, where, "ikTzLimit"));
    if (b.section_inner.size() != b.section_position.size() || b.section_outer.size() != b.section_position.size()) {
      return Invalid(where + "sectionPosition / sectionInner / sectionOuter have " +
                     std::to_string(b.section_position.size()) + " / " + std::to_string(b.section_inner.size()) +
                     " / " + std::to_string(b.section_outer.size()) + " values, expected equal lengths");
    }
    for (size_t k = 0; k < b.section_position.size(); ++k) {
      if (!std::isfinite(b.section_position[k]) || !(b.section_inner[k] >= 0.0) ||
          !(b.section_inner[k] <= b.section_outer[k]) || !std::isfinite(b.section_outer[k])) {
        return Invalid(where + "section " + std::to_string(k) + ": expected 0 <= sectionInner (" +
                       std::to_string(b.section_inner[k]) + ") <= sectionOuter (" +
                       std::to_string(b.section_outer[k]) + ")");
      }
    }
    if (b.skin_coord_weight.size() != b.skin_coord_index.size()) {
      return Invalid(where + std::to_string(b.skin_coord_weight.size()) + " skinCoordWeight values for " +
                     std::to_string(b.skin_coord_index.size()) + " skinCoordIndex values (expected one per index)");
    }
    for (size_t k = 0; k < b.skin_coord_index.size(); ++k) {
      const int32_t v = b.skin_coord_index[k];
      if (v < 0 || static_cast<size_t>(v) >= nv) {
        return Range(where + "skinCoordIndex[" + std::to_string(k) + "] = " + std::to_string(v) +
                     " is past skinCoord (" + std::to_string(nv) + " points)");
      }
      if (!std::isfinite(b.skin_coord_weight[k])) {
        return Invalid(where + "skinCoordWeight[" + std::to_string(k) + "] is not finite");
      }
      painted[static_cast<size_t>(v)] = 1;
      painted_sum[static_cast<size_t>(v)] += b.skin_coord_weight[k];
    }
    if (b.inverse_registration) {
      for (int c = 0; c < 4; ++c) {
        for (int r = 0; r < 4; ++r) {
          if (!std::isfinite((*b.inverse_registration)[c][r])) return Invalid(where + "inverse registration not finite");
        }
      }
    }
    for (size_t s = 0; s < b.shapes.size(); ++s) {
      BS_RETURN_IF_ERROR(CheckRigid(b.shapes[s], where + "children Shape " + std::to_string(s) + ": "));
    }
  }
  if (options.weight_sum_tolerance >= 0.0) {
    for (size_t v = 0; v < nv; ++v) {
      if (painted[v] && !(std::abs(painted_sum[v] - 1.0) <= options.weight_sum_tolerance)) {
        std::ostringstream os;
        os << "skinCoord point " << v << ": painted weights (skinCoordWeight over all bones) sum to "
           << painted_sum[v] << ", expected 1 within " << options.weight_sum_tolerance;
        return Invalid(os.str());
      }
    }
  }

  std::map<int32_t, size_t> mids;
  for (size_t i = 0; i < m.muscles.size(); ++i) {
    const SBMuscle& mu = m.muscles[i];
    const std::string where = "SBMuscle muscleID " + std::to_string(mu.muscle_id) + " (muscle " + std::to_string(i) + "): ";
    if (mu.muscle_id < 0 || mu.muscle_id > codec::kMaxMuscleId) {
      return Range(where + "muscleID " + std::to_string(mu.muscle_id) + " outside 0..1023");
    }
    if (auto [it, fresh] = mids.emplace(mu.muscle_id, i); !fresh) {
      return Invalid(where + "duplicate muscleID " + std::to_string(mu.muscle_id) + " (also muscle " +
                     std::to_string(it->second) + ")");
    }
    if (mu.parent_bone < -1 || mu.parent_bone >= static_cast<int>(m.bones.size())) {
      return Invalid(where + "parent bone " + std::to_string(mu.parent_bone) + " out of range");
    }
    if (!mu.muscle_curve) return Invalid(where + "muscleCurve is NULL, expected a NurbsCurve");
    if (Status c = ValidateNurbs(*mu.muscle_curve); !c.ok()) {
      return MakeError(c.error().code == ErrorCode::kInvalidArgument ? ErrorCode::kCorrupt : c.error().code,
                       where + "muscleCurve: " + c.error().message);
    }
    if (!mu.skin_coord_weight.empty() && mu.skin_coord_weight.size() != mu.skin_coord_index.size()) {
      return Invalid(where + std::to_string(mu.skin_coord_weight.size()) + " skinCoordWeight values for " +
                     std::to_string(mu.skin_coord_index.size()) + " skinCoordIndex values (expected none or one per index)");
    }
    for (size_t k = 0; k < mu.skin_coord_index.size(); ++k) {
      const int32_t v = mu.skin_coord_index[k];
      if (v < 0 || static_cast<size_t>(v) >= nv) {
        return Range(where + "skinCoordIndex[" + std::to_string(k) + "] = " + std::to_string(v) +
                     " is past skinCoord (" + std::to_string(nv) + " points)");
      }
    }
    if (mu.falloff < -1 || mu.falloff > 4) return Range(where + "falloff " + std::to_string(mu.falloff) + " outside -1..4");
    if (mu.radius < 0) return Range(where + "radius " + std::to_string(mu.radius) + " < 0");
  }
  for (size_t i = 0; i < m.segments.size(); ++i) {
    const SBSegment& s = m.segments[i];
    const std::string where = "SBSegment " + std::to_string(i) + " \"" + s.name + "\": ";
    if (s.parent_bone < -1 || s.parent_bone >= static_cast<int>(m.bones.size())) {
      return Invalid(where + "parent bone " + std::to_string(s.parent_bone) + " out of range");
    }
    for (size_t k = 0; k < s.shapes.size(); ++k) {
      BS_RETURN_IF_ERROR(CheckRigid(s.shapes[k], where + "children Shape " + std::to_string(k) + ": "));
    }
  }
  for (size_t i = 0; i < m.sites.size(); ++i) {
    const SBSite& s = m.sites[i];
    const std::string where = "SBSite " + std::to_string(i) + " \"" + s.name + "\": ";
    if (s.parent_bone < -1 || s.parent_bone >= static_cast<int>(m.bones.size())) {
      return Invalid(where + "parent bone " + std::to_string(s.parent_bone) + " out of range");
    }
    if (s.segment < -1 || s.segment >= static_cast<int>(m.segments.size())) {
      return Invalid(where + "segment " + std::to_string(s.segment) + " out of range");
    }
    if (s.segment >= 0 && m.segments[static_cast<size_t>(s.segment)].parent_bone != s.parent_bone) {
      return Invalid(where + "parent bone differs from its segment's parent bone");
    }
  }
  return Status::Ok();
}

}  // namespace bonestream::scene
