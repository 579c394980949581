// Validation of an SBSkinnedModel: every rule a decoder or the skinning relies on, each error
// naming the node (by its ID / index / name) and the field.
#pragma once

#include "bonestream/codec/status.hpp"
#include "bonestream/scene/sb_nodes.hpp"

namespace bonestream::scene {

struct ValidateOptions {
  // Painted weights of a vertex (over all bones) must sum to 1 within this; < 0 disables.
  double weight_sum_tolerance = 1e-3;
};

// Checks (the first failure is returned):
//  * bones: boneID in 0..1023 and unique, parent -1 or an earlier bone, falloff -1..4,
//    rotationOrder 0..23, ikChainPosition 0..3, IK limits empty or "min max" with min <= max,
//    sectionPosition/Inner/Outer of equal length with 0 <= inner <= outer,
//    skinCoordIndex inside skinCoord, one skinCoordWeight per skinCoordIndex;
//  * painted weights of each vertex summing to 1 (tolerance above);
//  * muscles: muscleID in 0..1023 and unique, parent bone valid, a valid muscleCurve (knot
//    count = control points + order, ...), indices inside skinCoord, skinCoordWeight empty or
//    one per index, falloff -1..4, radius >= 0;
//  * segments / sites: parent bone (and segment) valid;
//  * skin: skinNormal, texture coordinates and weighsComputationSkinCoord empty or one per
//    skinCoord point; shape index lists of whole triangles inside skinCoord (rigid shapes:
//    inside their own coordinates); all coordinates finite.
Status ValidateModel(const SBSkinnedModel& model, const ValidateOptions& options = {});

}  // namespace bonestream::scene
