#include "bonestream/codec/rans_coder.hpp"

#include <algorithm>
#include <cassert>

namespace bonestream::codec {

void RansEncoder::PutWide(uint64_t value, int n) {
  assert(n >= 0 && n <= 64);
  while (n > 0) {
    const int chunk = (n - 1) % kRansMaxRawBits + 1;
    n -= chunk;
    PutRaw(static_cast<uint32_t>((value >> n) & ((uint64_t{1} << chunk) - 1)), chunk);
  }
}

void RansEncoder::Finish(std::vector<uint8_t>* out) {
  uint32_t states[kRansStates] = {kRansLow, kRansLow};
  FinishChained(states, true, out);
}

void RansEncoder::FinishChained(uint32_t states[kRansStates], bool explicit_start, std::vector<uint8_t>* out) {
  // Code backwards, each symbol through its own state; the bytes come out in the reverse of
  // the order the decoder reads them.
  std::vector<uint8_t> rev;
  rev.reserve(ops_.size() + kRansHeadBytes);
  for (size_t i = ops_.size(); i-- > 0;) {
    uint32_t& x = states[ops_[i].lane];
    const uint32_t freq = ops_[i].freq;
    const uint32_t x_max = ((kRansLow >> kRansScaleBits) << 8) * freq;
    while (x >= x_max) {
      rev.push_back(static_cast<uint8_t>(x & 0xff));
      x >>= 8;
    }
    x = ((x / freq) << kRansScaleBits) + (x % freq) + ops_[i].start;
  }
  // state 1, then state 0, least significant byte first: the segment starts with state 0's
  // 4 bytes, most significant first, then state 1's
  for (int k = kRansStates; explicit_start && k-- > 0;) {
    for (int b = 0; b < 4; ++b) rev.push_back(static_cast<uint8_t>(states[k] >> (8 * b)));
  }
  out->insert(out->end(), rev.rbegin(), rev.rend());
  ops_.clear();
  lane_ = 0;
}

}  // namespace bonestream::codec
