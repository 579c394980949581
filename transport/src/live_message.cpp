#include "bonestream/transport/live_message.hpp"

#include <chrono>
#include <string>

namespace bonestream::transport {
namespace {

void PutBig(std::vector<uint8_t>* out, uint64_t v, int bytes) {
  for (int i = bytes - 1; i >= 0; --i) out->push_back(static_cast<uint8_t>(v >> (8 * i)));
}
uint64_t GetBig(const uint8_t* p, int bytes) {
  uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v = (v << 8) | p[i];
  return v;
}
std::vector<uint8_t> Head(LiveMessageType type, uint32_t seq, uint64_t capture_us) {
  std::vector<uint8_t> out;
  out.push_back(static_cast<uint8_t>((kLiveMessageVersion << 4) | static_cast<uint8_t>(type)));
  PutBig(&out, seq, 4);
  PutBig(&out, capture_us, 8);
  return out;
}

}  // namespace

std::vector<uint8_t> SerializeUnitMessage(uint32_t seq, uint64_t capture_us, const codec::BbaAccessUnit& unit) {
  std::vector<uint8_t> out = Head(LiveMessageType::kUnit, seq, capture_us);
  out.reserve(kLiveUnitHeadSize + unit.bytes.size());
  PutBig(&out, unit.frame_number, 4);
  out.insert(out.end(), unit.bytes.begin(), unit.bytes.end());
  return out;
}

Status JoinMessageBuilder::Start(uint32_t seq, uint64_t capture_us, const codec::BbaHeader& header, const codec::BbaModelChunk& model,
                                 const codec::BbaAccessUnit& intra_unit) {
  if (!intra_unit.intra)
    return MakeError(ErrorCode::kInvalidArgument, "a join message starts with an intra unit (frame " + std::to_string(intra_unit.frame_number) + " is predicted)");
  bytes_ = Head(LiveMessageType::kJoin, seq, capture_us);
  muxer_ = codec::BbaMuxer({.write_index = false, .repeat_model = false});
  units_ = 0;
  BS_RETURN_IF_ERROR(muxer_.Start(header, model, &bytes_));
  return Append(intra_unit);
}

Status JoinMessageBuilder::Append(const codec::BbaAccessUnit& unit) {
  if (bytes_.empty()) return MakeError(ErrorCode::kInvalidArgument, "JoinMessageBuilder::Append before Start");
  BS_RETURN_IF_ERROR(muxer_.WriteUnit(unit, &bytes_));
  ++units_;
  return Status::Ok();
}

std::vector<uint8_t> SerializeEndMessage(uint32_t units_sent, uint64_t capture_us) {
  return Head(LiveMessageType::kEnd, units_sent, capture_us);
}

Status ParseLiveMessage(const uint8_t* data, size_t size, LiveMessage* out) {
  if (size < kLiveMessageHeadSize)
    return MakeError(ErrorCode::kTruncated, "live message of " + std::to_string(size) + " bytes: the head needs " +
                                                std::to_string(kLiveMessageHeadSize));
  const uint8_t version = data[0] >> 4, type = data[0] & 0x0F;
  if (version != kLiveMessageVersion)
    return MakeError(ErrorCode::kUnsupported, "byte 0: live message version " + std::to_string(version) + " (this reader knows 1)");
  if (type > static_cast<uint8_t>(LiveMessageType::kEnd))
    return MakeError(ErrorCode::kUnsupported, "byte 0: unknown live message type " + std::to_string(type));
  LiveMessage m;
  m.type = static_cast<LiveMessageType>(type);
  m.seq = static_cast<uint32_t>(GetBig(data + 1, 4));
  m.capture_us = GetBig(data + 5, 8);
  size_t at = kLiveMessageHeadSize;
  if (m.type == LiveMessageType::kUnit) {
    if (size < kLiveUnitHeadSize + 1)
      return MakeError(ErrorCode::kTruncated, "unit message of " + std::to_string(size) + " bytes: a frame number (byte 13) and at least one payload byte expected");
    m.frame_number = static_cast<uint32_t>(GetBig(data + at, 4));
    at = kLiveUnitHeadSize;
    m.intra = (data[at] & 0x80) != 0;
  } else if (m.type == LiveMessageType::kEnd && size != kLiveMessageHeadSize) {
    return MakeError(ErrorCode::kCorrupt, "end message of " + std::to_string(size) + " bytes, expected " + std::to_string(kLiveMessageHeadSize));
  }
  m.payload = data + at;
  m.payload_size = size - at;
  *out = m;
  return Status::Ok();
}

uint64_t WallClockMicros() {
  return static_cast<uint64_t>(
      std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch()).count());
}

}  // namespace bonestream::transport
