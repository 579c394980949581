#include "bonestream/transport/live_receiver.hpp"

#include <string>

#include "bonestream/codec/bba_demuxer.hpp"

namespace bonestream::transport {
namespace {
// seq a is before b (sequence numbers wrap mod 2^32)
bool Before(uint32_t a, uint32_t b) { return static_cast<int32_t>(a - b) < 0; }
}  // namespace

Status LiveReceiver::OnMessage(const uint8_t* data, size_t size) {
  LiveMessage m;
  BS_RETURN_IF_ERROR(ParseLiveMessage(data, size, &m));
  ++stats_.messages;
  switch (m.type) {
    case LiveMessageType::kJoin:
      if (joined_) {
        ++stats_.stale_messages;
        return Status::Ok();
      }
      return Join(m);
    case LiveMessageType::kUnit:
      if (!joined_) {
        if (early_.size() >= options_.max_early_units) early_.pop_front();
        early_.emplace_back(data, data + size);
        return Status::Ok();
      }
      Unit(m);
      return Status::Ok();
    case LiveMessageType::kEnd:
      if (!joined_) {
        ended_ = true;  // the stream ended before this receiver could join
        return Status::Ok();
      }
      if (Before(next_seq_, m.seq)) {
        (first_live_ || in_join_gap_ ? stats_.join_gap_units : stats_.units_lost) += m.seq - next_seq_;
        decoder_.SendLost();  // the last units: nothing follows to conceal up to
      }
      decoder_.Flush();
      ended_ = true;
      return Status::Ok();
  }
  return Status::Ok();
}

Status LiveReceiver::Join(const LiveMessage& m) {
  codec::BbaDemuxer demux;
  demux.Push(m.payload, m.payload_size);
  codec::BbaDemuxEvent ev;
  std::vector<codec::BbaAccessUnit> units;
  while (demux.Next(&ev) == codec::BbaDemuxStatus::kEvent) {
    switch (ev.type) {
      case codec::BbaDemuxEventType::kHeader:
        BS_RETURN_IF_ERROR(decoder_.Init(demux.header(), options_.decoder).WithContext("join message: "));
        break;
      case codec::BbaDemuxEventType::kModel:
        model_.type = ev.model_type;
        model_.bytes.assign(ev.data, ev.data + ev.data_size);
        break;
      case codec::BbaDemuxEventType::kUnit:
        units.push_back({ev.unit.frame_number, ev.unit.intra, std::vector<uint8_t>(ev.unit.data, ev.unit.data + ev.unit.size)});
        break;
      case codec::BbaDemuxEventType::kDamage:
      case codec::BbaDemuxEventType::kUnitsLost:
        return MakeError(ErrorCode::kCorrupt, "join message (seq " + std::to_string(m.seq) + "): " +
                                                  (ev.message.empty() ? std::string("units missing") : ev.message));
      default:
        break;
    }
  }
  if (!demux.have_header() || units.empty() || !units.front().intra)
    return MakeError(ErrorCode::kCorrupt, "join message (seq " + std::to_string(m.seq) + "): a HEADER record and an intra UNIT record expected");
  joined_ = true;
  stats_.join_seq = m.seq;
  stats_.join_frame = units.front().frame_number;
  // no capture times for these: they were captured before this receiver joined (latency is
  // measured on live unit messages only)
  for (const auto& unit : units) {
    if (!decoder_.SendUnit(unit).ok()) ++stats_.units_failed;
    ++stats_.units;
    stats_.unit_bytes += unit.bytes.size();
  }
  next_seq_ = m.seq + static_cast<uint32_t>(units.size());
  first_live_ = true;
  std::deque<std::vector<uint8_t>> early;
  early.swap(early_);
  for (const auto& bytes : early) {
    LiveMessage e;
    if (ParseLiveMessage(bytes.data(), bytes.size(), &e).ok()) Unit(e);
  }
  return Status::Ok();
}

void LiveReceiver::Unit(const LiveMessage& m) {
  if (Before(m.seq, next_seq_)) {  // before the join point (or a duplicate)
    ++stats_.stale_messages;
    return;
  }
  if (m.seq != next_seq_) {
    if (first_live_ || in_join_gap_) {  // the join gap (and whatever is lost before it closes)
      stats_.join_gap_units += m.seq - next_seq_;
      in_join_gap_ = true;
    } else {
      stats_.units_lost += m.seq - next_seq_;
    }
    decoder_.SendLost();
  }
  first_live_ = false;
  if (in_join_gap_ && m.intra) {
    in_join_gap_ = false;
    join_gap_end_ = m.frame_number;
  }
  next_seq_ = m.seq + 1;
  captures_[m.frame_number] = m.capture_us;
  const Status st = decoder_.SendUnit({m.frame_number, m.intra, m.payload, m.payload_size});
  if (!st.ok()) ++stats_.units_failed;
  ++stats_.units;
  stats_.unit_bytes += m.payload_size;
}

bool LiveReceiver::ReceiveFrame(codec::BbaDecodedFrame* frame, LiveFrameInfo* info) {
  if (!joined_ || decoder_.ReceiveFrame(frame) != codec::BbaReceiveStatus::kFrame) return false;
  *info = {};
  info->join_gap = frame->concealed && (in_join_gap_ || frame->frame_number < join_gap_end_) && frame->frame_number > stats_.join_frame;
  auto it = captures_.find(frame->frame_number);
  if (it != captures_.end() && !frame->concealed && !frame->interpolated) info->capture_us = it->second;
  captures_.erase(captures_.begin(), captures_.upper_bound(frame->frame_number));
  return true;
}

}  // namespace bonestream::transport
