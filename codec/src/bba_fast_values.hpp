// Internal: the values() segment of a predictive-mode unit under the rANS entropy coder
// (entropy_coder 1 and 2, SPEC.md §10.3), encoder and decoder. The state of an intra period is
// kept per slot in flat arrays (the decoder's steady state allocates nothing).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "bba_syntax.hpp"
#include "bonestream/codec/bba_stream.hpp"
#include "bonestream/codec/rans_coder.hpp"
#include "bonestream/codec/status.hpp"

namespace bonestream::codec::bba {

// Tokens: 0 for a zero residual, k = 1..14 for |r| of bit length k (then k raw bits: the
// k - 1 bits of |r| below its leading one, then the sign), 15 an escape (5 raw bits
// k - 15, the k - 1 low bits of |r| as wide raw bits, the sign).
inline constexpr int kFastEscapeToken = 15;
inline constexpr int kFastMaxEscape = 17;  // k <= 32

// What the predicted-frame decoder needs of value i of a mask (one array, built when the
// mask changes): its slot, its class's first model (class * 16: the per-class contexts of
// kCodingMagnitude) and its step.
struct FastValueKey {
  double step = 0;
  uint32_t slot = 0;
  uint32_t class_models = 0;
};

class FastValueCoder {
 public:
  // An intra frame of `slots` values; coding kCodingMagnitude (per class x previous token
  // contexts) or kCodingMagnitudePerValue (one model per value).
  void Begin(size_t slots, ValueCoding coding);
  bool Accepts(ValueCoding coding) const { return coding == kCodingMagnitude || coding == kCodingMagnitudePerValue; }

  // Encoder. `classes[i]` is the class of value i; slots are 0..n-1 in intra frames.
  void EncodeIntra(RansEncoder& e, const BbaHeader& h, const int* classes, const int64_t* levels, size_t n);
  // `slot_of[i]` is the slot of value i of a predicted frame.
  void EncodePredicted(RansEncoder& e, int prediction_order, const int* classes, const size_t* slot_of,
                       const int64_t* levels, size_t n);

  // Decoder: the segment is exactly [data, data + size). On error the state is unusable
  // until the next Begin. Chained states (entropy_coder 2, SPEC.md §10.2): `carry_in` null:
  // the segment starts with its 8 explicit bytes, else with X[0], X[1] = carry_in[0..1];
  // `carry_out` null: the final states must be 2^23, else they are stored there.
  Status DecodeIntra(const uint8_t* data, size_t size, const BbaHeader& h, const int* classes, int64_t* levels, size_t n,
                     uint32_t* carry_out = nullptr);
  // Gives values[i] = level_i * keys[i].step (the decoded levels themselves stay in the
  // slots' state).
  Status DecodePredicted(const uint8_t* data, size_t size, int prediction_order, const FastValueKey* keys, double* values,
                         size_t n, const uint32_t* carry_in = nullptr, uint32_t* carry_out = nullptr);

 private:
  RansModel& ModelFor(int cls, size_t slot) {
    return models_[coding_ == kCodingMagnitude ? static_cast<size_t>(cls) * 16 + slots_[slot].token : slot];
  }
  void Start(size_t slot, int64_t level) { slots_[slot] = {level, level, 0, 1}; }

  // The state of one value of the intra period (one struct: the decoding loop reaches it
  // through one pointer; no byte-sized fields, whose stores could alias anything).
  struct Slot {
    int64_t last;
    int64_t before;
    uint32_t token;    // the token of the value's last residual (0 after intra)
    uint32_t history;  // levels since the intra frame, saturating at 2 (the decoder counts
                       // them under prediction order 2 only)
  };
  ValueCoding coding_ = kCodingMagnitude;
  std::vector<Slot> slots_;
  std::vector<RansModel> models_;
  std::vector<uint8_t> padded_;  // scratch: a predicted segment + zero padding (decoder)
};

}  // namespace bonestream::codec::bba
