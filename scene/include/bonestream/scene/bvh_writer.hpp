// A BVH file written frame by frame: Header() is the HIERARCHY with each joint's original
// channel layout (Bone::channels) plus "MOTION / Frames: N / Frame Time: T"; AppendFrame adds
// one data row. bba_decode writes its frames as they are decoded through it; FormatBvh
// (bvh.hpp), which writes a whole motion, is Header + AppendFrame per frame, so both give the
// same bytes. Layout decisions: bvh.hpp (FormatBvh).
#pragma once

#include <cstddef>
#include <memory>
#include <string>

#include "bonestream/scene/skeleton.hpp"

namespace bonestream::scene {

class BvhWriter {
 public:
  // Values are printed with `decimals` decimals (clamped to 0..17).
  explicit BvhWriter(const Skeleton& skeleton, int decimals = 6);
  BvhWriter(BvhWriter&&) noexcept;
  BvhWriter& operator=(BvhWriter&&) noexcept;
  ~BvhWriter();

  std::string Header(size_t frames, double frame_time) const;
  // One data row and its newline, appended to *out.
  void AppendFrame(const Pose& pose, std::string* out) const;

 private:
  class Layout;
  std::unique_ptr<Layout> layout_;
};

}  // namespace bonestream::scene
