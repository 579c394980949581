// What the tools print for people: bba_info in words (component names, "key frame index"),
// the decoded BVH's precision chosen from the quantization step (--precision overrides), and
// sb_convert's summary not counting animations it dropped.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "tool_test_support.hpp"

namespace {

namespace fs = std::filesystem;
using ToolWording = tool_test::ScratchTest;
using tool_test::RunTool;
using tool_test::RunToolCaptured;

const std::string kBvh = BONESTREAM_SOURCE_DIR "/data/cmu_01_01.bvh";
const std::string kGlb = BONESTREAM_SHARED_DATA "/gltf/Testwuson.glb";

// The largest number of decimals of a value in the MOTION section (after the two header lines).
int MotionDecimals(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line) && line.rfind("MOTION", 0) != 0) {
  }
  std::getline(in, line);
  std::getline(in, line);
  int most = 0;
  std::string tok;
  while (in >> tok) {
    const auto dot = tok.find('.');
    if (dot != std::string::npos) most = std::max(most, static_cast<int>(tok.size() - dot - 1));
  }
  return most;
}

TEST_F(ToolWording, BbaInfoSpeaksInWords) {
  const std::string bba = Path("w.bba");
  ASSERT_EQ(RunTool("bap_encode " + kBvh + " -o " + bba), 0);
  const auto r = RunToolCaptured("bba_info " + bba + " --frames");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(r.out.find("kfi"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find(":003f"), std::string::npos) << "hex masks in the text output";
  EXPECT_NE(r.out.find("key frame index 0"), std::string::npos);
  EXPECT_NE(r.out.find("translation, rotation: bone 0 (Hips)"), std::string::npos) << r.out.substr(0, 3000);
  EXPECT_NE(r.out.find("model: skeleton"), std::string::npos);
  // --json keeps the machine form
  const auto j = RunToolCaptured("bba_info " + bba + " --json");
  ASSERT_EQ(j.code, 0);
  const auto doc = nlohmann::json::parse(j.out);
  EXPECT_EQ(doc["units"][0]["mask"].get<std::string>().rfind("0:003f", 0), 0u);
}

TEST_F(ToolWording, DecodedBvhPrecisionFollowsTheStep) {
  const std::string bba = Path("w.bba");
  ASSERT_EQ(RunTool("bap_encode " + kBvh + " -o " + bba + " --q 1"), 0);
  const auto info = RunToolCaptured("bba_info " + bba + " --json");
  const auto doc = nlohmann::json::parse(info.out);
  // expectation from the steps bba_info reports: 10^-d <= step, rotations printed in degrees
  const double t_step = doc["classes"][0]["qstep"].get<double>();
  const double r_step_deg = doc["classes"][1]["qstep"].get<double>() * 180.0 / std::numbers::pi;
  int expect = 0;
  for (double step : {t_step, r_step_deg}) {
    int d = 0;
    while (std::pow(10.0, -d) > step) ++d;
    expect = std::max(expect, d);
  }
  ASSERT_EQ(RunTool("bba_decode " + bba + " -o " + Path("auto.bvh")), 0);
  EXPECT_EQ(MotionDecimals(Path("auto.bvh")), expect);
  ASSERT_EQ(RunTool("bba_decode " + bba + " -o " + Path("p6.bvh") + " --precision 6"), 0);
  EXPECT_EQ(MotionDecimals(Path("p6.bvh")), 6);
  EXPECT_LT(fs::file_size(Path("auto.bvh")), fs::file_size(Path("p6.bvh")));
  ASSERT_EQ(RunTool("bba_decode " + bba + " -o " + Path("d2.bvh") + " --decimals 2"), 0);  // the old name
  EXPECT_EQ(MotionDecimals(Path("d2.bvh")), 2);
  // a coarser Q: fewer decimals, never more than the step supports
  ASSERT_EQ(RunTool("bap_encode " + kBvh + " -o " + Path("q20.bba") + " --q 20"), 0);
  ASSERT_EQ(RunTool("bba_decode " + Path("q20.bba") + " -o " + Path("q20.bvh")), 0);
  EXPECT_LE(MotionDecimals(Path("q20.bvh")), expect);
}

TEST_F(ToolWording, ConvertSummaryCountsOnlyKeptAnimations) {
  const auto r = RunToolCaptured("sb_convert " + kGlb + " -o " + Path("m.bt"));
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("dropped"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" 0 animation(s)"), std::string::npos) << r.out;
}

}  // namespace

namespace {

TEST_F(ToolWording, NumbersInMessagesAreReadableAndNamed) {
  // a BVH channel value of 1e300: named with its line, printed %g-style
  std::ofstream(Path("huge.bvh")) << "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition Zposition\n"
                                     " End Site\n {\n  OFFSET 0 1 0\n }\n}\nMOTION\nFrames: 2\nFrame Time: 0.1\n0 0 0\n0 1e300 0\n";
  auto r = RunToolCaptured("bap_encode " + Path("huge.bvh") + " -o " + Path("h.bba"));
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("huge.bvh:15:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("1e+300"), std::string::npos) << r.out;
  EXPECT_LT(r.out.size(), 300u) << r.out;
  // a range error on the command line states the range readably
  r = RunToolCaptured("bap_encode " + kBvh + " -o " + Path("h.bba") + " --gltf-fps 0");
  EXPECT_EQ(r.code, 2);
  EXPECT_LT(r.out.size(), 300u) << r.out;
  // the FBA range error states value, limit and the way out
  r = RunToolCaptured("bap_encode " BONESTREAM_SHARED_DATA "/bap/1.bap -o " + Path("h.fba") + " --q 0");
  EXPECT_EQ(r.code, 1) << r.out;
  for (const char* says : {"value", "at most", "--q", ".bba"}) EXPECT_NE(r.out.find(says), std::string::npos) << says << ": " << r.out;
}

}  // namespace

namespace {

// Progress: one line on a terminal, updated in place with '\r'; nothing in a pipe or with -q.
TEST_F(ToolWording, ProgressOnlyOnATerminal) {
  const std::string bba = Path("p.bba");
  const std::string encode = std::string(BONESTREAM_BIN_DIR) + "/bap_encode " + kBvh + " -o " + bba + " -y";
  // script(1) gives the program a pseudo-terminal as its standard error
  auto tty = tool_test::RunShellCaptured("script -q -e -c '" + encode + "' /dev/null");
  ASSERT_EQ(tty.code, 0) << tty.out;
  EXPECT_NE(tty.out.find("\rbap_encode: encode "), std::string::npos) << tty.out;
  EXPECT_NE(tty.out.find("(100%)"), std::string::npos) << tty.out;
  // the clip has 600 frames: 3 x 600 units of work, reported in whole percents
  EXPECT_NE(tty.out.find("/1800 ("), std::string::npos) << tty.out;
  auto quiet = tool_test::RunShellCaptured("script -q -e -c '" + encode + " -q' /dev/null");
  ASSERT_EQ(quiet.code, 0) << quiet.out;
  EXPECT_EQ(quiet.out.find("encode "), std::string::npos) << quiet.out;
  auto pipe = RunToolCaptured("bap_encode " + kBvh + " -o " + bba + " -y");
  ASSERT_EQ(pipe.code, 0) << pipe.out;
  EXPECT_EQ(pipe.out.find('\r'), std::string::npos) << pipe.out;
}

}  // namespace
