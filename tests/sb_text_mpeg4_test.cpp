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
#include "bonestream/scene/registration.hpp"
#include "bonestream/scene/rotation.hpp"
#include "bonestream/scene/sb_pose.hpp"
#include "bonestream/scene/sb_text.hpp"
#include "bonestream/scene/sb_validate.hpp"
#include "gltf_reference.hpp"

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

TEST(SbTextMpeg4, GpacStyleSceneParsesAndPoses) {
  auto sc = bs::ReadSBScene(kScenes + "gpac_style.bt");
  ASSERT_TRUE(sc.ok()) << sc.error().ToString();
  const bs::SBSkinnedModel& m = sc->model;
  EXPECT_EQ(m.name, "gpac arm");
  ASSERT_EQ(m.bones.size(), 2u);
  ASSERT_EQ(m.skin.size(), 1u);
  EXPECT_EQ(m.skin[0].material.texture_url, "od:10");  // the unquoted OD URL
  EXPECT_EQ(m.skin[0].indices, (std::vector<int32_t>{0, 1, 3, 0, 3, 2}));
  // The IndexedLineSet is kept, the Box is left out with a note.
  ASSERT_EQ(sc->other_skin.size(), 1u);
  EXPECT_EQ(sc->other_skin[0].geometry, "IndexedLineSet");
  EXPECT_EQ(sc->other_skin[0].name, "LINES");
  EXPECT_EQ(sc->other_skin[0].coord_index, (std::vector<int32_t>{2, 4, -1, 3, 5, -1}));
  auto has_note = [&](const std::string& what) {
    for (const auto& n : sc->notes) {
      if (n.find(what) != std::string::npos) return true;
    }
    return false;
  };
  EXPECT_TRUE(has_note("gpac_style.bt:51:9: skin Shape: Box has no skinCoord points")) << ::testing::PrintToString(sc->notes);
  EXPECT_TRUE(has_note("IndexedLineSet: skinned")) << ::testing::PrintToString(sc->notes);
  EXPECT_TRUE(has_note("AT 1000: 2 scene command(s) skipped (INSERT, REPLACE)")) << ::testing::PrintToString(sc->notes);
  EXPECT_TRUE(has_note("InitialObjectDescriptor: ES IDs")) << ::testing::PrintToString(sc->notes);
  // Streams: two from the IOD, one from the OD update.
  ASSERT_EQ(sc->streams.size(), 3u);
  EXPECT_EQ(sc->streams[0], (bs::SBStreamInfo{1, true, 1, 3, 2, ""}));
  EXPECT_EQ(sc->streams[1], (bs::SBStreamInfo{1, true, 2, 1, 1, ""}));
  EXPECT_EQ(sc->streams[2], (bs::SBStreamInfo{10, false, 5, 4, 108, "skin.png"}));
  ASSERT_TRUE(bs::ValidateModel(m).ok()) << bs::ValidateModel(m).error().ToString();
  // Pose: the lower bone turns 90 degrees about z at (0 1 0). Points 4 and 5, which only the
  // line set uses, move with it: (0 2 0) -> (-1 1 0), (1 2 0) -> (-1 2 0).
  auto poser = bs::ModelPoser::Create(m);
  ASSERT_TRUE(poser.ok()) << poser.error().ToString();
  bs::SBSkinnedModel posed = m;
  posed.bones[1].rotation = {0, 0, 1, std::acos(-1.0) / 2};
  auto p = poser->PoseFields(posed);
  ASSERT_TRUE(p.ok()) << p.error().ToString();
  const std::vector<glm::dvec3> want = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 2, 0}, {-1, 1, 0}, {-1, 2, 0}};
  ASSERT_EQ(p->positions.size(), want.size());
  for (size_t i = 0; i < want.size(); ++i) EXPECT_LT(glm::length(p->positions[i] - want[i]), 1e-6) << i;
  // Written back: the line set is there, read again it is the same scene.
  const std::string text = bs::FormatSBScene(*sc);
  auto again = bs::ParseSBScene(text, "again.bt");
  ASSERT_TRUE(again.ok()) << again.error().ToString() << text;
  EXPECT_TRUE(again->model == m) << text;
  EXPECT_EQ(again->other_skin, sc->other_skin);
  EXPECT_EQ(bs::FormatSBScene(*again), text);
}

TEST(SbTextMpeg4, SbvcAnimationReadAndWritten) {
  auto sc = bs::ParseSBScene(
      "Group { children [ DEF Hero SBSkinnedModel { skeleton [ SBBone { boneID 1 } ] }\n"
      "  DEF Other SBSkinnedModel { }\n"
      "  SBVCAnimation { url [ \"walk.bba\" od:4 ] virtualCharacters [ USE Hero USE Other ] }\n"
      "  SBVCAnimation { url \"idle.bba\" } ] }",
      "vc.bt");
  ASSERT_TRUE(sc.ok()) << sc.error().ToString();
  ASSERT_EQ(sc->animations.size(), 2u);
  EXPECT_EQ(sc->animations[0], (bs::SBVCAnimation{{"walk.bba", "od:4"}, true, 1}));
  EXPECT_EQ(sc->animations[1], (bs::SBVCAnimation{{"idle.bba"}, false, 0}));
  std::vector<std::string> warnings;
  const std::string text = bs::FormatSBScene(*sc, {}, &warnings);
  EXPECT_NE(text.find("DEF model SBSkinnedModel {"), std::string::npos) << text;
  EXPECT_NE(text.find("SBVCAnimation {\n      url [ \"walk.bba\" \"od:4\" ]\n      virtualCharacters [ USE model ]"),
            std::string::npos)
      << text;
  ASSERT_EQ(warnings.size(), 1u);  // the second character is not kept
  auto back = bs::ParseSBScene(text, "vc2.bt");
  ASSERT_TRUE(back.ok()) << back.error().ToString();
  EXPECT_EQ(back->animations[0], (bs::SBVCAnimation{{"walk.bba", "od:4"}, true, 0}));
  EXPECT_EQ(back->animations[1], sc->animations[1]);
  EXPECT_TRUE(back->model == sc->model);
  // An unknown field is an error, as in every SB node.
  EXPECT_FALSE(bs::ParseSBScene("Group { children [ SBSkinnedModel { } SBVCAnimation { speed 2 } ] }", "e.bt").ok());
}

TEST(SbTextMpeg4, EveryPrefixOfTheGpacStyleFileFailsCleanlyOrParses) {
  auto text = bonestream::ReadFileText(kScenes + "gpac_style.bt");
  ASSERT_TRUE(text.ok());
  size_t parsed = 0;
  for (size_t n = 0; n <= text->size(); n += 3) {
    auto r = bs::ParseSBScene(std::string_view(*text).substr(0, n), "p.bt");
    if (r.ok()) {
      ++parsed;
    } else {
      EXPECT_EQ(r.error().message.rfind("p.bt", 0), 0u) << r.error().message;
    }
  }
  EXPECT_GT(parsed, 0u);  // the whole file, and prefixes that end between commands
}

TEST(SbTextMpeg4, BooleansInEitherCaseAndOdUrls) {
  // TRUE / true / True as MP4Box reads them; an od: URL alone or in a list.
  auto m = bs::ParseSBText(
      "Group { children [ SBSkinnedModel { skinCoord DEF C Coordinate { point [ 0 0 0, 1 0 0, 0 1 0 ] }\n"
      "  skin [ Shape { appearance Appearance { texture ImageTexture { url od:3 repeatT TRUE } }\n"
      "    geometry IndexedFaceSet { coord USE C coordIndex [ 0 1 2 ] solid true convex False ccw FALSE } } ] } ] }",
      "b.bt");
  ASSERT_TRUE(m.ok()) << m.error().ToString();
  EXPECT_EQ(m->skin[0].material.texture_url, "od:3");
  // A misspelt boolean is still an error with its position.
  auto bad = bs::ParseSBText("Group { children [ SBSkinnedModel { } ] } Shape { geometry IndexedFaceSet { solid yes } }", "x.bt");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("x.bt:1:"), std::string::npos) << bad.error().message;
}

using gltf_reference::Extent;
using gltf_reference::MaxDiff;

TEST(SbTextMpeg4, DecomposeTransformRebuildsTheMatrix) {
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto rotation = [&]() {
    return glm::dmat3(bs::AxisAngleToQuat(glm::dvec4(u(rng), u(rng), u(rng), 3.0 * u(rng))));
  };
  for (int k = 0; k < 500; ++k) {
    // R * S' * R2 with a non-uniform (k % 3 == 2: negative) scale, any translation: the
    // decomposition must rebuild it (the 3x3 part of any invertible matrix is R * SO * S * SO^T).
    glm::dvec3 sc(0.1 + std::abs(u(rng)) * 3, 0.1 + std::abs(u(rng)), 0.1 + std::abs(u(rng)) * 2);
    if (k % 3 == 2) sc.y = -sc.y;
    if (k % 5 == 0) sc = glm::dvec3(sc.x);  // uniform
    glm::dmat3 l = rotation() * glm::dmat3(glm::dvec3(sc.x, 0, 0), glm::dvec3(0, sc.y, 0), glm::dvec3(0, 0, sc.z));
    if (k % 2) l = l * rotation();
    glm::dmat4 m(l);
    m[3] = glm::dvec4(10 * u(rng), 10 * u(rng), 10 * u(rng), 1);
    auto f = bs::DecomposeTransform(m);
    ASSERT_TRUE(f.ok()) << f.error().ToString();
    EXPECT_EQ(f->center, glm::dvec3(0.0));
    const glm::dmat4 back = bs::ComposeTransform(*f);
    for (int c = 0; c < 4; ++c) {
      for (int r = 0; r < 4; ++r) EXPECT_NEAR(back[c][r], m[c][r], 1e-12 * (c == 3 ? 10 : 3)) << k << " " << c << r;
    }
  }
  glm::dmat4 singular(1.0);
  singular[1] = singular[0];
  EXPECT_FALSE(bs::DecomposeTransform(singular).ok());
  glm::dmat4 projective(1.0);
  projective[0][3] = 0.5;
  EXPECT_FALSE(bs::DecomposeTransform(projective).ok());
}

TEST(SbTextMpeg4, WrittenScenePosesWithAStreamAsTheGltfDoes) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.4, 0.4);
  for (const auto& nm : AllModels()) {
    SCOPED_TRACE(nm.name);
    const std::string text = bs::FormatSBText(nm.model);
    EXPECT_FALSE(HasSemanticComment(text));
    auto bt = bs::ParseSBText(text, nm.name + ".bt");
    ASSERT_TRUE(bt.ok()) << bt.error().ToString();
    for (const auto& b : bt->bones) EXPECT_FALSE(b.inverse_registration);
    // The written rest fields are the bind pose: the BT at rest is the skin as given.
    auto bt_poser = bs::ModelPoser::Create(*bt);
    ASSERT_TRUE(bt_poser.ok()) << bt_poser.error().ToString();
    auto rest = bt_poser->PoseDeltas(bs::RestPose(bt_poser->skeleton()));
    ASSERT_TRUE(rest.ok());
    const double size = Extent(nm.model.skin_coord);
    ASSERT_GT(size, 0.0);
    bs::PoseOptions raw;
    raw.apply_model_transform = false;
    auto bt_raw = bs::ModelPoser::Create(*bt, raw);
    ASSERT_TRUE(bt_raw.ok());
    EXPECT_LT(MaxDiff(bt_raw->PoseDeltas(bs::RestPose(bt_raw->skeleton()))->positions, nm.model.skin_coord), 1e-5 * size);
    // Streams: the model's own animation at several times, and random deltas on every bone.
    auto src_poser = bs::ModelPoser::Create(nm.model);
    ASSERT_TRUE(src_poser.ok()) << src_poser.error().ToString();
    const bs::Skeleton& from = src_poser->skeleton();
    const bs::Skeleton& to = bt_poser->skeleton();
    ASSERT_EQ(from.bones.size(), to.bones.size());
    std::vector<bs::Pose> stream;
    for (const auto& a : nm.animations) {
      for (double t : {0.0, 0.1, 0.37, 0.8, 2.5}) {
        auto p = bs::SampleGltfPose(nm.model, a, t);
        ASSERT_TRUE(p.ok()) << p.error().ToString();
        stream.push_back(*p);
      }
    }
    for (int k = 0; k < 3; ++k) {
      bs::Pose p = bs::RestPose(from);
      for (auto& v : p) {
        for (int c : {0, 1, 2}) v[static_cast<size_t>(c)] = u(rng) * 0.1 * size;
        for (int c : {3, 4, 5}) v[static_cast<size_t>(c)] = u(rng);
      }
      stream.push_back(p);
    }
    double worst = 0.0, worst_naive = 0.0;
    for (const bs::Pose& p : stream) {
      auto want = src_poser->PoseDeltas(p);
      ASSERT_TRUE(want.ok());
      bs::Pose q(to.bones.size());
      for (size_t i = 0; i < to.bones.size(); ++i) {
        const int j = from.IndexOfId(to.bones[i].id);
        ASSERT_GE(j, 0);
        q[i] = bs::RebaseBoneValues(from.bones[static_cast<size_t>(j)], p[static_cast<size_t>(j)], to.bones[i]);
      }
      auto got = bt_poser->PoseDeltas(q);
      ASSERT_TRUE(got.ok());
      EXPECT_LT(MaxDiff(got->positions, want->positions), 1e-5 * size);
      // Without the rebase the stream would pose the model GPAC holds wrongly where the bind
      // pose is not the rest pose.
      auto naive = bt_poser->PoseDeltas(p);
      worst_naive = std::max(worst_naive, MaxDiff(naive->positions, want->positions) / size);
      worst = std::max(worst, MaxDiff(got->positions, want->positions) / size);
    }
    // The models whose bind matrices are not the inverse of their rest pose (issue 13).
    if (nm.name == "simple_skin.gltf" || nm.name == "animation_with_skeleton.glb") {
      EXPECT_GT(worst_naive, 0.05);
    }
    const int rewritten = bs::BindPoseModel(nm.model).rewritten_bones;
    std::printf("%s: %d bone(s) written with their bind pose; %zu poses: max error %.3g of the model size "
                "(%.3g without rebasing the stream)\n",
                nm.name.c_str(), rewritten, stream.size(), worst, worst_naive);
  }
}

}  // namespace
