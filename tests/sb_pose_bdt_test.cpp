// ModelPoser applies body deformation tables as BAP values change (the FBA path), on the VREng
// body: its 16 segment meshes (../shared/data/vreng_body) become the skin shapes of an
// SBSkinnedModel over the default H-Anim skeleton, each mesh bound rigidly to its joint.
// Expected positions are computed independently: K_j (from WorldTransforms of the H-Anim pose)
// times (rest vertex + the hand-interpolated table displacement).
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <sstream>

#include "bonestream/scene/body_def_table.hpp"
#include "bonestream/scene/hanim_body.hpp"
#include "bonestream/scene/rotation.hpp"
#include "bonestream/scene/sb_pose.hpp"

using namespace bonestream;
using namespace bonestream::scene;

namespace {

// VREng's OFF variant: "nv nn np", vertex lines, normal lines, "v a b c n i j k" polygons.
bool ReadVrengOff(const std::string& path, std::vector<glm::dvec3>* v, std::vector<int>* tri) {
  std::ifstream in(path);
  if (!in) return false;
  size_t nv = 0, nn = 0, np = 0;
  in >> nv >> nn >> np;
  for (size_t i = 0; i < nv; ++i) {
    glm::dvec3 p;
    in >> p.x >> p.y >> p.z;
    v->push_back({p.x, p.z, -p.y});  // VREng Z up -> H-Anim Y up, facing +Z
  }
  for (size_t i = 0; i < nn; ++i) {
    double a, b, c;
    in >> a >> b >> c;
  }
  std::string tag;
  for (size_t i = 0; i < np && (in >> tag); ++i) {
    int a, b, c, x, y, z;
    std::string n;
    in >> a >> b >> c >> n >> x >> y >> z;
    tri->insert(tri->end(), {a, b, c});
  }
  return static_cast<bool>(in) && tri->size() == 3 * np;
}

struct VrengModel {
  HanimBody body;
  SBSkinnedModel model;
  std::map<std::string, std::pair<int, int>> range;  // mesh -> [first, end) skinCoord
  std::map<std::string, int> bone;                    // mesh -> bone index
};

const VrengModel& Vreng() {
  static const VrengModel vm = [] {
    VrengModel r;
    r.body = MakeDefaultHanimBody();
    const Skeleton& s = r.body.skeleton;
    for (const Bone& b : s.bones) {
      SBBone sb;
      sb.bone_id = b.id;
      sb.name = b.name;
      sb.parent = b.parent;
      sb.translation = b.rest.translation;
      sb.center = b.rest.center;
      sb.rotation = QuatToAxisAngle(b.rest.rotation);
      sb.rotation_order = b.rotation_order;
      r.model.bones.push_back(sb);
    }
    r.model.name = "vreng_man";
    const std::pair<const char*, const char*> parts[] = {
        {"head", "skullbase"},     {"neck", "vc6"},         {"chest", "vt10"},       {"hip", "HumanoidRoot"},
        {"shoulder_l", "l_shoulder"}, {"forearm_l", "l_elbow"}, {"hand_l", "l_wrist"}, {"shoulder_r", "r_shoulder"},
        {"forearm_r", "r_elbow"},  {"hand_r", "r_wrist"},   {"thigh_l", "l_hip"},    {"shin_l", "l_knee"},
        {"foot_l", "l_ankle"},     {"thigh_r", "r_hip"},    {"shin_r", "r_knee"},    {"foot_r", "r_ankle"}};
    for (const auto& [mesh, joint] : parts) {
      std::vector<glm::dvec3> v;
      std::vector<int> tri;
      const std::string path = std::string(BONESTREAM_SHARED_DATA) + "/vreng_body/off/" + mesh + ".off";
      EXPECT_TRUE(ReadVrengOff(path, &v, &tri)) << path;
      const int first = static_cast<int>(r.model.skin_coord.size());
      const int bi = s.IndexOfName(joint);
      EXPECT_GE(bi, 0) << joint;
      SBSkinShape shape;
      shape.name = mesh;
      for (int i : tri) shape.indices.push_back(first + i);
      r.model.skin.push_back(shape);
      for (size_t i = 0; i < v.size(); ++i) {
        r.model.skin_coord.push_back(v[i]);
        r.model.bones[static_cast<size_t>(bi)].skin_coord_index.push_back(first + static_cast<int>(i));
        r.model.bones[static_cast<size_t>(bi)].skin_coord_weight.push_back(1.0);
      }
      r.range[mesh] = {first, static_cast<int>(r.model.skin_coord.size())};
      r.bone[mesh] = bi;
    }
    return r;
  }();
  return vm;
}

// An elbow bulge on the left forearm: BAP 38 (l_elbow_flexion) keys 0, 100000, 200000 and
// BAP 40 (l_elbow_twisting) keys 0, 50000 (a 3 x 2 grid) for mesh vertices 0, 5 and 10.
BodyDefTable ElbowTable() {
  BodyDefTable t;
  t.body_scene_graph_node_name = "forearm_l";
  t.bap_ids = {38, 40};
  t.vertex_ids = {0, 5, 10};
  t.bap_combinations = {0, 0, 100000, 0, 200000, 0, 0, 50000, 100000, 50000, 200000, 50000};
  const glm::dvec3 d[6] = {{0, 0, 0}, {0.01, 0, 0}, {0.02, 0.01, 0}, {0, 0, 0.004}, {0.01, 0, 0.004}, {0.02, 0.01, 0.004}};
  for (const auto& x : d)
    for (int k = 0; k < 3; ++k) t.displacements.push_back(x * (1.0 + 0.5 * k));  // vertex k: scaled
  return t;
}

void ExpectPosed(const VrengModel& vm, const PosedModel& posed, const Pose& pose, const std::map<int, glm::dvec3>& disp,
                 const std::string& what) {
  const auto rest = WorldTransforms(vm.body.skeleton, RestPose(vm.body.skeleton));
  const auto world = WorldTransforms(vm.body.skeleton, pose);
  double worst = 0;
  for (const auto& [mesh, r] : vm.range) {
    const size_t b = static_cast<size_t>(vm.bone.at(mesh));
    const glm::dmat4 K = world[b] * glm::inverse(rest[b]);
    for (int v = r.first; v < r.second; ++v) {
      glm::dvec3 p = vm.model.skin_coord[static_cast<size_t>(v)];
      if (auto it = disp.find(v); it != disp.end()) p += it->second;
      const glm::dvec3 want = glm::dvec3(K * glm::dvec4(p, 1.0));
      worst = std::max(worst, glm::distance(want, posed.positions[static_cast<size_t>(v)]));
    }
  }
  EXPECT_LT(worst, 1e-6) << what;  // the skinning binding stores float positions
}

}  // namespace

TEST(SbPoseBdt, VrengBodyDeformsAsBapValuesChange) {
  const VrengModel& vm = Vreng();
  PoseOptions o;
  o.apply_model_transform = false;
  auto poser = ModelPoser::Create(vm.model, o);
  ASSERT_TRUE(poser.ok()) << poser.error().ToString();
  ASSERT_TRUE(poser->SetBodyDefTables({ElbowTable()}).ok());
  const int first = vm.range.at("forearm_l").first;  // mesh vertex k = skinCoord first + k
  // frame 0: flexion 150000 (halfway between keys 100000 and 200000), twist 0
  codec::BapFrame f0;
  f0.number = 0;
  f0.set(38, 150000);
  std::array<int32_t, codec::kNumBaps> baps{};
  HoldBapValues(f0, &baps);
  const Pose p0 = BapFrameToPose(vm.body, f0, RestPose(vm.body.skeleton));
  auto a = poser->PoseDeltas(p0, {}, &baps);
  ASSERT_TRUE(a.ok()) << a.error().ToString();
  std::map<int, glm::dvec3> d0;
  for (int k = 0; k < 3; ++k) d0[first + 5 * k] = glm::dvec3(0.015, 0.005, 0) * (1.0 + 0.5 * k);
  ExpectPosed(vm, *a, p0, d0, "frame 0");
  // the elbow really bends (the BDT sits on top of skinning, not instead of it)
  EXPECT_GT(glm::distance(a->positions[static_cast<size_t>(first)], vm.model.skin_coord[static_cast<size_t>(first)]), 0.05);
  // frame 1 sets only the twist (25000, halfway to 50000): the flexion holds at 150000
  codec::BapFrame f1;
  f1.number = 1;
  f1.set(40, 25000);
  HoldBapValues(f1, &baps);
  EXPECT_EQ(baps[37], 150000);
  const Pose p1 = BapFrameToPose(vm.body, f1, p0);
  auto b = poser->PoseDeltas(p1, {}, &baps);
  ASSERT_TRUE(b.ok());
  std::map<int, glm::dvec3> d1;
  for (int k = 0; k < 3; ++k) d1[first + 5 * k] = glm::dvec3(0.015, 0.005, 0.002) * (1.0 + 0.5 * k);
  ExpectPosed(vm, *b, p1, d1, "frame 1");
  // beyond the last key the displacement holds; without BAP values no table applies
  codec::BapFrame f2;
  f2.set(38, 400000);
  f2.set(40, 0);
  HoldBapValues(f2, &baps);
  const Pose p2 = BapFrameToPose(vm.body, f2, p1);
  auto c = poser->PoseDeltas(p2, {}, &baps);
  ASSERT_TRUE(c.ok());
  std::map<int, glm::dvec3> d2;
  for (int k = 0; k < 3; ++k) d2[first + 5 * k] = glm::dvec3(0.02, 0.01, 0) * (1.0 + 0.5 * k);
  ExpectPosed(vm, *c, p2, d2, "frame 2");
  auto plain = poser->PoseDeltas(p2);
  ASSERT_TRUE(plain.ok());
  ExpectPosed(vm, *plain, p2, {}, "no BAP values");
}

TEST(SbPoseBdt, TablesNameASkinShapeOrTheModel) {
  const VrengModel& vm = Vreng();
  auto poser = ModelPoser::Create(vm.model);
  ASSERT_TRUE(poser.ok());
  BodyDefTable t = ElbowTable();
  t.body_scene_graph_node_name = "l_forearm_missing";
  auto st = poser->SetBodyDefTables({t});
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.error().message.find("l_forearm_missing"), std::string::npos);
  t = ElbowTable();
  t.vertex_ids = {0, 5, 100000};
  EXPECT_EQ(poser->SetBodyDefTables({t}).error().code, ErrorCode::kOutOfRange);
  // the model's name: vertexIds are skinCoord indices
  t = ElbowTable();
  t.body_scene_graph_node_name = "vreng_man";
  const int first = vm.range.at("forearm_l").first;
  t.vertex_ids = {first, first + 5, first + 10};
  ASSERT_TRUE(poser->SetBodyDefTables({t}).ok());
  auto viaModel = poser->PoseDeltas(RestPose(vm.body.skeleton), {}, nullptr);
  ASSERT_TRUE(viaModel.ok());
  ASSERT_TRUE(poser->SetBodyDefTables({ElbowTable()}).ok());
  std::array<int32_t, codec::kNumBaps> baps{};
  baps[37] = 100000;
  auto x = poser->PoseDeltas(RestPose(vm.body.skeleton), {}, &baps);
  ASSERT_TRUE(poser->SetBodyDefTables({t}).ok());
  auto y = poser->PoseDeltas(RestPose(vm.body.skeleton), {}, &baps);
  ASSERT_TRUE(x.ok() && y.ok());
  EXPECT_EQ(x->positions, y->positions);
}
