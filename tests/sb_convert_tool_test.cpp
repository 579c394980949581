// sb_convert, run as a program: glTF -> .sbm (lossless and Draco) -> glTF / .bt round trips on
// the shared models, checked through the files' contents and through sb_pose; bad input gives a
// non-zero exit and no output file.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "bonestream/codec/file_io.hpp"
#include "bonestream/scene/gltf_io.hpp"
#include "bonestream/scene/sb_text.hpp"
#include "bonestream/scene/sbm_io.hpp"
#include "gltf_reference.hpp"
#include "tool_test_support.hpp"

namespace {

using namespace bonestream;
namespace fs = std::filesystem;

const std::string kData = BONESTREAM_SHARED_DATA "/gltf/";

using SbConvertTool = tool_test::ScratchTest;

using tool_test::RunTool;

using tool_test::ObjVertices;

TEST_F(SbConvertTool, LosslessSbmKeepsModelAndAnimationsExactly) {
  for (const char* f : {"Testwuson.glb", "animation_with_skeleton.glb", "simple_skin.gltf"}) {
    const std::string sbm = Path("m.sbm");
    ASSERT_EQ(RunTool("sb_convert " + kData + f + " -o " + sbm + " --lossless"), 0) << f;
    auto original = scene::ReadGltf(kData + f);
    ASSERT_TRUE(original.ok());
    std::vector<scene::GltfAnimation> anims;
    auto back = scene::ReadSbm(sbm, &anims);
    ASSERT_TRUE(back.ok()) << back.error().ToString();
    EXPECT_TRUE(*back == original->model) << f;
    EXPECT_TRUE(anims == original->animations) << f;
    // The animation survives: posing the .sbm at a time equals posing the glTF.
    const std::string a = Path("a.obj"), b = Path("b.obj");
    ASSERT_EQ(RunTool("sb_pose " + kData + f + " --time 0.3 -o " + a), 0);
    ASSERT_EQ(RunTool("sb_pose " + sbm + " --time 0.3 -o " + b), 0);
    EXPECT_EQ(ObjVertices(a), ObjVertices(b));
  }
}

TEST_F(SbConvertTool, DracoSbmIsSmallAndClose) {
  const std::string sbm = Path("w.sbm"), a = Path("a.obj"), b = Path("b.obj");
  ASSERT_EQ(RunTool("sb_convert " + kData + "Testwuson.glb -o " + sbm + " --position-bits 16"), 0);
  EXPECT_LT(fs::file_size(sbm), fs::file_size(kData + "Testwuson.glb") / 3);
  ASSERT_EQ(RunTool("sb_pose " + kData + "Testwuson.glb --time 0.7 -o " + a), 0);
  ASSERT_EQ(RunTool("sb_pose " + sbm + " --time 0.7 -o " + b), 0);
  const auto va = ObjVertices(a), vb = ObjVertices(b);
  // 16 bits over a 3.24-unit box: 2.5e-5 per component at rest; the pose scales it by the
  // joint matrices (about 1 here).
  EXPECT_LT(gltf_reference::MaxDiff(va, vb), 1e-4);
  EXPECT_GT(gltf_reference::MaxDiff(va, vb), 0.0);
}

TEST_F(SbConvertTool, TextAndGltfRoundTrips) {
  // glTF -> .bt -> lossless .sbm -> .wrl -> .bt: the text is the same every time after the first.
  const std::string bt1 = Path("a.bt"), sbm = Path("a.sbm"), wrl = Path("a.wrl"), bt2 = Path("b.bt");
  ASSERT_EQ(RunTool("sb_convert " + kData + "Testwuson.glb -o " + bt1), 0);
  ASSERT_EQ(RunTool("sb_convert " + bt1 + " -o " + sbm + " --lossless"), 0);
  ASSERT_EQ(RunTool("sb_convert " + sbm + " -o " + wrl), 0);
  ASSERT_EQ(RunTool("sb_convert " + wrl + " -o " + bt2), 0);
  EXPECT_EQ(*ReadFileText(bt1), *ReadFileText(bt2));
  EXPECT_EQ(ReadFileText(wrl)->rfind("#VRML V2.0 utf8", 0), 0u);
  // .bt -> .glb -> pose: same skin as the original glTF at rest.
  const std::string glb = Path("c.glb"), a = Path("a.obj"), b = Path("b.obj");
  ASSERT_EQ(RunTool("sb_convert " + bt1 + " -o " + glb), 0);
  ASSERT_EQ(RunTool("sb_pose " + kData + "Testwuson.glb -o " + a), 0);
  ASSERT_EQ(RunTool("sb_pose " + glb + " -o " + b), 0);
  EXPECT_LT(gltf_reference::MaxDiff(ObjVertices(a), ObjVertices(b)), 1e-5);
}

TEST_F(SbConvertTool, BadInputGivesNonZeroExitAndNoOutput) {
  const std::string sbm = Path("m.sbm");
  ASSERT_EQ(RunTool("sb_convert " + kData + "simple_skin.gltf -o " + sbm), 0);
  auto bytes = ReadFileBytes(sbm);
  ASSERT_TRUE(bytes.ok());
  const std::string cut = Path("cut.sbm");
  ASSERT_TRUE(WriteFileAtomic(cut, std::vector<uint8_t>(bytes->begin(), bytes->begin() + static_cast<long>(bytes->size() / 2))).ok());
  const std::string out = Path("out.glb");
  EXPECT_EQ(RunTool("sb_convert " + cut + " -o " + out), 1);
  EXPECT_FALSE(fs::exists(out));
  const std::string bt = Path("bad.bt");
  ASSERT_TRUE(WriteFileAtomic(bt, std::string("SBSkinnedModel { bones [ SBBone { boneID 2000 } ] }\n")).ok());
  EXPECT_EQ(RunTool("sb_convert " + bt + " -o " + out), 1);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(RunTool("sb_convert " + kData + "simple_skin.gltf -o " + Path("out.xyz")), 2);
  EXPECT_FALSE(fs::exists(Path("out.xyz")));
  EXPECT_EQ(RunTool("sb_convert " + kData + "simple_skin.gltf"), 2);
  EXPECT_EQ(RunTool("sb_convert /nonexistent.sbm -o " + out), 3);
  EXPECT_EQ(RunTool("sb_convert " + kData + "simple_skin.gltf -o " + out + " --position-bits 40"), 2);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(RunTool("sb_convert --help"), 0);
}

}  // namespace
