// The reference FBA encoder's bit string: bits kept one per element, MSB-first fields, so
// planes can be written separately and assembled (stuffing and start codes depend on where a
// plane lands). Favours clarity over speed. Not codec/'s BitWriter.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace bonestream::conformance::reference_fba {

class RefBits {
 public:
  void Bit(bool b) { bits_.push_back(b ? 1 : 0); }
  // `count` bits of `value`, most significant first.
  void Field(uint32_t value, int count) {
    for (int i = count - 1; i >= 0; --i) Bit(((value >> i) & 1u) != 0);
  }
  void Append(const RefBits& other) { bits_.insert(bits_.end(), other.bits_.begin(), other.bits_.end()); }
  size_t size() const { return bits_.size(); }
  bool at(size_t i) const { return bits_[i] != 0; }

  // next_start_code() stuffing (sheet §3): aligned: 0111 1111; else 0 then 1s to the boundary.
  void StartCodeStuffing() {
    const size_t left = 8 - bits_.size() % 8;  // 8 when aligned
    Bit(false);
    for (size_t i = 1; i < left; ++i) Bit(true);
  }

  // The 32 bits the byte-aligned look-ahead (sheet §3) sees from bit position p, or
  // 0xFFFFFFFF when they run past the end.
  uint32_t LookAhead(size_t p) const {
    const size_t slot = p % 8 == 0 ? p + 8 : (p / 8 + 1) * 8;
    if (slot + 32 > bits_.size()) return 0xFFFFFFFFu;
    uint32_t v = 0;
    for (size_t i = 0; i < 32; ++i) v = (v << 1) | bits_[slot + i];
    return v;
  }

  // Bytes, the last one padded with 0 bits.
  std::vector<uint8_t> Bytes() const {
    std::vector<uint8_t> out((bits_.size() + 7) / 8, 0);
    for (size_t i = 0; i < bits_.size(); ++i) {
      if (bits_[i]) out[i / 8] = static_cast<uint8_t>(out[i / 8] | (0x80u >> (i % 8)));
    }
    return out;
  }

 private:
  std::vector<uint8_t> bits_;
};

}  // namespace bonestream::conformance::reference_fba
