// Internal to scene/: reading glTF accessors with every bound checked, and building the
// buffer / bufferViews / accessors of a glTF being written. Not a public header (it exposes
// tinygltf, a private dependency of bonestream_scene).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <tiny_gltf.h>

#include "bonestream/codec/status.hpp"

namespace bonestream::scene::gltf_internal {

struct AccessorData {
  int components = 0;         // per element (VEC3 = 3, MAT4 = 16, ...)
  size_t count = 0;           // elements
  std::vector<double> values;  // count * components, normalized integers mapped to [0,1]/[-1,1]
};

// Reads accessor `index`. Integer components are converted to double; they are mapped to
// [0,1] / [-1,1] when the accessor is `normalized` or `force_normalized` (WEIGHTS_n, animated
// rotations: glTF requires normalized integers there). Sparse accessors are applied.
// `what` names the use in messages ("mesh 0 primitive 1 POSITION").
Result<AccessorData> ReadAccessor(const tinygltf::Model& model, int index, const std::string& what,
                                  bool force_normalized = false);

// Appends typed arrays to buffer 0 of `model` (created on first use) and makes a bufferView
// (4-byte aligned) + accessor for each. Returns the accessor index.
class BufferBuilder {
 public:
  explicit BufferBuilder(tinygltf::Model* model);
  // `type` is TINYGLTF_TYPE_*, `target` 0 / TINYGLTF_TARGET_ARRAY_BUFFER / ..._ELEMENT_...
  // `with_min_max` records per-component min / max (POSITION and animation inputs need them).
  int AddFloats(const std::vector<float>& values, int type, int target, bool with_min_max);
  int AddUint16(const std::vector<uint16_t>& values, int type, int target);
  int AddUint32(const std::vector<uint32_t>& values, int type, int target);

 private:
  int AddView(const void* data, size_t bytes, int target);
  tinygltf::Model* model_;
};

}  // namespace bonestream::scene::gltf_internal
