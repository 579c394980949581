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
  slots_.resize(slots);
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
    Slot& st = slots_[s];
    const int64_t r = levels[i] - Predict(prediction_order, st.last, st.before, static_cast<uint8_t>(st.history));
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
    st.token = static_cast<uint32_t>(token);
    st.before = st.last;
    st.last = levels[i];
    if (st.history < 2) ++st.history;
  }
}

Status FastValueCoder::DecodeIntra(const uint8_t* data, size_t size, const BbaHeader& h, const int* classes, int64_t* levels,
                                   size_t n, uint32_t* carry_out) {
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
  return SegmentEnd(carry_out ? d.FinishCarry(n, carry_out) : d.Finish(), d.consumed(data), size);
}

namespace {

// Zero bytes after the padded copy of a predicted frame's segment: the fast decoder calls
// (RansDecoder::fast_ok: 16 bytes readable) then cover a valid segment to its last byte.
constexpr size_t kPadding = 32;

// The values of a predicted frame. One instance per value coding and prediction order (the
// loop carries no test of either); the rANS decoder is a local, so its state stays in
// registers. Every array is reached through one pointer (few live registers: the loop
// keeps the two states, the read position and its pointers in registers).
template <bool kPerClass, bool kOrder2, typename SlotT>
Status DecodePredictedValues(const uint8_t* data, size_t size, SlotT* slots, RansModel* models, const FastValueKey* keys,
                             double* values, size_t n, const uint32_t* carry_in, uint32_t* carry_out) {
  RansDecoder d;
  if (carry_in) {
    d.StartChained(data, size, size + kPadding, carry_in);
  } else if (!d.Start(data, size, size + kPadding)) {
    return BadStart(size);
  }
  for (size_t i = 0; i < n; ++i) {
    const FastValueKey& key = keys[i];
    SlotT& slot = slots[key.slot];
    RansModel& model = models[kPerClass ? key.class_models + slot.token : key.slot];
    // far from the end of the segment: unchecked byte reads, branch-free renormalization
    uint32_t bits = 0;
    int token;
    if (d.fast_ok()) [[likely]] {
      // the token and its raw bits in one step (GetFast then GetRawFast)
      token = d.GetTokenAndRawFast(model, kFastEscapeToken, &bits);
    } else {
      token = d.Get(model);
      if (token != kFastEscapeToken) bits = d.GetRaw(token);
    }
    uint64_t mag;
    uint32_t sign;
    if (token != kFastEscapeToken) [[likely]] {
      // token 0 too, without a branch: 0 raw bits leave the state as it is and give 0, so
      // mag = (2^token >> 1) | 0 = 0 and the sign bit 0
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
    const int64_t l1 = slot.last;
    int64_t predicted = l1;
    if constexpr (kOrder2) {
      predicted = slot.history >= 2 ? 2 * l1 - slot.before : l1;
      slot.history = slot.history < 2 ? slot.history + 1 : 2;
    }
    const int64_t level = predicted + r;
    if (level > kMaxLevel || level < -kMaxLevel) [[unlikely]] {
      return MakeError(ErrorCode::kCorrupt, "byte " + std::to_string(d.consumed(data)) + " of the rANS segment: a decoded level beyond 2^30");
    }
    slot.token = static_cast<uint32_t>(token);
    if constexpr (kOrder2) slot.before = l1;  // read by order 2 only
    slot.last = level;
    // the output value here, off the decoder's dependency chain
    values[i] = static_cast<double>(level) * key.step;
  }
  return SegmentEnd(carry_out ? d.FinishCarry(n, carry_out) : d.Finish(), d.consumed(data), size);
}

}  // namespace

Status FastValueCoder::DecodePredicted(const uint8_t* data, size_t size, int prediction_order, const FastValueKey* keys,
                                       double* values, size_t n, const uint32_t* carry_in, uint32_t* carry_out) {
  // history only matters to order 2 (prediction_order is the header's: fixed for the stream)
  // decode from a zero-padded copy (a few dozen bytes): no end-of-data test per byte anywhere
  // in a valid segment
  padded_.resize(size + kPadding);
  if (size > 0) std::memcpy(padded_.data(), data, size);
  std::memset(padded_.data() + size, 0, kPadding);
  data = padded_.data();
  const bool per_class = coding_ == kCodingMagnitude;
  Slot* slots = slots_.data();
  RansModel* models = models_.data();
  if (prediction_order == 2) {
    return per_class ? DecodePredictedValues<true, true>(data, size, slots, models, keys, values, n, carry_in, carry_out)
                     : DecodePredictedValues<false, true>(data, size, slots, models, keys, values, n, carry_in, carry_out);
  }
  return per_class ? DecodePredictedValues<true, false>(data, size, slots, models, keys, values, n, carry_in, carry_out)
                   : DecodePredictedValues<false, false>(data, size, slots, models, keys, values, n, carry_in, carry_out);
}

}  // namespace bonestream::codec::bba
