// The registration (bind pose) of an SB skeleton: the pose in which skinCoord is given
// (DESIGN.md §3). MPEG-4 carries it in the SBBone rest fields alone; glTF carries it in the
// inverse bind matrices, apart from the node rest pose. These functions move a model's bind
// pose into its rest fields and re-express stream values given against one registration
// against another, so that both describe the same animated skeleton.
#pragma once

#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "bonestream/codec/bba_values.hpp"
#include "bonestream/codec/status.hpp"
#include "bonestream/scene/sb_nodes.hpp"
#include "bonestream/scene/skeleton.hpp"
#include "bonestream/scene/transform.hpp"

namespace bonestream::scene {

// VRML Transform fields (center 0) with ComposeTransform(result) == m to rounding:
// translation = the last column; the 3x3 part L = R * SO * S * SO^T from its polar
// decomposition L = Q * P (R = Q) and the eigenvectors (SO) and eigenvalues (S) of P. A
// negative determinant gives a negative scale. Errors (kCorrupt): a singular or non-finite
// matrix, or one whose last row is not 0 0 0 1 (within 1e-9: rounding of affine products).
Result<TransformFields> DecomposeTransform(const glm::dmat4& m);

struct BindPoseResult {
  SBSkinnedModel model;               // rest fields = the bind pose, no inverse_registration
  std::vector<std::string> warnings;
  int rewritten_bones = 0;            // bones whose rest fields changed
  // The largest |World_rest * inverse_registration - I| entry (the translation column divided
  // by the skin's size): how far the rest pose is from the bind pose (0 = identical, ~1e-7 =
  // float rounding of glTF matrices).
  double rest_to_bind = 0.0;
};

// The same model with its registration in the SB rest fields: every bone with an
// inverse_registration I gets rest fields whose world matrix is I^-1; a bone without one keeps
// its rest world matrix. Bones whose inverse registration already is the inverse of their rest
// world (to rounding: 1e-12 in the 3x3 part, 1e-12 of the skin's size in the translation), and
// whose parents are kept, keep their fields exactly; the others get the exact decomposition
// (glTF's float matrices are rarely the exact inverse of the node pose, so most glTF bones do). The skin is unchanged (it is given in the bind
// pose). A bind matrix that cannot be decomposed keeps the rest fields, with a warning.
BindPoseResult BindPoseModel(const SBSkinnedModel& model);

// True when the two bones have the same registration (rest fields and rotation order).
bool SameRegistration(const Bone& a, const Bone& b);
// The values that give bone `to` the local transform fields that `values` give bone `from`
// (AnimatedFields(to, result) == AnimatedFields(from, values) to rounding): a stream's values
// are relative to the registration of the skeleton it was made for.
codec::BoneValues RebaseBoneValues(const Bone& from, const codec::BoneValues& values, const Bone& to);

}  // namespace bonestream::scene
