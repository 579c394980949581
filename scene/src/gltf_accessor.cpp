#include "gltf_accessor.hpp"

#include <algorithm>
#include <cstring>
#include <limits>

namespace bonestream::scene::gltf_internal {
namespace {

// The largest accessor this reader accepts (elements * components): 2^28 doubles = 2 GiB.
constexpr size_t kMaxAccessorValues = size_t{1} << 28;

double ReadComponent(const unsigned char* p, int component_type, bool normalized) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      int8_t v;
      std::memcpy(&v, p, 1);
      return normalized ? std::max(v / 127.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: {
      uint8_t v;
      std::memcpy(&v, p, 1);
      return normalized ? v / 255.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      int16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? std::max(v / 32767.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      uint16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? v / 65535.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_INT: {
      int32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case TINYGLTF_COMPONENT_TYPE_DOUBLE: {
      double v;
      std::memcpy(&v, p, 8);
      return v;
    }
    default:
      return 0.0;
  }
}

bool IsFloatType(int component_type) {
  return component_type == TINYGLTF_COMPONENT_TYPE_FLOAT || component_type == TINYGLTF_COMPONENT_TYPE_DOUBLE;
}

// The bytes [offset, offset + size) of bufferView `view_index`, checked against the view and
// its buffer.
Result<const unsigned char*> ViewBytes(const tinygltf::Model& model, int view_index, size_t offset,
                                       size_t size, const std::string& what) {
  if (view_index < 0 || static_cast<size_t>(view_index) >= model.bufferViews.size()) {
    return MakeError(ErrorCode::kCorrupt, what + ": bufferView " + std::to_string(view_index) +
                                              " does not exist (" + std::to_string(model.bufferViews.size()) +
                                              " bufferViews)");
  }
  const tinygltf::BufferView& view = model.bufferViews[static_cast<size_t>(view_index)];
  if (view.buffer < 0 || static_cast<size_t>(view.buffer) >= model.buffers.size()) {
    return MakeError(ErrorCode::kCorrupt, what + ": bufferView " + std::to_string(view_index) +
                                              " names buffer " + std::to_string(view.buffer) +
                                              " which does not exist");
  }
  const std::vector<unsigned char>& data = model.buffers[static_cast<size_t>(view.buffer)].data;
  if (view.byteOffset > data.size() || view.byteLength > data.size() - view.byteOffset) {
    return MakeError(ErrorCode::kTruncated, what + ": bufferView " + std::to_string(view_index) + " (offset " +
                                                std::to_string(view.byteOffset) + ", length " +
                                                std::to_string(view.byteLength) + ") runs past its buffer of " +
                                                std::to_string(data.size()) + " bytes");
  }
  if (offset > view.byteLength || size > view.byteLength - offset) {
    return MakeError(ErrorCode::kTruncated, what + ": needs bytes " + std::to_string(offset) + ".." +
                                                std::to_string(offset + size) + " of bufferView " +
                                                std::to_string(view_index) + " which has " +
                                                std::to_string(view.byteLength));
  }
  return data.data() + view.byteOffset + offset;
}

}  // namespace

Result<AccessorData> ReadAccessor(const tinygltf::Model& model, int index, const std::string& what,
                                  bool force_normalized) {
  if (index < 0 || static_cast<size_t>(index) >= model.accessors.size()) {
    return MakeError(ErrorCode::kCorrupt, what + ": accessor " + std::to_string(index) + " does not exist (" +
                                              std::to_string(model.accessors.size()) + " accessors)");
  }
  const tinygltf::Accessor& acc = model.accessors[static_cast<size_t>(index)];
  const std::string where = what + " (accessor " + std::to_string(index) + ")";
  const int comps = tinygltf::GetNumComponentsInType(static_cast<uint32_t>(acc.type));
  const int comp_size = tinygltf::GetComponentSizeInBytes(static_cast<uint32_t>(acc.componentType));
  if (comps <= 0 || comp_size <= 0) {
    return MakeError(ErrorCode::kCorrupt, where + ": unknown type " + std::to_string(acc.type) +
                                              " / componentType " + std::to_string(acc.componentType));
  }
  if (acc.count > kMaxAccessorValues / static_cast<size_t>(comps)) {
    return MakeError(ErrorCode::kLimit, where + ": count " + std::to_string(acc.count) + " is too large");
  }
  const bool normalized = !IsFloatType(acc.componentType) && (acc.normalized || force_normalized);
  AccessorData out;
  out.components = comps;
  out.count = acc.count;
  out.values.assign(acc.count * static_cast<size_t>(comps), 0.0);
  const size_t elem_size = static_cast<size_t>(comps) * static_cast<size_t>(comp_size);

  if (acc.bufferView >= 0 && acc.count > 0) {
    if (static_cast<size_t>(acc.bufferView) >= model.bufferViews.size()) {
      return MakeError(ErrorCode::kCorrupt, where + ": bufferView " + std::to_string(acc.bufferView) +
                                                " does not exist");
    }
    const tinygltf::BufferView& view = model.bufferViews[static_cast<size_t>(acc.bufferView)];
    const size_t stride = view.byteStride != 0 ? view.byteStride : elem_size;
    if (stride < elem_size) {
      return MakeError(ErrorCode::kCorrupt, where + ": byteStride " + std::to_string(stride) +
                                                " is smaller than an element (" + std::to_string(elem_size) +
                                                " bytes)");
    }
    if (acc.count - 1 > (std::numeric_limits<size_t>::max() - elem_size - acc.byteOffset) / stride) {
      return MakeError(ErrorCode::kLimit, where + ": byte range overflows");
    }
    const size_t span = stride * (acc.count - 1) + elem_size;
    BS_ASSIGN_OR_RETURN(const unsigned char* base, ViewBytes(model, acc.bufferView, acc.byteOffset, span, where));
    for (size_t i = 0; i < acc.count; ++i) {
      const unsigned char* e = base + i * stride;
      for (int c = 0; c < comps; ++c) {
        out.values[i * static_cast<size_t>(comps) + static_cast<size_t>(c)] =
            ReadComponent(e + static_cast<size_t>(c) * static_cast<size_t>(comp_size), acc.componentType, normalized);
      }
    }
  }

  if (acc.sparse.isSparse && acc.sparse.count > 0) {
    const size_t n = static_cast<size_t>(acc.sparse.count);
    if (n > acc.count) {
      return MakeError(ErrorCode::kCorrupt, where + ": sparse count " + std::to_string(n) + " exceeds count " +
                                                std::to_string(acc.count));
    }
    const int idx_type = acc.sparse.indices.componentType;
    if (idx_type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && idx_type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
        idx_type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT) {
      return MakeError(ErrorCode::kCorrupt, where + ": sparse indices componentType " + std::to_string(idx_type) +
                                                " is not an unsigned integer type");
    }
    const size_t idx_size = static_cast<size_t>(tinygltf::GetComponentSizeInBytes(static_cast<uint32_t>(idx_type)));
    if (acc.sparse.indices.byteOffset < 0 || acc.sparse.values.byteOffset < 0) {
      return MakeError(ErrorCode::kCorrupt, where + ": negative sparse byteOffset");
    }
    BS_ASSIGN_OR_RETURN(const unsigned char* idx,
                        ViewBytes(model, acc.sparse.indices.bufferView,
                                  static_cast<size_t>(acc.sparse.indices.byteOffset), n * idx_size, where + " sparse indices"));
    BS_ASSIGN_OR_RETURN(const unsigned char* val,
                        ViewBytes(model, acc.sparse.values.bufferView,
                                  static_cast<size_t>(acc.sparse.values.byteOffset), n * elem_size, where + " sparse values"));
    for (size_t k = 0; k < n; ++k) {
      const double di = ReadComponent(idx + k * idx_size, idx_type, false);
      const size_t i = static_cast<size_t>(di);
      if (i >= acc.count) {
        return MakeError(ErrorCode::kCorrupt, where + ": sparse index " + std::to_string(i) + " >= count " +
                                                  std::to_string(acc.count));
      }
      for (int c = 0; c < comps; ++c) {
        out.values[i * static_cast<size_t>(comps) + static_cast<size_t>(c)] =
            ReadComponent(val + k * elem_size + static_cast<size_t>(c) * static_cast<size_t>(comp_size),
                          acc.componentType, normalized);
      }
    }
  }
  return out;
}

BufferBuilder::BufferBuilder(tinygltf::Model* model) : model_(model) {}

int BufferBuilder::AddView(const void* data, size_t bytes, int target) {
  if (model_->buffers.empty()) model_->buffers.emplace_back();
  std::vector<unsigned char>& buf = model_->buffers[0].data;
  while (buf.size() % 4 != 0) buf.push_back(0);
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = buf.size();
  view.byteLength = bytes;
  view.target = target;
  const auto* p = static_cast<const unsigned char*>(data);
  buf.insert(buf.end(), p, p + bytes);
  model_->bufferViews.push_back(view);
  return static_cast<int>(model_->bufferViews.size()) - 1;
}

int BufferBuilder::AddFloats(const std::vector<float>& values, int type, int target, bool with_min_max) {
  const int comps = tinygltf::GetNumComponentsInType(static_cast<uint32_t>(type));
  tinygltf::Accessor acc;
  acc.bufferView = AddView(values.data(), values.size() * sizeof(float), target);
  acc.byteOffset = 0;
  acc.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  acc.type = type;
  acc.count = values.size() / static_cast<size_t>(comps);
  if (with_min_max && acc.count > 0) {
    acc.minValues.assign(static_cast<size_t>(comps), std::numeric_limits<double>::infinity());
    acc.maxValues.assign(static_cast<size_t>(comps), -std::numeric_limits<double>::infinity());
    for (size_t i = 0; i < values.size(); ++i) {
      const size_t c = i % static_cast<size_t>(comps);
      acc.minValues[c] = std::min(acc.minValues[c], static_cast<double>(values[i]));
      acc.maxValues[c] = std::max(acc.maxValues[c], static_cast<double>(values[i]));
    }
  }
  model_->accessors.push_back(acc);
  return static_cast<int>(model_->accessors.size()) - 1;
}

int BufferBuilder::AddUint16(const std::vector<uint16_t>& values, int type, int target) {
  const int comps = tinygltf::GetNumComponentsInType(static_cast<uint32_t>(type));
  tinygltf::Accessor acc;
  acc.bufferView = AddView(values.data(), values.size() * sizeof(uint16_t), target);
  acc.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
  acc.type = type;
  acc.count = values.size() / static_cast<size_t>(comps);
  model_->accessors.push_back(acc);
  return static_cast<int>(model_->accessors.size()) - 1;
}

int BufferBuilder::AddUint32(const std::vector<uint32_t>& values, int type, int target) {
  const int comps = tinygltf::GetNumComponentsInType(static_cast<uint32_t>(type));
  tinygltf::Accessor acc;
  acc.bufferView = AddView(values.data(), values.size() * sizeof(uint32_t), target);
  acc.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
  acc.type = type;
  acc.count = values.size() / static_cast<size_t>(comps);
  model_->accessors.push_back(acc);
  return static_cast<int>(model_->accessors.size()) - 1;
}

}  // namespace bonestream::scene::gltf_internal
