// Exit codes as README.md "Exit codes" documents them, for every class of command-line error
// and every tool: 0 ok (also --help, --version), 1 bad input, 2 bad usage, 3 I/O -- never a
// CLI11-internal number (105, 106, 109, ...). Also: options that would do nothing are refused,
// naming the option.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "tool_test_support.hpp"

namespace {

namespace fs = std::filesystem;
using ExitCodes = tool_test::ScratchTest;
using tool_test::RunToolCaptured;

const std::string kBvh = BONESTREAM_SOURCE_DIR "/data/cmu_01_01.bvh";
const std::string kBap = BONESTREAM_SOURCE_DIR "/data/cmu_01_01_walk.bap";
const std::string kGlb = BONESTREAM_SHARED_DATA "/gltf/Testwuson.glb";
const char* const kTools[] = {"bap_encode", "bba_decode", "bba_info", "sb_pose", "sb_convert"};

size_t Count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

// Runs and checks the exit code and that the message contains `says`.
void Expect(const std::string& args, int code, const std::string& says = "") {
  const auto r = RunToolCaptured(args);
  EXPECT_EQ(r.code, code) << args << "\n" << r.out;
  if (!says.empty()) {
    EXPECT_NE(r.out.find(says), std::string::npos) << args << "\n" << r.out;
  }
}

TEST_F(ExitCodes, HelpVersionAndNoArguments) {
  for (const std::string tool : kTools) {
    auto r = RunToolCaptured(tool + " --help");
    EXPECT_EQ(r.code, 0) << tool;
    EXPECT_NE(r.out.find("Usage: " + tool), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("Examples:"), std::string::npos) << tool;
    EXPECT_NE(r.out.find("--quiet"), std::string::npos) << tool;
    r = RunToolCaptured(tool + " --version");
    EXPECT_EQ(r.code, 0) << tool;
    EXPECT_NE(r.out.find(tool + " (bonestream) 0."), std::string::npos) << r.out;
    r = RunToolCaptured(tool);  // no arguments: the usage, exit 2
    EXPECT_EQ(r.code, 2) << tool;
    EXPECT_NE(r.out.find("Usage: " + tool), std::string::npos) << r.out;
  }
  // defaults are shown
  const auto r = RunToolCaptured("bap_encode --help");
  EXPECT_NE(r.out.find("=1"), std::string::npos) << r.out;           // --q default
  EXPECT_NE(r.out.find("=predictive"), std::string::npos) << r.out;  // --mode default
}

TEST_F(ExitCodes, EveryParseErrorClassIsTwo) {
  const std::string out = " -o " + Path("o.bba");
  Expect("bap_encode " + kBvh + out + " --q 1000", 2, "--q");            // validation: out of range
  Expect("bap_encode " + kBvh + out + " --q abc", 2, "--q");             // conversion: not a number
  Expect("bap_encode " + kBvh + out + " --intra-period 1e11", 2, "--intra-period");
  Expect("bap_encode " + kBvh + out + " --intra-period auto4", 2, "--intra-period");      // a number or auto
  Expect("bap_encode " + kBvh + out + " --max-intra-seconds 8", 2, "--max-intra-seconds");  // only with auto
  Expect("bap_encode " + kBvh + out + " --keyframe-selection best", 2, "--keyframe-selection");  // greedy or fewest
  Expect("bap_encode " + kBvh, 2, "--output");                           // required option missing
  Expect("bap_encode " + kBvh + out + " --bogus", 2, "--bogus");         // unknown option
  Expect("bap_encode " + kBvh + out + " --q", 2, "--q");                 // option without its value
  Expect("bap_encode " + kBvh + out + " --mode fast", 2, "--mode");      // not one of the choices
  Expect("bap_encode " + kBvh + out + " extra.bvh", 2);                  // extra positional
  Expect("bap_encode " + kBvh + out + " -v -q", 2);                      // excluded pair
  Expect("bap_encode " + kBvh + out + " --gltf-fps 0", 2, "0.001");      // readable range
  Expect("bba_decode x.bba -o y.bvh --precision 13", 2, "--precision");
  Expect("bba_info", 2, "Usage");
  Expect("sb_pose " + kGlb + " --time 1 --stream x.bba -o " + Path("p.obj"), 2, "excludes");
  Expect("sb_convert " + kGlb + " -o " + Path("m.sbm") + " --level 11", 2, "--level");
  // each message names the tool and points to --help
  const auto r = RunToolCaptured("bba_decode --nope");
  EXPECT_NE(r.out.find("bba_decode: error:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--help"), std::string::npos) << r.out;
}

TEST_F(ExitCodes, InputErrors) {
  Expect("bap_encode " + Path("missing.bvh") + " -o " + Path("o.bba"), 3, "missing.bvh");
  Expect("bba_decode " + Path("missing.bba") + " -o " + Path("o.bvh"), 3, "missing.bba");
  Expect("bba_info " + Path("missing.bba"), 3, "missing.bba");
  Expect("sb_pose " + Path("missing.glb") + " -o " + Path("o.obj"), 3, "missing.glb");
  // a BVH with no frames: bad input (1), the file named once
  {
    std::ifstream in(kBvh);
    std::ofstream z(Path("zero.bvh"));
    std::string line;
    while (std::getline(in, line) && line.rfind("MOTION", 0) != 0) z << line << "\n";
    z << "MOTION\nFrames: 0\nFrame Time: 0.0083333\n";
  }
  const auto r = RunToolCaptured("bap_encode " + Path("zero.bvh") + " -o " + Path("z.bba"));
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_EQ(Count(r.out, "zero.bvh"), 1u) << r.out;
  EXPECT_FALSE(fs::exists(Path("z.bba")));
  // a damaged stream is bad input
  std::ofstream(Path("junk.bba")) << "this is not a stream";
  Expect("bba_decode " + Path("junk.bba") + " -o " + Path("j.bvh"), 1, "junk.bba");
}

TEST_F(ExitCodes, OptionsThatWouldDoNothingAreRefused) {
  const std::string bba = Path("o.bba"), fba = Path("o.fba");
  Expect("bap_encode " + kBvh + " -o " + bba + " --recon " + Path("r.bap"), 2, "--recon");
  Expect("bap_encode " + kBvh + " -o " + bba + " --gltf-fps 24", 2, "--gltf-fps");
  Expect("bap_encode " + kBvh + " -o " + bba + " --embed-model", 2, "--embed-model");
  Expect("bap_encode " + kBvh + " -o " + bba + " --strict", 2, "--strict");
  Expect("bap_encode " + kBap + " -o " + fba + " --embed-model", 2, "--embed-model");
  Expect("bap_encode " + kBap + " -o " + fba + " --keyframe-tolerance 0.01", 2, "--keyframe-tolerance");
  Expect("bap_encode " + kBap + " -o " + fba + " --keyframe-selection fewest", 2, "--keyframe-selection");
  Expect("bap_encode " + kBvh + " -o " + bba + " --keyframe-selection fewest", 2, "--keyframe-selection");  // no key frames dropped
  Expect("bap_encode " + kBap + " -o " + fba + " --prediction-order 2", 2, "--prediction-order");
  Expect("bap_encode " + kBap + " -o " + bba + " --union-mask", 2, "--union-mask");
  Expect("bap_encode " + kBvh + " -o " + bba + " --rotation-step 0", 2, "--rotation-step");
  Expect("bap_encode " + kBvh + " -o " + bba + " --rotation-step -1", 2, "--rotation-step");
  EXPECT_FALSE(fs::exists(bba));
  EXPECT_FALSE(fs::exists(fba));
  // .fap input (FAP face animation): the skeleton and .bba options do nothing
  Expect("bap_encode " BONESTREAM_SHARED_DATA "/fap/joy.fap -o " + fba + " --clamp-joints limits.json", 2, "--clamp-joints");
  Expect("bap_encode " BONESTREAM_SHARED_DATA "/fap/joy.fap -o " + fba + " --repeat-model", 2, "--repeat-model");
  EXPECT_FALSE(fs::exists(fba));
  // bba_decode: --from-frame beyond the stream (.fba and .bba); --precision for a .json output
  ASSERT_EQ(RunToolCaptured("bap_encode " + kBap + " -o " + fba).code, 0);
  ASSERT_EQ(RunToolCaptured("bap_encode " + kBvh + " -o " + bba).code, 0);
  Expect("bba_decode " + fba + " -o " + Path("d.bap") + " --from-frame 99999", 2, "has frames 0..");
  EXPECT_FALSE(fs::exists(Path("d.bap")));
  Expect("bba_decode " + bba + " -o " + Path("d.bvh") + " --from-frame 99999", 2, "frames 0..599");
  Expect("bba_decode " + bba + " -o " + Path("d.json") + " --precision 3", 2, "--precision");
  EXPECT_FALSE(fs::exists(Path("d.bvh")));
  Expect("bba_decode " + bba + " -o " + Path("d.bvh") + " --from-frame 599", 0);
  // sb_convert: .sbm settings for another output; sb_pose: --animation without --time, --frame without a stream
  Expect("sb_convert " + kGlb + " -o " + Path("m.glb") + " --position-bits 12", 2, "--position-bits");
  Expect("sb_convert " + kGlb + " -o " + Path("m.sbm") + " --mpeg4-strict", 2, "--mpeg4-strict");
  Expect("sb_pose " + kGlb + " --animation 1 -o " + Path("p.obj"), 2, "--animation");
  Expect("sb_pose " + kGlb + " --frame 3 -o " + Path("p.obj"), 2, "--frame");
  Expect("sb_pose " + kGlb + " --dqs --weights " + Path("w.csv"), 2, "--dqs");
  EXPECT_FALSE(fs::exists(Path("m.glb")) || fs::exists(Path("m.sbm")) || fs::exists(Path("p.obj")) || fs::exists(Path("w.csv")));
}

TEST_F(ExitCodes, QuietPrintsNothingOnSuccess) {
  auto r = RunToolCaptured("bap_encode -q " + kBvh + " -o " + Path("o.bba"));
  EXPECT_EQ(r.code, 0);
  EXPECT_EQ(r.out, "");
  r = RunToolCaptured("bap_encode " + kBvh + " -o " + Path("o2.bba"));
  EXPECT_NE(r.out.find("600 frames"), std::string::npos) << r.out;
  r = RunToolCaptured("bba_decode -v " + Path("o.bba") + " -o " + Path("o.bvh"));
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("wrote " + Path("o.bvh")), std::string::npos) << r.out;
}

}  // namespace
