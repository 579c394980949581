// The messages of a live BBA stream on a message transport (conformance/SPEC.md §11): one
// message per access unit, a join message (stream header, model and the latest intra unit, a
// receiver's starting point) and an end message. Every message carries the sequence number of
// a unit, so that a receiver sees a lost message as a gap, and a capture timestamp, so that it
// can measure the latency from capture to decoded frame. Bytes only: no I/O.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "bonestream/codec/bba_container.hpp"
#include "bonestream/codec/bba_stream.hpp"
#include "bonestream/codec/status.hpp"

namespace bonestream::transport {

inline constexpr uint8_t kLiveMessageVersion = 1;
inline constexpr size_t kLiveMessageHeadSize = 13;  // type, seq (4), capture time (8)
inline constexpr size_t kLiveUnitHeadSize = kLiveMessageHeadSize + 4;  // + frame number

enum class LiveMessageType : uint8_t {
  kUnit = 0,  // one access unit
  kJoin = 1,  // a .bba stream prefix: preamble, HEADER, MODEL, an intra unit and the units after it
  kEnd = 2,   // the stream ended; seq = the number of units sent
};

struct LiveMessage {
  LiveMessageType type = LiveMessageType::kUnit;
  uint32_t seq = 0;           // unit: its sequence number; join: its first (intra) unit's; end: units sent
  uint64_t capture_us = 0;    // microseconds since the Unix epoch (UTC); 0 = unknown
  uint32_t frame_number = 0;  // unit: of the key frame (predictive) / first frame (DCT)
  bool intra = false;         // unit: the payload's first bit
  // unit: the access unit; join: the .bba bytes. Parse points into the message it was given.
  const uint8_t* payload = nullptr;
  size_t payload_size = 0;
};

// A unit message: head + frame number + the unit's bytes.
std::vector<uint8_t> SerializeUnitMessage(uint32_t seq, uint64_t capture_us, const codec::BbaAccessUnit& unit);
// A join message: head (seq = the intra unit's sequence number, its capture time) + a .bba
// stream prefix: codec::BbaMuxer output of Start(header, model) and WriteUnit for the intra
// unit and for every unit after it so far (sequence numbers seq, seq + 1, ...). Built up unit
// by unit, so that the publisher can refresh it after every unit at the cost of one record.
class JoinMessageBuilder {
 public:
  // Error when the unit is not intra.
  Status Start(uint32_t seq, uint64_t capture_us, const codec::BbaHeader& header, const codec::BbaModelChunk& model,
               const codec::BbaAccessUnit& intra_unit);
  Status Append(const codec::BbaAccessUnit& unit);
  const std::vector<uint8_t>& bytes() const { return bytes_; }
  size_t units() const { return units_; }

 private:
  codec::BbaMuxer muxer_;
  std::vector<uint8_t> bytes_;
  size_t units_ = 0;
};

std::vector<uint8_t> SerializeEndMessage(uint32_t units_sent, uint64_t capture_us);

// Checks the head (version, type, sizes) and fills *out; errors name the byte offset.
Status ParseLiveMessage(const uint8_t* data, size_t size, LiveMessage* out);

// Microseconds since the Unix epoch, now (std::chrono::system_clock).
uint64_t WallClockMicros();

}  // namespace bonestream::transport
