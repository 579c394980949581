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

// Record syntax of container version 3 (SPEC.md §2.2): lead byte 0xB0 | tag, form byte,
// the form's varint fields, the payload, CRC-8 (covered bytes <= kBbaCrc8MaxCovered) or
// CRC-16 over every byte before it.
inline uint8_t LeadByte(uint8_t tag) { return static_cast<uint8_t>(kBbaLeadNibble | (tag & 15u)); }
inline uint8_t ControlForm(BbaControlType type) { return static_cast<uint8_t>(kBbaFormControl | static_cast<uint8_t>(type)); }

// A complete record: lead byte (tag), `form`, the pre-encoded `fields`, the payload length
// varint unless the form carries the length (short predicted unit), the payload, the CRC.
std::vector<uint8_t> MakeRecord(uint8_t tag, uint8_t form, const std::vector<uint8_t>& fields, const uint8_t* payload, size_t size);
inline std::vector<uint8_t> MakeControlRecord(BbaControlType type, const uint8_t* payload, size_t size) {
  return MakeRecord(0, ControlForm(type), {}, payload, size);
}
// A unit record: `tag` = the unit records before it, mod 16 (the continuity counter);
// intra: `frame` is the frame number; predicted: `frame` is the delta to the previous unit.
std::vector<uint8_t> MakeUnitRecord(uint8_t tag, bool intra, uint32_t frame, const uint8_t* payload, size_t size);

// The 12-byte preamble of `version`.
std::vector<uint8_t> Preamble(uint8_t version);

}  // namespace bonestream::codec::records

namespace bonestream::codec::records {
// The version-1 reader (data starts with the preamble; version byte checked by the caller).
Result<BbaFile> ParseBbaFileV1(const uint8_t* data, size_t size, const std::string& name);
}  // namespace bonestream::codec::records
