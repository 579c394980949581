#include "bonestream/scene/sb_pose.hpp"

#include <algorithm>
#include <set>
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
  p.ik_chains_ = FindIkChains(p.skeleton_, &p.ik_warnings_);
  return p;
}

Status ModelPoser::SetJointModels(JointModels models) {
  if (models.per_bone.size() > skeleton_.bones.size())
    return MakeError(ErrorCode::kInvalidArgument, "joint models for " + std::to_string(models.per_bone.size()) + " bones, the model has " +
                                                      std::to_string(skeleton_.bones.size()));
  for (size_t i = 0; i < models.per_bone.size(); ++i)
    for (const JointModel& m : models.per_bone[i])
      BS_RETURN_IF_ERROR(m.Validate().WithContext("bone \"" + skeleton_.bones[i].name + "\": "));
  joint_models_ = std::move(models);
  return Status::Ok();
}

Status ModelPoser::SetBodyDefTables(const std::vector<BodyDefTable>& tables) {
  std::vector<ResolvedTable> out;
  for (size_t t = 0; t < tables.size(); ++t) {
    const BodyDefTable& table = tables[t];
    const std::string where = "BodyDefTable " + std::to_string(t) + " (\"" + table.body_scene_graph_node_name + "\"): ";
    BS_RETURN_IF_ERROR(table.Validate(where));
    ResolvedTable r;
    r.table = table;
    std::vector<int> vertices;  // the mesh's vertex k -> skinCoord index
    bool found = false;
    for (const SBSkinShape& shape : model_.skin) {
      if (shape.name != table.body_scene_graph_node_name) continue;
      const std::set<int> used(shape.indices.begin(), shape.indices.end());
      vertices.assign(used.begin(), used.end());
      found = true;
      break;
    }
    if (!found && !model_.name.empty() && model_.name == table.body_scene_graph_node_name) {
      vertices.resize(model_.skin_coord.size());
      for (size_t k = 0; k < vertices.size(); ++k) vertices[k] = static_cast<int>(k);
      found = true;
    }
    if (!found)
      return MakeError(ErrorCode::kInvalidArgument, where + "no skin shape and not the model's name (bodySceneGraphNodeName names the skin it deforms)");
    for (int v : table.vertex_ids) {
      if (v < 0 || static_cast<size_t>(v) >= vertices.size())
        return MakeError(ErrorCode::kOutOfRange, where + "vertex ID " + std::to_string(v) + ", the mesh has " +
                                                     std::to_string(vertices.size()) + " vertices");
      r.skin_vertex.push_back(vertices[static_cast<size_t>(v)]);
    }
    out.push_back(std::move(r));
  }
  tables_ = std::move(out);
  return Status::Ok();
}

Result<std::vector<const NurbsCurve*>> ModelPoser::Curves(const std::vector<codec::MuscleValues>& muscles,
                                                          std::vector<NurbsCurve>* animated) const {
  animated->clear();
  animated->reserve(model_.muscles.size());
  for (size_t i = 0; i < model_.muscles.size(); ++i) {
    const NurbsCurve& rest = *model_.muscles[i].muscle_curve;
    if (i < muscles.size()) {
      auto c = AnimatedCurve(rest, muscles[i]);
      if (!c.ok()) {
        return c.status().WithContext("SBMuscle muscleID " + std::to_string(model_.muscles[i].muscle_id) + ": ").error();
      }
      animated->push_back(std::move(c).value());
    } else {
      animated->push_back(rest);
    }
  }
  std::vector<const NurbsCurve*> curves;
  for (const auto& c : *animated) curves.push_back(&c);
  return curves;
}

Status ModelPoser::SolveChains(const std::vector<std::pair<size_t, glm::dvec3>>& targets, std::vector<TransformFields>* local,
                               std::vector<std::pair<int, IkResult>>* results) const {
  for (const auto& [c, target] : targets) {
    IkJob job;
    job.skeleton = &skeleton_;
    job.chain = ik_chains_[c].bones;
    job.local = local;
    job.target = target;
    job.models = joint_models_.per_bone.empty() ? nullptr : &joint_models_;
    IkResult r;
    job.result = &r;
    BS_RETURN_IF_ERROR(job.Run().WithContext("IK chain of bone \"" + skeleton_.bones[static_cast<size_t>(job.chain.back())].name + "\": "));
    results->push_back({job.chain.back(), r});
  }
  return Status::Ok();
}

Result<std::vector<TransformFields>> ModelPoser::StreamLocal(const Pose& pose, const std::vector<codec::BoneMask>& mask,
                                                             std::vector<std::pair<int, IkResult>>* results) const {
  using namespace codec;
  static const BoneValues kZero{};
  std::vector<TransformFields> local = LocalFromPose(skeleton_, pose);
  std::vector<std::pair<size_t, glm::dvec3>> targets;
  for (size_t c = 0; c < ik_chains_.size(); ++c) {
    const std::vector<int>& chain = ik_chains_[c].bones;
    const size_t end = static_cast<size_t>(chain.back());
    const BoneMask m = end < mask.size() ? mask[end] : 0;
    const BoneMask tmask = static_cast<BoneMask>((1u << kTx) | (1u << kTy) | (1u << kTz));
    if ((m & tmask) == 0) continue;
    // root: the stream's values are ignored; end: its translation is the target
    const size_t root = static_cast<size_t>(chain.front());
    local[root] = AnimatedFields(skeleton_.bones[root], kZero);
    const BoneValues& ev = end < pose.size() ? pose[end] : kZero;
    local[end].translation = skeleton_.bones[end].rest.translation;
    const glm::dvec3 before = glm::dvec3(WorldFromLocal(skeleton_, local)[end][3]);
    glm::dvec3 target = before;
    for (int k = 0; k < 3; ++k)
      if (m & (1u << (kTx + k))) target[k] = ev[static_cast<size_t>(kTx + k)];
    targets.push_back({c, target});
    // chains are solved in order; a later chain below this one sees its solved pose
  }
  BS_RETURN_IF_ERROR(SolveChains(targets, &local, results));
  return local;
}

Result<PosedModel> ModelPoser::PoseStream(const Pose& pose, const std::vector<codec::BoneMask>& mask,
                                          const std::vector<codec::MuscleValues>& muscles,
                                          const std::array<int32_t, codec::kNumBaps>* baps) const {
  std::vector<std::pair<int, IkResult>> results;
  BS_ASSIGN_OR_RETURN(std::vector<TransformFields> local, StreamLocal(pose, mask, &results));
  std::vector<NurbsCurve> storage;
  BS_ASSIGN_OR_RETURN(std::vector<const NurbsCurve*> curves, Curves(muscles, &storage));
  BS_ASSIGN_OR_RETURN(PosedModel out, PoseWorld(WorldFromLocal(skeleton_, local), curves, baps));
  out.ik = std::move(results);
  return out;
}

Result<Pose> ModelPoser::SolveStreamPose(const Pose& pose, const std::vector<codec::BoneMask>& mask,
                                         std::vector<std::pair<int, IkResult>>* results) const {
  std::vector<std::pair<int, IkResult>> r;
  BS_ASSIGN_OR_RETURN(std::vector<TransformFields> local, StreamLocal(pose, mask, &r));
  Pose out = pose;
  out.resize(skeleton_.bones.size(), codec::BoneValues{});
  for (const auto& [end, res] : r) {
    size_t c = 0;
    while (c < ik_chains_.size() && ik_chains_[c].bones.back() != end) ++c;
    for (int b : ik_chains_[c].bones) {
      const size_t i = static_cast<size_t>(b);
      codec::BoneValues base = out[i];
      if (b == ik_chains_[c].bones.front()) base = codec::BoneValues{};  // the root's values were ignored
      out[i] = PoseValuesOf(skeleton_.bones[i], local[i], base);
    }
  }
  if (results) *results = std::move(r);
  return out;
}

Result<PosedModel> ModelPoser::PoseDeltas(const Pose& pose, const std::vector<codec::MuscleValues>& muscles,
                                          const std::array<int32_t, codec::kNumBaps>* baps) const {
  std::vector<NurbsCurve> storage;
  BS_ASSIGN_OR_RETURN(std::vector<const NurbsCurve*> curves, Curves(muscles, &storage));
  return PoseWorld(WorldTransforms(skeleton_, pose), curves, baps);
}

Result<PosedModel> ModelPoser::PoseFields(const SBSkinnedModel& animated,
                                          const std::vector<std::pair<int, glm::dvec3>>& targets) const {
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
  std::vector<TransformFields> local = LocalFromPose(s, RestPose(s));
  std::vector<std::pair<size_t, glm::dvec3>> chain_targets;
  for (const auto& [bone, position] : targets) {
    size_t c = 0;
    while (c < ik_chains_.size() && ik_chains_[c].bones.back() != bone) ++c;
    if (c == ik_chains_.size())
      return MakeError(ErrorCode::kInvalidArgument,
                       "PoseFields: bone " + std::to_string(bone) + " is not the end effector of an IK chain (ikChainPosition 2 below 3s and a 1)");
    chain_targets.push_back({c, position});
  }
  std::sort(chain_targets.begin(), chain_targets.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<std::pair<int, IkResult>> results;
  BS_RETURN_IF_ERROR(SolveChains(chain_targets, &local, &results));
  BS_ASSIGN_OR_RETURN(PosedModel out, PoseWorld(WorldFromLocal(s, local), curves, nullptr));
  out.ik = std::move(results);
  return out;
}

Result<PosedModel> ModelPoser::PoseWorld(const std::vector<glm::dmat4>& world, const std::vector<const NurbsCurve*>& curves,
                                         const std::array<int32_t, codec::kNumBaps>* baps) const {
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
  // (1b) body deformation tables for the BAP values
  if (baps) {
    for (const ResolvedTable& t : tables_) {
      const std::vector<glm::dvec3> d = t.table.Evaluate(*baps);
      for (size_t k = 0; k < d.size(); ++k) {
        if (d[k] == glm::dvec3(0.0)) continue;
        delta[static_cast<size_t>(t.skin_vertex[k])] += d[k];
        any = true;
      }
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
