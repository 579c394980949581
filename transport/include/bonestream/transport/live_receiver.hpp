// The receiving side of a live BBA stream (conformance/SPEC.md §11.3): give it every message
// of the stream's unit and join topics as it arrives; it starts at the first join message
// (the header, model and an intra unit, possibly units after it), feeds the units after it to
// the codec's BbaDecoder in sequence order, and turns a gap in the sequence numbers into a loss
// (BbaDecoder::SendLost: the frames up to the next intra unit come out concealed, SPEC.md
// §6.8). The gap between the join message and the first live unit (the units published
// between the intra unit and the moment this receiver subscribed) is the *join gap*: concealed
// the same way (the join frame held up to the next intra unit), but counted apart and flagged
// (LiveFrameInfo::join_gap), not a loss. Unit messages that arrive before the join message are
// kept (up to max_early_units) and replayed after it.
// Transport-independent: no I/O, no clock but the one the caller passes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <map>
#include <vector>

#include "bonestream/codec/bba_container.hpp"
#include "bonestream/codec/bba_decoder.hpp"
#include "bonestream/codec/status.hpp"
#include "bonestream/transport/live_message.hpp"

namespace bonestream::transport {

struct LiveReceiverOptions {
  codec::BbaDecoderOptions decoder;
  size_t max_early_units = 4096;  // unit messages kept while waiting for the join message
};

struct LiveReceiverStats {
  uint64_t messages = 0;
  uint64_t units = 0;            // unit messages decoded (after the join)
  uint64_t units_lost = 0;       // sequence numbers never seen after the join (join gap excepted)
  uint64_t join_gap_units = 0;   // units between the join message and the first live unit
  uint64_t units_failed = 0;     // units the decoder refused (concealed like lost ones)
  uint64_t unit_bytes = 0;       // access-unit payloads received after the join
  uint64_t stale_messages = 0;   // units before the join point, repeated joins
  uint32_t join_seq = 0;
  uint32_t join_frame = 0;
};

// What ReceiveFrame says about a frame beyond the codec's flags.
struct LiveFrameInfo {
  uint64_t capture_us = 0;  // capture time of the live unit message whose first frame this is
                            // (0: none; also for the frames of the join message)
  bool join_gap = false;    // concealed in the join gap (held until the first live intra unit)
};

class LiveReceiver {
 public:
  explicit LiveReceiver(LiveReceiverOptions options = {}) : options_(options) {}

  // One message (unit, join or end). A malformed message is an error and changes nothing
  // (a unit that was lost in transit shows as a gap when the next one comes).
  Status OnMessage(const uint8_t* data, size_t size);
  Status OnMessage(const std::vector<uint8_t>& m) { return OnMessage(m.data(), m.size()); }

  // The next decoded frame (in frame order); false when none is ready.
  bool ReceiveFrame(codec::BbaDecodedFrame* frame, LiveFrameInfo* info);

  bool joined() const { return joined_; }
  bool ended() const { return ended_; }  // the end message came (frames then drain)
  const codec::BbaHeader& header() const { return decoder_.header(); }
  const codec::BbaModelChunk& model() const { return model_; }
  const LiveReceiverStats& stats() const { return stats_; }
  uint64_t concealed_frames() const { return decoder_.concealed_frames(); }

 private:
  Status Join(const LiveMessage& m);
  void Unit(const LiveMessage& m);
  LiveReceiverOptions options_;
  codec::BbaDecoder decoder_;
  codec::BbaModelChunk model_;
  bool joined_ = false;
  bool ended_ = false;
  uint32_t next_seq_ = 0;
  bool first_live_ = true;          // no live unit taken since the join yet
  bool in_join_gap_ = false;        // a join gap is open: waiting for a live intra unit
  uint32_t join_gap_end_ = 0;       // frames concealed before this frame are join-gap frames
  std::deque<std::vector<uint8_t>> early_;     // unit messages before the join
  std::map<uint32_t, uint64_t> captures_;      // frame number -> capture time, until its frame is out
  LiveReceiverStats stats_;
};

}  // namespace bonestream::transport
