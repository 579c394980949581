// Where bba_decode puts decoded frames as they come: a BVH or JSON file written through the
// OutputPlan piece by piece (about 1 MiB at a time), so a long clip is never held whole.
// The bytes equal those of the whole-motion writers (scene::FormatBvh; the JSON object
// {"bones", "components", "fps", "frames"} as nlohmann::json dumps it).
//
// BVH names its frame count before the rows: the rows go to an anonymous temporary file
// and follow the header at End().
#pragma once

#include <cstdio>
#include <memory>
#include <string>

#include "bonestream/codec/status.hpp"
#include "bonestream/scene/bvh_writer.hpp"
#include "bonestream/scene/skeleton.hpp"
#include "output_plan.hpp"

namespace bonestream::tools {

class MotionSink {
 public:
  virtual ~MotionSink() = default;
  // Before the first frame: the skeleton (output bone order), the seconds per frame and the
  // decimals of BVH values.
  virtual Status Begin(const scene::Skeleton& skeleton, double frame_time, int decimals) = 0;
  virtual Status Frame(const scene::Pose& pose) = 0;
  virtual Status End() = 0;
  size_t frames() const { return frames_; }
  double frame_time() const { return frame_time_; }
  bool begun() const { return begun_; }

 protected:
  size_t frames_ = 0;
  double frame_time_ = 0.0;
  bool begun_ = false;
};

// "bvh" or "json"; written as output `path` of *plan.
std::unique_ptr<MotionSink> MakeMotionSink(const std::string& format, OutputPlan* plan, const std::string& path);

}  // namespace bonestream::tools
