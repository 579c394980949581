#include "bonestream/codec/quantizer.hpp"

namespace bonestream::codec {

int64_t FbaQuantize(int64_t x, int64_t q) {
  if (q == 0) return x;
  const int64_t half = q / 2;
  const int64_t ax = x < 0 ? -x : x;
  if (ax <= half) return 0;
  const int64_t level = (ax + half) / q;
  return x < 0 ? -level : level;
}

}  // namespace bonestream::codec
