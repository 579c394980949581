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
#pragma once

#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "bonestream/codec/bba_values.hpp"
#include "bonestream/codec/status.hpp"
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
  Result<PosedModel> PoseDeltas(const Pose& pose, const std::vector<codec::MuscleValues>& muscles = {}) const;

  // The skin as `animated` says: the same bones and muscles as the model (same count, same
  // order), with other field values (e.g. bone rotations, muscle curves). World_j(animated)
  // comes from animated's SBBone fields, the curves from animated's muscles.
  Result<PosedModel> PoseFields(const SBSkinnedModel& animated) const;

  const SBSkinnedModel& model() const { return model_; }
  const Skeleton& skeleton() const { return skeleton_; }
  const SkinWeights& weights() const { return weights_; }
  const SkinBinding& binding() const { return binding_; }
  const std::vector<MuscleBinding>& muscle_bindings() const { return muscle_bindings_; }

 private:
  Result<PosedModel> PoseWorld(const std::vector<glm::dmat4>& world, const std::vector<const NurbsCurve*>& curves) const;

  SBSkinnedModel model_;
  PoseOptions options_;
  Skeleton skeleton_;
  SkinWeights weights_;
  SkinBinding binding_;
  std::vector<glm::dmat4> inverse_registration_;
  std::vector<glm::dmat4> rest_world_;
  std::vector<MuscleBinding> muscle_bindings_;
};

}  // namespace bonestream::scene
