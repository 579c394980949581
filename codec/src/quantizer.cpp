#include "bonestream/codec/quantizer.hpp"

namespace bonestream::codec {

int64_t FbaQuantize(int64_t x, int64_t q) {
  if (q == 0) return x;
  // Unsigned magnitudes, so that x = INT64_MIN has no overflow.
  const uint64_t uq = static_cast<uint64_t>(q);
  const uint64_t half = uq / 2;
  const uint64_t ax = x < 0 ? 0 - static_cast<uint64_t>(x) : static_cast<uint64_t>(x);
  if (ax <= half) return 0;
  const uint64_t level = (ax + half) / uq;  // ax <= 2^63 and half < 2^62: no wrap
  // level <= 2^63 only for x = INT64_MIN, q = 1: -(level - 1) - 1 stays in range
  return x < 0 ? -static_cast<int64_t>(level - 1) - 1 : static_cast<int64_t>(level);
}

}  // namespace bonestream::codec
