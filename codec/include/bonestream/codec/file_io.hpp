// Whole-file reads and atomic writes (temporary file + rename), so that no tool ever leaves
// a partial output file behind.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "bonestream/codec/status.hpp"

namespace bonestream {

Result<std::vector<uint8_t>> ReadFileBytes(const std::string& path);
Result<std::string> ReadFileText(const std::string& path);
// Writes to "<path>.tmp.<pid>" in the same folder, then renames over `path`. On failure the
// temporary file is removed and `path` is left as it was.
Status WriteFileAtomic(const std::string& path, const void* data, size_t size);
inline Status WriteFileAtomic(const std::string& path, const std::string& text) {
  return WriteFileAtomic(path, text.data(), text.size());
}
inline Status WriteFileAtomic(const std::string& path, const std::vector<uint8_t>& bytes) {
  return WriteFileAtomic(path, bytes.data(), bytes.size());
}

}  // namespace bonestream
