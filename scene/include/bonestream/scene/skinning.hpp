// Skinning kernels: linear blend skinning (the default) and dual-quaternion skinning, with
// normals, over a structure-of-arrays layout with 4 influences per vertex. DESIGN.md §3.
//
// K_j = World_j(animated) * World_j(rest)^-1 (or the bone's explicit inverse registration) is
// the skinning matrix of bone j, in the model frame. LBS: v' = sum_k w_k K_k v, normals by the
// inverse transpose of the blended 3x3 (computed as its cofactor matrix, renormalized).
// DQS: the rigid part of each K_j as a unit dual quaternion, blended (each flipped to the
// hemisphere of the vertex's first influence), normalized; normals rotated by the blended
// rotation. DQS ignores any scale/shear in K_j (it is a rigid method).
//
// The hot loop works in float: positions and normals as separate x/y/z arrays, the influences
// as four index arrays and four weight arrays, the bone palette as 12 floats (3x4 row-major)
// per bone for LBS and 8 floats (real w x y z, dual w x y z) for DQS.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "bonestream/codec/status.hpp"
#include "bonestream/scene/plane_weights.hpp"

namespace bonestream::scene {

enum class SkinningMethod { kLinear, kDualQuaternion };

inline constexpr int kMaxInfluences = 4;

struct SkinBinding {
  size_t vertex_count = 0;
  size_t bone_count = 0;  // palette entries = bone_count + 1: the last one is the identity
                          // (a vertex without influence follows the model frame)
  std::vector<float> x, y, z;     // rest positions
  std::vector<float> nx, ny, nz;  // rest normals (empty when the skin has none)
  std::array<std::vector<uint16_t>, kMaxInfluences> bone;  // bone[k][v]: palette index
  std::array<std::vector<float>, kMaxInfluences> weight;   // weight[k][v]; sum over k = 1
};

// Packs positions, normals (empty or one per position) and weights (one list per position,
// bone indices < bone_count) into a SkinBinding. A vertex with more than 4 influences keeps
// its 4 largest (ties: lower bone index), renormalized. Errors on mismatched sizes, a bone
// index out of range, or more than 65534 bones.
Result<SkinBinding> BindSkin(const std::vector<glm::dvec3>& positions, const std::vector<glm::dvec3>& normals,
                             const SkinWeights& weights, size_t bone_count);

// Palettes from the skinning matrices K (one per bone); the identity is appended.
std::vector<float> MakeLbsPalette(const std::vector<glm::dmat4>& K);
std::vector<float> MakeDqsPalette(const std::vector<glm::dmat4>& K);

struct SkinOutput {
  std::vector<float> x, y, z;
  std::vector<float> nx, ny, nz;  // filled when the binding has normals
};

// The kernels. `palette` has (bone_count + 1) entries of 12 (LBS) or 8 (DQS) floats. `out`
// is resized to the vertex count.
void SkinLbs(const SkinBinding& b, const float* palette, SkinOutput& out);
void SkinDqs(const SkinBinding& b, const float* palette, SkinOutput& out);

// Convenience: skins with K (one matrix per bone) by `method`, results in double.
void SkinVertices(const SkinBinding& b, const std::vector<glm::dmat4>& K, SkinningMethod method,
                  std::vector<glm::dvec3>* positions, std::vector<glm::dvec3>* normals);

}  // namespace bonestream::scene
