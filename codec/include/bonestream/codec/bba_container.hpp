// The .bba container, version 3 (conformance/SPEC.md §2): a preamble, then a sequence of
// self-delimiting records that can be written and read front to back (files, pipes,
// sockets). Every record starts with a lead byte (sync nibble 0xB, a 4-bit tag), says its
// form and length and ends with a CRC (CRC-8 for records of at most 30 bytes, CRC-16
// above), so a damaged record loses only itself and a reader resynchronizes on the next one:
//
//   preamble  magic (8) version = 3 (1) reserved 0 0 0 (3)
//   HEADER    the stream header (§4), always the first record; may be repeated (identical)
//   MODEL     the model (skeleton record / .sbm), optional; may be repeated before intra units
//   UNIT      one per access unit: intra or predicted, frame number (intra) or delta, a
//             4-bit continuity counter (the tag: loss detection), payload; a
//             predicted unit of frame delta 1 and <= 127 bytes costs 3 bytes (<= 28 bytes) or 4
//   INDEX     optional, after the last unit: frame -> byte offset of every intra unit
//   END       last record: where the INDEX record starts (0 = none), the last unit's frame
//
// This header holds the writer (BbaMuxer: bytes into a caller-owned vector, no file I/O),
// the record constants, the in-memory BbaFile and the whole-buffer parse (version 1 and 3).
// The incremental reader is bba_demuxer.hpp.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "bonestream/codec/bba_decoder.hpp"
#include "bonestream/codec/bba_stream.hpp"
#include "bonestream/codec/status.hpp"

namespace bonestream::codec {

inline constexpr uint8_t kBbaFileVersion = 3;        // what the writer writes and the demuxer streams
inline constexpr uint8_t kBbaFileVersionLegacy = 1;  // still read (whole) by ParseBbaFile
inline constexpr size_t kBbaPreambleSize = 12;
inline constexpr uint8_t kBbaMagic[8] = {0x89, 'B', 'B', 'A', '\r', '\n', 0x1A, '\n'};

// Record syntax (SPEC.md §2.2). Byte 0 of a record: 0xB0 | tag (the high nibble is the sync
// pattern); byte 1 the form.
inline constexpr uint8_t kBbaLeadNibble = 0xB0;
inline constexpr uint8_t kBbaFormPredicted = 0x80;  // 0x00..0x7F: short predicted unit (delta 1, length = form)
inline constexpr uint8_t kBbaFormIntra = 0xC0;      // 0x80..0xBF: predicted unit, delta in the low 6 bits
inline constexpr uint8_t kBbaFormReserved = 0xC1;   // 0xC1..0xDF: reserved (skipped)
inline constexpr uint8_t kBbaFormControl = 0xE0;    // 0xE0..0xFF: control record, type in the low 5 bits
inline constexpr size_t kBbaShortUnitMax = 127;
inline constexpr size_t kBbaCrc8MaxCovered = 30;  // CRC-8 when at most this many bytes precede the CRC
inline constexpr uint32_t kBbaMaxRecordPayload = 1u << 24;  // 16 MiB: larger is an error
inline constexpr size_t kBbaEndPayloadSize = 13;            // INDEX offset (8), have-unit (1), last frame (4)
inline constexpr size_t kBbaEndRecordSize = 17;             // lead, form, length, 13, CRC-8

enum class BbaRecordKind : uint8_t {
  kPredictedUnit = 0,
  kIntraUnit = 1,
  kControl = 2,
  kReserved = 3,  // skipped by readers (room for later versions)
};
enum class BbaControlType : uint8_t { kHeader = 0, kModel = 1, kIndex = 2, kEnd = 3 };

// CRC-16/CCITT-FALSE (polynomial 0x1021, initial 0xFFFF, no reflection, no final XOR).
uint16_t Crc16(const uint8_t* data, size_t size, uint16_t crc = 0xFFFF);
// CRC-8 polynomial 0x1D (x^8 + x^4 + x^3 + x^2 + 1), initial 0xFF, no reflection, no final
// XOR (CRC-8/HITAG; check value of "123456789": 0xB4).
uint8_t Crc8(const uint8_t* data, size_t size, uint8_t crc = 0xFF);

enum class BbaModelType : uint8_t {
  kNone = 0,      // the model travels elsewhere
  kSkeleton = 1,  // bonestream skeleton record (scene/skeleton_chunk.hpp)
  kSbm = 2,       // a complete .sbm Skin&Bones model (scene/sbm_io.hpp)
};

struct BbaModelChunk {
  BbaModelType type = BbaModelType::kNone;
  std::vector<uint8_t> bytes;
};

// One intra unit of the INDEX record.
struct BbaIndexEntry {
  uint32_t frame_number = 0;
  uint64_t byte_offset = 0;  // of the unit record's sync byte, from the start of the stream
};

// The INDEX record: every intra unit of the stream, in order.
struct BbaIndex {
  std::vector<BbaIndexEntry> entries;
  // The last entry whose frame_number <= frame (the first entry when there is none);
  // nullptr when the index is empty.
  const BbaIndexEntry* Lookup(uint32_t frame) const;
  std::vector<uint8_t> Serialize() const;
  static Result<BbaIndex> Parse(const uint8_t* data, size_t size);
};

// Writes a version-3 stream record by record into a caller-owned byte vector (append). A
// live writer calls WritePreamble + WriteHeader once, then WriteUnit per access unit (and
// WriteModel before an intra unit when repeating the model), then Finish. Byte offsets
// count from the first byte of the preamble.
struct BbaMuxerOptions {
  bool write_index = true;   // INDEX record at Finish (set false for pipes)
  bool repeat_model = false; // write the MODEL record again (and a HEADER) before every intra unit
};

class BbaMuxer {
 public:
  explicit BbaMuxer(BbaMuxerOptions options = {}) : options_(options) {}
  // Preamble + HEADER record (+ MODEL record when model.type != kNone).
  Status Start(const BbaHeader& header, const BbaModelChunk& model, std::vector<uint8_t>* out);
  // One UNIT record. Frame numbers must increase; the first unit must be intra.
  Status WriteUnit(const BbaAccessUnit& unit, std::vector<uint8_t>* out);
  // INDEX (when asked) and END records.
  Status Finish(std::vector<uint8_t>* out);

  uint64_t bytes_written() const { return offset_; }
  uint64_t unit_overhead_bytes() const { return unit_overhead_; }  // record bytes beyond payloads
  const BbaIndex& index() const { return index_; }

 private:
  void Emit(std::vector<uint8_t>* out, const std::vector<uint8_t>& record);
  BbaMuxerOptions options_;
  bool started_ = false;
  bool finished_ = false;
  bool have_unit_ = false;
  uint32_t last_frame_ = 0;
  uint8_t continuity_ = 0;
  uint64_t offset_ = 0;
  uint64_t unit_overhead_ = 0;
  std::vector<uint8_t> header_record_;
  std::vector<uint8_t> model_record_;
  BbaIndex index_;
};

// A whole stream in memory (what tools and tests hold; a player uses the demuxer).
struct BbaFile {
  uint8_t container_version = kBbaFileVersion;  // what ParseBbaFile read (1 or 3); written: 3
  BbaHeader header;
  BbaModelChunk model;
  std::vector<BbaAccessUnit> units;

  // The intra units in order: frame numbers and unit positions.
  struct IntraUnit {
    uint32_t frame_number = 0;
    uint32_t unit = 0;  // index into units
  };
  std::vector<IntraUnit> IntraUnits() const;
  // The unit to start decoding at to reach `frame_number`: the last intra unit at or before
  // it (0 when there is none).
  uint32_t SeekUnit(uint32_t frame_number) const;
};

// Random access in a complete version-3 file (SPEC.md §2.5), for readers that can seek: the
// END record is the file's last kBbaEndRecordSize bytes and says where the INDEX record
// starts (0: none); the INDEX record is read from there. Errors name what is wrong.
Result<uint64_t> ParseBbaEndRecord(const uint8_t* data, size_t size);
Result<BbaIndex> ParseBbaIndexRecord(const uint8_t* data, size_t size);

// Serializes as version 3 (INDEX when options.write_index).
std::vector<uint8_t> SerializeBbaFile(const BbaFile& file, const BbaMuxerOptions& options = {});

// Strict whole-buffer parse of version 1 or 3 (version 2 is refused, SPEC.md §2.6): any damaged record is an error naming its
// byte offset. `name` prefixes messages ("walk.bba: byte 120: ..."). For damaged input use
// the demuxer (it skips damaged records).
Result<BbaFile> ParseBbaFile(const uint8_t* data, size_t size, const std::string& name);
// File versions of the above (codec/src/file_io.cpp does the I/O).
Result<BbaFile> ReadBbaFile(const std::string& path);
Status WriteBbaFile(const std::string& path, const BbaFile& file);

// Decodes units [first_unit, end) with a fresh decoder; every output frame in order.
Result<std::vector<BbaDecodedFrame>> DecodeBbaUnits(const BbaFile& file, size_t first_unit = 0);

}  // namespace bonestream::codec
