#include "bonestream/codec/bit_reader.hpp"

namespace bonestream::codec {

Error BitReader::PastEnd(int wanted) const {
  hit_end_ = true;
  return MakeError(ErrorCode::kTruncated, Where() + "the data ends: " + std::to_string(wanted) +
                                              " more bit(s) expected, " + std::to_string(bits_left()) +
                                              " left of " + std::to_string(origin_ + size_bits_));
}

Result<uint32_t> BitReader::PeekBits(int count) const {
  if (count < 0 || count > 32) return MakeError(ErrorCode::kInvalidArgument, Where() + "bad bit count");
  if (static_cast<uint64_t>(count) > bits_left()) return PastEnd(count);
  uint32_t v = 0;
  uint64_t p = pos_;
  for (int i = 0; i < count; ++i, ++p) {
    v = (v << 1) | ((data_[p >> 3] >> (7 - (p & 7))) & 1u);
  }
  return v;
}

Result<uint32_t> BitReader::ReadBits(int count) {
  auto v = PeekBits(count);
  if (v.ok()) pos_ += static_cast<uint64_t>(count);
  return v;
}

Result<bool> BitReader::ReadBit() {
  if (bits_left() == 0) return PastEnd(1);
  const bool bit = (data_[pos_ >> 3] >> (7 - (pos_ & 7))) & 1u;
  ++pos_;
  return bit;
}

Result<uint32_t> BitReader::ReadUe() {
  const uint64_t start = pos_;
  int zeros = 0;
  // A code that runs past the end is not consumed: the position stays where it was.
  for (;;) {
    auto b = ReadBit();
    if (!b.ok()) {
      pos_ = start;
      return b.error();
    }
    if (*b) break;
    if (++zeros > 32) {
      pos_ = start;
      return MakeError(ErrorCode::kCorrupt, Where() + "Exp-Golomb code with more than 32 leading zeros");
    }
  }
  uint64_t v = 1;
  for (int i = 0; i < zeros; ++i) {
    auto b = ReadBit();
    if (!b.ok()) {
      pos_ = start;
      return b.error();
    }
    v = (v << 1) | (*b ? 1u : 0u);
  }
  v -= 1;
  if (v > 0xfffffffeull) {
    pos_ = start;
    return MakeError(ErrorCode::kCorrupt, Where() + "Exp-Golomb value over 2^32-2");
  }
  return static_cast<uint32_t>(v);
}

Result<int32_t> BitReader::ReadSe() {
  auto u = ReadUe();
  if (!u.ok()) return u.error();
  const int64_t k = *u;
  const int64_t v = (k & 1) ? (k + 1) / 2 : -(k / 2);
  if (v > INT32_MAX || v < INT32_MIN) return MakeError(ErrorCode::kCorrupt, Where() + "signed Exp-Golomb overflow");
  return static_cast<int32_t>(v);
}

Status BitReader::Skip(uint64_t bits) {
  if (bits > bits_left()) return PastEnd(static_cast<int>(bits > 0x7fffffff ? 0x7fffffff : bits));
  pos_ += bits;
  return Status::Ok();
}

Status BitReader::Rewind(uint64_t bits) {
  if (bits > pos_) return MakeError(ErrorCode::kCorrupt, Where() + "cannot move back before the start");
  pos_ -= bits;
  return Status::Ok();
}

void BitReader::AlignToByte() {
  const uint64_t aligned = (pos_ + 7) & ~uint64_t{7};
  if (aligned > size_bits_) hit_end_ = true;
  pos_ = aligned > size_bits_ ? size_bits_ : aligned;
}

}  // namespace bonestream::codec
