// bap_encode and bba_decode in bounded memory (issue 9): a BVH file is encoded frame by frame
// (two passes for the whole-clip ranges) and gives byte for byte the stream, and the same
// --stats figures, as the whole-clip path (standard input, which cannot be read twice, still
// takes it); a bad row names its line and leaves no output; bba_decode writes BVH / JSON
// frames as they are decoded, the same bytes as the whole-motion writers.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>
#include <sys/wait.h>

#include <nlohmann/json.hpp>

#include "bonestream/codec/bba_container.hpp"
#include "bonestream/codec/file_io.hpp"
#include "bonestream/scene/bba_clip_codec.hpp"
#include "bonestream/scene/bvh.hpp"
#include "bvh_precision.hpp"
#include "tool_test_support.hpp"

using namespace bonestream;
using namespace tool_test;

namespace {

const std::string kBvh = BONESTREAM_SOURCE_DIR "/data/cmu_01_01.bvh";


class StreamMemory : public ScratchTest {};

TEST_F(StreamMemory, StreamingEncodeEqualsTheWholeClipPath) {
  // stdin takes the whole-clip path (no --latency: the ranges need every frame; Q 0: the
  // precision), a file the streaming one
  const std::vector<std::string> cases = {"", " --q 4 --intra-period 50", " --q 0", " --mode dct", " --latency normal --q 0",
                                          " --prediction-order 2 --repeat-model"};
  int k = 0;
  for (const std::string& opts : cases) {
    SCOPED_TRACE(opts);
    const std::string a = Path("file" + std::to_string(k) + ".bba"), b = Path("pipe" + std::to_string(k) + ".bba");
    const std::string sa = Path("file" + std::to_string(k) + ".json"), sb = Path("pipe" + std::to_string(k) + ".json");
    ++k;
    ASSERT_EQ(RunTool("bap_encode " + kBvh + " -o " + a + " --stats " + sa + opts), 0);
    ASSERT_EQ(Shell("cat " + kBvh + " | " + Bin("bap_encode") + " - -o " + b + " --stats " + sb + opts), 0);
    const auto fa = ReadFileBytes(a), fb = ReadFileBytes(b);
    ASSERT_TRUE(fa.ok() && fb.ok());
    EXPECT_GT(fa->size(), 1000u);
    EXPECT_TRUE(*fa == *fb) << "streamed " << fa->size() << " bytes, whole clip " << fb->size();
    EXPECT_EQ(FileText(sa), FileText(sb));  // frames, bytes, max / mean error, MSE, escapes
  }
}

TEST_F(StreamMemory, LiveEncodeFromAPipeEqualsTheFile) {
  ASSERT_EQ(RunTool("bap_encode " + kBvh + " -o " + Path("a.bba") + " --latency low --q 2"), 0);
  ASSERT_EQ(Shell("cat " + kBvh + " | " + Bin("bap_encode") + " - -o " + Path("b.bba") + " --latency low --q 2"), 0);
  EXPECT_EQ(FileText(Path("a.bba")), FileText(Path("b.bba")));
}

TEST_F(StreamMemory, ABadRowNamesItsLineAndLeavesNoOutput) {
  std::string text = FileText(kBvh);
  const size_t motion = text.find("Frame Time:");
  size_t pos = text.find('\n', motion) + 1;
  int line = 1;
  for (size_t i = 0; i < pos; ++i) line += text[i] == '\n';
  for (int r = 0; r < 300; ++r) pos = text.find('\n', pos) + 1;  // row 300: after two intra periods
  line += 300;
  text.replace(pos, text.find(' ', pos) - pos, "1.2.3");
  ASSERT_TRUE(WriteFileAtomic(Path("bad.bvh"), text).ok());
  for (const char* opts : {"", " --latency low", " --latency normal"}) {
    const auto r = RunToolCaptured("bap_encode " + Path("bad.bvh") + " -o " + Path("bad.bba") + opts);
    EXPECT_EQ(r.code, 1) << opts << r.out;
    EXPECT_NE(r.out.find("bad.bvh:" + std::to_string(line) + ": frame 300 value 1 \"1.2.3\": expected a number"), std::string::npos)
        << opts << r.out;
    EXPECT_FALSE(ReadFileBytes(Path("bad.bba")).ok()) << opts;
  }
  // a live encode to standard output sends each unit as it is made: the frames before the
  // bad row reached the pipe (a file output gets nothing, above)
  ASSERT_EQ(Shell(Bin("bap_encode") + " " + Path("bad.bvh") + " -o - --latency low > " + Path("live.bba")), 1);
  const std::string live = FileText(Path("live.bba"));
  ASSERT_GT(live.size(), 300u * 10);  // 300 units of at least 10 bytes
  EXPECT_EQ(live.substr(1, 3), "BBA");
}

TEST_F(StreamMemory, DecodedFramesAreWrittenAsTheWholeMotionWriters) {
  ASSERT_EQ(RunTool("bap_encode " + kBvh + " -o " + Path("a.bba") + " --q 3"), 0);
  ASSERT_EQ(RunTool("bba_decode " + Path("a.bba") + " -o " + Path("a.bvh")), 0);
  ASSERT_EQ(RunTool("bba_decode " + Path("a.bba") + " -o " + Path("a.json")), 0);
  ASSERT_EQ(Shell("cat " + Path("a.bba") + " | " + Bin("bba_decode") + " - -o - --format bvh > " + Path("p.bvh")), 0);
  auto file = codec::ReadBbaFile(Path("a.bba"));
  ASSERT_TRUE(file.ok()) << file.error().message;
  auto clip = scene::DecodeBbaToClip(*file);
  ASSERT_TRUE(clip.ok()) << clip.error().message;
  const std::string bvh = scene::FormatBvh(clip->skeleton, clip->motion, tools::BvhDecimalsForHeader(file->header));
  EXPECT_EQ(FileText(Path("a.bvh")), bvh);
  EXPECT_EQ(FileText(Path("p.bvh")), bvh);
  nlohmann::json bones = nlohmann::json::array();
  for (const auto& b : clip->skeleton.bones) bones.push_back({{"id", b.id}, {"name", b.name}, {"parent", b.parent}});
  nlohmann::json frames = nlohmann::json::array();
  for (const auto& pose : clip->motion.frames) frames.push_back(pose);
  const nlohmann::json doc = {{"fps", clip->motion.fps()}, {"bones", bones},
                              {"components", "tx ty tz ra rb rc sx sy sz sox soy soz soa cx cy cz"}, {"frames", frames}};
  EXPECT_EQ(FileText(Path("a.json")), doc.dump() + "\n");
}

}  // namespace
