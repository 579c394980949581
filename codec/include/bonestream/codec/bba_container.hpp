// The .bba file: magic + version, then chunks (tag, length, payload, CRC-32): the stream
// header, the model (a skeleton or an .sbm model), the access units with their frame
// numbers, and an index of the intra frames for seeking. SPEC.md §2.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "bonestream/codec/bba_stream.hpp"
#include "bonestream/codec/status.hpp"

namespace bonestream::codec {

inline constexpr uint8_t kBbaFileVersion = 1;

enum class BbaModelType : uint8_t {
  kNone = 0,      // the model travels elsewhere
  kSkeleton = 1,  // bonestream skeleton record (scene/skeleton_chunk.hpp)
  kSbm = 2,       // a complete .sbm Skin&Bones model (scene/sbm_io.hpp)
};

struct BbaModelChunk {
  BbaModelType type = BbaModelType::kNone;
  std::vector<uint8_t> bytes;
};

struct BbaIndexEntry {
  uint32_t frame_number = 0;
  uint32_t unit = 0;  // index into BbaFile::units
};

struct BbaFile {
  BbaHeader header;
  BbaModelChunk model;
  std::vector<BbaAccessUnit> units;

  // The intra units in order (what the INDX chunk holds).
  std::vector<BbaIndexEntry> IntraIndex() const;
  // The unit to start decoding at to reach `frame_number`: the last intra unit at or before
  // it (0 when there is none).
  uint32_t SeekUnit(uint32_t frame_number) const;
};

std::vector<uint8_t> SerializeBbaFile(const BbaFile& file);
// `name` prefixes messages ("walk.bba: chunk UNIT at byte 120: ...").
Result<BbaFile> ParseBbaFile(const uint8_t* data, size_t size, const std::string& name);
Result<BbaFile> ReadBbaFile(const std::string& path);
Status WriteBbaFile(const std::string& path, const BbaFile& file);

// Decodes units [first_unit, end) with a fresh decoder; every output frame in order.
Result<std::vector<BbaDecodedFrame>> DecodeBbaUnits(const BbaFile& file, size_t first_unit = 0);

}  // namespace bonestream::codec
