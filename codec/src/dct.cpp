#include "bonestream/codec/dct.hpp"

#include <string>

namespace bonestream::codec {

Result<DctCoefficients> ForwardDct(const DctSamples& x) {
  for (int n = 0; n < kDctSegmentLength; ++n) {
    const int32_t v = x[static_cast<size_t>(n)];
    if (v > kDctMaxSample || v < -kDctMaxSample) {
      return MakeError(ErrorCode::kOutOfRange, "DCT sample " + std::to_string(n) + " = " + std::to_string(v) +
                                                   ": expected |sample| <= " + std::to_string(kDctMaxSample));
    }
  }
  DctCoefficients out{};
  for (size_t k = 0; k < kDctSegmentLength; ++k) {
    int64_t sum = 0;
    for (size_t n = 0; n < kDctSegmentLength; ++n) sum += int64_t{kDctBasis[k][n]} * x[n];
    out[k] = DctRoundShift(sum, kDctBasisBits - kDctFractionBits);
  }
  return out;
}

Result<DctSamples> InverseDct(const DctCoefficients& coefficients) {
  for (int k = 0; k < kDctSegmentLength; ++k) {
    const int64_t c = coefficients[static_cast<size_t>(k)];
    if (c > kDctMaxCoefficient || c < -kDctMaxCoefficient) {
      return MakeError(ErrorCode::kCorrupt, "DCT coefficient " + std::to_string(k) + " = " + std::to_string(c) +
                                                " (1/16 units): expected |coefficient| <= 2^31");
    }
  }
  DctSamples out{};
  for (size_t n = 0; n < kDctSegmentLength; ++n) {
    int64_t sum = 0;
    for (size_t k = 0; k < kDctSegmentLength; ++k) sum += int64_t{kDctBasis[k][n]} * coefficients[k];
    out[n] = static_cast<int32_t>(DctRoundShift(sum, kDctBasisBits + kDctFractionBits));
  }
  return out;
}

DctSamples PadDctSegment(const int32_t* samples, int length) {
  DctSamples out{};
  if (length <= 0) return out;
  if (length > kDctSegmentLength) length = kDctSegmentLength;
  for (int n = 0; n < kDctSegmentLength; ++n) {
    out[static_cast<size_t>(n)] = samples[n < length ? n : length - 1];
  }
  return out;
}

}  // namespace bonestream::codec
