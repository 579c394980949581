// The transform above a glTF skeleton's root (an armature node with scale 100, a rotation
// and a translation) survives into the stream and the decoded BVH: joint positions of the
// BVH match the glTF scene's own node globals (tests/gltf_reference.hpp) at every frame.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "bonestream/scene/bvh.hpp"
#include "gltf_reference.hpp"
#include "tool_test_support.hpp"

namespace {

using ArmatureScale = tool_test::ScratchTest;
using tool_test::RunToolCaptured;

TEST_F(ArmatureScale, ScaledRotatedArmatureSurvivesIntoTheBvh) {
  // simple_skin.gltf with the skinned node (the joints' parent) scaled, rotated and moved
  nlohmann::json doc = nlohmann::json::parse(std::ifstream(BONESTREAM_SHARED_DATA "/gltf/simple_skin.gltf"));
  const std::string buffer_uri = doc["buffers"][0]["uri"].get<std::string>();
  ASSERT_EQ(buffer_uri.rfind("data:", 0), 0u) << "the test expects an embedded buffer";
  doc["nodes"][0]["scale"] = {100.0, 100.0, 100.0};
  const double h = std::sin(0.3), c = std::cos(0.3);  // 0.6 rad about x
  doc["nodes"][0]["rotation"] = {h, 0.0, 0.0, c};
  doc["nodes"][0]["translation"] = {1.0, 2.0, 3.0};
  const std::string gltf = Path("scaled.gltf"), bba = Path("scaled.bba"), bvh = Path("scaled.bvh");
  std::ofstream(gltf) << doc.dump();

  auto r = RunToolCaptured("bap_encode " + gltf + " -o " + bba + " --q 0 --gltf-fps 10");
  ASSERT_EQ(r.code, 0) << r.out;
  r = RunToolCaptured("bba_decode " + bba + " -o " + bvh + " --precision 9");
  ASSERT_EQ(r.code, 0) << r.out;
  auto data = bonestream::scene::ReadBvh(bvh);
  ASSERT_TRUE(data.ok()) << data.error().message;
  const auto& sk = data->skeleton;

  const tinygltf::Model ref_doc = gltf_reference::LoadDoc(gltf);
  const std::vector<int> joints = ref_doc.skins[0].joints;  // bone order of the skeleton
  ASSERT_GE(sk.bones.size(), joints.size());
  ASSERT_GT(data->motion.frames.size(), 5u);
  double worst = 0, extent = 0;
  for (size_t f = 0; f < data->motion.frames.size(); ++f) {
    const double t = static_cast<double>(f) * data->motion.frame_time;
    const auto globals = gltf_reference::ReferenceGlobals(ref_doc, 0, t);
    const auto pos = bonestream::scene::JointPositions(sk, data->motion.frames[f]);
    for (size_t j = 0; j < joints.size(); ++j) {
      const glm::dvec3 want(globals[static_cast<size_t>(joints[j])][3]);
      const int b = sk.IndexOfName("node" + std::to_string(joints[j]));  // unnamed nodes are named by index
      ASSERT_GE(b, 0) << "joint node " << joints[j];
      worst = std::max(worst, glm::length(pos[static_cast<size_t>(b)] - want));
      extent = std::max(extent, glm::length(want));
    }
  }
  EXPECT_GT(extent, 50.0) << "the scale did not reach the joints";
  EXPECT_LT(worst, 1e-4 * extent) << "max joint error " << worst << " of positions up to " << extent;
}

}  // namespace
