// Negative conformance: every malformed stream of conformance/negative/ fails with the error
// code and message its manifest lists; every truncation and many corruptions of the valid
// conformance streams give an error (or a valid decode), never a crash; the malformed frames
// of the real VREng .bap files get a precise message and leave the rest of the file usable.
#include <gtest/gtest.h>

#include <filesystem>
#include <random>
#include <set>

#include "../conformance/conformance_common.hpp"
#include "../fuzz/fuzz_targets.hpp"
#include "bonestream/codec/bap_text.hpp"
#include "bonestream/codec/file_io.hpp"

namespace bonestream::conformance {
namespace {

namespace fs = std::filesystem;
const fs::path kDir = fs::path(BONESTREAM_SOURCE_DIR) / "conformance";

TEST(NegativeConformance, EveryStreamFailsWithItsListedError) {
  auto text = ReadFileText((kDir / "negative" / "MANIFEST.txt").string());
  ASSERT_TRUE(text.ok());
  auto entries = ParseNegativeManifest(*text, "MANIFEST.txt");
  ASSERT_TRUE(entries.ok());
  ASSERT_GE(entries->size(), 40u);
  std::set<std::string> codes;
  for (const auto& e : *entries) {
    SCOPED_TRACE(e.file);
    auto bytes = ReadFileBytes((kDir / "negative" / e.file).string());
    ASSERT_TRUE(bytes.ok());
    EXPECT_EQ(CheckNegative(*bytes, e), "");
    codes.insert(e.code);
  }
  // the kinds of error the suite exercises
  for (const char* c : {"truncated", "corrupt", "unsupported", "limit exceeded", "out of range"}) {
    EXPECT_TRUE(codes.count(c)) << c;
  }
}

TEST(NegativeConformance, ManifestListsEveryNegativeFile) {
  auto text = ReadFileText((kDir / "negative" / "MANIFEST.txt").string());
  ASSERT_TRUE(text.ok());
  auto entries = ParseNegativeManifest(*text, "MANIFEST.txt");
  ASSERT_TRUE(entries.ok());
  std::set<std::string> listed;
  for (const auto& e : *entries) listed.insert(e.file);
  for (const auto& p : fs::directory_iterator(kDir / "negative")) {
    const std::string name = p.path().filename().string();
    if (name.ends_with(".bba") || name.ends_with(".fba")) {
      EXPECT_TRUE(listed.count(name)) << name;
    }
  }
}

// Every prefix of a valid stream is an error (a .bba needs its END chunk; an .fba prefix
// may decode to fewer frames, never crash).
TEST(NegativeConformance, EveryTruncationOfValidStreamsFails) {
  for (const char* name : {"mask_repeat_change.bba", "muscles.bba", "dct_partial_segment.bba", "fba_groups_mask_types.fba"}) {
    SCOPED_TRACE(name);
    auto bytes = ReadFileBytes((kDir / "streams" / name).string());
    ASSERT_TRUE(bytes.ok());
    const bool bba = std::string(name).ends_with(".bba");
    for (size_t n = 0; n < bytes->size(); ++n) {
      const std::vector<uint8_t> cut(bytes->begin(), bytes->begin() + static_cast<std::ptrdiff_t>(n));
      auto d = DecodeConformance(cut, name);
      if (bba) {
        ASSERT_FALSE(d.ok()) << "prefix of " << n << " bytes decoded";
        EXPECT_NE(d.error().message.find(name), std::string::npos) << d.error().message;
      }
    }
  }
}

// Bit flips in the access units (CRCs re-computed so that the flips reach the frame syntax):
// each either decodes or fails with a message naming the frame; the decoder never crashes.
TEST(NegativeConformance, BitFlipsInUnitsGiveErrorsNotCrashes) {
  std::mt19937 rng(7);
  for (const char* name : {"mask_repeat_change.bba", "muscles.bba", "value_coding_1.bba", "value_coding_2.bba", "dct_mask_change.bba"}) {
    SCOPED_TRACE(name);
    auto bytes = ReadFileBytes((kDir / "streams" / name).string());
    ASSERT_TRUE(bytes.ok());
    int errors = 0;
    for (int trial = 0; trial < 300; ++trial) {
      std::vector<uint8_t> b = *bytes;
      const size_t at = 12 + rng() % (b.size() - 12);
      b[at] = static_cast<uint8_t>(b[at] ^ (1u << (rng() % 8)));
      const auto fixed = fuzz::FixBbaCrcs(b.data(), b.size());
      auto d = DecodeConformance(fixed, name);
      if (!d.ok()) {
        ++errors;
        EXPECT_FALSE(d.error().message.empty());
      }
    }
    EXPECT_GT(errors, 0);
  }
}

// Issue 6 item 6: the VREng .bap files whose frames have 184 or 188 mask flags.
TEST(NegativeConformance, MalformedRealBapFramesGetPreciseMessages) {
  const fs::path dir = fs::path(BONESTREAM_SHARED_DATA) / "bap";
  ASSERT_TRUE(fs::exists(dir)) << "no " << dir << " (../shared/data is part of every checkout and CI run)";
  int files = 0, bad_frames = 0;
  for (const auto& p : fs::directory_iterator(dir)) {
    if (p.path().extension() != ".bap") continue;
    ++files;
    auto text = ReadFileText(p.path().string());
    ASSERT_TRUE(text.ok());
    std::vector<std::string> warnings;
    auto lenient = codec::ParseBapText(*text, p.path().filename().string(), {}, &warnings);
    ASSERT_TRUE(lenient.ok()) << lenient.error().ToString();
    int dropped = 0;
    for (const auto& w : warnings) {
      if (w.find("frame dropped") == std::string::npos) continue;
      ++dropped;
      // "<file>:<line>: frame N: mask line has 184 flags, expected 186 ..."
      EXPECT_EQ(w.rfind(p.path().filename().string() + ":", 0), 0u) << w;
      EXPECT_TRUE(w.find("has 184 flags") != std::string::npos || w.find("has 188 flags") != std::string::npos ||
                  w.find("flags, expected") != std::string::npos)
          << w;
    }
    bad_frames += dropped;
    codec::TextReadOptions strict;
    strict.strict = true;
    auto s = codec::ParseBapText(*text, p.path().filename().string(), strict, nullptr);
    if (dropped > 0) {
      ASSERT_FALSE(s.ok());
      EXPECT_NE(s.error().message.find("flags, expected"), std::string::npos) << s.error().message;
    } else {
      EXPECT_TRUE(s.ok());
    }
    // the kept frames are still usable: they encode and decode
    if (!lenient->frames.empty()) {
      codec::FbaEncoder enc;
      auto e = enc.Encode(lenient->ToSequence());
      ASSERT_TRUE(e.ok()) << p.path() << ": " << e.error().ToString();
    }
  }
  EXPECT_GT(files, 10);
  EXPECT_GT(bad_frames, 0);
}

}  // namespace
}  // namespace bonestream::conformance
