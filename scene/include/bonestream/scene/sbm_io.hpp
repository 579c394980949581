// .sbm: the compact Skin&Bones model file. Every SB node field plus the skin, the node section
// deflated with zlib, the skin mesh through Draco (or raw for the lossless option), and
// optionally the model's glTF animations. The byte layout is in scene/README.md "glTF and .sbm".
//
// Default (Draco) mode: positions, normals and texture coordinates are quantized by Draco
// (SbmOptions bits) on one bounding box for the whole skin, so that a vertex decodes to the
// same value in every shape; per component the error is at most range / (2^bits - 1) / 2
// (range = the largest side of the box), plus float rounding; normals come back unit length.
// Each shape is its own Draco (edgebreaker) mesh, so its triangle set is kept but Draco may
// reorder the triangles of a shape and rotate their corners (never flip them). Vertex order and
// count are kept exactly (a Draco generic attribute carries each point's skinCoord index), so
// painted weights, muscles and everything else in the node section stay valid. Painted weights
// in [0, 1] are stored as 16-bit fractions (error <= 0.5 / 65535; ComputeSkinWeights
// renormalizes), their vertex indices as varint deltas; every other field is exact. Shapes that
// Draco would change (degenerate triangles) fall back to Draco's sequential coder, then to raw
// indices; vertices no triangle uses are stored raw.
//
// Lossless mode: no Draco, every array raw (IEEE doubles) in the deflated node section:
// DecodeSbm(EncodeSbm(m)) == m exactly.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "bonestream/codec/status.hpp"
#include "bonestream/scene/gltf_io.hpp"
#include "bonestream/scene/sb_nodes.hpp"

namespace bonestream::scene {

inline constexpr uint16_t kSbmVersion = 1;

struct SbmOptions {
  bool lossless = false;   // raw arrays, exact round trip (no Draco)
  int position_bits = 14;  // Draco quantization bits, 1..30
  int normal_bits = 10;
  int texcoord_bits = 12;
  int level = 7;           // 0 (fastest) .. 10 (smallest): Draco speed = 10 - level; zlib level min(level, 9)
  // Optional animations to carry along (sb_convert glb -> sbm keeps them; tracks name bones
  // by their index in model.bones).
  const std::vector<GltfAnimation>* animations = nullptr;
};

// Validates the structural fields it relies on (index ranges, array sizes, finite Draco input)
// and encodes.
Result<std::vector<uint8_t>> EncodeSbm(const SBSkinnedModel& model, const SbmOptions& options = {});
// Decodes; `animations` (optional) receives the animations the file carries. Errors name the
// section and byte offset; a truncated, corrupt or oversized file is an error, never a crash.
Result<SBSkinnedModel> DecodeSbm(const std::vector<uint8_t>& bytes, std::vector<GltfAnimation>* animations = nullptr);
Result<SBSkinnedModel> DecodeSbm(const uint8_t* data, size_t size, std::vector<GltfAnimation>* animations = nullptr);

Result<SBSkinnedModel> ReadSbm(const std::string& path, std::vector<GltfAnimation>* animations = nullptr);
Status WriteSbm(const std::string& path, const SBSkinnedModel& model, const SbmOptions& options = {});

}  // namespace bonestream::scene
