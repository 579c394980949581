// bap_encode / bba_decode on the streaming core: pipes (`-`), --format, --latency,
// --repeat-model, damaged and truncated input (exit code 4, lost frame ranges on stderr),
// --strict.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>
#include <sys/wait.h>

#include "bonestream/codec/file_io.hpp"
#include "tool_test_support.hpp"

using namespace bonestream;
using namespace tool_test;

namespace {

const std::string kBvh = BONESTREAM_SOURCE_DIR "/data/cmu_01_01.bvh";

class StreamTools : public tool_test::ScratchTest {};

}  // namespace

TEST_F(StreamTools, PipeRoundTripEqualsTheFilePath) {
  ASSERT_EQ(RunTool("bap_encode " + kBvh + " -o " + Path("a.bba")), 0);
  ASSERT_EQ(RunTool("bba_decode " + Path("a.bba") + " -o " + Path("a.bvh")), 0);
  ASSERT_EQ(Shell("cat " + kBvh + " | " + Bin("bap_encode") + " - -o - | " + Bin("bba_decode") + " - -o - --format bvh > " + Path("p.bvh")), 0);
  auto a = ReadFileBytes(Path("a.bvh"));
  auto p = ReadFileBytes(Path("p.bvh"));
  ASSERT_TRUE(a.ok() && p.ok());
  EXPECT_FALSE(a->empty());
  EXPECT_EQ(*a, *p);
  // the piped stream has no index (not seekable), the file has one
  ASSERT_EQ(Shell(Bin("bap_encode") + " " + kBvh + " -o - > " + Path("p.bba")), 0);
  auto fa = ReadFileBytes(Path("a.bba"));
  auto fp = ReadFileBytes(Path("p.bba"));
  ASSERT_TRUE(fa.ok() && fp.ok());
  EXPECT_LT(fp->size(), fa->size());
  // JSON chosen by --format for an output without extension
  ASSERT_EQ(RunTool("bba_decode " + Path("p.bba") + " -o " + Path("motion") + " --format json"), 0);
  auto j = ReadFileBytes(Path("motion"));
  ASSERT_TRUE(j.ok());
  EXPECT_EQ((*j)[0], '{');
}

TEST_F(StreamTools, DamagedInputIsRecoveredWithExitCodeFour) {
  ASSERT_EQ(RunTool("bap_encode " + kBvh + " -o " + Path("a.bba")), 0);
  ASSERT_EQ(RunTool("bba_decode " + Path("a.bba") + " -o " + Path("a.bvh")), 0);
  auto bytes = ReadFileBytes(Path("a.bba"));
  ASSERT_TRUE(bytes.ok());
  auto damaged = *bytes;
  damaged[damaged.size() / 2] ^= 0x55;
  ASSERT_TRUE(WriteFileAtomic(Path("d.bba"), damaged).ok());
  const auto r = RunToolCaptured("bba_decode " + Path("d.bba") + " -o " + Path("d.bvh"));
  EXPECT_EQ(r.code, 4) << r.out;
  EXPECT_NE(r.out.find("lost: concealed"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("recovered from damaged input"), std::string::npos) << r.out;
  auto d = ReadFileBytes(Path("d.bvh"));
  auto a = ReadFileBytes(Path("a.bvh"));
  ASSERT_TRUE(d.ok() && a.ok());
  EXPECT_EQ(d->size() > a->size() / 2, true);  // every frame is there (concealed ones included)
  // --strict: the first damaged unit is an error, no output
  const auto s = RunToolCaptured("bba_decode " + Path("d.bba") + " -o " + Path("s.bvh") + " --strict");
  EXPECT_EQ(s.code, 1) << s.out;
  EXPECT_NE(s.out.find("CRC-16"), std::string::npos) << s.out;
  EXPECT_FALSE(ReadFileBytes(Path("s.bvh")).ok());
  // truncated: every complete unit decodes, the cut is named
  damaged = *bytes;
  damaged.resize(damaged.size() * 3 / 4);
  ASSERT_TRUE(WriteFileAtomic(Path("t.bba"), damaged).ok());
  const auto t = RunToolCaptured("bba_decode " + Path("t.bba") + " -o " + Path("t.bvh"));
  EXPECT_EQ(t.code, 4) << t.out;
  EXPECT_NE(t.out.find("ends before its END record"), std::string::npos) << t.out;
}

TEST_F(StreamTools, LiveLatencyAndRepeatModel) {
  ASSERT_EQ(RunTool("bap_encode " + kBvh + " -o " + Path("low.bba") + " --latency low"), 0);
  ASSERT_EQ(RunTool("bap_encode " + kBvh + " -o " + Path("normal.bba") + " --latency normal --repeat-model"), 0);
  EXPECT_EQ(RunTool("bap_encode " + kBvh + " -o " + Path("x.bba") + " --latency low --mode dct"), 1);  // DCT has no low latency
  for (const char* f : {"low.bba", "normal.bba"}) EXPECT_EQ(RunTool("bba_decode " + Path(f) + " -o " + Path(std::string(f) + ".bvh")), 0) << f;
}

// --stats reports the size of the file written: with --repeat-model the header and model stand
// again before every intra unit, so the file is larger than the job's default layout.
TEST_F(StreamTools, StatsBytesAreTheFileWritten) {
  for (const char* extra : {"", " --repeat-model"}) {
    const std::string out = Path("s.bba"), stats = Path("s.json");
    ASSERT_EQ(RunTool("bap_encode " + kBvh + " -o " + out + " --stats " + stats + " -y" + extra), 0) << extra;
    auto json = ReadFileBytes(stats);
    ASSERT_TRUE(json.ok());
    const std::string text(json->begin(), json->end());
    const auto file = ReadFileBytes(out);
    ASSERT_TRUE(file.ok());
    EXPECT_NE(text.find("\"bytes\": " + std::to_string(file->size()) + ","), std::string::npos) << extra << "\n" << text;
  }
}
