// sb_convert / sb_pose on MPEG-4 scenes (issue 13), run as programs: exit codes for scenes
// refused for a bad value, GPAC-style input, SBVCAnimation, --mpeg4-strict.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "bonestream/codec/file_io.hpp"
#include "tool_test_support.hpp"

namespace {

using namespace bonestream;
namespace fs = std::filesystem;
using tool_test::RunTool;
using tool_test::RunToolCaptured;
using SbSceneTool = tool_test::ScratchTest;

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

}  // namespace
