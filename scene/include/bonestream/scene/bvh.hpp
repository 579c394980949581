// BVH (Biovision hierarchy) motion files: reader and writer.
//
// Reader: any channel order per joint (positions and rotations in any order and number),
// End Sites, root translation, "#" is not a comment in BVH and is rejected like any other
// stray token. Errors name the file and line. Joints become bones with IDs 0, 1, 2, ... in
// file order (End Sites included, named "<parent>_End" unless the file names them).
// Rotation channels map to the rotating Euler order of their axes (ZYX channels -> ZYXr),
// values converted from degrees to radians; position channels become translation deltas
// added to OFFSET. A file with more data rows than "Frames:" loads the declared frames and
// warns; fewer rows, short or long rows, and non-numbers are errors.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "bonestream/codec/status.hpp"
#include "bonestream/scene/skeleton.hpp"

namespace bonestream::scene {

struct BvhData {
  Skeleton skeleton;
  Motion motion;
  std::vector<std::string> warnings;  // "file.bvh:2940: ..." (non-fatal problems)
  int decimals = 4;  // the most decimals any motion value in the file was written with
};

// `name` is used in messages ("name:LINE: ...").
Result<BvhData> ParseBvh(std::string_view text, const std::string& name);
Result<BvhData> ReadBvh(const std::string& path);

// Writes HIERARCHY + MOTION with each joint's original channel layout (Bone::channels),
// offsets from rest.translation, End Sites, and "Frame Time" from motion.frame_time.
// Values are printed with `decimals` decimals. A skeleton in which no bone has channels (not
// read from a BVH) gets "Xposition Yposition Zposition" on roots and on bones that animate
// translation, and three rotation channels spelling each bone's order (a static "ABCs" is
// written as "C B A" rotations); rotations are converted when the rest rotation is not the
// identity or the order differs from the channels'.
std::string FormatBvh(const Skeleton& skeleton, const Motion& motion, int decimals = 6);

}  // namespace bonestream::scene
