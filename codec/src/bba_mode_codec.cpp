// The frame queue the mode decoders fill, and the factories that name the pair of a mode.
#include "bonestream/codec/bba_mode_codec.hpp"

#include <utility>

namespace bonestream::codec {

BbaDecodedFrame& BbaFrameQueue::PushBack(size_t bones, size_t muscles) {
  BbaDecodedFrame& f = PushBackAsIs();
  f.bones.resize(bones);
  f.muscles.resize(muscles);
  return f;
}

BbaDecodedFrame& BbaFrameQueue::PushBackAsIs() {
  if (count_ == slots_.size()) {
    // grow: keep the order (head first), then add a slot
    std::vector<BbaDecodedFrame> grown;
    grown.reserve(slots_.size() * 2 + 1);
    for (size_t i = 0; i < count_; ++i) grown.push_back(std::move(slots_[(head_ + i) % slots_.size()]));
    grown.resize(slots_.size() * 2 + 1);
    slots_ = std::move(grown);
    head_ = 0;
  }
  BbaDecodedFrame& f = slots_[(head_ + count_) % slots_.size()];
  ++count_;
  return f;
}

void BbaFrameQueue::MoveFrontTo(BbaFrameQueue* to) {
  std::swap(to->PushBackAsIs(), slots_[head_]);
  DropFront();
}

void BbaFrameQueue::PopInto(BbaDecodedFrame* out) {
  std::swap(*out, slots_[head_]);
  DropFront();
}

void BbaFrameQueue::DropFront() {
  if (count_ == 0) return;
  head_ = (head_ + 1) % slots_.size();
  --count_;
}

std::unique_ptr<BbaModeDecoder> MakeBbaModeDecoder(BbaCodingMode mode) {
  switch (mode) {
    case BbaCodingMode::kPredictive: return MakeBbaPredictiveDecoder();
    case BbaCodingMode::kDct: return MakeBbaDctDecoder();
  }
  return nullptr;
}

std::unique_ptr<BbaModeEncoder> MakeBbaModeEncoder(BbaCodingMode mode) {
  switch (mode) {
    case BbaCodingMode::kPredictive: return MakeBbaPredictiveEncoder();
    case BbaCodingMode::kDct: return MakeBbaDctEncoder();
  }
  return nullptr;
}

}  // namespace bonestream::codec
