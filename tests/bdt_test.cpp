// Body deformation tables: piecewise-linear (1 BAP) and multilinear (grid) interpolation
// against hand-computed values, clamping, validation errors, and the text form.
#include <gtest/gtest.h>

#include "bonestream/scene/body_def_table.hpp"

using namespace bonestream;
using namespace bonestream::scene;

namespace {
std::array<int32_t, codec::kNumBaps> Baps(std::initializer_list<std::pair<int, int32_t>> v) {
  std::array<int32_t, codec::kNumBaps> a{};
  for (auto [b, x] : v) a[static_cast<size_t>(b - 1)] = x;
  return a;
}
void Near(glm::dvec3 a, glm::dvec3 b) {
  EXPECT_NEAR(a.x, b.x, 1e-12);
  EXPECT_NEAR(a.y, b.y, 1e-12);
  EXPECT_NEAR(a.z, b.z, 1e-12);
}
}  // namespace

TEST(Bdt, OneBapPiecewiseLinear) {
  BodyDefTable t;
  t.body_scene_graph_node_name = "l_forearm";
  t.bap_ids = {38};
  t.vertex_ids = {4, 7};
  t.bap_combinations = {100000, 0, 200000};  // any order
  t.displacements = {{0, 1, 0}, {1, 0, 0},    // at 100000
                     {0, 0, 0}, {0, 0, 0},    // at 0
                     {0, 3, 0}, {0, 0, 2}};   // at 200000
  ASSERT_TRUE(t.Validate().ok());
  auto d = t.Evaluate(Baps({{38, 50000}}));
  Near(d[0], {0, 0.5, 0});
  Near(d[1], {0.5, 0, 0});
  d = t.Evaluate(Baps({{38, 150000}}));
  Near(d[0], {0, 2, 0});
  Near(d[1], {0.5, 0, 1});
  d = t.Evaluate(Baps({{38, 900000}}));  // clamped
  Near(d[0], {0, 3, 0});
  d = t.Evaluate(Baps({{38, -5}}));
  Near(d[0], {0, 0, 0});
  d = t.Evaluate(Baps({}));  // BAP absent = 0
  Near(d[1], {0, 0, 0});
  std::vector<glm::dvec3> mesh(8, glm::dvec3(1.0));
  ASSERT_TRUE(t.Apply(Baps({{38, 100000}}), &mesh).ok());
  Near(mesh[4], {1, 2, 1});
  Near(mesh[7], {2, 1, 1});
  Near(mesh[5], {1, 1, 1});
  std::vector<glm::dvec3> small(5);
  EXPECT_FALSE(t.Apply(Baps({}), &small).ok());
}

TEST(Bdt, TwoBapsBilinear) {
  BodyDefTable t;
  t.bap_ids = {32, 34};
  t.vertex_ids = {0};
  // grid 32 in {0, 1000}, 34 in {0, 10, 30}, shuffled; displacement x = f(a, b)
  auto f = [](double a, double b) { return glm::dvec3(a / 1000 + 2 * b, a * b / 1000, 1); };
  for (int b : {30, 0, 10}) {
    for (int a : {1000, 0}) {
      t.bap_combinations.push_back(a);
      t.bap_combinations.push_back(b);
      t.displacements.push_back(f(a, b));
    }
  }
  ASSERT_TRUE(t.Validate().ok()) << t.Validate().error().ToString();
  // bilinear is exact for f (linear in each variable)
  Near(t.Evaluate(Baps({{32, 250}, {34, 4}}))[0], f(250, 4));
  Near(t.Evaluate(Baps({{32, 800}, {34, 25}}))[0], f(800, 25));
  Near(t.Evaluate(Baps({{32, 2000}, {34, 25}}))[0], f(1000, 25));  // clamped in 32
}

TEST(Bdt, ValidationErrors) {
  BodyDefTable t;
  t.body_scene_graph_node_name = "x";
  t.bap_ids = {32, 34};
  t.vertex_ids = {0};
  t.bap_combinations = {0, 0, 100, 0, 0, 50};  // missing (100, 50): not a grid
  t.displacements = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  auto s = t.Validate();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("full grid"), std::string::npos);
  t.bap_combinations = {0, 0, 100};
  EXPECT_NE(t.Validate().error().message.find("multiple of 2"), std::string::npos);
  t.bap_ids = {32};
  t.displacements.pop_back();
  EXPECT_NE(t.Validate().error().message.find("expected 3 combinations x 1 vertices"), std::string::npos);
  t.bap_ids = {297};
  EXPECT_FALSE(t.Validate().ok());
}

TEST(Bdt, SceneTextRoundTrip) {
  const std::string text = R"(#VRML V2.0 utf8
# a model file with other nodes around
DEF M SBSkinnedModel { name "body" }
DEF ELBOW BodyDefTable {
  bodySceneGraphNodeName "l_forearm"  # the mesh
  bapIDs [ 38 ]
  vertexIds [ 1, 2 ]
  bapCombinations [ 0, 150000 ]
  displacements [ 0 0 0, 0 0 0, 0.01 0 0, 0 -0.02 0.5 ]
}
Transform { children [ BodyDefTable { bodySceneGraphNodeName "r" bapIDs 39 vertexIds 0 bapCombinations [0 1] displacements [0 0 0 1 1 1] } ] }
)";
  auto r = ParseBodyDefTables(text, "m.bt");
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  ASSERT_EQ(r->size(), 2u);
  EXPECT_EQ((*r)[0].body_scene_graph_node_name, "l_forearm");
  EXPECT_EQ((*r)[0].vertex_ids, (std::vector<int>{1, 2}));
  Near((*r)[0].displacements[3], {0, -0.02, 0.5});
  EXPECT_EQ((*r)[1].bap_ids, std::vector<int>{39});
  for (const BodyDefTable& t : *r) {
    auto back = ParseBodyDefTables(FormatBodyDefTable(t), "w.bt");
    ASSERT_TRUE(back.ok()) << back.error().ToString();
    ASSERT_EQ(back->size(), 1u);
    EXPECT_EQ((*back)[0].bap_combinations, t.bap_combinations);
    EXPECT_EQ((*back)[0].displacements, t.displacements);
    EXPECT_EQ((*back)[0].vertex_ids, t.vertex_ids);
  }
  auto bad = ParseBodyDefTables("BodyDefTable { bapIDs [ 38 ] vertexIds [ 0 ] bapCombinations [ 0 ] displacements [ 1 2 ] }", "b.bt");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("b.bt:1:"), std::string::npos) << bad.error().message;
  auto bad2 = ParseBodyDefTables("BodyDefTable { bapIDz [ 38 ] }", "c.bt");
  ASSERT_FALSE(bad2.ok());
  EXPECT_NE(bad2.error().message.find("unknown field 'bapIDz'"), std::string::npos);
}
