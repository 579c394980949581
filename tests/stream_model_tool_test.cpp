// A stream and a model together: a .bba made with --embed-model is readable by sb_pose (posed
// by its own frames), sb_convert (the model, animated by the stream) and bba_decode; a
// stream made on another skeleton is refused by sb_pose --stream (or mapped by name).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "gltf_reference.hpp"
#include "tool_test_support.hpp"

namespace {

namespace fs = std::filesystem;
using StreamModelTool = tool_test::ScratchTest;
using tool_test::RunTool;
using tool_test::RunToolCaptured;

const std::string kData = BONESTREAM_SHARED_DATA "/gltf/";

using gltf_reference::Extent;
using gltf_reference::MaxDiff;
using tool_test::ObjVertices;

TEST_F(StreamModelTool, EmbeddedModelRoundTrip) {
  const std::string glb = kData + "Testwuson.glb", bba = Path("clip.bba");
  ASSERT_EQ(RunTool("bap_encode " + glb + " -o " + bba + " --embed-model"), 0);
  // reference: the original model posed by the stream's frame 12
  ASSERT_EQ(RunTool("sb_pose " + glb + " --stream " + bba + " --frame 12 -o " + Path("ref.obj")), 0);
  const auto ref = ObjVertices(Path("ref.obj"));
  ASSERT_GT(ref.size(), 100u);
  const double tol = 1e-3 * Extent(ref);  // the embedded .sbm is Draco-quantized
  // sb_pose poses the embedded model
  ASSERT_EQ(RunTool("sb_pose " + bba + " --frame 12 -o " + Path("emb.obj")), 0);
  const auto emb = ObjVertices(Path("emb.obj"));
  ASSERT_EQ(emb.size(), ref.size());
  EXPECT_LT(MaxDiff(emb, ref), tol);
  // sb_convert extracts it, animated by the stream: its animation at frame 12's time is that pose
  const auto conv = RunToolCaptured("sb_convert " + bba + " -o " + Path("model.glb"));
  ASSERT_EQ(conv.code, 0) << conv.out;
  EXPECT_NE(conv.out.find("1 animation(s)"), std::string::npos) << conv.out;
  ASSERT_EQ(RunTool("sb_pose " + Path("model.glb") + " --time 0.4 -o " + Path("conv.obj")), 0);  // 12 / 30 fps
  EXPECT_LT(MaxDiff(ObjVertices(Path("conv.obj")), ref), tol);
  // and differs from the rest pose (the animation is really there)
  ASSERT_EQ(RunTool("sb_pose " + Path("model.glb") + " -o " + Path("rest.obj")), 0);
  EXPECT_GT(MaxDiff(ObjVertices(Path("rest.obj")), ref), 10 * tol);
  // bba_decode reads it
  EXPECT_EQ(RunTool("bba_decode " + bba + " -o " + Path("clip.bvh")), 0);
  // a stream without an embedded model is not a model
  ASSERT_EQ(RunTool("bap_encode " + glb + " -o " + Path("bare.bba")), 0);
  const auto bare = RunToolCaptured("sb_pose " + Path("bare.bba") + " --frame 1 -o " + Path("x.obj"));
  EXPECT_EQ(bare.code, 2) << bare.out;
  EXPECT_NE(bare.out.find("--embed-model"), std::string::npos) << bare.out;
}

TEST_F(StreamModelTool, StreamOfAnotherSkeletonIsRefused) {
  const std::string other = Path("other.bba"), own = Path("own.bba");
  ASSERT_EQ(RunTool("bap_encode " + kData + "animation_with_skeleton.glb -o " + other), 0);
  ASSERT_EQ(RunTool("bap_encode " + kData + "Testwuson.glb -o " + own), 0);
  auto r = RunToolCaptured("sb_pose " + kData + "Testwuson.glb --stream " + other + " --frame 3 -o " + Path("x.obj"));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("does not fit the model"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--map names"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(Path("x.obj")));
  // by name: no joint name in common
  r = RunToolCaptured("sb_pose " + kData + "Testwuson.glb --stream " + other + " --frame 3 --map names -o " + Path("x.obj"));
  EXPECT_EQ(r.code, 2) << r.out;
  // the model's own stream fits, by ID and by name alike
  ASSERT_EQ(RunTool("sb_pose " + kData + "Testwuson.glb --stream " + own + " --frame 3 -o " + Path("ids.obj")), 0);
  ASSERT_EQ(RunTool("sb_pose " + kData + "Testwuson.glb --stream " + own + " --frame 3 --map names -o " + Path("names.obj")), 0);
  const auto a = ObjVertices(Path("ids.obj")), b = ObjVertices(Path("names.obj"));
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(MaxDiff(a, b), 0.0);
  // --map without --stream does nothing: refused
  EXPECT_EQ(RunTool("sb_pose " + kData + "Testwuson.glb --map names -o " + Path("y.obj")), 2);
}

}  // namespace
