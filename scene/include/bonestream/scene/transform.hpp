// The VRML97 Transform composition every SB node uses (DESIGN.md §3):
// M = T * C * R * SR * S * SR^-1 * C^-1.
#pragma once

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

namespace bonestream::scene {

struct TransformFields {
  glm::dvec3 translation{0.0};
  glm::dvec3 center{0.0};
  glm::dquat rotation{1.0, 0.0, 0.0, 0.0};           // w, x, y, z
  glm::dvec3 scale{1.0};
  glm::dquat scale_orientation{1.0, 0.0, 0.0, 0.0};
};

glm::dmat4 ComposeTransform(const TransformFields& t);

}  // namespace bonestream::scene
