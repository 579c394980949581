// MSB-first bit writer: the bit order of every bonestream and MPEG-4 FBA stream.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace bonestream::codec {

class BitWriter {
 public:
  // Writes the low `count` bits of `value` (0 <= count <= 32), most significant first.
  void WriteBits(uint32_t value, int count);
  void WriteBit(bool bit) { WriteBits(bit ? 1u : 0u, 1); }
  // Unsigned / signed Exp-Golomb (H.264 ue(v) / se(v)); ue values up to 2^32 - 2, se values
  // -(2^31 - 1) .. 2^31 - 1 (INT32_MIN would need ue(2^32), which has no 32-bit code).
  void WriteUe(uint32_t value);
  void WriteSe(int32_t value);
  // Pads with zero bits up to the next byte boundary.
  void AlignZero();
  // Appends whole bytes; the writer must be byte aligned.
  void WriteBytes(const uint8_t* data, size_t size);

  bool byte_aligned() const { return (bit_count_ & 7) == 0; }
  uint64_t bit_count() const { return bit_count_; }
  // Bits left in the current byte before the next boundary (8 when aligned).
  int bits_to_boundary() const { return 8 - static_cast<int>(bit_count_ & 7); }
  // The bytes so far; a partial last byte is padded with zeros.
  const std::vector<uint8_t>& bytes() const { return bytes_; }
  std::vector<uint8_t> TakeBytes() { return std::move(bytes_); }

 private:
  std::vector<uint8_t> bytes_;
  uint64_t bit_count_ = 0;
};

}  // namespace bonestream::codec
