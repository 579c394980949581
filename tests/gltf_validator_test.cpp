// The official Khronos glTF validator (npm gltf-validator, tests/js/) on every kind of .glb
// the tools write: sb_convert from glTF and from a Draco .sbm (weights renormalized on export),
// sb_pose's posed mesh, sb_pose's model animated by a stream. No error may be reported.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "tool_test_support.hpp"

namespace {

namespace fs = std::filesystem;
using GltfValidator = tool_test::ScratchTest;
using tool_test::RunTool;
using tool_test::RunToolCaptured;

const std::string kData = BONESTREAM_SHARED_DATA "/gltf/";
const std::string kJs = BONESTREAM_SOURCE_DIR "/tests/js";

TEST_F(GltfValidator, EveryGlbTheToolsWriteIsValid) {
  if (std::system("command -v npm >/dev/null 2>&1 && command -v node >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "npm/node are not installed: the Khronos glTF validator cannot run (scripts/install-deps.sh installs them)";
  }
  ASSERT_TRUE(fs::exists(kJs + "/node_modules/gltf-validator"))
      << "npm is installed but gltf-validator is not: run scripts/install-deps.sh (npm ci in tests/js)";
  std::vector<std::string> written;
  auto tool = [&](const std::string& args, const std::string& out) {
    ASSERT_EQ(RunTool(args + " -o " + out), 0) << args;
    written.push_back(out);
  };
  for (const char* model : {"Testwuson.glb", "animation_with_skeleton.glb", "simple_skin.gltf"}) {
    const std::string stem = fs::path(model).stem().string();
    tool("sb_convert " + kData + model, Path(stem + "_copy.glb"));
    ASSERT_EQ(RunTool("sb_convert " + kData + model + " -o " + Path(stem + ".sbm")), 0);  // Draco
    tool("sb_convert " + Path(stem + ".sbm"), Path(stem + "_from_sbm.glb"));
    tool("sb_pose " + kData + model + " --time 0.3", Path(stem + "_posed.glb"));
    ASSERT_EQ(RunTool("bap_encode " + kData + model + " -o " + Path(stem + ".bba")), 0);
    tool("sb_pose " + kData + model + " --stream " + Path(stem + ".bba"), Path(stem + "_animated.glb"));
  }
  // a .bba with an embedded model, extracted with the stream as its animation
  ASSERT_EQ(RunTool("bap_encode " + kData + "Testwuson.glb --embed-model -o " + Path("emb.bba")), 0);
  tool("sb_convert " + Path("emb.bba"), Path("emb.glb"));
  tool("sb_pose " + Path("emb.bba"), Path("emb_animated.glb"));
  std::string files;
  for (const auto& f : written) files += " " + f;
  const auto r = tool_test::RunShellCaptured("node " + kJs + "/validate_gltf.js" + files);
  EXPECT_EQ(r.code, 0) << r.out;
  // the validator itself works: the source file with unnormalized float weights is flagged
  const auto src = tool_test::RunShellCaptured("node " + kJs + "/validate_gltf.js " + kData + "Testwuson.glb");
  EXPECT_NE(src.out.find("ACCESSOR_WEIGHTS_NON_NORMALIZED"), std::string::npos) << src.out;
}

}  // namespace
