// BitWriter / BitReader, reviewed from outside: bit order, Exp-Golomb codes written out by
// hand, extremes, reads past the end (error, no advance) and Rewind.
#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "bonestream/codec/bit_reader.hpp"
#include "bonestream/codec/bit_writer.hpp"

namespace bonestream::codec {
namespace {

// The written bits as a '0'/'1' string (bit_count bits).
std::string BitString(const BitWriter& w) {
  std::string s;
  for (uint64_t i = 0; i < w.bit_count(); ++i) s.push_back(((w.bytes()[i / 8] >> (7 - i % 8)) & 1) ? '1' : '0');
  return s;
}

TEST(BitWriterTest, MsbFirstLayoutAndPadding) {
  BitWriter w;
  w.WriteBits(0b101, 3);
  w.WriteBits(0xF, 4);
  w.WriteBit(true);
  w.WriteBits(0x3, 2);
  ASSERT_EQ(w.bytes().size(), 2u);
  EXPECT_EQ(w.bytes()[0], 0xBF);  // 101 1111 1
  EXPECT_EQ(w.bytes()[1], 0xC0);  // 11 + zero padding
  EXPECT_EQ(w.bit_count(), 10u);
  EXPECT_FALSE(w.byte_aligned());
  EXPECT_EQ(w.bits_to_boundary(), 6);
  w.AlignZero();
  EXPECT_TRUE(w.byte_aligned());
  EXPECT_EQ(w.bit_count(), 16u);
  EXPECT_EQ(w.bits_to_boundary(), 8);
  w.AlignZero();  // no-op when aligned
  EXPECT_EQ(w.bit_count(), 16u);
  const uint8_t raw[2] = {0x12, 0x34};
  w.WriteBytes(raw, 2);
  EXPECT_EQ(w.bit_count(), 32u);
  EXPECT_EQ(w.bytes()[2], 0x12);
  EXPECT_EQ(w.bytes()[3], 0x34);
  w.WriteBits(0xDEADBEEF, 32);
  w.WriteBits(0, 0);  // zero bits: nothing
  EXPECT_EQ(w.bit_count(), 64u);
  EXPECT_EQ(w.bytes()[4], 0xDE);
  EXPECT_EQ(w.bytes()[7], 0xEF);
  // only the low `count` bits are written
  BitWriter m;
  m.WriteBits(0xFFFFFFF0u | 0x5u, 3);
  EXPECT_EQ(BitString(m), "101");
}

TEST(BitWriterTest, ExpGolombCodesByHand) {
  const std::vector<std::pair<uint32_t, std::string>> ue = {
      {0, "1"}, {1, "010"}, {2, "011"}, {3, "00100"}, {6, "00111"}, {7, "0001000"}, {14, "0001111"}, {15, "000010000"}};
  for (const auto& [v, code] : ue) {
    BitWriter w;
    w.WriteUe(v);
    EXPECT_EQ(BitString(w), code) << v;
  }
  const std::vector<std::pair<int32_t, std::string>> se = {
      {0, "1"}, {1, "010"}, {-1, "011"}, {2, "00100"}, {-2, "00101"}, {3, "00110"}, {-3, "00111"}};
  for (const auto& [v, code] : se) {
    BitWriter w;
    w.WriteSe(v);
    EXPECT_EQ(BitString(w), code) << v;
  }
  // the largest ue: 2^32 - 2 -> code number + 1 = 2^32 - 1 (32 ones) after 31 zeros
  BitWriter w;
  w.WriteUe(0xFFFFFFFEu);
  EXPECT_EQ(w.bit_count(), 63u);
  EXPECT_EQ(BitString(w), std::string(31, '0') + std::string(32, '1'));
  // 2^31 - 1 -> 2^31: 31 zeros, 1, 31 zeros
  BitWriter h;
  h.WriteUe(0x7FFFFFFFu);
  EXPECT_EQ(BitString(h), std::string(31, '0') + "1" + std::string(31, '0'));
}

TEST(BitIoTest, RoundTripsRandomFieldsAndExtremes) {
  std::mt19937_64 rng(42);
  BitWriter w;
  struct Item {
    int kind;  // 0 bits, 1 ue, 2 se
    int count;
    uint32_t u;
    int32_t s;
  };
  std::vector<Item> items;
  const std::vector<uint32_t> ue_extremes = {0, 1, 2, 0x7FFFFFFFu, 0x80000000u, 0xFFFFFFFDu, 0xFFFFFFFEu};
  const std::vector<int32_t> se_extremes = {0, 1, -1, std::numeric_limits<int32_t>::max(),
                                            -std::numeric_limits<int32_t>::max(), 1 << 30, -(1 << 30)};
  for (uint32_t v : ue_extremes) items.push_back({1, 0, v, 0});
  for (int32_t v : se_extremes) items.push_back({2, 0, 0, v});
  for (int i = 0; i < 3000; ++i) {
    const int kind = static_cast<int>(rng() % 3);
    const int count = static_cast<int>(rng() % 33);
    const uint32_t u = static_cast<uint32_t>(rng()) >> (rng() % 32);
    const int32_t s = static_cast<int32_t>(static_cast<uint32_t>(rng()) >> (1 + rng() % 31)) * ((rng() & 1) ? 1 : -1);
    const uint32_t mask = count == 32 ? 0xFFFFFFFFu : ((1u << count) - 1u);
    items.push_back({kind, count, kind == 0 ? (u & mask) : (u == 0xFFFFFFFFu ? 0u : u), s});
  }
  for (const Item& it : items) {
    if (it.kind == 0) w.WriteBits(it.u, it.count);
    if (it.kind == 1) w.WriteUe(it.u);
    if (it.kind == 2) w.WriteSe(it.s);
  }
  const uint64_t total = w.bit_count();
  BitReader r(w.bytes().data(), w.bytes().size());
  for (const Item& it : items) {
    if (it.kind == 0) {
      Result<uint32_t> v = r.ReadBits(it.count);
      ASSERT_TRUE(v.ok());
      EXPECT_EQ(*v, it.u);
    } else if (it.kind == 1) {
      Result<uint32_t> v = r.ReadUe();
      ASSERT_TRUE(v.ok()) << v.error().ToString();
      EXPECT_EQ(*v, it.u);
    } else {
      Result<int32_t> v = r.ReadSe();
      ASSERT_TRUE(v.ok()) << v.error().ToString();
      EXPECT_EQ(*v, it.s);
    }
  }
  EXPECT_EQ(r.position(), total);
}

TEST(BitReaderTest, ReadingPastTheEndErrorsAndDoesNotAdvance) {
  const uint8_t data[2] = {0xA5, 0x0F};
  BitReader r(data, 2);
  EXPECT_EQ(r.size_bits(), 16u);
  ASSERT_TRUE(r.ReadBits(5).ok());
  Result<uint32_t> big = r.ReadBits(12);
  ASSERT_FALSE(big.ok());
  EXPECT_EQ(big.error().code, ErrorCode::kTruncated);
  EXPECT_NE(big.error().message.find("bit 5"), std::string::npos) << big.error().message;
  EXPECT_EQ(r.position(), 5u);
  EXPECT_FALSE(r.PeekBits(12).ok());
  EXPECT_FALSE(r.Skip(12).ok());
  EXPECT_EQ(r.position(), 5u);
  // exactly to the end is fine; then every read fails
  Result<uint32_t> rest = r.ReadBits(11);
  ASSERT_TRUE(rest.ok());
  EXPECT_EQ(*rest, 0x50Fu & 0x7FFu);  // 0xA50F low 11 bits
  EXPECT_EQ(r.bits_left(), 0u);
  EXPECT_FALSE(r.ReadBit().ok());
  EXPECT_FALSE(r.ReadBits(1).ok());
  EXPECT_FALSE(r.ReadUe().ok());
  EXPECT_FALSE(r.ReadSe().ok());
  EXPECT_EQ(r.position(), 16u);
  Result<uint32_t> zero = r.ReadBits(0);
  ASSERT_TRUE(zero.ok());
  EXPECT_EQ(*zero, 0u);
  // bad counts
  EXPECT_FALSE(r.PeekBits(33).ok());
  EXPECT_FALSE(r.PeekBits(-1).ok());
  // an empty reader
  BitReader empty;
  EXPECT_FALSE(empty.ReadBit().ok());
  EXPECT_FALSE(empty.ReadUe().ok());
  EXPECT_EQ(empty.position(), 0u);
}

TEST(BitReaderTest, TruncatedAndOverlongExpGolomb) {
  {
    // ue(7) = 0001000 cut after 5 bits: the code is not consumed
    const uint8_t data[1] = {0b00010000};
    BitReader r(data, 1);
    ASSERT_TRUE(r.ReadBits(3).ok());  // now "10000" remain: prefix "1", value 0 -> ok
    Result<uint32_t> v = r.ReadUe();
    ASSERT_TRUE(v.ok());
    EXPECT_EQ(*v, 0u);
    BitReader r2(data, 1);
    ASSERT_TRUE(r2.ReadBits(4).ok());  // "0000": no terminating 1
    const uint64_t before = r2.position();
    EXPECT_FALSE(r2.ReadUe().ok());
    EXPECT_EQ(r2.position(), before);
  }
  {
    // 3 leading zeros, then 1, then only 2 of the 3 suffix bits
    BitWriter w;
    w.WriteBits(0b000110, 6);
    BitReader r(w.bytes().data(), 1);  // 8 bits: 000110 00 -> suffix "100" complete
    Result<uint32_t> v = r.ReadUe();
    ASSERT_TRUE(v.ok());
    EXPECT_EQ(*v, 0b1100u - 1u);
    const uint8_t cut[1] = {0b00000001};  // 7 zeros, 1, no suffix at all
    BitReader r2(cut, 1);
    EXPECT_FALSE(r2.ReadUe().ok());
    EXPECT_EQ(r2.position(), 0u);
  }
  {
    // 33 leading zeros: corrupt, position unchanged
    std::vector<uint8_t> z(8, 0);
    z[5] = 0x80;
    BitReader r(z.data(), z.size());
    Result<uint32_t> v = r.ReadUe();
    ASSERT_FALSE(v.ok());
    EXPECT_EQ(v.error().code, ErrorCode::kCorrupt);
    EXPECT_EQ(r.position(), 0u);
  }
  {
    // 32 leading zeros and a 33-bit value of 2^33 - 1 -> ue = 2^32 - 1: over the limit
    BitWriter w;
    w.WriteBits(0, 32);
    w.WriteBits(1, 1);
    w.WriteBits(0xFFFFFFFFu, 32);
    BitReader r(w.bytes().data(), w.bytes().size());
    EXPECT_FALSE(r.ReadUe().ok());
  }
}

TEST(BitReaderTest, RewindSkipAlign) {
  BitWriter w;
  for (int i = 0; i < 8; ++i) w.WriteBits(static_cast<uint32_t>(i), 5);
  BitReader r(w.bytes().data(), w.bytes().size());
  ASSERT_TRUE(r.Skip(10).ok());
  EXPECT_EQ(*r.ReadBits(5), 2u);
  ASSERT_TRUE(r.Rewind(10).ok());
  EXPECT_EQ(r.position(), 5u);
  EXPECT_EQ(*r.ReadBits(5), 1u);
  EXPECT_EQ(*r.PeekBits(5), 2u);
  EXPECT_EQ(r.position(), 10u);
  EXPECT_FALSE(r.Rewind(11).ok());
  EXPECT_EQ(r.position(), 10u);
  ASSERT_TRUE(r.Rewind(10).ok());
  EXPECT_EQ(r.position(), 0u);
  EXPECT_TRUE(r.Rewind(0).ok());
  ASSERT_TRUE(r.Skip(3).ok());
  r.AlignToByte();
  EXPECT_EQ(r.position(), 8u);
  EXPECT_TRUE(r.byte_aligned());
  r.AlignToByte();
  EXPECT_EQ(r.position(), 8u);
  ASSERT_TRUE(r.Skip(r.bits_left()).ok());
  r.AlignToByte();  // at the end: stays there
  EXPECT_EQ(r.position(), r.size_bits());
}

}  // namespace
}  // namespace bonestream::codec
