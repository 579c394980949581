// glTF import + posing against an independent implementation of the glTF 2.0 skinning rule,
// written here on top of tinygltf alone: node globals from the animated TRS, joint matrix =
// global * inverse bind matrix, v' = sum_k w_k * J_k * v (the mesh node's transform ignored).
#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>

#include "bonestream/codec/file_io.hpp"
#include "bonestream/scene/gltf_io.hpp"
#include "bonestream/scene/sb_pose.hpp"
#include "bonestream/scene/sb_validate.hpp"

namespace bonestream::scene {
namespace {

const std::string kData = BONESTREAM_SHARED_DATA "/gltf/";

// ---- the independent reference -------------------------------------------------------------

bool NoImage(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) {
  return true;
}

tinygltf::Model LoadDoc(const std::string& path) {
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(&NoImage, nullptr);
  tinygltf::Model m;
  std::string err, warn;
  const bool binary = path.size() > 4 && path.substr(path.size() - 4) == ".glb";
  const bool ok = binary ? loader.LoadBinaryFromFile(&m, &err, &warn, path) : loader.LoadASCIIFromFile(&m, &err, &warn, path);
  EXPECT_TRUE(ok) << err;
  return m;
}

// Float / unsigned byte / unsigned short accessors, non-sparse (all these files need).
std::vector<double> Floats(const tinygltf::Model& m, int index, bool normalized = false) {
  const tinygltf::Accessor& a = m.accessors.at(static_cast<size_t>(index));
  const tinygltf::BufferView& v = m.bufferViews.at(static_cast<size_t>(a.bufferView));
  const auto& data = m.buffers.at(static_cast<size_t>(v.buffer)).data;
  const int comps = tinygltf::GetNumComponentsInType(static_cast<uint32_t>(a.type));
  const int size = tinygltf::GetComponentSizeInBytes(static_cast<uint32_t>(a.componentType));
  const size_t stride = v.byteStride ? v.byteStride : static_cast<size_t>(comps * size);
  std::vector<double> out;
  for (size_t i = 0; i < a.count; ++i) {
    const unsigned char* p = data.data() + v.byteOffset + a.byteOffset + i * stride;
    for (int c = 0; c < comps; ++c) {
      const unsigned char* q = p + c * size;
      if (a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT) {
        float f;
        std::memcpy(&f, q, 4);
        out.push_back(f);
      } else if (a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) {
        uint16_t u;
        std::memcpy(&u, q, 2);
        out.push_back(normalized ? u / 65535.0 : u);
      } else if (a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE) {
        out.push_back(normalized ? *q / 255.0 : *q);
      } else if (a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT) {
        uint32_t u;
        std::memcpy(&u, q, 4);
        out.push_back(u);
      } else {
        ADD_FAILURE() << "component type " << a.componentType;
      }
    }
  }
  return out;
}

struct Trs {
  glm::dvec3 t{0.0};
  glm::dquat r{1.0, 0.0, 0.0, 0.0};
  glm::dvec3 s{1.0};
  std::vector<double> matrix;
};

// LINEAR (slerp for rotations) / STEP sampling, clamped outside the keys.
std::vector<double> Sample(const tinygltf::Model& m, const tinygltf::AnimationSampler& s, double t, int comps) {
  const std::vector<double> in = Floats(m, s.input);
  const std::vector<double> out = Floats(m, s.output);
  auto key = [&](size_t k) { return std::vector<double>(out.begin() + static_cast<long>(k) * comps, out.begin() + static_cast<long>(k + 1) * comps); };
  if (t <= in.front()) return key(0);
  if (t >= in.back()) return key(in.size() - 1);
  size_t k = 0;
  while (in[k + 1] <= t) ++k;
  if (s.interpolation == "STEP") return key(k);
  const double u = (t - in[k]) / (in[k + 1] - in[k]);
  std::vector<double> a = key(k), b = key(k + 1), r(static_cast<size_t>(comps));
  if (comps == 4) {
    // Keys are unit quaternions in glTF; the files round them (simple_skin: |q| = 0.99985),
    // so they are normalized before the slerp. glm::slerp takes the short path.
    const glm::dquat qa = glm::normalize(glm::dquat(a[3], a[0], a[1], a[2]));
    const glm::dquat qb = glm::normalize(glm::dquat(b[3], b[0], b[1], b[2]));
    const glm::dquat q = glm::normalize(glm::slerp(qa, qb, u));
    return {q.x, q.y, q.z, q.w};
  }
  for (int c = 0; c < comps; ++c) r[static_cast<size_t>(c)] = a[static_cast<size_t>(c)] * (1 - u) + b[static_cast<size_t>(c)] * u;
  return r;
}

// Skinned positions of every skinned primitive (node order, then primitive order).
std::vector<glm::dvec3> ReferencePose(const tinygltf::Model& m, int anim, double t, bool normalize_weights) {
  std::vector<Trs> local(m.nodes.size());
  for (size_t i = 0; i < m.nodes.size(); ++i) {
    const auto& n = m.nodes[i];
    if (!n.matrix.empty()) local[i].matrix = n.matrix;
    if (!n.translation.empty()) local[i].t = {n.translation[0], n.translation[1], n.translation[2]};
    if (!n.rotation.empty()) local[i].r = glm::dquat(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]);
    if (!n.scale.empty()) local[i].s = {n.scale[0], n.scale[1], n.scale[2]};
  }
  if (anim >= 0) {
    const auto& a = m.animations.at(static_cast<size_t>(anim));
    for (const auto& ch : a.channels) {
      const auto& s = a.samplers.at(static_cast<size_t>(ch.sampler));
      Trs& x = local.at(static_cast<size_t>(ch.target_node));
      if (ch.target_path == "translation") {
        const auto v = Sample(m, s, t, 3);
        x.t = {v[0], v[1], v[2]};
      } else if (ch.target_path == "rotation") {
        const auto v = Sample(m, s, t, 4);
        x.r = glm::dquat(v[3], v[0], v[1], v[2]);
      } else if (ch.target_path == "scale") {
        const auto v = Sample(m, s, t, 3);
        x.s = {v[0], v[1], v[2]};
      }
    }
  }
  std::vector<int> parent(m.nodes.size(), -1);
  for (size_t i = 0; i < m.nodes.size(); ++i)
    for (int c : m.nodes[i].children) parent[static_cast<size_t>(c)] = static_cast<int>(i);
  auto local_matrix = [&](size_t i) {
    if (!local[i].matrix.empty()) {
      glm::dmat4 M;
      for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) M[c][r] = local[i].matrix[static_cast<size_t>(c * 4 + r)];
      return M;
    }
    return glm::translate(glm::dmat4(1.0), local[i].t) * glm::mat4_cast(glm::normalize(local[i].r)) *
           glm::scale(glm::dmat4(1.0), local[i].s);
  };
  auto global = [&](int i) {
    glm::dmat4 G(1.0);
    for (int n = i; n >= 0; n = parent[static_cast<size_t>(n)]) G = local_matrix(static_cast<size_t>(n)) * G;
    return G;
  };
  std::vector<glm::dvec3> result;
  int the_skin = -1;
  for (const auto& node : m.nodes) {
    if (node.mesh < 0 || node.skin < 0) continue;
    if (the_skin < 0) the_skin = node.skin;
    if (node.skin != the_skin) continue;
    const auto& skin = m.skins.at(static_cast<size_t>(node.skin));
    std::vector<glm::dmat4> joint;
    const std::vector<double> ibm = Floats(m, skin.inverseBindMatrices);
    for (size_t j = 0; j < skin.joints.size(); ++j) {
      glm::dmat4 I;
      for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) I[c][r] = ibm[j * 16 + static_cast<size_t>(c * 4 + r)];
      joint.push_back(global(skin.joints[j]) * I);
    }
    for (const auto& prim : m.meshes.at(static_cast<size_t>(node.mesh)).primitives) {
      const auto pos = Floats(m, prim.attributes.at("POSITION"));
      const auto jts = Floats(m, prim.attributes.at("JOINTS_0"));
      const auto wts = Floats(m, prim.attributes.at("WEIGHTS_0"), true);
      for (size_t v = 0; v < pos.size() / 3; ++v) {
        const glm::dvec4 p(pos[3 * v], pos[3 * v + 1], pos[3 * v + 2], 1.0);
        double sum = 0;
        for (int k = 0; k < 4; ++k) sum += wts[4 * v + static_cast<size_t>(k)];
        glm::dvec4 q(0.0);
        for (int k = 0; k < 4; ++k) {
          const double w = wts[4 * v + static_cast<size_t>(k)] / (normalize_weights ? sum : 1.0);
          q += w * (joint[static_cast<size_t>(jts[4 * v + static_cast<size_t>(k)])] * p);
        }
        result.emplace_back(q);
      }
    }
  }
  return result;
}

double Extent(const std::vector<glm::dvec3>& p) {
  glm::dvec3 lo(1e300), hi(-1e300);
  for (const auto& x : p) {
    lo = glm::min(lo, x);
    hi = glm::max(hi, x);
  }
  return glm::length(hi - lo);
}

double MaxDiff(const std::vector<glm::dvec3>& a, const std::vector<glm::dvec3>& b) {
  EXPECT_EQ(a.size(), b.size());
  double e = 0;
  for (size_t i = 0; i < std::min(a.size(), b.size()); ++i) e = std::max(e, glm::length(a[i] - b[i]));
  return e;
}

// ---- the tests ------------------------------------------------------------------------------

struct Case {
  const char* file;
  int animation;
};

class GltfPoseTest : public ::testing::TestWithParam<Case> {};

TEST_P(GltfPoseTest, MatchesIndependentGltfSkinningAtSeveralTimes) {
  const Case c = GetParam();
  const std::string path = kData + c.file;
  auto scene = ReadGltf(path);
  ASSERT_TRUE(scene.ok()) << scene.error().ToString();
  ASSERT_TRUE(ValidateModel(scene->model).ok()) << ValidateModel(scene->model).error().ToString();
  auto poser = ModelPoser::Create(scene->model);
  ASSERT_TRUE(poser.ok()) << poser.error().ToString();
  const tinygltf::Model doc = LoadDoc(path);
  ASSERT_LT(static_cast<size_t>(c.animation), scene->animations.size());
  const GltfAnimation& anim = scene->animations[static_cast<size_t>(c.animation)];
  const double d = anim.Duration();
  for (double t : {0.0, 0.1234, 0.37 * d, 0.5 * d, 0.81 * d, d, d + 1.0}) {
    auto pose = SampleGltfPose(scene->model, anim, t);
    ASSERT_TRUE(pose.ok()) << pose.error().ToString();
    auto posed = poser->PoseDeltas(*pose);
    ASSERT_TRUE(posed.ok()) << posed.error().ToString();
    const std::vector<glm::dvec3> ref = ReferencePose(doc, c.animation, t, true);
    ASSERT_EQ(posed->positions.size(), ref.size());
    // The skinning kernel runs in float: 1e-5 of the model's extent (Testwuson and
    // simple_skin are ~1-3 units wide, animation_with_skeleton ~ 1000).
    const double tol = 1e-5 * std::max(1.0, Extent(ref));
    EXPECT_LT(MaxDiff(posed->positions, ref), tol) << c.file << " t=" << t;
  }
}

INSTANTIATE_TEST_SUITE_P(SharedData, GltfPoseTest,
                         ::testing::Values(Case{"simple_skin.gltf", 0}, Case{"animation_with_skeleton.glb", 0},
                                           Case{"Testwuson.glb", 0}, Case{"Testwuson.glb", 1},
                                           Case{"Testwuson.glb", 2}));

TEST(GltfImport, StructureOfTestwuson) {
  auto scene = ReadGltf(kData + "Testwuson.glb");
  ASSERT_TRUE(scene.ok()) << scene.error().ToString();
  const SBSkinnedModel& m = scene->model;
  // 37 joints + the non-joint animated "Root" and "$dummy_root" ancestors.
  ASSERT_EQ(m.bones.size(), 39u);
  EXPECT_EQ(m.skin_coord.size(), 3205u);
  EXPECT_EQ(m.skin_normal.size(), 3205u);
  EXPECT_EQ(m.skin_texcoord.size(), 3205u);
  ASSERT_EQ(m.skin.size(), 1u);
  EXPECT_EQ(m.skin[0].indices.size(), 11196u);
  ASSERT_EQ(scene->animations.size(), 3u);
  EXPECT_EQ(scene->animations[0].name, "Wuson_Run");
  EXPECT_NEAR(scene->animations[0].Duration(), 0.9666666388511658, 1e-9);
  // Joint 0 of the skin is node 39 "ForeLeg_R_05": boneID 0.
  const int b0 = m.BoneIndexOfId(0);
  ASSERT_GE(b0, 0);
  EXPECT_EQ(m.bones[static_cast<size_t>(b0)].name, "ForeLeg_R_05");
  EXPECT_TRUE(m.bones[static_cast<size_t>(b0)].inverse_registration.has_value());
  const int root = m.BoneIndexOfId(37);  // first non-joint ancestor in node order
  ASSERT_GE(root, 0);
  EXPECT_EQ(m.bones[static_cast<size_t>(root)].name, "$dummy_root");
  EXPECT_EQ(m.bones[static_cast<size_t>(m.BoneIndexOfId(38))].name, "Root");
  for (size_t b = 0; b < m.bones.size(); ++b) EXPECT_LT(m.bones[b].parent, static_cast<int>(b));
}

TEST(GltfImport, RenormalisesTheOffWeightsOfAnimationWithSkeleton) {
  const std::string path = kData + "animation_with_skeleton.glb";
  auto scene = ReadGltf(path);
  ASSERT_TRUE(scene.ok()) << scene.error().ToString();
  const SBSkinnedModel& m = scene->model;
  std::vector<double> sum(m.skin_coord.size(), 0.0);
  for (const SBBone& b : m.bones)
    for (size_t k = 0; k < b.skin_coord_index.size(); ++k) sum[static_cast<size_t>(b.skin_coord_index[k])] += b.skin_coord_weight[k];
  for (double s : sum) EXPECT_NEAR(s, 1.0, 1e-12);
  bool warned = false;
  for (const auto& w : scene->warnings) warned |= w.find("renormalized") != std::string::npos;
  EXPECT_TRUE(warned);

  // The raw sums really are off (0.82 .. 1.38), the raw import keeps them, and that model
  // fails SB validation.
  GltfImportOptions raw;
  raw.normalize_weights = false;
  auto raw_scene = ReadGltf(path, raw);
  ASSERT_TRUE(raw_scene.ok());
  std::vector<double> raw_sum(m.skin_coord.size(), 0.0);
  for (const SBBone& b : raw_scene->model.bones)
    for (size_t k = 0; k < b.skin_coord_index.size(); ++k) raw_sum[static_cast<size_t>(b.skin_coord_index[k])] += b.skin_coord_weight[k];
  const auto [lo, hi] = std::minmax_element(raw_sum.begin(), raw_sum.end());
  EXPECT_NEAR(*lo, 0.824, 0.01);
  EXPECT_NEAR(*hi, 1.377, 0.01);
  EXPECT_FALSE(ValidateModel(raw_scene->model).ok());

  // Ratios are kept: weight_a / weight_b of a vertex is the same in both imports.
  for (size_t b = 0; b < m.bones.size(); ++b) {
    ASSERT_EQ(m.bones[b].skin_coord_index, raw_scene->model.bones[b].skin_coord_index);
    for (size_t k = 0; k < m.bones[b].skin_coord_index.size(); ++k) {
      const size_t v = static_cast<size_t>(m.bones[b].skin_coord_index[k]);
      EXPECT_NEAR(m.bones[b].skin_coord_weight[k], raw_scene->model.bones[b].skin_coord_weight[k] / raw_sum[v], 1e-12);
    }
  }
  // And renormalising matters for the posed skin: the unnormalised glTF formula is far off.
  const tinygltf::Model doc = LoadDoc(path);
  const auto normalized = ReferencePose(doc, 0, 0.4, true);
  const auto unnormalized = ReferencePose(doc, 0, 0.4, false);
  EXPECT_GT(MaxDiff(normalized, unnormalized), 1.0);
}

TEST(GltfImport, BadFilesGiveErrorsNamingTheFile) {
  const std::vector<uint8_t> junk = {'g', 'l', 'T', 'F', 2, 0, 0, 0, 99, 0, 0, 0};
  auto r = ParseGltf(junk, "junk.glb", "");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("junk.glb"), std::string::npos);
  const std::string text = "{\"asset\":{\"version\":\"2.0\"},\"nodes\":[{\"mesh\":0}]}";
  auto r2 = ParseGltf(std::vector<uint8_t>(text.begin(), text.end()), "x.gltf", "");
  ASSERT_FALSE(r2.ok());
  EXPECT_NE(r2.error().message.find("x.gltf"), std::string::npos);
  auto r3 = ReadGltf("/nonexistent/file.glb");
  ASSERT_FALSE(r3.ok());
  EXPECT_EQ(r3.error().code, ErrorCode::kIo);
}

TEST(GltfImport, TruncatedGlbNeverCrashes) {
  auto bytes = ReadFileBytes(kData + "simple_skin.gltf");
  ASSERT_TRUE(bytes.ok());
  // Every prefix of the JSON file, and a few byte flips: an error or a valid scene, no crash.
  for (size_t n = 0; n < bytes->size(); n += 97) {
    std::vector<uint8_t> cut(bytes->begin(), bytes->begin() + static_cast<long>(n));
    auto r = ParseGltf(cut, "cut.gltf", "");
    EXPECT_FALSE(r.ok());
  }
  auto glb = ReadFileBytes(kData + "animation_with_skeleton.glb");
  ASSERT_TRUE(glb.ok());
  for (size_t n : {size_t{0}, size_t{11}, size_t{20}, size_t{1000}, glb->size() / 2, glb->size() - 1}) {
    std::vector<uint8_t> cut(glb->begin(), glb->begin() + static_cast<long>(n));
    auto r = ParseGltf(cut, "cut.glb", "");
    EXPECT_FALSE(r.ok()) << n;
  }
}

}  // namespace
}  // namespace bonestream::scene
