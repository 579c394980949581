// BbaEncoder: the encoder of the header's coding mode (bba_mode_codec.hpp), whole clip or live.
#include "bonestream/codec/bba_mode_codec.hpp"
#include "bonestream/codec/bba_stream.hpp"

namespace bonestream::codec {

BbaEncoder::BbaEncoder(BbaEncoderOptions options) : options_(options) {}
BbaEncoder::~BbaEncoder() = default;
BbaEncoder::BbaEncoder(BbaEncoder&&) noexcept = default;
BbaEncoder& BbaEncoder::operator=(BbaEncoder&&) noexcept = default;

Result<std::vector<BbaAccessUnit>> BbaEncoder::Encode(BbaHeader* header, const std::vector<BbaSourceFrame>& frames) {
  mode_ = MakeBbaModeEncoder(header->mode);
  if (!mode_) return MakeError(ErrorCode::kUnsupported, "coding mode " + std::to_string(static_cast<int>(header->mode)));
  return mode_->EncodeClip(header, frames, options_);
}

Status BbaEncoder::Start(const BbaHeader& header) {
  mode_ = MakeBbaModeEncoder(header.mode);
  if (!mode_) return MakeError(ErrorCode::kUnsupported, "coding mode " + std::to_string(static_cast<int>(header.mode)));
  return mode_->Start(header, options_);
}

Status BbaEncoder::BeginScan(const BbaHeader& header) {
  mode_ = MakeBbaModeEncoder(header.mode);
  if (!mode_) return MakeError(ErrorCode::kUnsupported, "coding mode " + std::to_string(static_cast<int>(header.mode)));
  return mode_->StartScan(header, options_);
}

Status BbaEncoder::ScanFrame(const BbaSourceFrame& frame) {
  if (!mode_) return MakeError(ErrorCode::kInvalidArgument, "BbaEncoder::ScanFrame before BeginScan");
  return mode_->ScanFrame(frame);
}

Result<BbaHeader> BbaEncoder::FinishScan() {
  if (!mode_) return MakeError(ErrorCode::kInvalidArgument, "BbaEncoder::FinishScan before BeginScan");
  return mode_->FinishScan();
}

Status BbaEncoder::StartWithRanges(const BbaHeader& scanned) {
  if (!mode_ || mode_->mode() != scanned.mode) mode_ = MakeBbaModeEncoder(scanned.mode);
  if (!mode_) return MakeError(ErrorCode::kUnsupported, "coding mode " + std::to_string(static_cast<int>(scanned.mode)));
  return mode_->StartWithRanges(scanned, options_);
}

Status BbaEncoder::PushFrame(const BbaSourceFrame& frame, std::vector<BbaAccessUnit>* out) {
  if (!mode_) return MakeError(ErrorCode::kInvalidArgument, "BbaEncoder::PushFrame before Start");
  return mode_->PushFrame(frame, out);
}

Status BbaEncoder::Finish(std::vector<BbaAccessUnit>* out) {
  if (!mode_) return MakeError(ErrorCode::kInvalidArgument, "BbaEncoder::Finish before Start");
  return mode_->Finish(out);
}

const BbaHeader& BbaEncoder::header() const { return mode_ ? mode_->header() : empty_header_; }
const BbaEncodeStats& BbaEncoder::stats() const { return mode_ ? mode_->stats() : empty_stats_; }

}  // namespace bonestream::codec
