// sb_pose, run as a program on the shared glTF models: --time against the independent glTF
// skinning reference, --set against hand expectations (a rotated joint; a muscle whose control
// points all move by d moves its vertices by weight * d), --weights against the file's own
// weights, --stream against --time, and bad input (non-zero exit, no output file).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "bonestream/codec/file_io.hpp"
#include "bonestream/scene/sb_text.hpp"
#include "gltf_reference.hpp"
#include "tool_test_support.hpp"

namespace {

using namespace gltf_reference;
namespace fs = std::filesystem;

const std::string kData = BONESTREAM_SHARED_DATA "/gltf/";

using SbPoseTool = tool_test::ScratchTest;

using tool_test::RunTool;

std::vector<glm::dvec3> ObjVertices(const std::string& path, size_t* faces = nullptr) {
  std::ifstream in(path);
  std::vector<glm::dvec3> v;
  std::string line;
  size_t f = 0;
  while (std::getline(in, line)) {
    if (line.rfind("v ", 0) == 0) {
      std::istringstream s(line.substr(2));
      glm::dvec3 p;
      s >> p.x >> p.y >> p.z;
      v.push_back(p);
    } else if (line.rfind("f ", 0) == 0) {
      ++f;
    }
  }
  if (faces) *faces = f;
  return v;
}

TEST_F(SbPoseTool, TimeMatchesTheGltfReference) {
  for (const auto& [file, t] : std::vector<std::pair<std::string, double>>{{"Testwuson.glb", 0.5}, {"simple_skin.gltf", 2.3},
                                                                           {"animation_with_skeleton.glb", 0.61}}) {
    const std::string out = Path("posed.obj");
    ASSERT_EQ(RunTool("sb_pose " + kData + file + " --time " + std::to_string(t) + " -o " + out), 0) << file;
    size_t faces = 0;
    const auto v = ObjVertices(out, &faces);
    const auto ref = ReferencePose(LoadDoc(kData + file), 0, t, true);
    ASSERT_EQ(v.size(), ref.size());
    EXPECT_LT(MaxDiff(v, ref), 1e-5 * std::max(1.0, Extent(ref))) << file;
    EXPECT_GT(faces, 0u);
  }
  // .glb output: a static mesh with the same positions.
  const std::string glb = Path("posed.glb");
  ASSERT_EQ(RunTool("sb_pose " + kData + "Testwuson.glb --time 0.25 --animation 1 -o " + glb), 0);
  const tinygltf::Model doc = LoadDoc(glb);
  ASSERT_EQ(doc.meshes.size(), 1u);
  const auto pos = Floats(doc, doc.meshes[0].primitives[0].attributes.at("POSITION"));
  const auto ref = ReferencePose(LoadDoc(kData + "Testwuson.glb"), 1, 0.25, true);
  ASSERT_EQ(pos.size(), 3 * ref.size());
  double e = 0;
  for (size_t i = 0; i < ref.size(); ++i) e = std::max(e, glm::length(glm::dvec3(pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]) - ref[i]));
  EXPECT_LT(e, 1e-5 * std::max(1.0, Extent(ref)));
}

TEST_F(SbPoseTool, SetBoneRotationMatchesTheReferenceWithThatRotation) {
  const std::string out = Path("set.obj");
  // boneID 1 = joint 1 of simple_skin = node 2; rotation 0.6 rad about z.
  ASSERT_EQ(RunTool("sb_pose " + kData + "simple_skin.gltf --set \"bone:1.rotation=0 0 1 0.6\" -o " + out), 0);
  tinygltf::Model doc = LoadDoc(kData + "simple_skin.gltf");
  doc.nodes[2].rotation = {0.0, 0.0, std::sin(0.3), std::cos(0.3)};
  const auto ref = ReferencePose(doc, -1, 0.0, true);
  const auto v = ObjVertices(out);
  EXPECT_LT(MaxDiff(v, ref), 1e-6);
  // The two lowest vertices (weight 1 on joint 0) do not move; the top ones do.
  EXPECT_NEAR(v[0].y, 0.0, 1e-6);
  EXPECT_GT(std::abs(v[9].x - 1.0), 0.1);
}

TEST_F(SbPoseTool, SetMuscleControlPointsMovesVerticesByWeightTimesTheShift) {
  // A two-triangle skin, one bone weighting everything, one muscle on vertices 1 (w 1) and
  // 2 (w 0.5). Moving every control point by d moves the whole curve by d (affine
  // invariance), so the bound vertices move by w * d.
  using namespace bonestream::scene;
  SBSkinnedModel m;
  m.skin_coord = {{0, 0, 0}, {4, 5, 0}, {6, 10, 0}, {0, 10, 0}};
  SBSkinShape s;
  s.indices = {0, 1, 2, 0, 2, 3};
  m.skin = {s};
  SBBone b;
  b.name = "root";
  b.skin_coord_index = {0, 1, 2, 3};
  b.skin_coord_weight = {1, 1, 1, 1};
  m.bones = {b};
  SBMuscle mu;
  mu.name = "muscle";
  mu.skin_coord_index = {1, 2};
  mu.skin_coord_weight = {1.0, 0.5};
  NurbsCurve c;
  c.order = 3;
  c.control_point = {{3, 5, 0, 1}, {6, 10, 0, 1}, {3, 15, 0, 1}};
  c.knot = {0, 0, 0, 1, 1, 1};
  mu.muscle_curve = c;
  m.muscles = {mu};
  const std::string bt = Path("muscle.bt");
  ASSERT_TRUE(WriteSBText(bt, m).ok());
  const std::string out = Path("muscle.obj");
  ASSERT_EQ(RunTool("sb_pose " + bt + " --set \"muscle:0.controlPoint=3.5 5 0 1, 6.5 10 0 1, 3.5 15 0 1\" -o " + out), 0);
  const auto v = ObjVertices(out);
  ASSERT_EQ(v.size(), 4u);
  EXPECT_NEAR(v[0].x, 0.0, 1e-6);
  EXPECT_NEAR(v[1].x, 4.5, 1e-5);
  EXPECT_NEAR(v[1].y, 5.0, 1e-5);
  EXPECT_NEAR(v[2].x, 6.25, 1e-5);
  EXPECT_NEAR(v[3].x, 0.0, 1e-6);
  // Wrong number of control points: a usage error and no file.
  const std::string bad = Path("bad.obj");
  EXPECT_EQ(RunTool("sb_pose " + bt + " --set \"muscle:0.controlPoint=1 2 3 1\" -o " + bad), 2);
  EXPECT_FALSE(fs::exists(bad));
  EXPECT_EQ(RunTool("sb_pose " + bt + " --set \"bone:5.rotation=0 0 1 1\" -o " + bad), 2);
  EXPECT_EQ(RunTool("sb_pose " + bt + " --set \"bone:0.rotation=0 0 1\" -o " + bad), 2);
  EXPECT_FALSE(fs::exists(bad));
}

TEST_F(SbPoseTool, WeightsAreTheFilesWeightsNormalizedAndSorted) {
  const std::string csv = Path("w.csv");
  ASSERT_EQ(RunTool("sb_pose " + kData + "animation_with_skeleton.glb --weights " + csv), 0);
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "vertex,boneID,weight");
  std::map<long, std::map<int, double>> w;
  long prev_v = -1;
  int prev_b = -1;
  size_t rows = 0;
  while (std::getline(in, line)) {
    long v;
    int b;
    double x;
    ASSERT_EQ(std::sscanf(line.c_str(), "%ld,%d,%lf", &v, &b, &x), 3) << line;
    EXPECT_TRUE(v > prev_v || (v == prev_v && b > prev_b)) << line;
    EXPECT_GT(x, 0.0);
    prev_v = v;
    prev_b = b;
    w[v][b] = x;
    ++rows;
  }
  // Independent: the file's JOINTS_0 / WEIGHTS_0 (joint index = boneID), divided by their sum.
  const tinygltf::Model doc = LoadDoc(kData + "animation_with_skeleton.glb");
  const auto& prim = doc.meshes[0].primitives[0];
  const auto jts = Floats(doc, prim.attributes.at("JOINTS_0"));
  const auto wts = Floats(doc, prim.attributes.at("WEIGHTS_0"), true);
  ASSERT_EQ(w.size(), jts.size() / 4);
  size_t expected_rows = 0;
  for (size_t v = 0; v < jts.size() / 4; ++v) {
    std::map<int, double> e;
    double sum = 0;
    for (int k = 0; k < 4; ++k) {
      const double x = wts[4 * v + static_cast<size_t>(k)];
      if (x > 0) e[static_cast<int>(jts[4 * v + static_cast<size_t>(k)])] += x;
      sum += x;
    }
    expected_rows += e.size();
    for (const auto& [b, x] : e) EXPECT_NEAR(w[static_cast<long>(v)][b], x / sum, 1e-8) << v << " " << b;
  }
  EXPECT_EQ(rows, expected_rows);
}

TEST_F(SbPoseTool, StreamFramesMatchTheAnimation) {
  const std::string bba = Path("wuson.bba");
  ASSERT_EQ(RunTool("bap_encode " + kData + "Testwuson.glb -o " + bba), 0);
  const std::string a = Path("stream.obj"), b = Path("time.obj");
  ASSERT_EQ(RunTool("sb_pose " + kData + "Testwuson.glb --stream " + bba + " --frame 12 -o " + a), 0);
  ASSERT_EQ(RunTool("sb_pose " + kData + "Testwuson.glb --time 0.4 -o " + b), 0);  // frame 12 at 30 fps
  const auto va = ObjVertices(a), vb = ObjVertices(b);
  ASSERT_EQ(va.size(), vb.size());
  // The BBA stream is lossy (default Q): within 0.5% of the model's size.
  EXPECT_LT(MaxDiff(va, vb), 5e-3 * Extent(vb));
  // The whole stream as an animated glTF: its frame 12 (t = 0.4 s) poses like --frame 12.
  const std::string anim = Path("anim.glb"), c = Path("anim.obj");
  ASSERT_EQ(RunTool("sb_pose " + kData + "Testwuson.glb --stream " + bba + " -o " + anim), 0);
  ASSERT_EQ(RunTool("sb_pose " + anim + " --time 0.4 -o " + c), 0);
  EXPECT_LT(MaxDiff(ObjVertices(c), va), 1e-5 * Extent(va));
  EXPECT_EQ(RunTool("sb_pose " + kData + "Testwuson.glb --stream " + bba + " -o " + Path("no.obj")), 2);
  EXPECT_EQ(RunTool("sb_pose " + kData + "Testwuson.glb --stream " + bba + " --frame 100000 -o " + Path("no.obj")), 2);
  EXPECT_FALSE(fs::exists(Path("no.obj")));
}

TEST_F(SbPoseTool, BadInputGivesNonZeroExitAndNoOutput) {
  const std::string junk = Path("junk.glb");
  ASSERT_TRUE(bonestream::WriteFileAtomic(junk, std::string("glTF\x02\0\0\0garbage", 15)).ok());
  const std::string out = Path("out.obj");
  EXPECT_EQ(RunTool("sb_pose " + junk + " --time 0 -o " + out), 1);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(RunTool("sb_pose " + kData + "Testwuson.glb --time 0 -o " + Path("out.xyz")), 2);
  EXPECT_EQ(RunTool("sb_pose " + kData + "Testwuson.glb"), 2);  // no output asked for
  EXPECT_EQ(RunTool("sb_pose"), 2);
  EXPECT_EQ(RunTool("sb_pose " + kData + "Testwuson.glb --time 0 --animation 9 -o " + out), 2);
  EXPECT_EQ(RunTool("sb_pose /nonexistent.glb --time 0 -o " + out), 3);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(RunTool("sb_pose --help"), 0);
}

}  // namespace
