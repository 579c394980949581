#include "bonestream/scene/transform.hpp"

#include <glm/gtc/matrix_transform.hpp>

namespace bonestream::scene {

glm::dmat4 ComposeTransform(const TransformFields& t) {
  const glm::dmat4 T = glm::translate(glm::dmat4(1.0), t.translation);
  const glm::dmat4 C = glm::translate(glm::dmat4(1.0), t.center);
  const glm::dmat4 Ci = glm::translate(glm::dmat4(1.0), -t.center);
  const glm::dmat4 R = glm::mat4_cast(t.rotation);
  const glm::dmat4 SR = glm::mat4_cast(t.scale_orientation);
  const glm::dmat4 SRi = glm::mat4_cast(glm::conjugate(t.scale_orientation));
  const glm::dmat4 S = glm::scale(glm::dmat4(1.0), t.scale);
  return T * C * R * SR * S * SRi * Ci;
}

}  // namespace bonestream::scene
