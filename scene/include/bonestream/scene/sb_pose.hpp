// Posing an SBSkinnedModel: skeleton (scene::WorldTransforms), skin (LBS or DQS with normals),
// muscles, segment and bone rigid shapes, site frames. DESIGN.md §3.
//
// Order of operations for the skin: (1) every muscle displaces its bound rest vertices by
// weight * (C'(u) - C(u)), expressed in the model frame through the rest registration of the
// muscle's parent bone; (2) skinning with K_j = World_j(animated) * World_j(rest)^-1 (or the
// bone's explicit inverse registration); (3) the SBSkinnedModel transform (when
// PoseOptions::apply_model_transform). A vertex without weights keeps its (muscle-displaced)
// rest position, then follows the model transform. Normals are skinned, not re-derived from
// muscle displacement.
// Rigid geometry (SBBone Shape children, SBSegment shapes) follows its bone: Model * World_j.
// Sites: Model * World_parent * SiteLocal (a site in a segment is in the segment's bone).
//
// IK (conformance/SPEC.md §6.8, ik_job.hpp): PoseStream and PoseFields with targets solve the
// model's IK chains (FindIkChains) before skinning; PoseDeltas is plain forward kinematics.
// Body deformation tables (body_def_table.hpp, the FBA path): given BAP values, the tables set
// with SetBodyDefTables displace the rest skin (added to the muscle displacement, step 1)
// before skinning. A table names the skin it deforms by bodySceneGraphNodeName: an SBSkinShape
// name (its vertexIds number the skinCoord points that shape uses, in increasing skinCoord
// order: vertex k = the k-th smallest index in its triangles), or the SBSkinnedModel's name
// (vertexIds are skinCoord indices).
#pragma once

#include <string>
#include <vector>

#include <glm/glm.hpp>

#include <array>

#include "bonestream/codec/bap_frame.hpp"
#include "bonestream/codec/bba_values.hpp"
#include "bonestream/codec/status.hpp"
#include "bonestream/scene/body_def_table.hpp"
#include "bonestream/scene/ik_job.hpp"
#include "bonestream/scene/joint_limits.hpp"
#include "bonestream/scene/muscle.hpp"
#include "bonestream/scene/plane_weights.hpp"
#include "bonestream/scene/sb_nodes.hpp"
#include "bonestream/scene/sb_validate.hpp"
#include "bonestream/scene/skeleton.hpp"
#include "bonestream/scene/skinning.hpp"

namespace bonestream::scene {

struct PoseOptions {
  SkinningMethod method = SkinningMethod::kLinear;
  bool apply_model_transform = true;  // multiply everything by the SBSkinnedModel transform
  // The validation ModelPoser::Create runs. Posing normalizes weights anyway, so the painted
  // weight sums are checked loosely (8-bit glTF weights can be off by a few 1/255).
  ValidateOptions validation{.weight_sum_tolerance = 0.02};
};

struct PosedRigidShape {
  int bone = -1;     // the bone it follows (-1: model frame)
  int segment = -1;  // the segment that holds it, -1 for a Shape child of a bone
  int shape = 0;     // index in SBSegment::shapes / SBBone::shapes
  std::vector<glm::dvec3> positions;
  std::vector<glm::dvec3> normals;
};

struct PosedModel {
  std::vector<glm::dvec3> positions;  // one per skinCoord point
  std::vector<glm::dvec3> normals;    // one per skinNormal vector (empty without normals)
  std::vector<glm::dmat4> bone_world;  // per bone: Model * World_j(animated)
  std::vector<glm::dmat4> skinning;    // per bone: K_j (model frame)
  std::vector<glm::dmat4> site_world;  // per site
  std::vector<PosedRigidShape> rigid;  // bone shapes (bone order), then segment shapes
  std::vector<std::string> site_names;
  // One per IK chain that was solved (its end effector's bone index and the solver's result).
  std::vector<std::pair<int, IkResult>> ik;

  // The world frame of the first site with this name; error when there is none.
  Result<glm::dmat4> SiteWorld(const std::string& name) const;
};

// Precomputes weights, the skin binding and the muscle bindings of a model once, then poses
// it many times.
class ModelPoser {
 public:
  // Validates the model first (sb_validate.hpp, with options.validation).
  static Result<ModelPoser> Create(const SBSkinnedModel& model, const PoseOptions& options = {});

  // A BBA-style pose: `pose[i]` = the 16 deltas of bones[i] (missing entries = rest);
  // `muscles[i]` = the deltas of muscles[i] (missing entries = rest).
  // Forward kinematics only (IK chains are posed as their values say). `baps` (index = BAP
  // number - 1): the BAP values for the body deformation tables (nullptr: none applied).
  Result<PosedModel> PoseDeltas(const Pose& pose, const std::vector<codec::MuscleValues>& muscles = {},
                                const std::array<int32_t, codec::kNumBaps>* baps = nullptr) const;

  // A frame of a BBA stream with the IK semantics of SPEC.md §6.8: `mask[i]` = the components
  // the stream carries for bones[i] (missing entries: none). A chain whose end effector's mask
  // carries a translation component is solved: the end's translation values are its target
  // position in the skeleton's world frame (components the mask lacks are taken from the end's
  // position before solving), the root's stream values are ignored (rest registration, then
  // IK orientation), middle bones start from (and keep, where the target allows) the stream's
  // orientation. Other chains, and every bone outside a chain, follow their values.
  Result<PosedModel> PoseStream(const Pose& pose, const std::vector<codec::BoneMask>& mask,
                                const std::vector<codec::MuscleValues>& muscles = {},
                                const std::array<int32_t, codec::kNumBaps>* baps = nullptr) const;

  // The skin as `animated` says: the same bones and muscles as the model (same count, same
  // order), with other field values (e.g. bone rotations, muscle curves). World_j(animated)
  // comes from animated's SBBone fields, the curves from animated's muscles.
  // The values PoseStream poses with, as forward-kinematics values: `pose` with the solved
  // chains' bones rewritten (rotation and translation deltas; an end's translation is then
  // its local delta, no longer the target). WorldTransforms(skeleton(), result) = the bones of
  // PoseStream. For exporting a stream with IK as plain FK animation (sb_pose --stream -o .glb).
  Result<Pose> SolveStreamPose(const Pose& pose, const std::vector<codec::BoneMask>& mask,
                               std::vector<std::pair<int, IkResult>>* results = nullptr) const;

  // `targets`: (end effector bone index, world position in the skeleton frame) pairs; each
  // one's chain is solved from animated's fields (the root keeps its translation).
  Result<PosedModel> PoseFields(const SBSkinnedModel& animated,
                                const std::vector<std::pair<int, glm::dvec3>>& targets = {}) const;

  // Body deformation tables applied by PoseDeltas / PoseStream when BAP values are given.
  // Validates each table and resolves its bodySceneGraphNodeName and vertexIds (see above).
  Status SetBodyDefTables(const std::vector<BodyDefTable>& tables);
  // Extra joint models (per skeleton bone) the IK solver honours on top of the SBBone limits.
  Status SetJointModels(JointModels models);
  const std::vector<IkChain>& ik_chains() const { return ik_chains_; }
  // Malformed chains left to forward kinematics (FindIkChains' messages).
  const std::vector<std::string>& ik_warnings() const { return ik_warnings_; }

  const SBSkinnedModel& model() const { return model_; }
  const Skeleton& skeleton() const { return skeleton_; }
  const SkinWeights& weights() const { return weights_; }
  const SkinBinding& binding() const { return binding_; }
  const std::vector<MuscleBinding>& muscle_bindings() const { return muscle_bindings_; }

 private:
  Result<PosedModel> PoseWorld(const std::vector<glm::dmat4>& world, const std::vector<const NurbsCurve*>& curves,
                               const std::array<int32_t, codec::kNumBaps>* baps) const;
  Result<std::vector<const NurbsCurve*>> Curves(const std::vector<codec::MuscleValues>& muscles,
                                                std::vector<NurbsCurve>* storage) const;
  // The local pose of a stream frame with its driven chains solved.
  Result<std::vector<TransformFields>> StreamLocal(const Pose& pose, const std::vector<codec::BoneMask>& mask,
                                                   std::vector<std::pair<int, IkResult>>* results) const;
  // Solves the chains that have a target (index into ik_chains_ -> position) in `local`.
  Status SolveChains(const std::vector<std::pair<size_t, glm::dvec3>>& targets, std::vector<TransformFields>* local,
                     std::vector<std::pair<int, IkResult>>* results) const;

  struct ResolvedTable {
    BodyDefTable table;
    std::vector<int> skin_vertex;  // skinCoord index of every vertexIds entry
  };

  SBSkinnedModel model_;
  PoseOptions options_;
  Skeleton skeleton_;
  SkinWeights weights_;
  SkinBinding binding_;
  std::vector<glm::dmat4> inverse_registration_;
  std::vector<glm::dmat4> rest_world_;
  std::vector<MuscleBinding> muscle_bindings_;
  std::vector<IkChain> ik_chains_;
  std::vector<std::string> ik_warnings_;
  JointModels joint_models_;
  std::vector<ResolvedTable> tables_;
};

}  // namespace bonestream::scene
