// BVH read frame by frame as it arrives (bba_live - : a capture program writing BVH into a
// pipe): the HIERARCHY and the MOTION lines up to "Frame Time:" first, then one pose per
// data line, each as soon as its line is complete. "Frames:" may hold any count (a live
// source cannot know it); the input ends the motion.
#pragma once

#include <cstdio>
#include <string>

#include "bonestream/codec/status.hpp"
#include "bonestream/scene/bvh.hpp"

namespace bonestream::tools {

class BvhFrameReader {
 public:
  BvhFrameReader(std::FILE* in, std::string name) : in_(in), name_(std::move(name)) {}
  // Reads up to and including the "Frame Time:" line; the skeleton and frame time (no frames).
  Result<scene::BvhData> ReadHeader();
  // The next frame's pose into *out (and the decimals its values were written with); false at
  // the end of the input. Errors name the line.
  Result<bool> NextFrame(scene::Pose* out, int* decimals = nullptr);

 private:
  bool ReadLine(std::string* line);
  std::FILE* in_;
  std::string name_;
  std::string header_;  // the header text with "Frames: 1"
  int line_ = 0;
  int header_lines_ = 0;
};

}  // namespace bonestream::tools
