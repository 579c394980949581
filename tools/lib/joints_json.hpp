// sb_pose --joints: every bone's world position and rotation of a posed model as JSON.
//   {"model": NAME, "bones": [{"boneID": 1, "name": "elbow", "parent": 0,
//     "position": [x, y, z], "rotation": [x, y, z, angle], "quaternion": [w, x, y, z]}, ...],
//    "ik": [{"end": boneID, "distance": d, "chain_length": L, "reached": true, "method": "two_bone"}]}
// position = Model * World_j * (0, 0, 0, 1); rotation = the rotation of Model * World_j (scale
// removed), as a VRML SFRotation (radians) and as a unit quaternion.
#pragma once

#include <nlohmann/json.hpp>

#include "bonestream/scene/sb_pose.hpp"

namespace bonestream::tools {

nlohmann::json JointsJson(const scene::SBSkinnedModel& model, const scene::PosedModel& posed);

}  // namespace bonestream::tools
