// Incremental reader of a version-3 .bba stream (conformance/SPEC.md §2): push bytes in
// chunks of any size (one byte at a time works), pull records as soon as each is complete.
// No file I/O: the caller reads the file, pipe or socket.
//
//   BbaDemuxer demux;
//   while (have bytes) {
//     demux.Push(data, n);
//     BbaDemuxEvent ev;
//     while (demux.Next(&ev) == BbaDemuxStatus::kEvent) { ... }
//   }
//   demux.PushEnd();  // then Next until kEnd
//
// Damage: a record whose CRC fails, whose length is impossible, or that the input ends
// inside is reported as a kDamage event (byte offset and length of the skipped bytes, error
// code and message); the demuxer then resynchronizes on the next lead byte that starts a
// valid record. Units lost with it are reported as one kUnitsLost event (each unit record's
// tag, a 4-bit continuity counter, tells lost units from a lost MODEL record); after a loss,
// predicted units are still delivered (unit.after_loss = true) with a lower bound of their
// frame number (the last one known + the units lost + their delta), so that the decoder
// conceals up to them at once; they cannot be decoded until the next intra unit.
//
// Memory: the demuxer buffers at most one record (plus what the caller pushes at once);
// event pointers stay valid until the next call of Push, PushEnd, Next or Reset.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "bonestream/codec/bba_container.hpp"
#include "bonestream/codec/bba_stream.hpp"
#include "bonestream/codec/status.hpp"

namespace bonestream::codec {

enum class BbaDemuxStatus : uint8_t {
  kEvent = 0,  // *event is filled
  kAgain = 1,  // more bytes are needed (Push) or PushEnd
  kEnd = 2,    // the END record was read, or PushEnd was called and everything is consumed
};

enum class BbaDemuxEventType : uint8_t {
  kHeader = 0,     // header(): the stream header (first HEADER record; repeats are not reported)
  kModel = 1,      // model_type, data/size: the model bytes (also for repeated MODEL records)
  kUnit = 2,       // unit: one access unit (view into the demuxer's buffer)
  kIndex = 3,      // index(): the INDEX record
  kEnd = 4,        // the END record (a stream without one was cut short: see truncated())
  kDamage = 5,     // bytes skipped: offset, size, error, message
  kUnitsLost = 6,  // one or more units lost before the next unit event; last_frame = the
                   // last frame number delivered before the loss (have_last_frame)
};

struct BbaDemuxEvent {
  BbaDemuxEventType type = BbaDemuxEventType::kHeader;
  uint64_t offset = 0;  // stream byte offset of the record (kDamage: of the first skipped byte)
  uint64_t size = 0;    // bytes of the record (kDamage: bytes skipped)
  BbaUnitView unit;     // kUnit (unit.after_loss: a predicted unit after a loss, see above)
  BbaModelType model_type = BbaModelType::kNone;  // kModel
  const uint8_t* data = nullptr;                  // kModel: the model bytes
  size_t data_size = 0;
  ErrorCode error = ErrorCode::kCorrupt;  // kDamage
  std::string message;                    // kDamage: "byte 1234: UNIT record fails its CRC-16"
  bool have_last_frame = false;           // kUnitsLost
  uint32_t last_frame = 0;
};

struct BbaDemuxerOptions {
  // The stream starts with the preamble (a file, or a pipe from its start). false: a
  // receiver joining mid-stream; bytes are skipped up to the first HEADER record (a stream
  // written with repeat_model repeats it before every intra unit).
  bool expect_preamble = true;
};

class BbaDemuxer {
 public:
  explicit BbaDemuxer(BbaDemuxerOptions options = {})
      : options_(options), preamble_done_(!options.expect_preamble), silent_skip_(!options.expect_preamble) {}

  void Push(const uint8_t* data, size_t size);
  void PushEnd();
  BbaDemuxStatus Next(BbaDemuxEvent* event);

  // Restart at stream byte `offset` (a seek in the byte source: the next Push holds the bytes
  // from there on). The header is kept; the demuxer resynchronizes and drops predicted units
  // until the first intra unit.
  void Reset(uint64_t offset);

  bool have_header() const { return have_header_; }
  const BbaHeader& header() const { return header_; }
  const BbaIndex& index() const { return index_; }
  uint8_t version() const { return version_; }
  bool saw_end() const { return saw_end_; }
  // After kEnd: the input ended without an END record (or inside a record).
  bool truncated() const { return ended_ && !saw_end_; }
  uint64_t damaged_bytes() const { return damaged_bytes_; }
  uint64_t offset() const { return base_ + pos_; }  // stream offset of the next unread byte

 private:
  struct Record;  // one parsed record (bba_demuxer.cpp)
  enum class Parse : uint8_t { kRecord, kNeedMore, kBad };
  Parse TryRecord(size_t at, Record* rec, ErrorCode* error, std::string* why) const;
  void StartDamage(ErrorCode error, const std::string& why);
  bool TakeDamage(BbaDemuxEvent* event);  // ends a damaged region: fills *event
  bool HandleRecord(const Record& rec, BbaDemuxEvent* event);  // true: *event filled

  BbaDemuxerOptions options_;
  std::vector<uint8_t> buf_;
  size_t pos_ = 0;     // next unread byte in buf_
  uint64_t base_ = 0;  // stream offset of buf_[0]
  bool ended_ = false;
  bool preamble_done_ = false;
  bool silent_skip_ = false;  // joining mid-stream / after Reset: skip to a valid record quietly
  uint8_t version_ = 0;
  bool have_header_ = false;
  BbaHeader header_;
  std::vector<uint8_t> header_payload_;
  BbaIndex index_;
  bool saw_end_ = false;
  bool finished_ = false;
  bool end_reported_ = false;  // the end-of-input loss report was made
  // damage / loss tracking
  bool in_damage_ = false;  // skipping bytes since damage_start_
  uint64_t damage_start_ = 0;
  ErrorCode damage_error_ = ErrorCode::kCorrupt;
  std::string damage_message_;
  uint64_t damaged_bytes_ = 0;
  bool damage_since_unit_ = false;  // damage seen since the last delivered unit
  bool lost_ = false;               // units lost: predicted units are undecodable until intra
  bool have_unit_ = false;          // a unit was delivered (since the start / Reset)
  uint32_t last_frame_ = 0;
  uint8_t next_continuity_ = 0;
  bool pending_unit_ = false;  // a unit event held back behind a kUnitsLost event
  BbaDemuxEvent pending_;
};

}  // namespace bonestream::codec
