// MSB-first bit reader over a byte span. Reading past the end is never performed: the
// reader returns an error naming the bit offset, and stays at the end.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "bonestream/codec/status.hpp"

namespace bonestream::codec {

class BitReader {
 public:
  BitReader() = default;
  BitReader(const uint8_t* data, size_t size) : data_(data), size_bits_(static_cast<uint64_t>(size) * 8) {}

  // Reads `count` bits (0..32), most significant first.
  Result<uint32_t> ReadBits(int count);
  Result<bool> ReadBit();
  // The next bit (0/1), or -1 at the end of the data (then the position does not move):
  // the arithmetic decoder's hot path.
  int ReadBitOrEnd() {
    if (pos_ >= size_bits_) return -1;
    const int bit = (data_[pos_ >> 3] >> (7 - (pos_ & 7))) & 1;
    ++pos_;
    return bit;
  }
  // Peeks without consuming; past-the-end bits are an error.
  Result<uint32_t> PeekBits(int count) const;
  Result<uint32_t> ReadUe();   // Exp-Golomb, at most 32 leading zeros
  Result<int32_t> ReadSe();
  Status Skip(uint64_t bits);
  // Moves the position back by `bits` (the FBA decoder's 14-bit rewind). Fails before 0.
  Status Rewind(uint64_t bits);
  void AlignToByte();  // skips to the next byte boundary (no-op when aligned)

  uint64_t position() const { return pos_; }
  uint64_t size_bits() const { return size_bits_; }
  uint64_t bits_left() const { return size_bits_ - pos_; }
  bool byte_aligned() const { return (pos_ & 7) == 0; }

  // "bit 1234: " — the prefix of every error this reader makes.
  std::string Where() const { return "bit " + std::to_string(pos_) + ": "; }

 private:
  Error PastEnd(int wanted) const;
  const uint8_t* data_ = nullptr;
  uint64_t size_bits_ = 0;
  uint64_t pos_ = 0;
};

}  // namespace bonestream::codec
