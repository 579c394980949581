// Retargeting a skeletal motion (e.g. a CMU BVH clip) onto the default H-Anim body as BAP
// frames: how the project makes its own .bap samples (data/cmu_01_01_walk.bap).
//
// For each mapped pair (H-Anim joint h, source joint c) the world-space rotation of c away
// from its rest orientation, A_c, is applied to h after a constant correction C_h that turns
// h's rest bone direction (h -> hanim_child) onto c's (c -> source_child): W_h = A_c * C_h
// (HumanoidRoot: C = identity). Unmapped H-Anim joints keep their rest rotation, so a joint's
// local rotation is W(nearest mapped ancestor)^-1 * W_h; it is written as the joint's BAPs
// (hanim_body.hpp order); a rotation component with no BAP (e.g. the knee's Z) is dropped.
// The root translation (source units * unit_scale) becomes BAPs 181..183.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "bonestream/codec/bap_frame.hpp"
#include "bonestream/codec/status.hpp"
#include "bonestream/scene/hanim_body.hpp"
#include "bonestream/scene/skeleton.hpp"

namespace bonestream::scene {

struct RetargetPair {
  std::string hanim, hanim_child;    // H-Anim joint and the joint its bone points to
  std::string source, source_child;  // source joint and the joint its bone points to
};

// The pairs for the CMU BVH skeleton (Hips, LeftUpLeg, ..., LeftArm, LeftForeArm, ...).
std::vector<RetargetPair> CmuToHanimPairs();

struct RetargetOptions {
  double unit_scale = 1.0;   // model units (metres) per source unit, for the root translation
  size_t first_frame = 0;
  size_t frame_count = 0;    // 0 = to the end
  size_t frame_step = 1;     // keep every n-th source frame
};

// One BAP frame per kept source frame, numbered 0, 1, 2, ...; fps = source fps / step. Each
// frame sets the BAPs of the mapped joints and 181..183. Errors name a missing joint.
Result<codec::BapSequence> RetargetToHanim(const HanimBody& body, const Skeleton& source, const Motion& motion,
                                           std::span<const RetargetPair> pairs, const RetargetOptions& options);

}  // namespace bonestream::scene
