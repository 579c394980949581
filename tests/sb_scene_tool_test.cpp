// sb_convert / sb_pose on MPEG-4 scenes (issue 13), run as programs: exit codes for scenes
// refused for a bad value, GPAC-style input, SBVCAnimation, --mpeg4-strict.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "bonestream/codec/file_io.hpp"
#include "gltf_reference.hpp"
#include "tool_test_support.hpp"

namespace {

using namespace bonestream;
namespace fs = std::filesystem;
using tool_test::RunTool;
using tool_test::RunToolCaptured;
using SbSceneTool = tool_test::ScratchTest;

const std::string kData = BONESTREAM_SHARED_DATA "/gltf/";

using gltf_reference::Extent;
using gltf_reference::MaxDiff;
using tool_test::ObjVertices;

TEST_F(SbSceneTool, SceneRefusedForABadValueExitsOne) {
  const std::string out = Path("out.glb");
  // min > max, painted weights that do not sum to 1: values the validator refuses.
  for (const char* field : {"ikYawLimit [ 1 -1 ]", "skinCoordIndex [ 0 ] skinCoordWeight [ 0.3 ]"}) {
    const std::string bt = Path("bad.bt");
    ASSERT_TRUE(WriteFileAtomic(bt, "Group { children [ SBSkinnedModel { skinCoord Coordinate { point [ 0 0 0 ] }\n"
                                    "  skeleton [ SBBone { boneID 1 " + std::string(field) + " } ] } ] }\n").ok());
    const auto r = RunToolCaptured("sb_convert " + bt + " -o " + out);
    EXPECT_EQ(r.code, 1) << field << "\n" << r.out;
    EXPECT_NE(r.out.find("bad.bt"), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(out));
    EXPECT_EQ(RunTool("sb_pose " + bt + " -o " + Path("p.obj")), 1) << field;
  }
}

TEST_F(SbSceneTool, WrittenSceneWithTheGltfStreamPosesAsTheGltf) {
  // glTF -> .bba (its animation) and glTF -> .bt; the .bt posed with that stream equals the
  // glTF posed with it (sb_pose rebases the stream to the scene's registration, the bind pose).
  for (const char* f : {"simple_skin.gltf", "animation_with_skeleton.glb", "Testwuson.glb"}) {
    SCOPED_TRACE(f);
    const std::string bba = Path("s.bba"), bt = Path("m.bt"), a = Path("a.obj"), b = Path("b.obj");
    ASSERT_EQ(RunTool("bap_encode " + kData + f + " -o " + bba), 0);
    const auto conv = RunToolCaptured("sb_convert " + kData + f + " -o " + bt);
    ASSERT_EQ(conv.code, 0) << conv.out;
    // Where the glTF rest pose is not the bind pose, the tool says so; float rounding is not news.
    EXPECT_EQ(conv.out.find("written with their bind pose") != std::string::npos, std::string(f) != "Testwuson.glb") << conv.out;
    const std::string text = *ReadFileText(bt);
    EXPECT_EQ(text.find("#@"), std::string::npos);
    EXPECT_NE(text.find("\nGroup {"), std::string::npos);
    for (int frame : {0, 7, 20}) {
      ASSERT_EQ(RunTool("sb_pose " + kData + f + " --stream " + bba + " --frame " + std::to_string(frame) + " -o " + a), 0);
      const auto r = RunToolCaptured("sb_pose " + bt + " --stream " + bba + " --frame " + std::to_string(frame) + " -o " + b);
      ASSERT_EQ(r.code, 0) << r.out;
      EXPECT_NE(r.out.find("values rebased"), std::string::npos) << r.out;
      const auto va = ObjVertices(a), vb = ObjVertices(b);
      ASSERT_FALSE(va.empty());
      EXPECT_LT(MaxDiff(va, vb), 1e-5 * Extent(va)) << frame;
    }
  }
}

TEST_F(SbSceneTool, XmtConvertsBothWays) {
  const std::string xmt = Path("a.xmt"), bt1 = Path("b.bt"), bt2 = Path("c.bt"), a = Path("a.obj"), b = Path("b.obj");
  ASSERT_EQ(RunTool("sb_convert " + kData + "Testwuson.glb -o " + xmt), 0);
  ASSERT_EQ(RunTool("sb_convert " + xmt + " -o " + bt1), 0);
  ASSERT_EQ(RunTool("sb_convert " + kData + "Testwuson.glb -o " + bt2), 0);
  EXPECT_EQ(*ReadFileText(bt1), *ReadFileText(bt2));
  EXPECT_EQ(ReadFileText(xmt)->rfind("<?xml", 0), 0u);
  ASSERT_EQ(RunTool("sb_pose " + xmt + " -o " + a), 0);
  ASSERT_EQ(RunTool("sb_pose " + bt2 + " -o " + b), 0);
  EXPECT_EQ(ObjVertices(a), ObjVertices(b));
  // A bad value in an XMT file: exit 1, the message names the XML line.
  const std::string bad = Path("bad.xmt");
  ASSERT_TRUE(WriteFileAtomic(bad, "<XMT-A><Body><Replace><Scene><Group><children>\n<SBSkinnedModel>\n<skeleton>\n"
                                   "<SBBone boneID=\"x\"/></skeleton></SBSkinnedModel></children></Group></Scene></Replace></Body></XMT-A>\n").ok());
  const auto r = RunToolCaptured("sb_convert " + bad + " -o " + Path("o.bt"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("bad.xmt:4: SBBone.boneID: expected numbers"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(Path("o.bt")));
}

TEST_F(SbSceneTool, SbvcAnimationPlaysItsStream) {
  // A scene that names its stream: sb_pose scene.bt --time T poses the frame at T of walk.bba.
  const std::string bba = Path("walk.bba"), bt = Path("m.bt"), scene = Path("scene.bt");
  ASSERT_EQ(RunTool("bap_encode " + kData + "animation_with_skeleton.glb -o " + bba), 0);
  ASSERT_EQ(RunTool("sb_convert " + kData + "animation_with_skeleton.glb -o " + bt), 0);
  std::string text = *ReadFileText(bt);
  const size_t model = text.find("    SBSkinnedModel {");
  const size_t end = text.rfind("  ]\n}");
  ASSERT_NE(model, std::string::npos);
  ASSERT_NE(end, std::string::npos);
  text = text.substr(0, end) + "    SBVCAnimation { url [ \"walk.bba\" ] virtualCharacters [ USE hero ] }\n" + text.substr(end);
  text.replace(model, 20, "    DEF hero SBSkinnedModel {");
  ASSERT_TRUE(WriteFileAtomic(scene, text).ok());
  const std::string a = Path("a.obj"), b = Path("b.obj"), c = Path("c.obj");
  ASSERT_EQ(RunTool("sb_pose " + kData + "animation_with_skeleton.glb --stream " + bba + " --frame 12 -o " + a), 0);
  const auto r = RunToolCaptured("sb_pose " + scene + " --time 0.4 -o " + b);  // 30 fps: frame 12
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("frame 12 of"), std::string::npos) << r.out;
  const auto va = ObjVertices(a);
  EXPECT_LT(MaxDiff(va, ObjVertices(b)), 1e-5 * Extent(va));
  // The scene keeps its SBVCAnimation through sb_convert (to XMT and back), and plays from there.
  const std::string xmt = Path("scene.xmt");
  ASSERT_EQ(RunTool("sb_convert " + scene + " -o " + xmt), 0);
  EXPECT_NE(ReadFileText(xmt)->find("<SBVCAnimation url=\"&quot;walk.bba&quot;\">"), std::string::npos);
  ASSERT_EQ(RunTool("sb_pose " + xmt + " --time 0.4 -o " + c), 0);
  EXPECT_EQ(ObjVertices(b), ObjVertices(c));
  // Past the end: the last frame. A missing stream: an I/O error, no output.
  ASSERT_EQ(RunTool("sb_pose " + scene + " --time 100 -o " + c), 0);
  fs::remove(bba);
  EXPECT_EQ(RunTool("sb_pose " + scene + " --time 0.4 -o " + Path("d.obj")), 3);
  EXPECT_FALSE(fs::exists(Path("d.obj")));
}

TEST_F(SbSceneTool, Mpeg4StrictDropsWeighsComputationSkinCoordAndSaysSo) {
  const std::string in = Path("w.bt"), paper = Path("paper.bt"), strict = Path("strict.bt");
  ASSERT_TRUE(WriteFileAtomic(in, "Group { children [ SBSkinnedModel {\n"
                                  "  skinCoord Coordinate { point [ 0 0 0, 0 1 0 ] }\n"
                                  "  weighsComputationSkinCoord Coordinate { point [ 0 0 0, 0 1.5 0 ] }\n"
                                  "  skeleton [ SBBone { boneID 0 sectionPosition [ 0 1 ] sectionInner [ 1 1 ] sectionOuter [ 2 2 ] } ] } ] }\n")
                  .ok());
  // Default: what the paper means (a Coordinate), no warning about it.
  auto r = RunToolCaptured("sb_convert " + in + " -o " + paper);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(r.out.find("weighsComputationSkinCoord"), std::string::npos) << r.out;
  EXPECT_NE(ReadFileText(paper)->find("weighsComputationSkinCoord Coordinate {"), std::string::npos);
  // --mpeg4-strict: what GPAC accepts (the field left out), and the tool says so.
  r = RunToolCaptured("sb_convert " + in + " -o " + strict + " --mpeg4-strict");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("warning: weighsComputationSkinCoord left out"), std::string::npos) << r.out;
  EXPECT_EQ(ReadFileText(strict)->find("weighsComputationSkinCoord"), std::string::npos);
}

TEST_F(SbSceneTool, GpacStyleSceneNotesWhatItSkipsAndKeepsTheLineSet) {
  const std::string in = std::string(BONESTREAM_SOURCE_DIR) + "/tests/data/scenes/gpac_style.bt";
  auto r = RunToolCaptured("sb_pose " + in + " -o " + Path("p.obj"));
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("warning: " + in + ":51:9: skin Shape: Box has no skinCoord points"), std::string::npos) << r.out;
  EXPECT_EQ(ObjVertices(Path("p.obj")).size(), 6u);
  const std::string xmt = Path("g.xmt"), bt = Path("g.bt");
  ASSERT_EQ(RunTool("sb_convert " + in + " -o " + xmt), 0);
  ASSERT_EQ(RunTool("sb_convert " + xmt + " -o " + bt), 0);
  EXPECT_NE(ReadFileText(xmt)->find("<IndexedLineSet coordIndex=\"2 4 -1 3 5 -1\">"), std::string::npos);
  EXPECT_NE(ReadFileText(bt)->find("geometry IndexedLineSet {"), std::string::npos);
}

}  // namespace
