// The rANS value coding of the predictive mode: SPEC.md §10.3 (syntax) and §10.4 (contexts).
#include "bba_fast_values.hpp"

#include <bit>
#include <cstring>
#include <string>

namespace bonestream::codec::bba {
namespace {

// Bits of the intra offset level - min of a class intra range.
int IntraBits(const LevelRange& r) { return static_cast<int>(std::bit_width(r.span() - 1)); }

int64_t Predict(int order, int64_t last, int64_t before, uint8_t history) {
  return order == 2 && history >= 2 ? 2 * last - before : last;
}

// Takes the decoder's results by value: a decoder whose address escapes would be kept in
// memory instead of registers in the value loops.
Status SegmentEnd(RansDecoder::End end, size_t consumed, size_t size) {
  switch (end) {
    case RansDecoder::End::kOk: return Status::Ok();
    case RansDecoder::End::kTruncated:
      return MakeError(ErrorCode::kTruncated, "byte " + std::to_string(size) + " of the rANS segment: the data ends inside it");
    case RansDecoder::End::kBadState:
      return MakeError(ErrorCode::kCorrupt, "byte " + std::to_string(size) + " of the rANS segment: a final state is not 2^23");
    case RansDecoder::End::kTrailing:
      return MakeError(ErrorCode::kCorrupt, "byte " + std::to_string(consumed) + " of the rANS segment: " +
                                                std::to_string(size - consumed) + " bytes of unexpected data after it");
  }
  return Status::Ok();
}

Status BadStart(size_t size) {
  if (size < kRansHeadBytes) {
    return MakeError(ErrorCode::kTruncated, "byte " + std::to_string(size) + " of the rANS segment: the data ends inside it (" +
                                                std::to_string(size) + " bytes, at least " + std::to_string(kRansHeadBytes) + ")");
  }
  return MakeError(ErrorCode::kCorrupt, "byte 0 of the rANS segment: an initial state outside [2^23, 2^31)");
}

}  // namespace

void FastValueCoder::Begin(size_t slots, ValueCoding coding) {
  coding_ = coding;
  last_.resize(slots);
  before_.resize(slots);
  history_.resize(slots);
  token_.resize(slots);
  models_.resize(coding == kCodingMagnitude ? static_cast<size_t>(kBbaClasses) * 16 : slots);
  for (RansModel& m : models_) m.Reset();
}

void FastValueCoder::EncodeIntra(RansEncoder& e, const BbaHeader& h, const int* classes, const int64_t* levels, size_t n) {
  for (size_t i = 0; i < n; ++i) {
    const LevelRange& r = h.ranges[static_cast<size_t>(classes[i])].intra;
    e.PutWide(static_cast<uint64_t>(levels[i] - r.min), IntraBits(r));
    e.NextValue();
    Start(i, levels[i]);
  }
}

void FastValueCoder::EncodePredicted(RansEncoder& e, int prediction_order, const int* classes, const size_t* slot_of,
                                     const int64_t* levels, size_t n) {
  for (size_t i = 0; i < n; ++i) {
    const size_t s = slot_of[i];
    const int64_t r = levels[i] - Predict(prediction_order, last_[s], before_[s], history_[s]);
    const uint64_t mag = static_cast<uint64_t>(r < 0 ? -r : r);
    const int k = static_cast<int>(std::bit_width(mag));
    const int token = k < kFastEscapeToken ? k : kFastEscapeToken;
    e.Put(token, ModelFor(classes[i], s));
    const uint32_t sign = r < 0 ? 1u : 0u;
    if (token == kFastEscapeToken) {
      e.PutRaw(static_cast<uint32_t>(k - kFastEscapeToken), 5);
      e.PutWide(mag - (uint64_t{1} << (k - 1)), k - 1);
      e.PutRaw(sign, 1);
    } else if (k > 0) {
      e.PutRaw(static_cast<uint32_t>(((mag - (uint64_t{1} << (k - 1))) << 1) | sign), k);
    }
    e.NextValue();
    token_[s] = static_cast<uint8_t>(token);
    before_[s] = last_[s];
    last_[s] = levels[i];
    if (history_[s] < 2) ++history_[s];
  }
}

Status FastValueCoder::DecodeIntra(const uint8_t* data, size_t size, const BbaHeader& h, const int* classes, int64_t* levels,
                                   size_t n) {
  RansDecoder d;
  if (!d.Start(data, size)) return BadStart(size);
  for (size_t i = 0; i < n; ++i) {
    const LevelRange& r = h.ranges[static_cast<size_t>(classes[i])].intra;
    const uint64_t v = d.GetWide(IntraBits(r));
    d.NextValue();
    if (v > r.span() - 1) {
      return MakeError(ErrorCode::kCorrupt, "byte " + std::to_string(d.consumed(data)) + " of the rANS segment: intra level " +
                                                "beyond its class range");
    }
    levels[i] = r.min + static_cast<int64_t>(v);
    Start(i, levels[i]);
  }
  return SegmentEnd(d.Finish(), d.consumed(data), size);
}

namespace {

// Zero bytes after the padded copy of a predicted frame's segment: the fast decoder calls
// (RansDecoder::fast_ok: 16 bytes readable) then cover a valid segment to its last byte.
constexpr size_t kPadding = 32;

// The per-value state of FastValueCoder, for the decoding loop.
struct PredictedState {
  int64_t* last;
  int64_t* before;
  uint8_t* history;
  uint8_t* tokens;
  RansModel* models;
};

// The values of a predicted frame. One instance per value coding and prediction order (the
// loop carries no test of either); the rANS decoder is a local, so its state stays in
// registers.
template <bool kPerClass, bool kOrder2>
Status DecodePredictedValues(const uint8_t* data, size_t size, const PredictedState& st, const int* classes,
                             const size_t* slot_of, int64_t* levels, size_t n, const FastValueSink& sink) {
  RansDecoder d;
  if (!d.Start(data, size, size + kPadding)) return BadStart(size);
  int64_t* last = st.last;
  int64_t* before = st.before;
  uint8_t* history = st.history;
  uint8_t* tokens = st.tokens;
  RansModel* models = st.models;
  for (size_t i = 0; i < n; ++i) {
    const size_t s = slot_of[i];
    RansModel& model = models[kPerClass ? static_cast<size_t>(classes[i]) * 16 + tokens[s] : s];
    // far from the end of the segment: unchecked byte reads, branch-free renormalization
    const bool fast = d.fast_ok();
    const int token = fast ? d.GetFast(model) : d.Get(model);
    uint64_t mag;
    uint32_t sign;
    if (token != kFastEscapeToken) [[likely]] {
      // token 0 too, without a branch: 0 raw bits leave the state as it is and give 0, so
      // mag = (2^token >> 1) | 0 = 0 and the sign bit 0
      const uint32_t bits = fast ? d.GetRawFast(token) : d.GetRaw(token);
      mag = ((uint64_t{1} << token) >> 1) | (bits >> 1);
      sign = bits & 1u;
    } else {
      const int k = static_cast<int>(d.GetRaw(5)) + kFastEscapeToken;
      if (k > kFastEscapeToken + kFastMaxEscape) {
        return MakeError(ErrorCode::kCorrupt, "byte " + std::to_string(d.consumed(data)) +
                                                  " of the rANS segment: escape magnitude beyond 32 bits");
      }
      mag = (uint64_t{1} << (k - 1)) | d.GetWide(k - 1);
      sign = d.GetRaw(1);
    }
    // branch-free sign: (mag ^ -sign) + sign
    const uint64_t neg = uint64_t{0} - sign;
    const int64_t r = static_cast<int64_t>((mag ^ neg) + sign);
    d.NextValue();  // value i + 1 runs on the other state
    const int64_t l1 = last[s];
    int64_t predicted = l1;
    if constexpr (kOrder2) {
      predicted = history[s] >= 2 ? 2 * l1 - before[s] : l1;
      history[s] = static_cast<uint8_t>(history[s] < 2 ? history[s] + 1 : 2);
    }
    const int64_t level = predicted + r;
    if (level > kMaxLevel || level < -kMaxLevel) [[unlikely]] {
      return MakeError(ErrorCode::kCorrupt, "byte " + std::to_string(d.consumed(data)) + " of the rANS segment: a decoded level beyond 2^30");
    }
    tokens[s] = static_cast<uint8_t>(token);
    if constexpr (kOrder2) before[s] = l1;  // read by order 2 only
    last[s] = level;
    levels[i] = level;
    // the output value here, off the decoder's dependency chain
    if (sink.values) sink.values[i] = static_cast<double>(level) * sink.steps[i];
  }
  return SegmentEnd(d.Finish(), d.consumed(data), size);
}

}  // namespace

Status FastValueCoder::DecodePredicted(const uint8_t* data, size_t size, int prediction_order, const int* classes,
                                       const size_t* slot_of, int64_t* levels, size_t n, const FastValueSink& sink) {
  // history only matters to order 2 (prediction_order is the header's: fixed for the stream)
  const PredictedState st{last_.data(), before_.data(), history_.data(), token_.data(), models_.data()};
  // decode from a zero-padded copy (a few dozen bytes): no end-of-data test per byte anywhere
  // in a valid segment
  padded_.resize(size + kPadding);
  if (size > 0) std::memcpy(padded_.data(), data, size);
  std::memset(padded_.data() + size, 0, kPadding);
  data = padded_.data();
  const bool per_class = coding_ == kCodingMagnitude;
  if (prediction_order == 2) {
    return per_class ? DecodePredictedValues<true, true>(data, size, st, classes, slot_of, levels, n, sink)
                     : DecodePredictedValues<false, true>(data, size, st, classes, slot_of, levels, n, sink);
  }
  return per_class ? DecodePredictedValues<true, false>(data, size, st, classes, slot_of, levels, n, sink)
                   : DecodePredictedValues<false, false>(data, size, st, classes, slot_of, levels, n, sink);
}

}  // namespace bonestream::codec::bba
