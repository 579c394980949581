#include "bonestream/transport/live_publisher.hpp"

namespace bonestream::transport {

Status LivePublisher::Start(const codec::BbaHeader& header, const codec::BbaModelChunk& model, LiveMessageSink* sink) {
  if (!sink) return MakeError(ErrorCode::kInvalidArgument, "LivePublisher::Start: no sink");
  BS_RETURN_IF_ERROR(encoder_.Start(header));
  model_ = model;
  sink_ = sink;
  return Status::Ok();
}

Status LivePublisher::PushFrame(const codec::BbaSourceFrame& frame, uint64_t capture_us) {
  if (!sink_) return MakeError(ErrorCode::kInvalidArgument, "LivePublisher::PushFrame before Start");
  captures_.emplace_back(frame.frame_number, capture_us);
  std::vector<codec::BbaAccessUnit> units;
  BS_RETURN_IF_ERROR(encoder_.PushFrame(frame, &units));
  return SendUnits(&units);
}

Status LivePublisher::Finish(uint64_t now_us) {
  if (!sink_) return MakeError(ErrorCode::kInvalidArgument, "LivePublisher::Finish before Start");
  std::vector<codec::BbaAccessUnit> units;
  BS_RETURN_IF_ERROR(encoder_.Finish(&units));
  BS_RETURN_IF_ERROR(SendUnits(&units));
  return sink_->Send(LiveMessageType::kEnd, SerializeEndMessage(next_seq_, now_us));
}

Status LivePublisher::SendUnits(std::vector<codec::BbaAccessUnit>* units) {
  for (const auto& u : *units) {
    // the capture time of the unit's (first) frame; frames the encoder dropped are skipped
    uint64_t capture_us = 0;
    while (!captures_.empty() && captures_.front().first <= u.frame_number) {
      if (captures_.front().first == u.frame_number) capture_us = captures_.front().second;
      captures_.pop_front();
    }
    const uint32_t seq = next_seq_++;
    if (u.intra) {  // the join message: header, model and this intra unit (SPEC.md §11.2)
      BS_RETURN_IF_ERROR(join_.Start(seq, capture_us, encoder_.header(), model_, u));
      ++stats_.intra_units;
      ++stats_.join_messages;
      stats_.join_messages_bytes += join_.bytes().size();
      BS_RETURN_IF_ERROR(sink_->Send(LiveMessageType::kJoin, join_.bytes()));
    }
    const auto message = SerializeUnitMessage(seq, capture_us, u);
    ++stats_.units;
    stats_.unit_bytes += u.bytes.size();
    stats_.unit_messages_bytes += message.size();
    BS_RETURN_IF_ERROR(sink_->Send(LiveMessageType::kUnit, message));
    if (observer_) observer_(u, seq);
  }
  return Status::Ok();
}

}  // namespace bonestream::transport
