// Internal: the byte-level pieces of .bba version-2 records (SPEC.md §2.2), shared by the
// muxer, the demuxer and the version-1 reader.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "bonestream/codec/bba_container.hpp"
#include "bonestream/codec/status.hpp"

namespace bonestream::codec::records {

void PutU32(std::vector<uint8_t>& out, uint32_t v);
void PutU64(std::vector<uint8_t>& out, uint64_t v);
uint32_t GetU32(const uint8_t* p);
uint64_t GetU64(const uint8_t* p);
// LEB128: 7 bits a byte, low group first, high bit = more.
void PutVarint(std::vector<uint8_t>& out, uint64_t v);
// Reads a varint of at most `max_bytes` from p[0..n): the bytes used, 0 when n ends first,
// -1 when it is longer than max_bytes.
int GetVarint(const uint8_t* p, size_t n, int max_bytes, uint64_t* value);

// byte 1 of a record
inline uint8_t UnitKindByte(bool intra, uint8_t continuity, uint8_t frame_code) {
  return static_cast<uint8_t>(((intra ? 1u : 0u) << 6) | ((continuity & 15u) << 2) | (frame_code & 3u));
}
inline uint8_t ControlKindByte(BbaControlType type) { return static_cast<uint8_t>((2u << 6) | static_cast<uint8_t>(type)); }

// A complete record: sync, `kind`, the frame varint when `frame_field` (units), the payload
// length, the payload, CRC-16 over everything before it.
std::vector<uint8_t> MakeRecord(uint8_t kind, bool frame_field, uint64_t frame_value, const uint8_t* payload, size_t size);

// The 12-byte preamble of `version`.
std::vector<uint8_t> Preamble(uint8_t version);

}  // namespace bonestream::codec::records

namespace bonestream::codec::records {
// The version-1 reader (data starts with the preamble; version byte checked by the caller).
Result<BbaFile> ParseBbaFileV1(const uint8_t* data, size_t size, const std::string& name);
}  // namespace bonestream::codec::records
