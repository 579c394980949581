#include "bonestream/codec/bit_writer.hpp"

#include <cassert>
#include <cstdint>

namespace bonestream::codec {

void BitWriter::WriteBits(uint32_t value, int count) {
  assert(count >= 0 && count <= 32);
  for (int i = count - 1; i >= 0; --i) {
    const int bit = static_cast<int>((value >> i) & 1u);
    const int in_byte = static_cast<int>(bit_count_ & 7);
    if (in_byte == 0) bytes_.push_back(0);
    if (bit) bytes_.back() = static_cast<uint8_t>(bytes_.back() | (0x80u >> in_byte));
    ++bit_count_;
  }
}

void BitWriter::WriteUe(uint32_t value) {
  const uint64_t v = static_cast<uint64_t>(value) + 1;
  int len = 0;
  while ((v >> (len + 1)) != 0) ++len;
  WriteBits(0, len);
  // len + 1 significant bits of v, written in two parts to stay within 32 bits per call
  if (len + 1 > 32) {
    WriteBits(static_cast<uint32_t>(v >> 32), len + 1 - 32);
    WriteBits(static_cast<uint32_t>(v & 0xffffffffu), 32);
  } else {
    WriteBits(static_cast<uint32_t>(v), len + 1);
  }
}

void BitWriter::WriteSe(int32_t value) {
  // 0, 1, -1, 2, -2, ... -> 0, 1, 2, 3, 4, ...
  assert(value != INT32_MIN);
  const int64_t v = value;
  WriteUe(static_cast<uint32_t>(v > 0 ? 2 * v - 1 : -2 * v));
}

void BitWriter::AlignZero() {
  if (!byte_aligned()) WriteBits(0, bits_to_boundary());
}

void BitWriter::WriteBytes(const uint8_t* data, size_t size) {
  assert(byte_aligned());
  bytes_.insert(bytes_.end(), data, data + size);
  bit_count_ += static_cast<uint64_t>(size) * 8;
}

}  // namespace bonestream::codec
