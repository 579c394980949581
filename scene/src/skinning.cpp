#include "bonestream/scene/skinning.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <glm/gtc/quaternion.hpp>

namespace bonestream::scene {

Result<SkinBinding> BindSkin(const std::vector<glm::dvec3>& positions, const std::vector<glm::dvec3>& normals,
                             const SkinWeights& weights, size_t bone_count) {
  const size_t n = positions.size();
  if (!normals.empty() && normals.size() != n) {
    return MakeError(ErrorCode::kInvalidArgument, "skinning: " + std::to_string(normals.size()) + " normals for " +
                                                      std::to_string(n) + " positions (expected one per position or none)");
  }
  if (weights.size() != n) {
    return MakeError(ErrorCode::kInvalidArgument, "skinning: " + std::to_string(weights.size()) +
                                                      " weight lists for " + std::to_string(n) + " positions");
  }
  if (bone_count > 65534) {
    return MakeError(ErrorCode::kLimit, "skinning: " + std::to_string(bone_count) + " bones, at most 65534");
  }
  SkinBinding b;
  b.vertex_count = n;
  b.bone_count = bone_count;
  b.x.resize(n);
  b.y.resize(n);
  b.z.resize(n);
  if (!normals.empty()) {
    b.nx.resize(n);
    b.ny.resize(n);
    b.nz.resize(n);
  }
  for (int k = 0; k < kMaxInfluences; ++k) {
    b.bone[static_cast<size_t>(k)].assign(n, static_cast<uint16_t>(bone_count));
    b.weight[static_cast<size_t>(k)].assign(n, 0.0f);
  }
  std::vector<VertexInfluence> list;
  for (size_t v = 0; v < n; ++v) {
    b.x[v] = static_cast<float>(positions[v].x);
    b.y[v] = static_cast<float>(positions[v].y);
    b.z[v] = static_cast<float>(positions[v].z);
    if (!normals.empty()) {
      b.nx[v] = static_cast<float>(normals[v].x);
      b.ny[v] = static_cast<float>(normals[v].y);
      b.nz[v] = static_cast<float>(normals[v].z);
    }
    list.clear();
    for (const VertexInfluence& i : weights[v]) {
      if (i.bone < 0 || static_cast<size_t>(i.bone) >= bone_count) {
        return MakeError(ErrorCode::kOutOfRange, "skinning: vertex " + std::to_string(v) + ": bone index " +
                                                     std::to_string(i.bone) + " past " + std::to_string(bone_count) +
                                                     " bones");
      }
      if (i.weight > 0.0) list.push_back(i);
    }
    std::stable_sort(list.begin(), list.end(), [](const VertexInfluence& a, const VertexInfluence& c) {
      return a.weight > c.weight || (a.weight == c.weight && a.bone < c.bone);
    });
    if (list.size() > static_cast<size_t>(kMaxInfluences)) list.resize(kMaxInfluences);
    double sum = 0.0;
    for (const auto& i : list) sum += i.weight;
    if (list.empty() || !(sum > 0.0)) {
      b.weight[0][v] = 1.0f;  // identity entry
      continue;
    }
    for (size_t k = 0; k < list.size(); ++k) {
      b.bone[k][v] = static_cast<uint16_t>(list[k].bone);
      b.weight[k][v] = static_cast<float>(list[k].weight / sum);
    }
  }
  return b;
}

std::vector<float> MakeLbsPalette(const std::vector<glm::dmat4>& K) {
  std::vector<float> p;
  p.reserve((K.size() + 1) * 12);
  auto push = [&](const glm::dmat4& m) {
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 4; ++c) p.push_back(static_cast<float>(m[c][r]));  // glm: m[column][row]
    }
  };
  for (const auto& m : K) push(m);
  push(glm::dmat4(1.0));
  return p;
}

std::vector<float> MakeDqsPalette(const std::vector<glm::dmat4>& K) {
  std::vector<float> p;
  p.reserve((K.size() + 1) * 8);
  auto push = [&](const glm::dmat4& m) {
    glm::dmat3 r(m);
    // Remove scale from the columns so that quat_cast sees a rotation.
    for (int c = 0; c < 3; ++c) {
      const double len = glm::length(r[c]);
      if (len > 0.0) r[c] /= len;
    }
    glm::dquat q = glm::normalize(glm::quat_cast(r));
    const glm::dvec3 t(m[3]);
    // dual part = 0.5 * (0, t) * q
    const glm::dquat tq(0.0, t.x, t.y, t.z);
    const glm::dquat d = 0.5 * (tq * q);
    p.push_back(static_cast<float>(q.w));
    p.push_back(static_cast<float>(q.x));
    p.push_back(static_cast<float>(q.y));
    p.push_back(static_cast<float>(q.z));
    p.push_back(static_cast<float>(d.w));
    p.push_back(static_cast<float>(d.x));
    p.push_back(static_cast<float>(d.y));
    p.push_back(static_cast<float>(d.z));
  };
  for (const auto& m : K) push(m);
  push(glm::dmat4(1.0));
  return p;
}

namespace {

// The kernels are compiled twice on x86-64: for the baseline and for x86-64-v3 (AVX2 + FMA),
// chosen at load time (GCC function multiversioning). Sanitizer builds keep one version.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_ADDRESS__)
#define BS_SKIN_KERNEL __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define BS_SKIN_KERNEL
#endif

void ResizeOutput(const SkinBinding& b, SkinOutput& out) {
  out.x.resize(b.vertex_count);
  out.y.resize(b.vertex_count);
  out.z.resize(b.vertex_count);
  const size_t nn = b.nx.empty() ? 0 : b.vertex_count;
  out.nx.resize(nn);
  out.ny.resize(nn);
  out.nz.resize(nn);
}

}  // namespace

BS_SKIN_KERNEL void SkinLbs(const SkinBinding& b, const float* palette, SkinOutput& out) {
  ResizeOutput(b, out);
  const size_t n = b.vertex_count;
  const float* __restrict px = b.x.data();
  const float* __restrict py = b.y.data();
  const float* __restrict pz = b.z.data();
  const uint16_t* __restrict b0 = b.bone[0].data();
  const uint16_t* __restrict b1 = b.bone[1].data();
  const uint16_t* __restrict b2 = b.bone[2].data();
  const uint16_t* __restrict b3 = b.bone[3].data();
  const float* __restrict w0 = b.weight[0].data();
  const float* __restrict w1 = b.weight[1].data();
  const float* __restrict w2 = b.weight[2].data();
  const float* __restrict w3 = b.weight[3].data();
  float* __restrict ox = out.x.data();
  float* __restrict oy = out.y.data();
  float* __restrict oz = out.z.data();
  const bool normals = !b.nx.empty();
  for (size_t v = 0; v < n; ++v) {
    const float* M0 = palette + 12 * static_cast<size_t>(b0[v]);
    const float* M1 = palette + 12 * static_cast<size_t>(b1[v]);
    const float* M2 = palette + 12 * static_cast<size_t>(b2[v]);
    const float* M3 = palette + 12 * static_cast<size_t>(b3[v]);
    const float a0 = w0[v], a1 = w1[v], a2 = w2[v], a3 = w3[v];
    float m[12];
    for (int e = 0; e < 12; ++e) m[e] = a0 * M0[e] + a1 * M1[e] + a2 * M2[e] + a3 * M3[e];
    const float x = px[v], y = py[v], z = pz[v];
    ox[v] = m[0] * x + m[1] * y + m[2] * z + m[3];
    oy[v] = m[4] * x + m[5] * y + m[6] * z + m[7];
    oz[v] = m[8] * x + m[9] * y + m[10] * z + m[11];
    if (normals) {
      // cofactor of the 3x3 part = det * inverse transpose
      const float c00 = m[5] * m[10] - m[6] * m[9];
      const float c01 = m[6] * m[8] - m[4] * m[10];
      const float c02 = m[4] * m[9] - m[5] * m[8];
      const float c10 = m[2] * m[9] - m[1] * m[10];
      const float c11 = m[0] * m[10] - m[2] * m[8];
      const float c12 = m[1] * m[8] - m[0] * m[9];
      const float c20 = m[1] * m[6] - m[2] * m[5];
      const float c21 = m[2] * m[4] - m[0] * m[6];
      const float c22 = m[0] * m[5] - m[1] * m[4];
      const float det = m[0] * c00 + m[1] * c01 + m[2] * c02;
      const float nxv = b.nx[v], nyv = b.ny[v], nzv = b.nz[v];
      // inverse transpose * n = (cofactor matrix C) n / det, C_ij = cofactor of element (i, j)
      const float rx = c00 * nxv + c01 * nyv + c02 * nzv;
      const float ry = c10 * nxv + c11 * nyv + c12 * nzv;
      const float rz = c20 * nxv + c21 * nyv + c22 * nzv;
      const float len = std::sqrt(rx * rx + ry * ry + rz * rz);
      const float s = len > 0.0f ? (det < 0.0f ? -1.0f : 1.0f) / len : 0.0f;
      out.nx[v] = rx * s;
      out.ny[v] = ry * s;
      out.nz[v] = rz * s;
    }
  }
}

BS_SKIN_KERNEL void SkinDqs(const SkinBinding& b, const float* palette, SkinOutput& out) {
  ResizeOutput(b, out);
  const size_t n = b.vertex_count;
  const bool normals = !b.nx.empty();
  for (size_t v = 0; v < n; ++v) {
    const float* Q0 = palette + 8 * static_cast<size_t>(b.bone[0][v]);
    const float* Q1 = palette + 8 * static_cast<size_t>(b.bone[1][v]);
    const float* Q2 = palette + 8 * static_cast<size_t>(b.bone[2][v]);
    const float* Q3 = palette + 8 * static_cast<size_t>(b.bone[3][v]);
    // each influence in the hemisphere of the first one (q and -q are the same rotation)
    auto signed_weight = [&](const float* Q, float w) {
      const float dot = Q[0] * Q0[0] + Q[1] * Q0[1] + Q[2] * Q0[2] + Q[3] * Q0[3];
      return dot < 0.0f ? -w : w;
    };
    const float a0 = b.weight[0][v];
    const float a1 = signed_weight(Q1, b.weight[1][v]);
    const float a2 = signed_weight(Q2, b.weight[2][v]);
    const float a3 = signed_weight(Q3, b.weight[3][v]);
    float r[4], d[4];
    for (int e = 0; e < 4; ++e) {
      r[e] = a0 * Q0[e] + a1 * Q1[e] + a2 * Q2[e] + a3 * Q3[e];
      d[e] = a0 * Q0[4 + e] + a1 * Q1[4 + e] + a2 * Q2[4 + e] + a3 * Q3[4 + e];
    }
    const float len = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2] + r[3] * r[3]);
    const float inv = len > 0.0f ? 1.0f / len : 0.0f;
    const float rw = r[0] * inv, rx = r[1] * inv, ry = r[2] * inv, rz = r[3] * inv;
    const float dw = d[0] * inv, dx = d[1] * inv, dy = d[2] * inv, dz = d[3] * inv;
    // translation t = 2 * (rw * dv - dw * rv + rv x dv)
    const float tx = 2.0f * (rw * dx - dw * rx + (ry * dz - rz * dy));
    const float ty = 2.0f * (rw * dy - dw * ry + (rz * dx - rx * dz));
    const float tz = 2.0f * (rw * dz - dw * rz + (rx * dy - ry * dx));
    auto rotate = [&](float x, float y, float z, float& ox, float& oy, float& oz) {
      // v + 2 rv x (rv x v + rw v)
      const float cx = ry * z - rz * y + rw * x;
      const float cy = rz * x - rx * z + rw * y;
      const float cz = rx * y - ry * x + rw * z;
      ox = x + 2.0f * (ry * cz - rz * cy);
      oy = y + 2.0f * (rz * cx - rx * cz);
      oz = z + 2.0f * (rx * cy - ry * cx);
    };
    float ox, oy, oz;
    rotate(b.x[v], b.y[v], b.z[v], ox, oy, oz);
    out.x[v] = ox + tx;
    out.y[v] = oy + ty;
    out.z[v] = oz + tz;
    if (normals) {
      rotate(b.nx[v], b.ny[v], b.nz[v], ox, oy, oz);
      const float nl = std::sqrt(ox * ox + oy * oy + oz * oz);
      const float s = nl > 0.0f ? 1.0f / nl : 0.0f;
      out.nx[v] = ox * s;
      out.ny[v] = oy * s;
      out.nz[v] = oz * s;
    }
  }
}

void SkinVertices(const SkinBinding& b, const std::vector<glm::dmat4>& K, SkinningMethod method,
                  std::vector<glm::dvec3>* positions, std::vector<glm::dvec3>* normals) {
  SkinOutput out;
  // The palette must have exactly bone_count entries before the identity.
  std::vector<glm::dmat4> k = K;
  k.resize(b.bone_count, glm::dmat4(1.0));
  if (method == SkinningMethod::kDualQuaternion) {
    const std::vector<float> pal = MakeDqsPalette(k);
    SkinDqs(b, pal.data(), out);
  } else {
    const std::vector<float> pal = MakeLbsPalette(k);
    SkinLbs(b, pal.data(), out);
  }
  if (positions) {
    positions->resize(b.vertex_count);
    for (size_t v = 0; v < b.vertex_count; ++v) (*positions)[v] = glm::dvec3(out.x[v], out.y[v], out.z[v]);
  }
  if (normals) {
    normals->resize(out.nx.size());
    for (size_t v = 0; v < out.nx.size(); ++v) (*normals)[v] = glm::dvec3(out.nx[v], out.ny[v], out.nz[v]);
  }
}

}  // namespace bonestream::scene
