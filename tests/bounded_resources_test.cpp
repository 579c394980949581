// Bounded resources: inputs that claim huge sizes (10^9 frames, units, bones, entries) fail
// fast with kLimit / kTruncated / a parse error, and no decoder allocates from an unchecked
// length. This program replaces the global operator new to record the largest single
// allocation, and checks it stays small for each hostile input.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <new>
#include <string>

#include "bonestream/codec/bap_text.hpp"
#include "bonestream/codec/bba_container.hpp"
#include "bonestream/codec/bit_writer.hpp"
#include "bonestream/codec/crc32.hpp"
#include "bonestream/codec/fba_stream.hpp"
#include "bonestream/scene/bvh.hpp"
#include "bonestream/scene/skeleton_chunk.hpp"

// The largest single allocation is recorded by replacing the global operator new. Under
// AddressSanitizer the replacement is left out (ASan owns the allocator; mixing the two is
// not supported), so there the tests check the errors and run time only.
#if defined(__SANITIZE_ADDRESS__)
#define BS_TRACK_ALLOCATIONS 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define BS_TRACK_ALLOCATIONS 0
#endif
#endif
#ifndef BS_TRACK_ALLOCATIONS
#define BS_TRACK_ALLOCATIONS 1
#endif

namespace {
std::atomic<size_t> g_largest{0};
[[maybe_unused]] void Note(size_t n) {
  size_t cur = g_largest.load();
  while (n > cur && !g_largest.compare_exchange_weak(cur, n)) {
  }
}
}  // namespace

#if BS_TRACK_ALLOCATIONS
// The replacement operators pair malloc with free; GCC's inliner cannot see that the replaced
// new and delete belong together and warns.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(size_t n) {
  Note(n);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](size_t n) {
  Note(n);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, size_t) noexcept { std::free(p); }
void operator delete[](void* p, size_t) noexcept { std::free(p); }
#endif

namespace bonestream {
namespace {

constexpr size_t kCap = size_t{16} << 20;  // no single allocation over 16 MiB

void PutU32(std::vector<uint8_t>& out, uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out.push_back(static_cast<uint8_t>(v >> s));
}
void PutChunk(std::vector<uint8_t>& out, const std::string& tag, const std::vector<uint8_t>& payload) {
  out.insert(out.end(), tag.begin(), tag.end());
  PutU32(out, static_cast<uint32_t>(payload.size()));
  out.insert(out.end(), payload.begin(), payload.end());
  uint32_t crc = codec::Crc32(reinterpret_cast<const uint8_t*>(tag.data()), 4);
  crc = codec::Crc32(payload.data(), payload.size(), crc);
  PutU32(out, crc);
}
void PutVarint(std::vector<uint8_t>& out, uint64_t v) {
  while (v >= 0x80) {
    out.push_back(static_cast<uint8_t>(v | 0x80));
    v >>= 7;
  }
  out.push_back(static_cast<uint8_t>(v));
}
std::vector<uint8_t> Preamble() { return {0x89, 'B', 'B', 'A', '\r', '\n', 0x1A, '\n', 1, 0, 0, 0}; }

std::vector<uint8_t> ValidHeader() {
  codec::BbaHeader h;
  h.step.fill(1e-3);
  h.bones = {{1, 0}, {2, 0}};
  return codec::SerializeBbaHeader(h);
}

// Runs f with the allocation high-water mark reset, returns the largest single allocation.
template <typename F>
size_t Largest(F&& f) {
  g_largest = 0;
  f();
  return g_largest.load();
}

#if BS_TRACK_ALLOCATIONS
TEST(BoundedResources, TheTrackerSeesALargeAllocation) {
  const size_t n = Largest([] {
    std::vector<uint8_t> v(size_t{32} << 20);
    volatile uint8_t* p = v.data();
    p[v.size() - 1] = 1;
  });
  EXPECT_GE(n, size_t{32} << 20);
}
#endif

TEST(BoundedResources, ContainerClaiming1e9UnitsFailsFast) {
  auto b = Preamble();
  PutChunk(b, "HEAD", ValidHeader());
  std::vector<uint8_t> units;
  PutVarint(units, 1000000000u);
  PutChunk(b, "UNIT", units);
  PutChunk(b, "END ", {});
  Result<codec::BbaFile> r = codec::BbaFile{};
  EXPECT_LT(Largest([&] { r = codec::ParseBbaFile(b.data(), b.size(), "big.bba"); }), kCap);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kLimit);
  EXPECT_NE(r.error().message.find("1000000000 access units"), std::string::npos) << r.error().message;
}

TEST(BoundedResources, UnitClaimingHugeLengthIsTruncated) {
  auto b = Preamble();
  PutChunk(b, "HEAD", ValidHeader());
  std::vector<uint8_t> units;
  PutVarint(units, 1);
  PutVarint(units, 1);  // frame 0, intra
  PutVarint(units, 0xfffffff0u);
  PutChunk(b, "UNIT", units);
  PutChunk(b, "END ", {});
  Result<codec::BbaFile> r = codec::BbaFile{};
  EXPECT_LT(Largest([&] { r = codec::ParseBbaFile(b.data(), b.size(), "big.bba"); }), kCap);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kTruncated);
}

TEST(BoundedResources, IndexClaiming1e9EntriesFailsFast) {
  auto b = Preamble();
  PutChunk(b, "HEAD", ValidHeader());
  std::vector<uint8_t> units;
  PutVarint(units, 0);
  PutChunk(b, "UNIT", units);
  std::vector<uint8_t> index;
  PutU32(index, 1000000000u);
  PutChunk(b, "INDX", index);
  PutChunk(b, "END ", {});
  Result<codec::BbaFile> r = codec::BbaFile{};
  EXPECT_LT(Largest([&] { r = codec::ParseBbaFile(b.data(), b.size(), "big.bba"); }), kCap);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kLimit);
}

TEST(BoundedResources, HeaderClaimingTooManyBonesFails) {
  // a header with a 2047-bone count, and one with a 1000-bone count that the header cannot hold
  for (uint32_t count : {2047u, 1000u}) {
    codec::BitWriter w;
    // the header written field by field (SPEC.md §4) with zero ranges and no ID list
    auto write_f64 = [&](double v) {
      uint64_t u;
      std::memcpy(&u, &v, 8);
      w.WriteBits(static_cast<uint32_t>(u >> 32), 32);
      w.WriteBits(static_cast<uint32_t>(u), 32);
    };
    w.WriteBits(1, 8);
    write_f64(30.0);
    w.WriteBits(0, 2);
    w.WriteBits(1, 5);
    w.WriteBits(1, 2);
    w.WriteUe(30);
    for (int c = 0; c < codec::kBbaClasses; ++c) write_f64(1e-3);
    for (int c = 0; c < 2 * codec::kBbaClasses; ++c) {
      w.WriteSe(0);
      w.WriteUe(0);
    }
    w.WriteBits(count, 11);
    w.WriteBits(0, 32);
    w.AlignZero();
    const auto head = w.TakeBytes();
    Result<codec::BbaHeader> r = codec::BbaHeader{};
    EXPECT_LT(Largest([&] { r = codec::ParseBbaHeader(head.data(), head.size()); }), kCap);
    ASSERT_FALSE(r.ok()) << count;
    EXPECT_EQ(r.error().code, count > 1024 ? ErrorCode::kLimit : ErrorCode::kTruncated) << r.error().ToString();
  }
}

TEST(BoundedResources, FrameMaskClaiming2047EntriesFailsBeforeReading) {
  codec::BbaHeader h;
  h.step.fill(1e-3);
  h.bones = {{1, 0}, {2, 0}};
  codec::BbaDecoder d;
  ASSERT_TRUE(d.Init(h).ok());
  codec::BitWriter w;
  w.WriteBit(true);
  w.WriteUe(0);
  w.WriteBits(2047, 11);
  w.AlignZero();
  codec::BbaAccessUnit u{0, true, w.TakeBytes()};
  std::vector<codec::BbaDecodedFrame> out;
  Status st;
  EXPECT_LT(Largest([&] { st = DecodeUnitInto(d, u, &out); }), kCap);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.error().message.find("2047 bone entries"), std::string::npos) << st.error().message;
}

TEST(BoundedResources, KeyFrameIndexOf1e9IsRejectedWithoutInterpolating) {
  // a P frame whose KeyFrameIndex claims 10^9 dropped frames must not make the decoder emit
  // (or allocate) 10^9 frames: the container's frame numbers disagree, so it is an error
  codec::BbaHeader h;
  h.step.fill(1e-3);
  h.bones = {{1, 0}};
  std::vector<codec::BbaSourceFrame> frames(2);
  for (uint32_t i = 0; i < 2; ++i) {
    frames[i].frame_number = i;
    frames[i].bones = {codec::BoneValues{}};
    frames[i].bones[0][0] = 0.01 * i;
    frames[i].mask.bones = {{0, 1}};
  }
  codec::BbaEncoderOptions o;
  o.keep_masks = true;
  codec::BbaEncoder enc(o);
  auto units = enc.Encode(&h, frames);
  ASSERT_TRUE(units.ok());
  codec::BitWriter w;
  w.WriteBit(false);
  w.WriteUe(1000000000u);
  w.WriteBit(true);
  w.WriteBits(0, 16);
  codec::BbaAccessUnit p{1, false, w.TakeBytes()};
  codec::BbaDecoder d;
  ASSERT_TRUE(d.Init(h).ok());
  std::vector<codec::BbaDecodedFrame> out;
  ASSERT_TRUE(DecodeUnitInto(d, (*units)[0], &out).ok());
  Status st;
  EXPECT_LT(Largest([&] { st = DecodeUnitInto(d, p, &out); }), kCap);
  EXPECT_FALSE(st.ok());
  EXPECT_EQ(out.size(), 1u);
}

TEST(BoundedResources, SkeletonChunkClaimingManyBonesFails) {
  std::vector<uint8_t> b;
  PutU32(b, 1000000000u);
  Result<scene::Skeleton> r = scene::Skeleton{};
  EXPECT_LT(Largest([&] { r = scene::ParseSkeleton(b.data(), b.size()); }), kCap);
  EXPECT_FALSE(r.ok());
}

TEST(BoundedResources, FbaSkipOf1e9FramesFailsFast) {
  codec::BitWriter w;
  w.WriteBits(codec::kFbaObjectStartCode, 32);
  w.WriteBit(true);
  w.WriteBits(2, 2);
  w.WriteBit(false);
  w.WriteBit(false);
  w.WriteBit(true);  // number_of_frames_to_skip follows: 4-bit chunks of 15 ...
  for (int i = 0; i < 100; ++i) w.WriteBits(15, 4);
  w.AlignZero();
  const auto bytes = w.TakeBytes();
  // 100 x 15 is small; a stream that really claims 10^9 needs 6.7e7 chunks: the decoder's
  // 10^8 cap stops it at the cap. Build that claim compactly: repeat the chunk pattern.
  codec::BitWriter big;
  big.WriteBits(codec::kFbaObjectStartCode, 32);
  big.WriteBit(true);
  big.WriteBits(2, 2);
  big.WriteBit(false);
  big.WriteBit(false);
  big.WriteBit(true);
  for (int i = 0; i < 7000000; ++i) big.WriteBits(15, 4);
  big.AlignZero();
  const auto claim = big.TakeBytes();
  codec::FbaDecoder d;
  Result<codec::FbaDecoded> r = codec::FbaDecoded{};
  EXPECT_LT(Largest([&] { r = d.Decode(claim); }), kCap);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kLimit) << r.error().ToString();
  r = d.Decode(bytes);
  EXPECT_FALSE(r.ok());
}

TEST(BoundedResources, FbaFrameCapStopsEndlessEmptyPlanes) {
  // a valid intra plane with no BAP, then thousands of 1-byte predictive planes: the
  // max_frames cap of the decoder options bounds the output
  codec::BapSequence seq;
  for (int n = 0; n < 3; ++n) {
    codec::BapFrame f;
    f.number = n;
    f.set(1, 100 * n);
    seq.frames.push_back(f);
  }
  codec::FbaEncoder enc;
  auto e = enc.Encode(seq);
  ASSERT_TRUE(e.ok()) << e.error().ToString();
  codec::FbaDecodeOptions o;
  o.max_frames = 2;
  codec::FbaDecoder d(o);
  auto r = d.Decode(e->bytes);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kLimit);
}

TEST(BoundedResources, BvhClaiming1e9FramesFailsFast) {
  const std::string head =
      "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 3 Xrotation Yrotation Zrotation\n  End Site\n  {\n    OFFSET 0 1 0\n  }\n}\n"
      "MOTION\nFrames: 1000000000\nFrame Time: 0.033333\n0 0 0\n";
  Result<scene::BvhData> r = scene::BvhData{};
  EXPECT_LT(Largest([&] { r = scene::ParseBvh(head, "big.bvh"); }), kCap);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("big.bvh"), std::string::npos);
  const std::string no_channels =
      "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 0\n  End Site\n  {\n    OFFSET 0 1 0\n  }\n}\n"
      "MOTION\nFrames: 1000000000\nFrame Time: 0.033333\n";
  EXPECT_LT(Largest([&] { r = scene::ParseBvh(no_channels, "big.bvh"); }), kCap);
  EXPECT_FALSE(r.ok());
}

TEST(BoundedResources, BapTextClaiming1e9FramesReadsWhatIsThere) {
  const std::string text = "3.1 test 25 1000000000\n";
  std::vector<std::string> warnings;
  Result<codec::BapText> r = codec::BapText{};
  EXPECT_LT(Largest([&] { r = codec::ParseBapText(text, "big.bap", {}, &warnings); }), kCap);
  if (r.ok()) {
    EXPECT_TRUE(r->frames.empty());
  }
}

}  // namespace
}  // namespace bonestream
