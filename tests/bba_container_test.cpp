// The .bba container: chunk layout, CRC, index, seeking, and every kind of damage.
#include <gtest/gtest.h>

#include "bonestream/codec/bba_container.hpp"
#include "bonestream/codec/crc32.hpp"

using namespace bonestream;
using namespace bonestream::codec;

namespace {

BbaFile MakeFile() {
  BbaFile file;
  BbaHeader& h = file.header;
  h.frame_rate = 25;
  h.intra_period = 5;
  h.step.fill(1e-3);
  h.bones = {{0, 0}, {7, 1}};
  std::vector<BbaSourceFrame> frames(12);
  for (size_t f = 0; f < frames.size(); ++f) {
    frames[f].frame_number = static_cast<uint32_t>(f * 2);  // every other frame: KeyFrameIndex 1
    frames[f].bones.assign(2, BoneValues{});
    frames[f].bones[0][kTy] = 0.1 * static_cast<double>(f);
    frames[f].bones[1][kRb] = 0.05 * static_cast<double>(f);
    frames[f].mask.bones = {{0, 0x0002}, {1, 0x0010}};
  }
  auto units = BbaEncoder().Encode(&h, frames);
  EXPECT_TRUE(units.ok());
  file.units = std::move(*units);
  file.model.type = BbaModelType::kSkeleton;
  file.model.bytes = {1, 2, 3};
  return file;
}

}  // namespace

TEST(Crc32, KnownValue) {
  const char* s = "123456789";
  EXPECT_EQ(Crc32(reinterpret_cast<const uint8_t*>(s), 9), 0xCBF43926u);  // the standard check value
}

TEST(BbaContainer, RoundTrip) {
  const BbaFile file = MakeFile();
  const auto bytes = SerializeBbaFile(file);
  auto back = ParseBbaFile(bytes.data(), bytes.size(), "t.bba");
  ASSERT_TRUE(back.ok()) << back.error().ToString();
  EXPECT_EQ(SerializeBbaFile(*back), bytes);
  EXPECT_EQ(back->model.bytes, file.model.bytes);
  ASSERT_EQ(back->units.size(), 12u);
  EXPECT_EQ(back->units[11].frame_number, 22u);
  const auto index = back->IntraUnits();
  ASSERT_EQ(index.size(), 4u);  // intra at frames 0, 6, 12, 18: the first key frame >= 5 frames after the last intra
  EXPECT_EQ(back->SeekUnit(0), 0u);
  EXPECT_EQ(back->SeekUnit(11), index[1].unit);
  auto all = DecodeBbaUnits(*back);
  ASSERT_TRUE(all.ok());
  EXPECT_EQ(all->size(), 23u);  // 12 key frames + 11 interpolated
  EXPECT_TRUE((*all)[1].interpolated);
  EXPECT_NEAR((*all)[1].bones[0][kTy], 0.05, 1e-3);
  auto tail = DecodeBbaUnits(*back, back->SeekUnit(11));
  ASSERT_TRUE(tail.ok());
  EXPECT_EQ(tail->front().frame_number, index[1].frame_number);
  EXPECT_EQ(tail->back().bones, all->back().bones);
}

TEST(BbaContainer, EveryTruncationFails) {
  const auto bytes = SerializeBbaFile(MakeFile());
  for (size_t n = 0; n < bytes.size(); ++n) {
    auto r = ParseBbaFile(bytes.data(), n, "t.bba");
    EXPECT_FALSE(r.ok()) << "length " << n;
  }
}

TEST(BbaContainer, EveryBitFlipIsCaught) {
  const auto bytes = SerializeBbaFile(MakeFile());
  for (size_t i = 0; i < bytes.size(); ++i) {
    auto copy = bytes;
    copy[i] ^= 0x10;
    auto r = ParseBbaFile(copy.data(), copy.size(), "t.bba");
    EXPECT_FALSE(r.ok()) << "byte " << i;
  }
}

TEST(BbaContainer, MessagesNameTheProblem) {
  auto bytes = SerializeBbaFile(MakeFile());
  bytes[1] = 'X';
  EXPECT_NE(ParseBbaFile(bytes.data(), bytes.size(), "t.bba").error().message.find("bad magic"), std::string::npos);
  bytes = SerializeBbaFile(MakeFile());
  bytes[8] = 9;
  EXPECT_EQ(ParseBbaFile(bytes.data(), bytes.size(), "t.bba").error().code, ErrorCode::kUnsupported);
  bytes = SerializeBbaFile(MakeFile());
  bytes[30] ^= 1;  // inside the HEADER record
  const auto e = ParseBbaFile(bytes.data(), bytes.size(), "t.bba").error();
  EXPECT_NE(e.message.find("CRC-16"), std::string::npos) << e.message;
  EXPECT_NE(e.message.find("byte 12"), std::string::npos) << e.message;  // where the record starts
  EXPECT_NE(e.message.find("t.bba"), std::string::npos);
}
