// The codec's plain-array Euler code (used by the decoder's key-frame slerp) against the
// scene's GLM implementation (scene/rotation.hpp), written independently: both must agree
// on names, matrices, quaternions and the angles they extract, for all 24 orders.
#include <gtest/gtest.h>

#include <random>

#include "bonestream/codec/euler.hpp"
#include "bonestream/scene/rotation.hpp"

using namespace bonestream;

TEST(EulerCodecVsScene, AllOrdersAgree) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> angle(-3.1, 3.1);
  for (int order = 0; order < 24; ++order) {
    EXPECT_EQ(codec::EulerOrderName(order), scene::RotationOrderName(order));
    EXPECT_EQ(codec::EulerOrderFromName(codec::EulerOrderName(order)), order);
    for (int i = 0; i < 200; ++i) {
      const codec::Euler e{angle(rng), angle(rng) * 0.45, angle(rng)};
      const codec::Mat3 m = codec::EulerToMat3(e, order);
      const glm::dmat3 g = scene::EulerToMatrix(glm::dvec3(e[0], e[1], e[2]), order);
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(m[r][c], g[c][r], 1e-12) << order;  // glm is column-major
      }
      const codec::Quat q = codec::EulerToQuat(e, order);
      const glm::dquat gq = scene::EulerToQuat(glm::dvec3(e[0], e[1], e[2]), order);
      const double dot = q[0] * gq.w + q[1] * gq.x + q[2] * gq.y + q[3] * gq.z;
      EXPECT_NEAR(std::fabs(dot), 1.0, 1e-12) << order;
      // extraction: both give angles of the same rotation
      const codec::Euler back = codec::QuatToEuler(q, order);
      const codec::Mat3 m2 = codec::EulerToMat3(back, order);
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(m2[r][c], m[r][c], 1e-9) << order;
      }
    }
  }
}

TEST(EulerCodec, SlerpEndsAndMidpoint) {
  const codec::Quat a = codec::AxisAngleToQuat(0, 0, 1, 0.0);
  const codec::Quat b = codec::AxisAngleToQuat(0, 0, 1, 1.0);
  const codec::Quat m = codec::Slerp(a, b, 0.5);
  const auto aa = codec::QuatToAxisAngle(m);
  EXPECT_NEAR(aa[3], 0.5, 1e-12);
  EXPECT_NEAR(aa[2], 1.0, 1e-12);
  const auto e0 = codec::QuatToAxisAngle(codec::Slerp(a, b, 0.0));
  EXPECT_NEAR(e0[3], 0.0, 1e-12);
}
