// Skinning kernels: LBS against a double-precision implementation written here (positions and
// inverse-transpose normals), LBS == DQS for single-influence vertices, DQS preserving length
// where LBS shrinks, influence packing.
#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>

#include "bonestream/scene/skinning.hpp"

namespace bs = bonestream::scene;

namespace {

glm::dmat4 RandomRigid(std::mt19937& rng) {
  std::uniform_real_distribution<double> d(-1, 1);
  glm::dvec3 axis(d(rng), d(rng), d(rng));
  if (glm::length(axis) < 1e-3) axis = {0, 0, 1};
  const glm::dmat4 R = glm::mat4_cast(glm::angleAxis(3.0 * d(rng), glm::normalize(axis)));
  return glm::translate(glm::dmat4(1.0), glm::dvec3(5 * d(rng), 5 * d(rng), 5 * d(rng))) * R;
}

TEST(Skinning, LbsMatchesDoubleReferenceWithFourInfluencesAndScale) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> d(-1, 1), u(0.05, 1);
  const size_t nb = 6, nv = 500;
  std::vector<glm::dmat4> K;
  for (size_t j = 0; j < nb; ++j) {
    glm::dmat4 m = RandomRigid(rng);
    if (j % 2) m = m * glm::scale(glm::dmat4(1.0), glm::dvec3(1.5, 0.7, 1.1));  // non-rigid bones too
    K.push_back(m);
  }
  std::vector<glm::dvec3> pos(nv), nrm(nv);
  bs::SkinWeights w(nv);
  for (size_t v = 0; v < nv; ++v) {
    pos[v] = {3 * d(rng), 3 * d(rng), 3 * d(rng)};
    nrm[v] = glm::normalize(glm::dvec3(d(rng), d(rng), d(rng)) + glm::dvec3(0, 0, 1e-3));
    const size_t k = 1 + v % 4;
    double sum = 0;
    for (size_t i = 0; i < k; ++i) {
      const double x = u(rng);
      w[v].push_back({static_cast<int>((v + 2 * i) % nb), x});
      sum += x;
    }
    for (auto& i : w[v]) i.weight /= sum;
  }
  auto b = bs::BindSkin(pos, nrm, w, nb);
  ASSERT_TRUE(b.ok()) << b.error().ToString();
  std::vector<glm::dvec3> p, n;
  bs::SkinVertices(*b, K, bs::SkinningMethod::kLinear, &p, &n);
  ASSERT_EQ(p.size(), nv);
  ASSERT_EQ(n.size(), nv);
  for (size_t v = 0; v < nv; ++v) {
    glm::dmat4 M(0.0);
    for (const auto& i : w[v]) M += i.weight * K[static_cast<size_t>(i.bone)];
    const glm::dvec3 ep(M * glm::dvec4(pos[v], 1.0));
    const glm::dvec3 en = glm::normalize(glm::transpose(glm::inverse(glm::dmat3(M))) * nrm[v]);
    EXPECT_NEAR(glm::length(p[v] - ep), 0.0, 1e-4 * (1 + glm::length(ep))) << v;
    EXPECT_NEAR(glm::length(n[v] - en), 0.0, 1e-4) << v;
  }
}

TEST(Skinning, LbsEqualsDqsForSingleInfluenceVertices) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> d(-1, 1);
  const size_t nb = 8, nv = 400;
  std::vector<glm::dmat4> K;
  for (size_t j = 0; j < nb; ++j) K.push_back(RandomRigid(rng));
  std::vector<glm::dvec3> pos(nv), nrm(nv);
  bs::SkinWeights w(nv);
  for (size_t v = 0; v < nv; ++v) {
    pos[v] = {3 * d(rng), 3 * d(rng), 3 * d(rng)};
    nrm[v] = glm::normalize(glm::dvec3(d(rng), d(rng), d(rng)) + glm::dvec3(1e-3, 0, 0));
    w[v] = {{static_cast<int>(v % nb), 1.0}};
  }
  auto b = bs::BindSkin(pos, nrm, w, nb);
  ASSERT_TRUE(b.ok());
  std::vector<glm::dvec3> pl, nl, pd, nd;
  bs::SkinVertices(*b, K, bs::SkinningMethod::kLinear, &pl, &nl);
  bs::SkinVertices(*b, K, bs::SkinningMethod::kDualQuaternion, &pd, &nd);
  for (size_t v = 0; v < nv; ++v) {
    const glm::dvec3 exact(K[v % nb] * glm::dvec4(pos[v], 1.0));
    EXPECT_NEAR(glm::length(pl[v] - pd[v]), 0.0, 1e-4) << v;
    EXPECT_NEAR(glm::length(pd[v] - exact), 0.0, 1e-4) << v;
    EXPECT_NEAR(glm::length(nl[v] - nd[v]), 0.0, 1e-5) << v;
  }
}

TEST(Skinning, DqsKeepsLengthWhereLbsShrinks) {
  // (1,0,0) half on the identity, half on a 90 degree turn about z.
  const std::vector<glm::dvec3> pos = {{1, 0, 0}};
  const bs::SkinWeights w = {{{0, 0.5}, {1, 0.5}}};
  const std::vector<glm::dmat4> K = {glm::dmat4(1.0),
                                     glm::rotate(glm::dmat4(1.0), std::numbers::pi / 2, glm::dvec3(0, 0, 1))};
  auto b = bs::BindSkin(pos, {}, w, 2);
  ASSERT_TRUE(b.ok());
  std::vector<glm::dvec3> pl, pd;
  bs::SkinVertices(*b, K, bs::SkinningMethod::kLinear, &pl, nullptr);
  bs::SkinVertices(*b, K, bs::SkinningMethod::kDualQuaternion, &pd, nullptr);
  EXPECT_NEAR(pl[0].x, 0.5, 1e-6);
  EXPECT_NEAR(pl[0].y, 0.5, 1e-6);
  EXPECT_NEAR(pd[0].x, std::sqrt(0.5), 1e-6);  // the 45 degree turn
  EXPECT_NEAR(pd[0].y, std::sqrt(0.5), 1e-6);
  EXPECT_NEAR(pd[0].z, 0.0, 1e-6);
}

TEST(Skinning, DqsHandlesAntipodalQuaternions) {
  // A 350 degree turn and a -10 degree turn are the same rotation with opposite quaternions.
  const std::vector<glm::dvec3> pos = {{2, 0, 0}};
  const bs::SkinWeights w = {{{0, 0.5}, {1, 0.5}}};
  const double a = 10 * std::numbers::pi / 180;
  const std::vector<glm::dmat4> K = {glm::rotate(glm::dmat4(1.0), -a, glm::dvec3(0, 0, 1)),
                                     glm::rotate(glm::dmat4(1.0), 2 * std::numbers::pi - a, glm::dvec3(0, 0, 1))};
  auto b = bs::BindSkin(pos, {}, w, 2);
  ASSERT_TRUE(b.ok());
  std::vector<glm::dvec3> pd;
  bs::SkinVertices(*b, K, bs::SkinningMethod::kDualQuaternion, &pd, nullptr);
  EXPECT_NEAR(pd[0].x, 2 * std::cos(a), 1e-5);
  EXPECT_NEAR(pd[0].y, -2 * std::sin(a), 1e-5);
}

TEST(Skinning, BindKeepsFourLargestAndUnweightedFollowIdentity) {
  const std::vector<glm::dvec3> pos = {{1, 2, 3}, {4, 5, 6}};
  bs::SkinWeights w(2);
  w[0] = {{0, 0.1}, {1, 0.3}, {2, 0.05}, {3, 0.2}, {4, 0.35}};
  auto b = bs::BindSkin(pos, {}, w, 5);
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(b->bone[0][0], 4);
  EXPECT_EQ(b->bone[1][0], 1);
  EXPECT_EQ(b->bone[2][0], 3);
  EXPECT_EQ(b->bone[3][0], 0);
  EXPECT_NEAR(b->weight[0][0], 0.35 / 0.95, 1e-7);
  EXPECT_NEAR(b->weight[3][0], 0.1 / 0.95, 1e-7);
  EXPECT_EQ(b->bone[0][1], 5);  // the identity entry
  EXPECT_EQ(b->weight[0][1], 1.0f);
  std::vector<glm::dmat4> K(5, glm::translate(glm::dmat4(1.0), glm::dvec3(10, 0, 0)));
  std::vector<glm::dvec3> p;
  bs::SkinVertices(*b, K, bs::SkinningMethod::kLinear, &p, nullptr);
  EXPECT_NEAR(p[0].x, 11, 1e-5);
  EXPECT_EQ(p[1], glm::dvec3(4, 5, 6));
  // errors
  w[1] = {{5, 1.0}};
  EXPECT_FALSE(bs::BindSkin(pos, {}, w, 5).ok());
  EXPECT_FALSE(bs::BindSkin(pos, {{0, 0, 1}}, bs::SkinWeights(2), 5).ok());
  EXPECT_FALSE(bs::BindSkin(pos, {}, bs::SkinWeights(3), 5).ok());
}

TEST(Skinning, MirrorMatrixKeepsNormalsOutward) {
  // K mirrors x: the inverse transpose is the mirror itself, the cofactor has the opposite sign.
  const std::vector<glm::dvec3> pos = {{1, 0, 0}};
  const std::vector<glm::dvec3> nrm = {{1, 0, 0}};
  auto b = bs::BindSkin(pos, nrm, {{{0, 1.0}}}, 1);
  ASSERT_TRUE(b.ok());
  const std::vector<glm::dmat4> K = {glm::scale(glm::dmat4(1.0), glm::dvec3(-1, 1, 1))};
  std::vector<glm::dvec3> p, n;
  bs::SkinVertices(*b, K, bs::SkinningMethod::kLinear, &p, &n);
  EXPECT_NEAR(p[0].x, -1, 1e-7);
  EXPECT_NEAR(n[0].x, -1, 1e-7);
}

}  // namespace
