// What real MPEG-4 tools need from the text scene format (issue 13): a grouping top node,
// unique DEF names, no semantic comments, bind poses in the SB rest fields (the written scene
// poses with a stream as the glTF does), GPAC-style input (IOD / OD blocks, lowercase
// booleans, od: URLs, any geometry in the skin).
#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bonestream/codec/file_io.hpp"
#include "bonestream/scene/gltf_io.hpp"
#include "bonestream/scene/sb_pose.hpp"
#include "bonestream/scene/sb_text.hpp"
#include "bonestream/scene/sb_validate.hpp"

namespace bs = bonestream::scene;
using bonestream::ErrorCode;

namespace {

const std::string kScenes = std::string(BONESTREAM_SOURCE_DIR) + "/tests/data/scenes/";
const std::string kGltf = std::string(BONESTREAM_SHARED_DATA) + "/gltf/";

// Every "DEF name" of a text, in order (an independent scan: words after the keyword DEF,
// comments dropped).
std::vector<std::string> DefNames(const std::string& text) {
  std::vector<std::string> words;
  std::string w;
  bool comment = false, in_string = false;
  for (char c : text) {
    if (comment) {
      if (c == '\n') comment = false;
      continue;
    }
    if (in_string) {
      if (c == '"') in_string = false;
      continue;
    }
    if (c == '#') comment = true;
    if (c == '"') in_string = true;
    if (std::isspace(static_cast<unsigned char>(c)) || c == '{' || c == '}' || c == '[' || c == ']' || c == ',' ||
        c == '#' || c == '"') {
      if (!w.empty()) words.push_back(w);
      w.clear();
    } else {
      w.push_back(c);
    }
  }
  if (!w.empty()) words.push_back(w);
  std::vector<std::string> defs;
  for (size_t i = 0; i + 1 < words.size(); ++i) {
    if (words[i] == "DEF") defs.push_back(words[i + 1]);
  }
  return defs;
}

// The first word of the text that is not in a comment.
std::string FirstWord(const std::string& text) {
  size_t p = 0;
  while (p < text.size()) {
    if (text[p] == '#') {
      p = text.find('\n', p);
      if (p == std::string::npos) return "";
    } else if (std::isspace(static_cast<unsigned char>(text[p]))) {
      ++p;
    } else {
      const size_t e = text.find_first_of(" \t\r\n{", p);
      return text.substr(p, e - p);
    }
  }
  return "";
}

[[maybe_unused]] bool HasSemanticComment(const std::string& text) { return text.find("#@") != std::string::npos; }

struct NamedModel {
  std::string name;
  bs::SBSkinnedModel model;
  std::vector<bs::GltfAnimation> animations;
};

// The models the project ships or shares: the glTF models and the hand-written scenes.
std::vector<NamedModel> AllModels() {
  std::vector<NamedModel> out;
  for (const char* f : {"Testwuson.glb", "animation_with_skeleton.glb", "simple_skin.gltf"}) {
    auto g = bs::ReadGltf(kGltf + f);
    EXPECT_TRUE(g.ok()) << f << ": " << g.error().ToString();
    if (g.ok()) out.push_back({f, g->model, g->animations});
  }
  for (const char* f : {"arm.bt", "paper_nurbs.wrl"}) {
    auto m = bs::ReadSBText(kScenes + f);
    EXPECT_TRUE(m.ok()) << f << ": " << m.error().ToString();
    if (m.ok()) out.push_back({f, *m, {}});
  }
  return out;
}

TEST(SbTextMpeg4, TopNodeIsAGroupAndBothFormsRead) {
  for (const auto& nm : AllModels()) {
    const std::string text = bs::FormatSBText(nm.model);
    EXPECT_EQ(FirstWord(text), "Group") << nm.name;
    EXPECT_NE(text.find("Group {\n  children [\n    SBSkinnedModel {"), std::string::npos) << nm.name;
  }
  // The bare form (a top-level SBSkinnedModel, as arm.bt is) and the grouped form read alike.
  auto bare = bs::ReadSBText(kScenes + "arm.bt");
  ASSERT_TRUE(bare.ok());
  auto grouped = bs::ParseSBText(bs::FormatSBText(*bare), "grouped.bt");
  ASSERT_TRUE(grouped.ok()) << grouped.error().ToString();
  EXPECT_TRUE(*bare == *grouped);
  for (const char* group : {"OrderedGroup", "Layer3D", "Transform"}) {
    auto r = bs::ParseSBText(std::string(group) + " { children [ SBSkinnedModel { skeleton [ SBBone { boneID 4 } ] } ] }",
                             "g.bt");
    ASSERT_TRUE(r.ok()) << group << ": " << r.error().ToString();
    ASSERT_EQ(r->bones.size(), 1u);
    EXPECT_EQ(r->bones[0].bone_id, 4);
  }
}

TEST(SbTextMpeg4, EveryDefNameIsUnique) {
  // Names that collide: three materials named "material" (two equal, one not), shapes named
  // like a bone and like each other.
  bs::SBSkinnedModel m;
  m.skin_coord = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  bs::SBSkinShape s;
  s.indices = {0, 1, 2};
  s.name = "hip";
  s.material.name = "material";
  m.skin = {s, s, s};
  m.skin[1].name = "body";
  m.skin[2].name = "body";
  m.skin[2].material.diffuse_color = {1, 0, 0};
  bs::SBBone hip;
  hip.name = "hip";
  hip.bone_id = 0;
  hip.skin_coord_index = {0, 1, 2};
  hip.skin_coord_weight = {1, 1, 1};
  bs::SBRigidShape rigid;
  rigid.name = "body";
  rigid.material.name = "material";
  rigid.coord = {{0, 0, 0}, {0, 0, 1}, {1, 0, 0}};
  rigid.indices = {0, 1, 2};
  hip.shapes = {rigid};
  m.bones = {hip};
  const std::string text = bs::FormatSBText(m);
  std::vector<std::string> defs = DefNames(text);
  std::vector<std::string> sorted = defs;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(std::adjacent_find(sorted.begin(), sorted.end()), sorted.end()) << text;
  auto r = bs::ParseSBText(text, "unique.bt");
  ASSERT_TRUE(r.ok()) << r.error().ToString() << text;
  EXPECT_EQ(r->bones[0].name, "hip");  // bones keep their names first
  EXPECT_EQ(r->skin[0].name, "hip_2");
  EXPECT_EQ(r->skin[1].name, "body");
  EXPECT_EQ(r->skin[2].name, "body_2");
  // Equal materials are one node (DEF once, USE after); the different one is renamed.
  EXPECT_EQ(r->skin[0].material, m.skin[0].material);
  EXPECT_EQ(r->skin[1].material, m.skin[1].material);
  EXPECT_EQ(r->skin[2].material.name, "material_2");
  EXPECT_EQ(r->skin[2].material.diffuse_color, glm::dvec3(1, 0, 0));
  EXPECT_EQ(r->bones[0].shapes[0].material, m.skin[0].material);
  EXPECT_NE(text.find("material USE material"), std::string::npos) << text;
  // And on the real models.
  for (const auto& nm : AllModels()) {
    const std::string t = bs::FormatSBText(nm.model);
    std::vector<std::string> d = DefNames(t);
    std::sort(d.begin(), d.end());
    EXPECT_EQ(std::adjacent_find(d.begin(), d.end()), d.end()) << nm.name;
  }
}

TEST(SbTextMpeg4, BadValuesAreBadInputNotBadUsage) {
  // A model refused by validation is bad input (ErrorCode other than kInvalidArgument, which
  // the tools map to "bad usage").
  auto m = bs::ParseSBText(
      "Group { children [ SBSkinnedModel { skinCoord Coordinate { point [ 0 0 0 ] }\n"
      "  skeleton [ SBBone { boneID 1 skinCoordIndex [ 0 ] skinCoordWeight [ 0.3 ] ikYawLimit [ 1 -1 ] } ] } ] }",
      "bad.bt");
  ASSERT_TRUE(m.ok()) << m.error().ToString();
  const bonestream::Status s = bs::ValidateModel(*m);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().code, ErrorCode::kInvalidArgument) << s.error().ToString();
}

}  // namespace
