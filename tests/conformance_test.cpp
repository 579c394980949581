// The conformance suite as a test: the runner program on the checked-in streams, the same
// checks in-process stream by stream, the coverage the suite claims, and that the runner
// notices a wrong expectation.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "../conformance/conformance_common.hpp"
#include "bonestream/codec/file_io.hpp"

namespace bonestream::conformance {
namespace {

namespace fs = std::filesystem;
const fs::path kDir = fs::path(BONESTREAM_SOURCE_DIR) / "conformance";

std::vector<StreamEntry> Manifest() {
  auto text = ReadFileText((kDir / "streams" / "MANIFEST.txt").string());
  EXPECT_TRUE(text.ok());
  if (!text.ok()) return {};
  auto entries = ParseStreamManifest(*text, "MANIFEST.txt");
  EXPECT_TRUE(entries.ok());
  return entries.ok() ? *entries : std::vector<StreamEntry>{};
}

TEST(Sha256, KnownVectors) {
  // FIPS 180-2 examples
  EXPECT_EQ(Sha256Hex(std::string()), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(Sha256Hex(std::string("abc")), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(Sha256Hex(std::string("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq")),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(Sha256Hex(std::string(1000, 'a')).substr(0, 16), "41edece42d63e8d9");
}

TEST(Conformance, EveryStreamDecodesToItsExpectedDump) {
  const auto entries = Manifest();
  ASSERT_GE(entries.size(), 30u);
  for (const auto& e : entries) {
    SCOPED_TRACE(e.file);
    auto bytes = ReadFileBytes((kDir / "streams" / e.file).string());
    ASSERT_TRUE(bytes.ok());
    EXPECT_EQ(Sha256Hex(*bytes), e.stream_sha);
    auto decoded = DecodeConformance(*bytes, e.file);
    ASSERT_TRUE(decoded.ok()) << decoded.error().ToString();
    const std::string stem = e.file.substr(0, e.file.rfind('.'));
    auto expected = ReadFileText((kDir / "streams" / (stem + ".expected.txt")).string());
    ASSERT_TRUE(expected.ok());
    EXPECT_EQ(Sha256Hex(*expected), e.expected_sha);
    EXPECT_TRUE(decoded->dump == *expected);
    EXPECT_EQ(decoded->features, e.features);
    // one line per decoded frame
    const size_t lines = static_cast<size_t>(std::count(expected->begin(), expected->end(), '\n'));
    if (e.file.ends_with(".bba")) {
      EXPECT_NE(e.features.find("frames=" + std::to_string(lines)), std::string::npos);
    }
  }
}

// SPEC.md §6.6.7/§6.6.8: a decoder following the text reproduces every frame byte for byte,
// interpolated (I) frames included — the 1e-9 tolerance is only for decoders that use their C
// library's sin/cos/acos/atan2. Ours does: line by line, every expected file.
TEST(Conformance, InterpolatedFramesAreReproducedByteForByte) {
  size_t interpolated = 0, streams = 0;
  for (const auto& e : Manifest()) {
    SCOPED_TRACE(e.file);
    auto bytes = ReadFileBytes((kDir / "streams" / e.file).string());
    ASSERT_TRUE(bytes.ok());
    auto decoded = DecodeConformance(*bytes, e.file);
    ASSERT_TRUE(decoded.ok()) << decoded.error().ToString();
    auto expected = ReadFileText((kDir / "streams" / (e.file.substr(0, e.file.rfind('.')) + ".expected.txt")).string());
    ASSERT_TRUE(expected.ok());
    std::istringstream got(decoded->dump), want(*expected);
    std::string g, w;
    size_t here = 0;
    while (std::getline(want, w)) {
      ASSERT_TRUE(static_cast<bool>(std::getline(got, g)));
      EXPECT_EQ(g, w);
      if (w.find(" I ") != std::string::npos) ++here;
    }
    EXPECT_FALSE(static_cast<bool>(std::getline(got, g)));
    interpolated += here;
    streams += here > 0 ? 1 : 0;
  }
  EXPECT_GE(streams, 6u);
  EXPECT_GE(interpolated, 30u);
}

TEST(Conformance, EveryStreamFileIsInTheManifest) {
  std::set<std::string> listed;
  for (const auto& e : Manifest()) listed.insert(e.file);
  for (const auto& p : fs::directory_iterator(kDir / "streams")) {
    const std::string name = p.path().filename().string();
    if (name.ends_with(".bba") || name.ends_with(".fba")) {
      EXPECT_TRUE(listed.count(name)) << name;
    }
  }
}

// The syntax elements the suite claims to cover, as features read back from the streams.
TEST(Conformance, CoversEverySyntaxElement) {
  std::set<std::string> tokens;
  unsigned components = 0;
  for (const auto& e : Manifest()) {
    std::istringstream in(e.features);
    std::string t;
    while (in >> t) {
      tokens.insert(t);
      if (t.rfind("components=", 0) == 0) components |= std::stoul(t.substr(11), nullptr, 16);
    }
  }
  EXPECT_EQ(components, 0xffffu);
  for (const char* t : {"value_coding=0", "value_coding=1", "value_coding=2", "mask_repeat", "p_mask_explicit", "key_frame_index",
                        "muscle_control_points", "muscle_weights", "muscle_knots", "muscle_count_change", "rotation_orders=24",
                        "bones=1", "bones=1024", "mode=dct", "mode=predictive", "q=0", "q=1", "q=31", "order=1", "order=2",
                        "full_groups=31", "intra_period=4", "fba", "mask_type=0", "mask_type=1", "mask_type=3", "skip_frames",
                        // FBA paths of generate_fba_streams.cpp: DCT mode, skip chunks, extension BAPs, FAP / FAP+BAP
                        "coding_type=1", "skip_chunks", "extension_baps", "object_mask=1", "object_mask=3"}) {
    EXPECT_TRUE(tokens.count(t)) << t;
  }
  // the coder and interpolation paths of issue 14, counted while decoding (features "<name>=<count>")
  for (const char* prefix : {"stuffing_bits=", "lookahead_zero_runs=", "rescales_16383=", "escapes_positive=", "escapes_negative=",
                             "interpolated_scale_orientation=", "interpolated_muscles=", "key_frame_index_intra=", "p_mask_partial=",
                             "empty_masks=", "muscle_left_intra_mask="}) {
    bool found = false;
    for (const auto& t : tokens) found = found || t.rfind(prefix, 0) == 0;
    EXPECT_TRUE(found) << prefix;
  }
}

// SPEC.md §6.6.7: key frames byte for byte; interpolated frames within 1e-9 * max(1, |e|).
TEST(ConformanceTolerance, InterpolatedFramesWithinToleranceKeyFramesExact) {
  const std::string key = "2 K b0 0.10000000000000001 0.5\n";
  const std::string interp = "3 I b0 0.5 1000 -0 0.25\n";
  EXPECT_EQ(CompareDumps(key + interp, key + interp), "");
  // a key frame differing in the last digit, or in the sign of zero, fails
  EXPECT_NE(CompareDumps("2 K b0 0.10000000000000002 0.5\n" + interp, key + interp), "");
  EXPECT_NE(CompareDumps("2 K b0 -0 0.5\n", "2 K b0 0 0.5\n"), "");
  // an interpolated frame within the tolerance passes: 4e-10 absolute, 5e-7 on 1000, -0 vs 0
  EXPECT_EQ(CompareDumps(key + "3 I b0 0.50000000040000003 1000.0000005 0 0.25\n", key + interp), "");
  // beyond it fails: 2e-9 on 0.5, 2e-6 on 1000
  EXPECT_NE(CompareDumps(key + "3 I b0 0.50000000200000002 1000 -0 0.25\n", key + interp), "");
  EXPECT_NE(CompareDumps(key + "3 I b0 0.5 1000.000002 -0 0.25\n", key + interp), "");
  // the frame number, flag and labels are exact; token counts and line counts must match
  EXPECT_NE(CompareDumps(key + "4 I b0 0.5 1000 -0 0.25\n", key + interp), "");
  EXPECT_NE(CompareDumps(key + "3 I b1 0.5 1000 -0 0.25\n", key + interp), "");
  EXPECT_NE(CompareDumps(key + "3 I b0 0.5 1000 -0\n", key + interp), "");
  EXPECT_NE(CompareDumps(key, key + interp), "");
  EXPECT_NE(CompareDumps(key + interp + interp, key + interp), "");
  EXPECT_NE(CompareDumps(key + "3 I b0 0.5 1000 -0 nan\n", key + interp), "");
  // a linear-interpolation stream (header extension 6): interpolated frames byte for byte too
  EXPECT_EQ(CompareDumps(key + interp, key + interp, true), "");
  EXPECT_NE(CompareDumps(key + "3 I b0 0.50000000040000003 1000 -0 0.25\n", key + interp, true), "");
  EXPECT_NE(CompareDumps(key + "3 I b0 0.5 1000 0 0.25\n", key + interp, true), "");
}

// The runner program applies the tolerance: a copy of the suite whose expected interpolated
// value moved by 1e-12 (manifest hash updated) passes; moved by 1e-6 it fails.
TEST(ConformanceTolerance, RunnerAcceptsWithinToleranceAndRejectsBeyond) {
  const fs::path runner = fs::path(BONESTREAM_BIN_DIR) / "conformance_run";
  ASSERT_TRUE(fs::exists(runner)) << runner;
  for (double delta : {1e-12, 1e-6}) {
    const fs::path tmp = fs::temp_directory_path() / ("bonestream_tolerance_" + std::to_string(::getpid()));
    fs::remove_all(tmp);
    fs::create_directories(tmp);
    fs::copy(kDir / "streams", tmp / "streams", fs::copy_options::recursive);
    fs::copy(kDir / "negative", tmp / "negative", fs::copy_options::recursive);
    const fs::path expected = tmp / "streams" / "keyframe_slerp.expected.txt";
    auto text = ReadFileText(expected.string());
    ASSERT_TRUE(text.ok());
    std::string t = *text;
    // the first value of bone 0 (tx) of the first interpolated frame
    const size_t line = t.find(" I b0 ");
    ASSERT_NE(line, std::string::npos);
    const size_t start = line + 6, end = t.find(' ', start);
    const double v = std::stod(t.substr(start, end - start));
    t.replace(start, end - start, FormatDouble(v + delta));
    std::ofstream(expected, std::ios::binary) << t;
    auto manifest = ReadFileText((tmp / "streams" / "MANIFEST.txt").string());
    ASSERT_TRUE(manifest.ok());
    std::string m = *manifest;
    const size_t at = m.find(Sha256Hex(*text));
    ASSERT_NE(at, std::string::npos);
    m.replace(at, 64, Sha256Hex(t));
    std::ofstream(tmp / "streams" / "MANIFEST.txt", std::ios::binary) << m;
    const std::string cmd = runner.string() + " " + tmp.string() + " > /dev/null 2>&1";
    if (delta < 1e-9) {
      EXPECT_EQ(std::system(cmd.c_str()), 0) << "within the tolerance";
    } else {
      EXPECT_NE(std::system(cmd.c_str()), 0) << "beyond the tolerance";
    }
    fs::remove_all(tmp);
  }
}

TEST(Conformance, RunnerProgramPassesAndDetectsAWrongExpectation) {
  const fs::path runner = fs::path(BONESTREAM_BIN_DIR) / "conformance_run";
  ASSERT_TRUE(fs::exists(runner)) << runner;
  const std::string ok_cmd = runner.string() + " " + kDir.string() + " > /dev/null 2>&1";
  EXPECT_EQ(std::system(ok_cmd.c_str()), 0);

  // a copy whose expected dump has one value changed must fail
  const fs::path tmp = fs::temp_directory_path() / ("bonestream_conformance_" + std::to_string(::getpid()));
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  fs::copy(kDir / "streams", tmp / "streams", fs::copy_options::recursive);
  fs::copy(kDir / "negative", tmp / "negative", fs::copy_options::recursive);
  {
    auto text = ReadFileText((tmp / "streams" / "q1.expected.txt").string());
    ASSERT_TRUE(text.ok());
    std::string t = *text;
    const size_t pos = t.find(" b0 ");
    ASSERT_NE(pos, std::string::npos);
    t.insert(pos + 4, "1");  // one value of frame 0 gets a leading digit
    std::ofstream(tmp / "streams" / "q1.expected.txt", std::ios::binary) << t;
  }
  const std::string bad_cmd = runner.string() + " " + tmp.string() + " > /dev/null 2>&1";
  EXPECT_NE(std::system(bad_cmd.c_str()), 0);
  fs::remove_all(tmp);
}

}  // namespace
}  // namespace bonestream::conformance
