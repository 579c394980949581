// Replays every input the fuzzers ever found (fuzz/regression/<target>/*) through the same
// entry points as the libFuzzer targets (fuzz/fuzz_targets.hpp), in the normal test build and
// under ASan+UBSan (make test). Also feeds every conformance stream, valid and malformed, to
// the stream targets (.bba to bba and rans, .fba to fba, .mp4 to mp4). None may crash, leak or hang.
#include <gtest/gtest.h>

#include <filesystem>

#include "../fuzz/fuzz_targets.hpp"
#include "bonestream/codec/file_io.hpp"

namespace bonestream::fuzz {
namespace {

namespace fs = std::filesystem;
const fs::path kRoot = fs::path(BONESTREAM_SOURCE_DIR);

size_t ReplayDir(const fs::path& dir, void (*run)(const uint8_t*, size_t), const std::string& only_ext = "") {
  size_t n = 0;
  if (!fs::exists(dir)) return 0;
  for (const auto& p : fs::directory_iterator(dir)) {
    if (!p.is_regular_file()) continue;
    if (!only_ext.empty() && p.path().extension() != only_ext) continue;
    auto bytes = ReadFileBytes(p.path().string());
    EXPECT_TRUE(bytes.ok()) << p.path();
    if (!bytes.ok()) continue;
    SCOPED_TRACE(p.path().string());
    run(bytes->data(), bytes->size());
    ++n;
  }
  return n;
}

class FuzzRegression : public ::testing::TestWithParam<Target> {};

TEST_P(FuzzRegression, KeptInputsRunCleanly) {
  const Target t = GetParam();
  const size_t n = ReplayDir(kRoot / "fuzz" / "regression" / t.name, t.run);
  // an empty or missing directory is fine: no finding yet for this target
  RecordProperty("inputs", static_cast<int>(n));
  SUCCEED() << n << " inputs";
}

INSTANTIATE_TEST_SUITE_P(Targets, FuzzRegression, ::testing::ValuesIn(kTargets),
                         [](const ::testing::TestParamInfo<Target>& i) { return std::string(i.param.name); });

TEST(FuzzSeeds, ConformanceStreamsRunThroughTheStreamTargets) {
  size_t n = 0;
  for (const char* d : {"streams", "negative"}) {
    n += ReplayDir(kRoot / "conformance" / d, FuzzBbaFile, ".bba");
    n += ReplayDir(kRoot / "conformance" / d, FuzzFba, ".fba");
    n += ReplayDir(kRoot / "conformance" / d, FuzzMp4, ".mp4");
    n += ReplayDir(kRoot / "conformance" / d, FuzzRansUnits, ".bba");  // the fuzzer's seeds are the rANS ones; any .bba is an input
  }
  EXPECT_GT(n, 50u);
}

TEST(FuzzSeeds, TextTargetsOnTheProjectData) {
  EXPECT_GT(ReplayDir(kRoot / "tests" / "data" / "scenes", FuzzSbText), 0u);
  ReplayDir(kRoot / "data", FuzzBvh, ".bvh");
  ReplayDir(kRoot / "data", FuzzBapText, ".bap");
}

// The CRC fix-up the bba target relies on: a payload byte flip with fixed CRCs gets past the
// CRC check (and is then judged by the parsers), without the fix-up it does not.
TEST(FuzzHelpers, FixBbaCrcsRepairsChunkChecksums) {
  auto bytes = ReadFileBytes((kRoot / "conformance" / "streams" / "q1.bba").string());
  ASSERT_TRUE(bytes.ok());
  std::vector<uint8_t> b = *bytes;
  ASSERT_LT(b[12 + 2], 0x80);  // a one-byte HEADER length
  b[12 + 3] ^= 0x01;  // first byte of the HEADER payload (the stream version)
  auto broken = codec::ParseBbaFile(b.data(), b.size(), "x.bba");
  ASSERT_FALSE(broken.ok());
  EXPECT_NE(broken.error().message.find("CRC-16"), std::string::npos);
  const auto fixed = FixBbaCrcs(b.data(), b.size());
  auto reparsed = codec::ParseBbaFile(fixed.data(), fixed.size(), "x.bba");
  ASSERT_FALSE(reparsed.ok());
  EXPECT_NE(reparsed.error().message.find("BBA stream version 0"), std::string::npos) << reparsed.error().message;
  EXPECT_EQ(FixBbaCrcs(bytes->data(), bytes->size()), *bytes);
}

}  // namespace
}  // namespace bonestream::fuzz
