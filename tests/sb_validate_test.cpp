// Model validation: one test per rule, each checking that the message names the node and
// the field.
#include <functional>
#include <string>

#include <gtest/gtest.h>

#include "bonestream/scene/sb_validate.hpp"

namespace bs = bonestream::scene;
using bonestream::ErrorCode;

namespace {

bs::SBSkinnedModel Good() {
  bs::SBSkinnedModel m;
  m.skin_coord = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  m.skin_normal = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
  m.skin.push_back({"s", {}, {0, 1, 2}});
  bs::SBBone a;
  a.bone_id = 10;
  a.skin_coord_index = {0, 1, 2};
  a.skin_coord_weight = {1, 0.6, 1};
  bs::SBBone b;
  b.bone_id = 11;
  b.parent = 0;
  b.skin_coord_index = {1};
  b.skin_coord_weight = {0.4};
  b.section_position = {0, 1};
  b.section_inner = {0.1, 0.1};
  b.section_outer = {0.5, 0.5};
  b.ik_yaw_limit = {-1, 1};
  m.bones = {a, b};
  bs::SBMuscle mu;
  mu.muscle_id = 3;
  mu.parent_bone = 1;
  bs::NurbsCurve c;
  c.order = 2;
  c.knot = {0, 0, 1, 1};
  c.control_point = {{0, 0, 0, 1}, {0, 1, 0, 1}};
  mu.muscle_curve = c;
  m.muscles = {mu};
  bs::SBSegment s;
  s.parent_bone = 1;
  m.segments = {s};
  bs::SBSite site;
  site.parent_bone = 1;
  site.segment = 0;
  m.sites = {site};
  return m;
}

void ExpectInvalid(const std::function<void(bs::SBSkinnedModel&)>& change, const std::string& text,
                   ErrorCode code = ErrorCode::kCorrupt) {
  bs::SBSkinnedModel m = Good();
  change(m);
  const bonestream::Status s = bs::ValidateModel(m);
  ASSERT_FALSE(s.ok()) << text;
  EXPECT_EQ(s.error().code, code) << s.error().message;
  EXPECT_NE(s.error().message.find(text), std::string::npos) << s.error().message;
}

TEST(SbValidate, GoodModelPasses) {
  const bonestream::Status s = bs::ValidateModel(Good());
  EXPECT_TRUE(s.ok()) << s.error().ToString();
}

TEST(SbValidate, Ids) {
  ExpectInvalid([](auto& m) { m.bones[1].bone_id = 10; }, "SBBone boneID 10 (bone 1): duplicate boneID 10 (also bone 0)");
  ExpectInvalid([](auto& m) { m.bones[0].bone_id = 1024; }, "boneID 1024 outside 0..1023", ErrorCode::kOutOfRange);
  ExpectInvalid([](auto& m) { m.bones[0].bone_id = -1; }, "outside 0..1023", ErrorCode::kOutOfRange);
  ExpectInvalid([](auto& m) { m.muscles[0].muscle_id = 2000; }, "muscleID 2000 outside 0..1023", ErrorCode::kOutOfRange);
  ExpectInvalid([](auto& m) { m.muscles.push_back(m.muscles[0]); }, "duplicate muscleID 3");
}

TEST(SbValidate, BoneFields) {
  ExpectInvalid([](auto& m) { m.bones[0].parent = 1; }, "expected -1 or an earlier bone");
  ExpectInvalid([](auto& m) { m.bones[0].falloff = 5; }, "falloff 5 outside -1..4", ErrorCode::kOutOfRange);
  ExpectInvalid([](auto& m) { m.bones[0].rotation_order = 24; }, "rotationOrder 24 outside 0..23", ErrorCode::kOutOfRange);
  ExpectInvalid([](auto& m) { m.bones[0].ik_chain_position = 4; }, "ikChainPosition 4", ErrorCode::kOutOfRange);
  ExpectInvalid([](auto& m) { m.bones[1].ik_yaw_limit = {1, -1}; }, "ikYawLimit: min 1");
  ExpectInvalid([](auto& m) { m.bones[1].ik_tz_limit = {1}; }, "ikTzLimit: 1 values, expected none or 2");
  ExpectInvalid([](auto& m) { m.bones[1].section_outer.pop_back(); },
                "sectionPosition / sectionInner / sectionOuter have 2 / 2 / 1 values, expected equal lengths");
  ExpectInvalid([](auto& m) { m.bones[1].section_inner[0] = 0.9; }, "section 0: expected 0 <= sectionInner");
}

TEST(SbValidate, PaintedWeights) {
  ExpectInvalid([](auto& m) { m.bones[0].skin_coord_index[2] = 3; }, "skinCoordIndex[2] = 3 is past skinCoord (3 points)",
                ErrorCode::kOutOfRange);
  ExpectInvalid([](auto& m) { m.bones[0].skin_coord_weight.pop_back(); },
                "2 skinCoordWeight values for 3 skinCoordIndex values");
  ExpectInvalid([](auto& m) { m.bones[1].skin_coord_weight[0] = 0.3; },
                "skinCoord point 1: painted weights (skinCoordWeight over all bones) sum to 0.9, expected 1 within 0.001");
  // within the tolerance, or with the check off
  bs::SBSkinnedModel m = Good();
  m.bones[1].skin_coord_weight[0] = 0.4005;
  EXPECT_TRUE(bs::ValidateModel(m).ok());
  m.bones[1].skin_coord_weight[0] = 0.1;
  bs::ValidateOptions o;
  o.weight_sum_tolerance = -1;
  EXPECT_TRUE(bs::ValidateModel(m, o).ok());
}

TEST(SbValidate, Muscles) {
  ExpectInvalid([](auto& m) { m.muscles[0].muscle_curve->knot.pop_back(); },
                "SBMuscle muscleID 3 (muscle 0): muscleCurve: NurbsCurve: 3 knots, expected controlPoints + order = 2 + 2 = 4");
  ExpectInvalid([](auto& m) { m.muscles[0].muscle_curve.reset(); }, "muscleCurve is NULL");
  ExpectInvalid([](auto& m) { m.muscles[0].skin_coord_index = {7}; }, "skinCoordIndex[0] = 7 is past skinCoord",
                ErrorCode::kOutOfRange);
  ExpectInvalid(
      [](auto& m) {
        m.muscles[0].skin_coord_index = {0, 1};
        m.muscles[0].skin_coord_weight = {1};
      },
      "1 skinCoordWeight values for 2 skinCoordIndex values");
  ExpectInvalid([](auto& m) { m.muscles[0].parent_bone = 2; }, "parent bone 2 out of range");
  ExpectInvalid([](auto& m) { m.muscles[0].radius = -1; }, "radius -1 < 0", ErrorCode::kOutOfRange);
}

TEST(SbValidate, SkinSegmentsSites) {
  ExpectInvalid([](auto& m) { m.skin_normal.pop_back(); }, "skinNormal: 2 normals for 3 skinCoord points");
  ExpectInvalid([](auto& m) { m.skin_texcoord = {{0, 0}}; }, "texture coordinates: 1 for 3");
  ExpectInvalid([](auto& m) { m.weighs_computation_skin_coord = {{0, 0, 0}}; }, "weighsComputationSkinCoord: 1 points");
  ExpectInvalid([](auto& m) { m.skin[0].indices = {0, 1, 3}; }, "skin[0]: index[2] = 3 is past the 3 coordinates",
                ErrorCode::kOutOfRange);
  ExpectInvalid([](auto& m) { m.skin[0].indices = {0, 1}; }, "expected whole triangles");
  ExpectInvalid([](auto& m) { m.segments[0].parent_bone = 5; }, "SBSegment 0");
  ExpectInvalid([](auto& m) { m.sites[0].segment = 1; }, "SBSite 0");
  ExpectInvalid([](auto& m) { m.sites[0].parent_bone = 0; }, "parent bone differs from its segment's parent bone");
  ExpectInvalid(
      [](auto& m) {
        bs::SBRigidShape r;
        r.coord = {{0, 0, 0}};
        r.indices = {0, 0, 1};
        m.bones[0].shapes.push_back(r);
      },
      "children Shape 0: index[2] = 1", ErrorCode::kOutOfRange);
}

}  // namespace
