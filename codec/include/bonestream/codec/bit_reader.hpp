// MSB-first bit reader over a byte span. Reading past the end is never performed: the
// reader returns an error naming the bit offset, and stays at the end. Every attempt to
// read or peek past the end is remembered (hit_end()): a push decoder that holds only the
// bytes received so far uses it to tell "needs more bytes" from a decoded result.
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
  // `data` starts `origin_bits` into a longer stream: positions in messages are the stream's.
  BitReader(const uint8_t* data, size_t size, uint64_t origin_bits)
      : data_(data), size_bits_(static_cast<uint64_t>(size) * 8), origin_(origin_bits) {}

  // Reads `count` bits (0..32), most significant first.
  Result<uint32_t> ReadBits(int count);
  Result<bool> ReadBit();
  // The next bit (0/1), or -1 at the end of the data (then the position does not move):
  // the arithmetic decoder's hot path.
  int ReadBitOrEnd() {
    if (pos_ >= size_bits_) {
      hit_end_ = true;
      return -1;
    }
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

  // True once anything wanted a bit past the end (a failed read, peek or skip, a clamped
  // alignment, ReadBitOrEnd's -1, or NoteEnd()). Copies carry the flag.
  bool hit_end() const { return hit_end_; }
  // Records that a look-ahead made on a copy of this reader needed bits past the end.
  void NoteEnd() const { hit_end_ = true; }

  // "bit 1234: " — the prefix of every error this reader makes (position in the stream).
  std::string Where() const { return "bit " + std::to_string(origin_ + pos_) + ": "; }

 private:
  Error PastEnd(int wanted) const;
  const uint8_t* data_ = nullptr;
  uint64_t size_bits_ = 0;
  uint64_t pos_ = 0;
  uint64_t origin_ = 0;
  mutable bool hit_end_ = false;
};

}  // namespace bonestream::codec
