// glTF 2.0 in and out (through tinygltf): a skinned glTF becomes an SBSkinnedModel plus its
// animations; an SBSkinnedModel (optionally with a Motion) becomes a skinned glTF / .glb; a
// posed skin becomes a static glTF. scene/README.md "glTF and .sbm" has the decisions.
//
// Import (ReadGltf / ParseGltf):
//  * The skin of the first node (node order) that has both a mesh and a skin is imported;
//    other skins and unskinned meshes are skipped with a warning.
//  * Bones: the skin's joints get boneIDs 0..N-1 in joint order; every non-joint ancestor of
//    a joint (e.g. an "Armature" node, an animated "Root") becomes an extra bone with boneID
//    N, N+1, ... in node order, so that a bone's world matrix is the node's global matrix.
//    `bones` is in depth-first (parents-first) order from the roots, node order among
//    siblings. Names come from the nodes ("node<i>" when unnamed). TRS -> translation,
//    rotation (SFRotation), scale; a node `matrix` is decomposed (a warning when it is not a
//    pure TRS). rotationOrder = 0 (XYZs, the SBBone default). endpoint = the translation of
//    the bone's first child bone (when non-zero).
//  * Inverse bind matrices -> SBBone::inverse_registration (identity when the skin has none,
//    as glTF says); non-joint bones have none (they carry no weights).
//  * JOINTS_n / WEIGHTS_n -> painted weights (skinCoordIndex / skinCoordWeight of each bone).
//    Entries of the same joint are summed, zero weights dropped, and each vertex's weights
//    are RENORMALISED to sum 1 (GltfImportOptions::normalize_weights, default on; glTF
//    requires the sum 1 but real exporters break it, and the SB rule is "normalized to 1").
//    With the option off the raw weights are kept (the model then fails SB validation when
//    a sum is off by more than its tolerance).
//  * Mesh primitives of that skin (triangles only) in document order (node, mesh primitive)
//    -> one SBSkinShape each; all their vertices are concatenated into skinCoord (and
//    skinNormal / skin_texcoord from NORMAL / TEXCOORD_0, dropped with a warning when some
//    primitive lacks them). The skinned mesh node's own transform is ignored (glTF rule), and
//    the SBSkinnedModel transform is the identity, so posing gives, for every vertex,
//    v' = sum_j w_j * Global_j * IBM_j * v exactly as glTF 2.0 specifies.
//  * Materials: baseColorFactor -> diffuseColor, emissiveFactor -> emissiveColor, the base
//    colour texture's image uri -> texture_url. Images are not decoded.
//  * Animations: every channel on a bone node (translation / rotation / scale) is kept as a
//    GltfTrack with its sampler's times and values; channels on other nodes (the mesh node)
//    and "weights" (morph) channels are dropped with a warning.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "bonestream/codec/status.hpp"
#include "bonestream/scene/sb_nodes.hpp"
#include "bonestream/scene/skeleton.hpp"

namespace bonestream::scene {

enum class GltfPath : uint8_t { kTranslation = 0, kRotation, kScale };
enum class GltfInterpolation : uint8_t { kLinear = 0, kStep, kCubicSpline };

// One animated property of one bone, as the glTF sampler holds it: key times (seconds,
// strictly increasing) and values, 3 (translation, scale) or 4 (rotation quaternion x y z w)
// components per element; CUBICSPLINE has 3 elements per key (in-tangent, value,
// out-tangent).
struct GltfTrack {
  int bone = 0;  // index into SBSkinnedModel::bones
  GltfPath path = GltfPath::kTranslation;
  GltfInterpolation interpolation = GltfInterpolation::kLinear;
  std::vector<double> times;
  std::vector<double> values;

  bool operator==(const GltfTrack&) const = default;
};

struct GltfAnimation {
  std::string name;
  std::vector<GltfTrack> tracks;

  // The last key time of any track (0 when there is none).
  double Duration() const;
  bool operator==(const GltfAnimation&) const = default;
};

struct GltfScene {
  SBSkinnedModel model;
  std::vector<GltfAnimation> animations;
  std::vector<std::string> warnings;  // "file.glb: ..." (non-fatal problems)
};

struct GltfImportOptions {
  bool normalize_weights = true;
};

// Reads a .gltf (JSON, buffers embedded or next to it) or .glb (told apart by the "glTF"
// magic, not the extension).
Result<GltfScene> ReadGltf(const std::string& path, const GltfImportOptions& options = {});
// `name` is used in messages; `base_dir` resolves external buffer uris ("" = none allowed).
Result<GltfScene> ParseGltf(const std::vector<uint8_t>& bytes, const std::string& name,
                            const std::string& base_dir, const GltfImportOptions& options = {});

// The value of one track at `time` (seconds): clamped to the first / last key outside the
// key range; LINEAR lerps (rotation: shortest-arc slerp), STEP holds the key at or before
// `time`, CUBICSPLINE is the glTF Hermite spline (rotation re-normalised). Returns 3 or 4
// components. Error when the track is malformed (sizes, time order).
Result<std::vector<double>> SampleGltfTrack(const GltfTrack& track, double time);

// The pose of `model` (values per bone, model.bones order, relative to the bones' rest
// fields as skeleton.hpp defines them) that `animation` gives at `time`: bones without a
// track keep their rest value; rotation deltas are Euler angles in each bone's
// rotationOrder with R = R_rest * R_euler.
Result<Pose> SampleGltfPose(const SBSkinnedModel& model, const GltfAnimation& animation, double time);

// Frames at t_k = k / fps for k = 0 .. floor(Duration() * fps + 1e-6) (at least one frame).
// Euler angles are continuous from frame to frame (the equivalent angle triple closest to
// the previous frame, unwrapped by multiples of 2 pi).
Result<Motion> SampleGltfMotion(const SBSkinnedModel& model, const GltfAnimation& animation, double fps);

// The components each bone's tracks animate (codec::BoneMask per model.bones entry).
std::vector<codec::BoneMask> GltfAnimatedMasks(const SBSkinnedModel& model, const GltfAnimation& animation);

// A glTF animation as a skeleton + motion the BBA encoder takes (bap_encode model.glb):
// skeleton = SkeletonOf(model) with Bone::animated set from the tracks, motion sampled at
// `fps` (SampleGltfMotion). Error when the file has no animation `animation_index`.
struct GltfClip {
  Skeleton skeleton;
  Motion motion;
  std::string name;                   // the animation's name
  double duration = 0.0;              // seconds (GltfAnimation::Duration)
  std::vector<std::string> warnings;
};
Result<GltfClip> LoadGltfClip(const std::string& path, int animation_index = 0, double fps = 30.0);

// ---- export -----------------------------------------------------------------------------

struct GltfExportOptions {
  bool binary = true;                 // .glb; false = .gltf with the buffer as a data uri
  std::string animation_name = "motion";
  // Animations to write as they are (tracks name bones by model.bones index; a track on a
  // bone that needs a `matrix` is dropped with a warning). Written after the `motion`.
  const std::vector<GltfAnimation>* animations = nullptr;
};

// A skinned glTF of `model`: one node per bone (TRS; a bone with a non-identity center or
// scaleOrientation gets a `matrix` and cannot be animated: warning), under a root node that
// carries the SBSkinnedModel transform; one mesh with a primitive per skin shape (POSITION,
// NORMAL, TEXCOORD_0, JOINTS_0 / WEIGHTS_0, more sets when a vertex has more than 4 weights);
// a skin whose joints are the bones in `bones` order with inverse bind matrices =
// inverse_registration or the inverse of the bone's rest world matrix. Vertices without a
// weight get the root node as their joint (identity inverse bind matrix), so that they
// follow the model transform as in SB. Painted weights are exported as they are in the model
// (normalized); plane-based weights and muscles are not representable (warning).
// With `motion` (frames in model.bones order), it becomes one LINEAR animation sampled at
// the motion's frame times.
Result<std::vector<uint8_t>> EncodeGltf(const SBSkinnedModel& model, const Motion* motion,
                                        const GltfExportOptions& options,
                                        std::vector<std::string>* warnings);
// Writes EncodeGltf atomically; binary when `path` ends in .glb.
Status WriteGltf(const std::string& path, const SBSkinnedModel& model, const Motion* motion,
                 std::vector<std::string>* warnings);

// A static (unskinned) glTF of a posed skin: the model's skin shapes with these positions
// (and normals when non-empty), one per skin coordinate, in world coordinates.
Result<std::vector<uint8_t>> EncodePosedGltf(const SBSkinnedModel& model,
                                             const std::vector<glm::dvec3>& positions,
                                             const std::vector<glm::dvec3>& normals, bool binary);
Status WritePosedGltf(const std::string& path, const SBSkinnedModel& model,
                      const std::vector<glm::dvec3>& positions,
                      const std::vector<glm::dvec3>& normals);

}  // namespace bonestream::scene
