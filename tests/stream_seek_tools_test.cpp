// bba_decode --from-frame through the trailing INDEX (a file) equals decoding from the start
// (a pipe), for .bba and .fba; .fba through pipes (bap_encode .bap -o -, bba_decode - telling
// .fba from .bba by the first byte); bba_info names the container version.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <sys/wait.h>

#include <nlohmann/json.hpp>

#include "bonestream/codec/file_io.hpp"
#include "tool_test_support.hpp"

using namespace bonestream;
using namespace tool_test;

namespace {

const std::string kBvh = BONESTREAM_SOURCE_DIR "/data/cmu_01_01.bvh";  // 600 frames at 120 fps
const std::string kBap = BONESTREAM_SOURCE_DIR "/data/cmu_01_01_walk.bap";
const std::string kLegacy = BONESTREAM_SOURCE_DIR "/tests/data/legacy_v1.bba";
nlohmann::json Json(const std::string& path) { return nlohmann::json::parse(FileText(path), nullptr, false); }
size_t BvhFrames(const std::string& text) {
  const size_t at = text.find("Frames: ");
  return at == std::string::npos ? 0 : std::stoul(text.substr(at + 8));
}

class SeekTools : public ScratchTest {};

TEST_F(SeekTools, FromFrameThroughTheIndexEqualsDecodingFromTheStart) {
  const std::string bba = Path("a.bba");
  ASSERT_EQ(RunTool("bap_encode " + kBvh + " -o " + bba + " --q 2 --intra-period 100"), 0);  // intra units at 0, 100, ..., 500
  const auto size = std::filesystem::file_size(bba);
  for (uint32_t n : {0u, 99u, 100u, 250u, 599u}) {
    SCOPED_TRACE(n);
    const std::string f = Path("f" + std::to_string(n) + ".bvh"), p = Path("p" + std::to_string(n) + ".bvh");
    const std::string s = Path("s" + std::to_string(n) + ".json");
    ASSERT_EQ(RunTool("bba_decode " + bba + " -o " + f + " --from-frame " + std::to_string(n) + " --stats " + s), 0);
    ASSERT_EQ(Shell("cat " + bba + " | " + Bin("bba_decode") + " - -o - --format bvh --from-frame " + std::to_string(n) + " > " + p), 0);
    EXPECT_EQ(FileText(f), FileText(p));
    EXPECT_EQ(BvhFrames(FileText(f)), 600 - n / 100 * 100);  // from the intra frame at or before n
    const auto bytes = Json(s)["bytes"].get<uint64_t>();
    if (n >= 100) {
      EXPECT_LT(bytes, size) << "the file was read whole: no seek";
    } else {
      EXPECT_EQ(bytes, size);
    }
  }
  EXPECT_EQ(RunTool("bba_decode " + bba + " -o " + Path("x.bvh") + " --from-frame 600"), 2);  // beyond the last frame
}

TEST_F(SeekTools, FbaThroughPipesAndFromFrame) {
  const std::string fba = Path("w.fba");
  ASSERT_EQ(RunTool("bap_encode " + kBap + " -o " + fba + " --intra-period 30"), 0);
  ASSERT_EQ(Shell(Bin("bap_encode") + " " + kBap + " -o - --intra-period 30 > " + Path("p.fba")), 0);
  EXPECT_EQ(FileText(fba), FileText(Path("p.fba")));  // .bap input: - is an .fba stream
  ASSERT_EQ(Shell(Bin("bap_encode") + " " + kBap + " -o - --format bba > " + Path("p.bba")), 0);
  EXPECT_EQ(FileText(Path("p.bba")).substr(1, 3), "BBA");
  EXPECT_EQ(RunTool("bap_encode " + kBap + " -o " + Path("x.fba") + " --format fba"), 2);  // --format names what - writes
  // bba_decode - tells .fba from .bba by the first byte
  ASSERT_EQ(RunTool("bba_decode " + fba + " -o " + Path("stdout.bap")), 0);  // the .bap header names the output's stem
  ASSERT_EQ(Shell("cat " + fba + " | " + Bin("bba_decode") + " - -o - --format bap > " + Path("p.bap")), 0);
  EXPECT_EQ(FileText(Path("stdout.bap")), FileText(Path("p.bap")));
  ASSERT_EQ(Shell("cat " + Path("p.bba") + " | " + Bin("bba_decode") + " - -o - --format json > " + Path("p.json")), 0);
  EXPECT_TRUE(Json(Path("p.json")).contains("bones"));
  // --from-frame: the frames from the intra frame at or before it, as in the full decode
  ASSERT_EQ(RunTool("bba_decode " + fba + " -o " + Path("all.json")), 0);
  ASSERT_EQ(RunTool("bba_decode " + fba + " -o " + Path("from.json") + " --from-frame 70"), 0);
  const auto all = Json(Path("all.json"))["frames"], from = Json(Path("from.json"))["frames"];
  ASSERT_GT(all.size(), 100u);
  ASSERT_EQ(from.size(), all.size() - 60);  // intra frames every 30: from frame 60
  EXPECT_EQ(from.front(), all[60]);
  EXPECT_EQ(from.back(), all.back());
}

TEST_F(SeekTools, InfoNamesTheContainerVersion) {
  ASSERT_EQ(RunTool("bap_encode " + kBvh + " -o " + Path("a.bba")), 0);
  const auto v3 = RunToolCaptured("bba_info " + Path("a.bba"));
  EXPECT_EQ(v3.code, 0);
  EXPECT_NE(v3.out.find(".bba container version 3, stream syntax version 1"), std::string::npos) << v3.out;
  const auto v1 = RunToolCaptured("bba_info " + kLegacy);
  EXPECT_EQ(v1.code, 0);
  EXPECT_NE(v1.out.find(".bba container version 1,"), std::string::npos) << v1.out;
  ASSERT_EQ(Shell(Bin("bba_info") + " " + kLegacy + " --json > " + Path("v1.json")), 0);
  const auto j = Json(Path("v1.json"));
  EXPECT_EQ(j["container_version"], 1);
  EXPECT_EQ(j["bytes"].get<uintmax_t>(), std::filesystem::file_size(kLegacy));
  // DCT units: the segment structure through the mode's own Inspect
  ASSERT_EQ(RunTool("bap_encode " + kBvh + " -o " + Path("d.bba") + " --mode dct --q 16"), 0);
  ASSERT_EQ(Shell(Bin("bba_info") + " " + Path("d.bba") + " --json > " + Path("d.json")), 0);
  const auto d = Json(Path("d.json"));
  EXPECT_EQ(d["summary"]["frames"], 600);
  EXPECT_EQ(d["units"][1]["segment"]["first_frame"], 16);
  EXPECT_EQ(d["units"][1]["segment"]["frames"], 16);
}

}  // namespace
