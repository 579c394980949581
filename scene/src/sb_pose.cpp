#include "bonestream/scene/sb_pose.hpp"

#include <string>

#include "bonestream/scene/nurbs.hpp"
#include "bonestream/scene/sb_validate.hpp"

namespace bonestream::scene {

Result<glm::dmat4> PosedModel::SiteWorld(const std::string& name) const {
  for (size_t i = 0; i < site_names.size() && i < site_world.size(); ++i) {
    if (site_names[i] == name) return site_world[i];
  }
  return MakeError(ErrorCode::kInvalidArgument, "no SBSite named \"" + name + "\"");
}

Result<ModelPoser> ModelPoser::Create(const SBSkinnedModel& model, const PoseOptions& options) {
  BS_RETURN_IF_ERROR(ValidateModel(model, options.validation));
  ModelPoser p;
  p.model_ = model;
  p.options_ = options;
  p.skeleton_ = SkeletonOf(model);
  BS_ASSIGN_OR_RETURN(p.weights_, ComputeSkinWeights(model));
  BS_ASSIGN_OR_RETURN(p.binding_, BindSkin(model.skin_coord, model.skin_normal, p.weights_, model.bones.size()));
  p.rest_world_ = WorldTransforms(p.skeleton_, RestPose(p.skeleton_));
  p.inverse_registration_ = InverseRegistrations(model);
  for (const SBMuscle& m : model.muscles) {
    // The skin in the muscle's frame: inverse registration of its parent bone.
    std::vector<glm::dvec3> pts = model.skin_coord;
    if (m.parent_bone >= 0) {
      const glm::dmat4& inv = p.inverse_registration_[static_cast<size_t>(m.parent_bone)];
      for (auto& q : pts) q = glm::dvec3(inv * glm::dvec4(q, 1.0));
    }
    BS_ASSIGN_OR_RETURN(MuscleBinding mb, BindMuscle(m, pts));
    p.muscle_bindings_.push_back(std::move(mb));
  }
  return p;
}

Result<PosedModel> ModelPoser::PoseDeltas(const Pose& pose, const std::vector<codec::MuscleValues>& muscles) const {
  const std::vector<glm::dmat4> world = WorldTransforms(skeleton_, pose);
  std::vector<NurbsCurve> animated;
  animated.reserve(model_.muscles.size());
  std::vector<const NurbsCurve*> curves;
  for (size_t i = 0; i < model_.muscles.size(); ++i) {
    const NurbsCurve& rest = *model_.muscles[i].muscle_curve;
    if (i < muscles.size()) {
      auto c = AnimatedCurve(rest, muscles[i]);
      if (!c.ok()) {
        return c.status().WithContext("SBMuscle muscleID " + std::to_string(model_.muscles[i].muscle_id) + ": ").error();
      }
      animated.push_back(std::move(c).value());
    } else {
      animated.push_back(rest);
    }
  }
  for (const auto& c : animated) curves.push_back(&c);
  return PoseWorld(world, curves);
}

Result<PosedModel> ModelPoser::PoseFields(const SBSkinnedModel& animated) const {
  if (animated.bones.size() != model_.bones.size() || animated.muscles.size() != model_.muscles.size()) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "PoseFields: the animated model has " + std::to_string(animated.bones.size()) + " bones and " +
                         std::to_string(animated.muscles.size()) + " muscles, expected " +
                         std::to_string(model_.bones.size()) + " and " + std::to_string(model_.muscles.size()));
  }
  std::vector<const NurbsCurve*> curves;
  for (size_t i = 0; i < animated.muscles.size(); ++i) {
    const auto& c = animated.muscles[i].muscle_curve;
    if (!c) return MakeError(ErrorCode::kInvalidArgument, "PoseFields: muscle " + std::to_string(i) + " has no curve");
    BS_RETURN_IF_ERROR(ValidateNurbs(*c).WithContext("PoseFields: muscle " + std::to_string(i) + ": "));
    curves.push_back(&*c);
  }
  const Skeleton s = SkeletonOf(animated);
  return PoseWorld(WorldTransforms(s, RestPose(s)), curves);
}

Result<PosedModel> ModelPoser::PoseWorld(const std::vector<glm::dmat4>& world,
                                         const std::vector<const NurbsCurve*>& curves) const {
  PosedModel out;
  const size_t nb = model_.bones.size();
  out.skinning.resize(nb);
  for (size_t j = 0; j < nb; ++j) out.skinning[j] = world[j] * inverse_registration_[j];

  const glm::dmat4 model_m =
      options_.apply_model_transform ? ComposeTransform(ModelTransformFields(model_)) : glm::dmat4(1.0);
  const glm::dmat3 model_n = glm::transpose(glm::inverse(glm::dmat3(model_m)));

  // (1) muscles on the rest skin
  const SkinBinding* binding = &binding_;
  SkinBinding displaced;
  bool any = false;
  std::vector<glm::dvec3> delta(model_.skin_coord.size(), glm::dvec3(0.0));
  for (size_t i = 0; i < model_.muscles.size(); ++i) {
    const SBMuscle& m = model_.muscles[i];
    const MuscleBinding& mb = muscle_bindings_[i];
    const std::vector<glm::dvec3> d = MuscleDisplacements(mb, *m.muscle_curve, *curves[i]);
    // muscle frame -> model frame: the linear part of the parent's rest world
    const glm::dmat3 to_model =
        m.parent_bone >= 0 ? glm::dmat3(glm::inverse(inverse_registration_[static_cast<size_t>(m.parent_bone)]))
                           : glm::dmat3(1.0);
    for (size_t k = 0; k < d.size(); ++k) {
      if (d[k] == glm::dvec3(0.0)) continue;
      delta[static_cast<size_t>(mb.vertex[k])] += to_model * d[k];
      any = true;
    }
  }
  if (any) {
    displaced = binding_;
    for (size_t v = 0; v < delta.size(); ++v) {
      displaced.x[v] = static_cast<float>(model_.skin_coord[v].x + delta[v].x);
      displaced.y[v] = static_cast<float>(model_.skin_coord[v].y + delta[v].y);
      displaced.z[v] = static_cast<float>(model_.skin_coord[v].z + delta[v].z);
    }
    binding = &displaced;
  }
  // (2) skinning, (3) model transform
  SkinVertices(*binding, out.skinning, options_.method, &out.positions, &out.normals);
  for (auto& p : out.positions) p = glm::dvec3(model_m * glm::dvec4(p, 1.0));
  for (auto& n : out.normals) {
    const glm::dvec3 t = model_n * n;
    const double len = glm::length(t);
    n = len > 0.0 ? t / len : t;
  }

  out.bone_world.resize(nb);
  for (size_t j = 0; j < nb; ++j) out.bone_world[j] = model_m * world[j];

  auto pose_rigid = [&](const SBRigidShape& s, int bone, int segment, int index) {
    PosedRigidShape r;
    r.bone = bone;
    r.segment = segment;
    r.shape = index;
    const glm::dmat4 M = bone >= 0 ? out.bone_world[static_cast<size_t>(bone)] : model_m;
    const glm::dmat3 N = glm::transpose(glm::inverse(glm::dmat3(M)));
    for (const auto& p : s.coord) r.positions.push_back(glm::dvec3(M * glm::dvec4(p, 1.0)));
    for (const auto& n : s.normal) {
      const glm::dvec3 t = N * n;
      const double len = glm::length(t);
      r.normals.push_back(len > 0.0 ? t / len : t);
    }
    out.rigid.push_back(std::move(r));
  };
  for (size_t j = 0; j < nb; ++j) {
    for (size_t k = 0; k < model_.bones[j].shapes.size(); ++k) {
      pose_rigid(model_.bones[j].shapes[k], static_cast<int>(j), -1, static_cast<int>(k));
    }
  }
  for (size_t i = 0; i < model_.segments.size(); ++i) {
    const SBSegment& s = model_.segments[i];
    for (size_t k = 0; k < s.shapes.size(); ++k) pose_rigid(s.shapes[k], s.parent_bone, static_cast<int>(i), static_cast<int>(k));
  }
  for (const SBSite& s : model_.sites) {
    const glm::dmat4 parent = s.parent_bone >= 0 ? out.bone_world[static_cast<size_t>(s.parent_bone)] : model_m;
    out.site_world.push_back(parent * ComposeTransform(SiteTransformFields(s)));
    out.site_names.push_back(s.name);
  }
  return out;
}

}  // namespace bonestream::scene
