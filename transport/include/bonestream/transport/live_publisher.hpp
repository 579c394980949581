// The sending side of a live BBA stream (conformance/SPEC.md §11): frames go through the
// codec's live encoder (BbaEncoder Start / PushFrame / Finish, with its latency mode), every
// access unit out of it becomes one unit message with the next sequence number and its
// frame's capture time; every intra unit is preceded by a join message (header + model + that
// intra unit) that the transport keeps for late joiners: a receiver shows the join message's
// intra frame at once and holds it (concealed frames, SPEC.md §11.3) until the next intra unit
// on the live topic, exact from there. Where the messages go is the sink's business
// (MQTT: mqtt_live_sink.hpp). No clock of its own: the caller says when each frame was captured.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <utility>
#include <vector>

#include "bonestream/codec/bba_container.hpp"
#include "bonestream/codec/bba_stream.hpp"
#include "bonestream/codec/status.hpp"
#include "bonestream/transport/live_message.hpp"

namespace bonestream::transport {

class LiveMessageSink {
 public:
  virtual ~LiveMessageSink() = default;
  virtual Status Send(LiveMessageType type, const std::vector<uint8_t>& message) = 0;
};

struct LivePublisherStats {
  uint64_t units = 0;
  uint64_t intra_units = 0;
  uint64_t unit_bytes = 0;      // access-unit payloads (the stream's own rate)
  uint64_t unit_messages_bytes = 0;  // unit messages (payload + the §11 head)
  uint64_t join_messages = 0;        // one per intra unit
  uint64_t join_messages_bytes = 0;
};

class LivePublisher {
 public:
  explicit LivePublisher(codec::BbaEncoderOptions options = {}) : encoder_(options) {}

  // `sink` must outlive the publisher's use.
  Status Start(const codec::BbaHeader& header, const codec::BbaModelChunk& model, LiveMessageSink* sink);
  Status PushFrame(const codec::BbaSourceFrame& frame, uint64_t capture_us);
  // Flushes the encoder and sends the end message.
  Status Finish(uint64_t now_us);

  // Called with every unit sent and its sequence number (a recorder, a test's reference).
  void set_unit_observer(std::function<void(const codec::BbaAccessUnit&, uint32_t seq)> f) { observer_ = std::move(f); }
  const codec::BbaHeader& header() const { return encoder_.header(); }
  const LivePublisherStats& stats() const { return stats_; }

 private:
  Status SendUnits(std::vector<codec::BbaAccessUnit>* units);
  codec::BbaEncoder encoder_;
  codec::BbaModelChunk model_;
  JoinMessageBuilder join_;
  LiveMessageSink* sink_ = nullptr;
  std::deque<std::pair<uint32_t, uint64_t>> captures_;  // frames pushed, not yet out of the encoder
  uint32_t next_seq_ = 0;
  LivePublisherStats stats_;
  std::function<void(const codec::BbaAccessUnit&, uint32_t)> observer_;
};

}  // namespace bonestream::transport
