// The transform of the node above a glTF skeleton's root (an "armature" node, e.g. scale 100
// in Blender exports) belongs to the motion: a BBA stream and its BVH carry joint positions
// in world units, so the encoder bakes that transform into the skeleton (issue 10):
// every rest offset, center and translation delta scaled by the uniform scale s; the root
// bones' rest rotation pre-multiplied by R and their rest translation mapped to T + R s t,
// their translation deltas rotated by R. Joint world positions are then exactly those of the
// glTF scene. Likewise a bone's own uniform, not animated rest scale (an armature that is
// itself a bone) moves into its descendants' offsets and translation deltas, as BVH has no
// scale. Non-uniform scale, a model center or scaleOrientation are not baked (reported).
#pragma once

#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include "bonestream/scene/sb_nodes.hpp"
#include "bonestream/scene/skeleton.hpp"

namespace bonestream::scene {

struct ArmatureTransform {
  glm::dvec3 translation{0.0};
  glm::dquat rotation{1.0, 0.0, 0.0, 0.0};
  double scale = 1.0;
  bool identity = true;
};

// The model's own transform fields as a bakeable transform; `warnings` gets what cannot be
// baked (non-uniform scale: the mean is used; center, scaleOrientation: ignored).
ArmatureTransform ArmatureOf(const scene::SBSkinnedModel& model, std::vector<std::string>* warnings);

// Bakes `a` into the skeleton and (when not null) the motion's deltas.
void BakeArmature(const ArmatureTransform& a, scene::Skeleton* skeleton, scene::Motion* motion);

// The inverse for one pose (model bone order): the deltas for the bones of `unbaked` (the
// skeleton before BakeArmature).
scene::Pose UnbakePose(const ArmatureTransform& a, const scene::Skeleton& unbaked, scene::Pose pose);

}  // namespace bonestream::scene
