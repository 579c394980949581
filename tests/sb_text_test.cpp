// The text scene format: reading the hand-written models, read -> write -> read exactness,
// the paper's NurbsCurve form, BT wrappers, errors with line and column, truncated input.
#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "bonestream/codec/file_io.hpp"
#include "bonestream/scene/nurbs.hpp"
#include "bonestream/scene/registration.hpp"
#include "bonestream/scene/sb_pose.hpp"
#include "bonestream/scene/sb_text.hpp"
#include "bonestream/scene/sb_validate.hpp"

namespace bs = bonestream::scene;

namespace {

const std::string kScenes = std::string(BONESTREAM_SOURCE_DIR) + "/tests/data/scenes/";

TEST(SbText, ReadsTheHandWrittenArm) {
  auto m = bs::ReadSBText(kScenes + "arm.bt");
  ASSERT_TRUE(m.ok()) << m.error().ToString();
  EXPECT_EQ(m->name, "arm");
  ASSERT_EQ(m->skin_coord.size(), 8u);
  EXPECT_EQ(m->skin_coord[7], glm::dvec3(0.5, 3, 0));
  ASSERT_EQ(m->skin_normal.size(), 8u);
  ASSERT_EQ(m->skin.size(), 1u);
  EXPECT_EQ(m->skin[0].name, "ARM_SHAPE");
  EXPECT_EQ(m->skin[0].material.name, "SKIN_MAT");
  EXPECT_EQ(m->skin[0].material.diffuse_color, glm::dvec3(0.9, 0.7, 0.6));
  // three quads -> six triangles (fans)
  EXPECT_EQ(m->skin[0].indices, (std::vector<int32_t>{0, 1, 3, 0, 3, 2, 2, 3, 5, 2, 5, 4, 4, 5, 7, 4, 7, 6}));
  ASSERT_EQ(m->bones.size(), 2u);
  const bs::SBBone& s = m->bones[0];
  EXPECT_EQ(s.name, "shoulder");
  EXPECT_EQ(s.bone_id, 1);
  EXPECT_EQ(s.parent, -1);
  EXPECT_EQ(s.scale, glm::dvec3(1.0));  // 0 0 0 reads as 1 1 1
  EXPECT_EQ(s.endpoint, glm::dvec3(0, 2, 0));
  EXPECT_EQ(s.skin_coord_weight, (std::vector<double>{1, 1, 1, 1, 0.5, 0.5}));
  const bs::SBBone& e = m->bones[1];
  EXPECT_EQ(e.name, "elbow");
  EXPECT_EQ(e.parent, 0);
  EXPECT_EQ(e.scale, glm::dvec3(1.0));  // missing scale: the default, read as 1 1 1
  EXPECT_EQ(e.rotation_order, 5);
  EXPECT_EQ(e.falloff, 2);
  EXPECT_EQ(e.ik_chain_position, 2);
  EXPECT_EQ(e.ik_yaw_limit, (std::vector<double>{-1, 1}));
  EXPECT_EQ(e.section_outer, (std::vector<double>{1, 1}));
  ASSERT_EQ(m->muscles.size(), 1u);
  EXPECT_EQ(m->muscles[0].parent_bone, 0);
  ASSERT_TRUE(m->muscles[0].muscle_curve);
  EXPECT_EQ(m->muscles[0].muscle_curve->order, 3);
  EXPECT_EQ(m->muscles[0].muscle_curve->control_point[1], glm::dvec4(0, 1, 0.6, 0.5));
  ASSERT_EQ(m->segments.size(), 1u);
  EXPECT_EQ(m->segments[0].name, "hand");
  EXPECT_EQ(m->segments[0].parent_bone, 1);
  EXPECT_EQ(m->segments[0].mass, 0.4);
  EXPECT_EQ(m->segments[0].moments_of_inertia.size(), 3u);
  ASSERT_EQ(m->sites.size(), 1u);
  EXPECT_EQ(m->sites[0].name, "fingertip");
  EXPECT_EQ(m->sites[0].parent_bone, 1);
  EXPECT_EQ(m->sites[0].segment, 0);
  EXPECT_TRUE(bs::ValidateModel(*m).ok());
  // and it poses
  auto p = bs::ModelPoser::Create(*m);
  ASSERT_TRUE(p.ok()) << p.error().ToString();
  auto r = p->PoseDeltas({});
  ASSERT_TRUE(r.ok());
  auto tip = r->SiteWorld("fingertip");
  ASSERT_TRUE(tip.ok());
  EXPECT_EQ(glm::dvec3((*tip)[3]), glm::dvec3(0, 3, 0));
}

TEST(SbText, ReadWriteReadIsExact) {
  for (const char* file : {"arm.bt", "paper_nurbs.wrl"}) {
    auto a = bs::ReadSBText(kScenes + file);
    ASSERT_TRUE(a.ok()) << a.error().ToString();
    const std::string text = bs::FormatSBText(*a);
    auto b = bs::ParseSBText(text, "written");
    ASSERT_TRUE(b.ok()) << b.error().ToString() << "\n" << text;
    EXPECT_TRUE(*a == *b) << file << "\n" << text;
    EXPECT_EQ(bs::FormatSBText(*b), text) << file;  // writing is stable
    EXPECT_NE(text.find("scale 1 1 1"), std::string::npos);  // SBBone scale always written
  }
}

bs::SBSkinnedModel EveryField() {
  bs::SBSkinnedModel m;
  m.name = "every \"field\" \\ here";
  m.center = {0.1, 1.0 / 3.0, -2e-300};
  m.rotation = {0.6, 0.8, 0, 1.2345678901234567};
  m.translation = {1e22, -0.3, 5};
  m.scale = {2, 2, 2};
  m.scale_orientation = {1, 0, 0, 0.25};
  m.skin_coord = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {std::nextafter(1.0, 2.0), 0.7, 0.1}};
  m.skin_normal = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}, {0, 0, 1}, {0, 0.6, 0.8}};
  m.skin_texcoord = {{0, 0}, {1, 0}, {0, 1}, {1, 1}, {0.5, 0.25}};
  bs::SBSkinShape s1;
  s1.name = "front";
  s1.material.name = "mat1";
  s1.material.diffuse_color = {0.1, 0.2, 0.3};
  s1.material.specular_color = {1, 1, 1};
  s1.material.emissive_color = {0.5, 0, 0};
  s1.material.ambient_intensity = 0.5;
  s1.material.shininess = 0.9;
  s1.material.transparency = 0.25;
  s1.material.texture_url = "skin.png";
  s1.indices = {0, 1, 2, 1, 3, 2};
  bs::SBSkinShape s2;
  s2.indices = {2, 3, 4};
  m.skin = {s1, s2};
  bs::SBBone root;
  root.name = "root";
  root.bone_id = 1023;
  root.skin_coord_index = {0, 1, 2, 3};
  root.skin_coord_weight = {1, 1, 0.25, 1};
  root.center = {0.5, 0.5, 0};
  root.rotation = {0, 1, 0, -0.5};
  root.translation = {0, 0, 1};
  root.scale = {1, 2, 3};
  root.scale_orientation = {0, 0, 1, 0.1};
  root.rotation_order = 23;
  root.endpoint = {0, 0, 0.5};
  root.falloff = -1;
  root.section_position = {-0.5, 0.25, 1.5};
  root.section_inner = {0.1, 0.2, 0.3};
  root.section_outer = {1, 2, 3};
  root.ik_chain_position = 1;
  root.ik_yaw_limit = {-1, 1};
  root.ik_pitch_limit = {-0.5, 0.5};
  root.ik_roll_limit = {0, 0.1};
  root.ik_tx_limit = {-2, 2};
  root.ik_ty_limit = {-3, 3};
  root.ik_tz_limit = {-4, 4};
  glm::dmat4 inv(1.0);
  inv[3] = glm::dvec4(0.1, -0.2, 1.0 / 7.0, 1);
  inv[0][1] = 1e-17;
  root.inverse_registration = inv;
  bs::SBRigidShape hat;
  hat.name = "hat";
  hat.coord = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  hat.normal = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
  hat.texcoord = {{0, 0}, {1, 0}, {0, 1}};
  hat.indices = {0, 1, 2};
  root.shapes = {hat};
  bs::SBBone child;
  child.name = "child";
  child.bone_id = 0;
  child.parent = 0;
  child.skin_coord_index = {2, 4};
  child.skin_coord_weight = {0.75, 1};
  bs::SBBone second_root;  // a second root, no name: written as bone5
  second_root.name = "bone5";
  second_root.bone_id = 5;
  bs::SBBone grandchild;
  grandchild.name = "gc";
  grandchild.bone_id = 6;
  grandchild.parent = 1;
  m.bones = {root, child, second_root, grandchild};
  bs::SBMuscle mu;
  mu.name = "m1";
  mu.muscle_id = 12;
  mu.parent_bone = 1;
  mu.skin_coord_index = {0, 1};
  mu.skin_coord_weight = {0.5, -0.25};
  mu.radius = 3;
  mu.falloff = 4;
  bs::NurbsCurve c;
  c.order = 3;
  c.knot = {0, 0, 0, 0.3, 1, 1, 1};
  c.control_point = {{0, 0, 0, 1}, {1, 2, 3, 0.5}, {2, 0, 1, 2}, {3, 3, 3, 1}};
  c.tessellation = 16;
  mu.muscle_curve = c;
  bs::SBMuscle free_muscle;  // in the model frame
  free_muscle.name = "m2";
  free_muscle.muscle_id = 13;
  bs::NurbsCurve c2;
  c2.control_point = {{0, 0, 0, 1}, {1, 0, 0, 1}, {2, 0, 0, 1}, {3, 1, 0, 1}};
  free_muscle.muscle_curve = c2;
  m.muscles = {free_muscle, mu};
  bs::SBSegment seg;
  seg.name = "seg";
  seg.parent_bone = 3;
  seg.mass = 2.5;
  seg.center_of_mass = {0, 0.5, 0};
  seg.moments_of_inertia = {{1, 0, 0}, {0, 2, 0}, {0, 0, 3}};
  seg.shapes = {hat};
  seg.shapes[0].name = "cap";  // DEF names are unique: a second "hat" would become hat_2
  bs::SBSegment free_seg;
  free_seg.name = "free";
  m.segments = {seg, free_seg};
  bs::SBSite in_seg;
  in_seg.name = "a";
  in_seg.parent_bone = 3;
  in_seg.segment = 0;
  in_seg.translation = {0, 1, 0};
  bs::SBSite on_bone;
  on_bone.name = "b";
  on_bone.parent_bone = 2;
  on_bone.center = {1, 1, 1};
  on_bone.rotation = {1, 0, 0, 1};
  on_bone.scale = {2, 1, 1};
  on_bone.scale_orientation = {0, 1, 0, 2};
  bs::SBSite top;
  top.name = "c";
  m.sites = {on_bone, top, in_seg};
  m.weighs_computation_skin_coord = m.skin_coord;
  m.weighs_computation_skin_coord[4].z = 0.2;
  return m;
}

TEST(SbText, EveryFieldRoundTripsExactly) {
  // The root's inverse registration is written as the bind pose in the rest fields
  // (registration.hpp), so read(write(m)) is BindPoseModel(m), exactly; and exactly m for a
  // model without inverse registrations.
  const bs::SBSkinnedModel with_ibm = EveryField();
  ASSERT_TRUE(bs::ValidateModel(with_ibm).ok()) << bs::ValidateModel(with_ibm).error().ToString();
  {
    const bs::SBSkinnedModel bind = bs::BindPoseModel(with_ibm).model;
    auto r = bs::ParseSBText(bs::FormatSBText(with_ibm), "every");
    ASSERT_TRUE(r.ok()) << r.error().ToString();
    EXPECT_TRUE(*r == bind);
    EXPECT_FALSE(r->bones[0].inverse_registration);
  }
  bs::SBSkinnedModel m = with_ibm;
  m.bones[0].inverse_registration.reset();
  const std::string text = bs::FormatSBText(m);
  auto r = bs::ParseSBText(text, "every");
  ASSERT_TRUE(r.ok()) << r.error().ToString() << "\n" << text;
  EXPECT_TRUE(*r == m) << text;
  EXPECT_EQ(r->bones[3].parent, 1);
  EXPECT_EQ(r->muscles[0].parent_bone, -1);
  EXPECT_EQ(r->sites[2].segment, 0);
  EXPECT_EQ(r->center.z, -2e-300);
  // The strict MPEG-4 form leaves out weighsComputationSkinCoord, with a warning.
  std::vector<std::string> warnings;
  bs::SBTextOptions strict;
  strict.mpeg4_strict = true;
  const std::string s = bs::FormatSBText(m, strict, &warnings);
  EXPECT_EQ(s.find("weighsComputationSkinCoord"), std::string::npos);
  ASSERT_EQ(warnings.size(), 1u);
  auto rs = bs::ParseSBText(s, "strict");
  ASSERT_TRUE(rs.ok());
  EXPECT_TRUE(rs->weighs_computation_skin_coord.empty());
}

TEST(SbText, WriteFileAtomicAndWrlHeader) {
  const std::string path = ::testing::TempDir() + "sb_text_test_model.wrl";
  bs::SBSkinnedModel m = EveryField();
  m.bones[0].inverse_registration.reset();
  ASSERT_TRUE(bs::WriteSBText(path, m).ok());
  auto text = bonestream::ReadFileText(path);
  ASSERT_TRUE(text.ok());
  EXPECT_TRUE(text->starts_with("#VRML V2.0 utf8\n"));
  auto r = bs::ReadSBText(path);
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  EXPECT_TRUE(*r == m);
  std::remove(path.c_str());
}

TEST(SbText, PaperNurbsFormAndWrappers) {
  auto m = bs::ReadSBText(kScenes + "paper_nurbs.wrl");
  ASSERT_TRUE(m.ok()) << m.error().ToString();
  ASSERT_EQ(m->bones.size(), 1u);
  EXPECT_EQ(m->bones[0].name, "bone7");  // no DEF: named after its ID
  ASSERT_EQ(m->muscles.size(), 1u);
  EXPECT_EQ(m->muscles[0].name, "muscle4");
  EXPECT_EQ(m->muscles[0].parent_bone, -1);
  EXPECT_EQ(m->muscles[0].falloff, -1);
  ASSERT_TRUE(m->muscles[0].muscle_curve);
  const bs::NurbsCurve& c = *m->muscles[0].muscle_curve;
  ASSERT_EQ(c.control_point.size(), 3u);
  EXPECT_EQ(c.control_point[1], glm::dvec4(1, 1, 0, 0.7071067811865476));
  // The paper form with the wrong number of weights is an error.
  auto bad = bs::ParseSBText(
      "SBSkinnedModel { muscles [ SBMuscle { muscleCurve NurbsCurve {\n"
      "  controlPoint [ 1 0 0, 1 1 0 ] weight [ 1 ] } } ] }",
      "bad.wrl");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("bad.wrl:2:3:"), std::string::npos) << bad.error().message;
}

TEST(SbText, BtSceneWithDescriptorAndCommands) {
  const std::string bt =
      "InitialObjectDescriptor {\n"
      "  objectDescriptorID 1\n"
      "  esDescr [ ES_Descriptor { ES_ID 1 decConfigDescr DecoderConfigDescriptor { streamType 3 } } ]\n"
      "}\n"
      "OrderedGroup { children [\n"
      "  DEF M SBSkinnedModel { skeleton [ DEF B SBBone { boneID 3 center 0 1 0 } ] bones [ USE B ] }\n"
      "] }\n"
      "AT 500 { REPLACE B.center BY 0 2 0 }\n";
  auto m = bs::ParseSBText(bt, "scene.bt");
  ASSERT_TRUE(m.ok()) << m.error().ToString();
  ASSERT_EQ(m->bones.size(), 1u);
  EXPECT_EQ(m->bones[0].bone_id, 3);
  EXPECT_EQ(m->bones[0].name, "B");
  EXPECT_EQ(m->bones[0].center, glm::dvec3(0, 1, 0));
}

TEST(SbText, BonesFieldOrderIsTheDocumentOrder) {
  // `bones` lists the child after its parent but in another order than the tree walk.
  const std::string t =
      "SBSkinnedModel { skeleton [ DEF A SBBone { boneID 0 children [ DEF B SBBone { boneID 1 } DEF C SBBone { boneID 2 } ] } ]\n"
      "  bones [ USE A USE C USE B ] }";
  auto m = bs::ParseSBText(t, "order");
  ASSERT_TRUE(m.ok()) << m.error().ToString();
  ASSERT_EQ(m->bones.size(), 3u);
  EXPECT_EQ(m->bones[1].bone_id, 2);
  EXPECT_EQ(m->bones[2].bone_id, 1);
  EXPECT_EQ(m->bones[1].parent, 0);
  EXPECT_EQ(m->bones[2].parent, 0);
  // A `bones` order that puts a child first falls back to the tree (pre-)order.
  auto n = bs::ParseSBText(
      "SBSkinnedModel { skeleton [ DEF A SBBone { boneID 0 children [ DEF B SBBone { boneID 1 } ] } ] bones [ USE B USE A ] }",
      "order2");
  ASSERT_TRUE(n.ok());
  EXPECT_EQ(n->bones[0].bone_id, 0);
  EXPECT_EQ(n->bones[1].parent, 0);
}

TEST(SbText, InvalidNamesBecomeIdNames) {
  bs::SBSkinnedModel m;
  bs::SBBone a;
  a.name = "Armature|Upper arm";  // a glTF node name: not a VRML identifier
  a.bone_id = 3;
  bs::SBBone b;
  b.name = "bone3";  // collides with the generated name of the first bone
  b.bone_id = 4;
  b.parent = 0;
  m.bones = {a, b};
  const std::string text = bs::FormatSBText(m);
  auto r = bs::ParseSBText(text, "names");
  ASSERT_TRUE(r.ok()) << r.error().ToString() << text;
  ASSERT_EQ(r->bones.size(), 2u);
  EXPECT_EQ(r->bones[0].name, "Armature|Upper_arm");  // the space made '_' (SceneIdentifier)
  EXPECT_EQ(r->bones[1].name, "bone3");
  EXPECT_EQ(r->bones[1].parent, 0);
}

TEST(SbText, ValidNamesWinOverNamesMadeIdentifiers) {
  bs::SBSkinnedModel m;
  bs::SBBone a, b, c;
  a.name = "Bone.001";  // '.' cannot stand in an identifier: "Bone_001"
  a.bone_id = 1;
  b.name = "Bone_001";  // valid, and the same identifier: keeps it
  b.bone_id = 2;
  b.parent = 0;
  c.name = "";  // no name: generated from the ID
  c.bone_id = 7;
  c.parent = 1;
  m.bones = {a, b, c};
  auto r = bs::ParseSBText(bs::FormatSBText(m), "names");
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  ASSERT_EQ(r->bones.size(), 3u);
  EXPECT_EQ(r->bones[0].name, "bone1");  // its identifier is taken: generated from the ID
  EXPECT_EQ(r->bones[1].name, "Bone_001");
  EXPECT_EQ(r->bones[2].name, "bone7");
  EXPECT_EQ(bs::SceneIdentifier("Bone.001"), "Bone_001");
  EXPECT_EQ(bs::SceneIdentifier("3 spine"), "_3_spine");
  EXPECT_EQ(bs::SceneIdentifier("TRUE"), "TRUE_");
  EXPECT_EQ(bs::SceneIdentifier("hips"), "hips");
}

TEST(SbText, ListedBonesOutsideTheSkeletonAreRoots) {
  auto m = bs::ParseSBText(
      "SBSkinnedModel { skeleton [ DEF A SBBone { boneID 0 } ]\n"
      "  bones [ USE A DEF B SBBone { boneID 1 children [ DEF C SBBone { boneID 2 } ] } ] }",
      "roots");
  ASSERT_TRUE(m.ok()) << m.error().ToString();
  ASSERT_EQ(m->bones.size(), 3u);
  EXPECT_EQ(m->bones[1].parent, -1);
  EXPECT_EQ(m->bones[2].parent, 1);
  auto again = bs::ParseSBText(bs::FormatSBText(*m), "again");
  ASSERT_TRUE(again.ok());
  EXPECT_TRUE(*again == *m);
}

TEST(SbText, ParsedArmPosesWithAMuscleFrame) {
  auto m = bs::ReadSBText(kScenes + "arm.bt");
  ASSERT_TRUE(m.ok());
  auto p = bs::ModelPoser::Create(*m);
  ASSERT_TRUE(p.ok()) << p.error().ToString();
  // vertices 2 and 3 (y = 1) are bound to the biceps with weight 0.5; lift the middle
  // control point by 0.4 in z: the curve's displacement at u is 0.4 * B1(u) * w-ratio; the
  // vertex moves by half of it, in +z only.
  bonestream::codec::MuscleValues d;
  d.control_points = {0, 0, 0, 0, 0, 0.4};
  auto r = p->PoseDeltas({}, {d});
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  const auto& mb = p->muscle_bindings()[0];
  ASSERT_EQ(mb.vertex, (std::vector<int32_t>{2, 3}));
  const bs::NurbsCurve& rest = *m->muscles[0].muscle_curve;
  bs::NurbsCurve moved = rest;
  moved.control_point[1].z += 0.4;
  for (size_t k = 0; k < 2; ++k) {
    const size_t v = static_cast<size_t>(mb.vertex[k]);
    const glm::dvec3 expected = m->skin_coord[v] + 0.5 * (bs::EvaluateNurbs(moved, mb.u[k]) - bs::EvaluateNurbs(rest, mb.u[k]));
    EXPECT_NEAR(glm::length(r->positions[v] - expected), 0.0, 1e-5);
    EXPECT_GT(r->positions[v].z, 0.01);
  }
  EXPECT_NEAR(glm::length(r->positions[0] - m->skin_coord[0]), 0.0, 1e-6);  // not bound
}

void ExpectError(const std::string& text, const std::string& where, const std::string& what) {
  auto m = bs::ParseSBText(text, "e.bt");
  ASSERT_FALSE(m.ok()) << text;
  EXPECT_NE(m.error().message.find(where), std::string::npos) << m.error().message;
  EXPECT_NE(m.error().message.find(what), std::string::npos) << m.error().message;
}

TEST(SbText, ErrorsNameLineAndColumn) {
  ExpectError("SBSkinnedModel {\n  skeleton [ SBBone {\n    IkchainPosition 1 } ] }", "e.bt:3:5:",
              "SBBone.IkchainPosition: unknown field");
  ExpectError("SBSkinnedModel { skeleton [ SBBone { boneID 1.5 } ] }", "e.bt:1:45:", "expected an integer");
  ExpectError("SBSkinnedModel { bones [ USE nothing ] }", "e.bt:1:30:", "USE nothing");
  ExpectError("SBSkinnedModel { name \"abc }", "e.bt:1:23:", "unterminated string");
  ExpectError("SBSkinnedModel { skeleton [ SBBone { boneID 1 }", "e.bt:1:", "unexpected end of file");
  ExpectError("SBSkinnedModel {\n center 0 1 }", "e.bt:2:2:", "expected SFVec3f (3 numbers), got 2");
  ExpectError("SBSkinnedModel { muscles [ SBMuscle { muscleCurve NurbsCurve { controlPoint [ 1 2 3 ] } } ] }",
              "e.bt:1:", "expected MFVec4f");
  ExpectError("SBSkinnedModel { skeleton [ Transform { } ] }", "e.bt:1:29:", "Transform is not supported");
  ExpectError("SBSkinnedModel { bones [ Transform { } ] }", "e.bt:1:26:", "expected SBBone, got Transform");
  ExpectError("SBSkinnedModel { skinCoord Normal { } }", "e.bt:1:28:", "expected Coordinate, got Normal");
  ExpectError("Group { }", "e.bt", "no SBSkinnedModel");
  ExpectError("SBSkinnedModel { center 0 1 2x }", "e.bt:1:29:", "bad number '2x'");
  ExpectError("SBSkinnedModel { skeleton [ DEF A SBBone { children [ USE A ] } ] }", "e.bt:1:59:",
              "USE A: no node was DEF'd");
  ExpectError("SBSkinnedModel { skeleton [ DEF A SBBone { } USE A ] }", "e.bt:1:", "appears twice");
  // "#@..." is a comment like any other: no semantic data in comments.
  auto c = bs::ParseSBText("SBSkinnedModel { skeleton [ SBBone { #@inverseRegistration 1 2 3\n } ] }", "c.bt");
  ASSERT_TRUE(c.ok()) << c.error().ToString();
  EXPECT_FALSE(c->bones[0].inverse_registration);
}

TEST(SbText, EveryPrefixOfAValidFileFailsCleanlyOrParses) {
  auto text = bonestream::ReadFileText(kScenes + "arm.bt");
  ASSERT_TRUE(text.ok());
  int ok = 0;
  const size_t last_brace = text->rfind('}');
  for (size_t n = 0; n <= last_brace; ++n) {
    auto m = bs::ParseSBText(std::string_view(*text).substr(0, n), "prefix");
    if (m.ok()) ++ok;
  }
  EXPECT_EQ(ok, 0);  // the closing brace is the last character
  EXPECT_TRUE(bs::ParseSBText(*text, "full").ok());
}

}  // namespace
