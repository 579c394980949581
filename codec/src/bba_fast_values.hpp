// Internal: the values() segment of a predictive-mode unit under the rANS entropy coder
// (entropy_coder 1, SPEC.md §10.3), encoder and decoder. The state of an intra period is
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

// Where DecodePredicted also puts the values level * step (when `values` is not null),
// computed in the decoding loop, off the rANS decoder's dependency chain.
struct FastValueSink {
  const double* steps = nullptr;
  double* values = nullptr;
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
  // until the next Begin.
  Status DecodeIntra(const uint8_t* data, size_t size, const BbaHeader& h, const int* classes, int64_t* levels, size_t n);
  // Optionally also gives sink.values[i] = levels[i] * sink.steps[i] (FastValueSink).
  Status DecodePredicted(const uint8_t* data, size_t size, int prediction_order, const int* classes, const size_t* slot_of,
                         int64_t* levels, size_t n, const FastValueSink& sink = {});

 private:
  RansModel& ModelFor(int cls, size_t slot) {
    return models_[coding_ == kCodingMagnitude ? static_cast<size_t>(cls) * 16 + token_[slot] : slot];
  }
  void Start(size_t slot, int64_t level) {
    last_[slot] = before_[slot] = level;
    history_[slot] = 1;
    token_[slot] = 0;
  }

  ValueCoding coding_ = kCodingMagnitude;
  std::vector<int64_t> last_;
  std::vector<int64_t> before_;
  std::vector<uint8_t> history_;  // levels since the intra frame, saturating at 2 (the decoder
                                  // counts them under prediction order 2 only)
  std::vector<uint8_t> token_;    // the token of the value's last residual (0 after intra)
  std::vector<RansModel> models_;
  std::vector<uint8_t> padded_;  // scratch: a predicted segment + zero padding (decoder)
};

}  // namespace bonestream::codec::bba
