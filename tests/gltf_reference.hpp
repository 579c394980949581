// The independent glTF 2.0 reference the glTF tests compare against, written on tinygltf
// alone (no bonestream code): accessor reading, LINEAR / STEP sampling, node globals, and the
// skinning rule v' = sum_k w_k * (Global_joint * IBM_joint) * v.
#pragma once

#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include <algorithm>
#include <cstring>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>

namespace gltf_reference {

inline bool NoImage(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) {
  return true;
}

inline tinygltf::Model LoadDoc(const std::string& path) {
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
inline std::vector<double> Floats(const tinygltf::Model& m, int index, bool normalized = false) {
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
inline std::vector<double> Sample(const tinygltf::Model& m, const tinygltf::AnimationSampler& s, double t, int comps) {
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

// Global matrix of every node at time t of animation `anim` (-1: the file's node TRS).
inline std::vector<glm::dmat4> ReferenceGlobals(const tinygltf::Model& m, int anim, double t) {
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
  std::vector<glm::dmat4> globals(m.nodes.size());
  for (size_t i = 0; i < m.nodes.size(); ++i) {
    glm::dmat4 G(1.0);
    for (int n = static_cast<int>(i); n >= 0; n = parent[static_cast<size_t>(n)]) G = local_matrix(static_cast<size_t>(n)) * G;
    globals[i] = G;
  }
  return globals;
}

// Skinned positions of every primitive of the first skin (node order, then primitive order),
// JOINTS_0 / WEIGHTS_0 only, weights divided by their sum when `normalize_weights`.
inline std::vector<glm::dvec3> ReferencePose(const tinygltf::Model& m, int anim, double t, bool normalize_weights) {
  const std::vector<glm::dmat4> global = ReferenceGlobals(m, anim, t);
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
      joint.push_back(global[static_cast<size_t>(skin.joints[j])] * I);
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

inline double Extent(const std::vector<glm::dvec3>& p) {
  glm::dvec3 lo(1e300), hi(-1e300);
  for (const auto& x : p) {
    lo = glm::min(lo, x);
    hi = glm::max(hi, x);
  }
  return glm::length(hi - lo);
}

inline double MaxDiff(const std::vector<glm::dvec3>& a, const std::vector<glm::dvec3>& b) {
  EXPECT_EQ(a.size(), b.size());
  double e = 0;
  for (size_t i = 0; i < std::min(a.size(), b.size()); ++i) e = std::max(e, glm::length(a[i] - b[i]));
  return e;
}

}  // namespace gltf_reference
