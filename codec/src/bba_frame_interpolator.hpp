// Internal: key-frame interpolation (SPEC.md §6.5) of many frames between the same two key
// frames, as the predictive decoder fills a KeyFrameIndex gap. Gives bit for bit what
// bba::InterpolateFrame gives for each t, with what depends only on the two key frames (the
// Euler -> quaternion conversions, the slerp angles) computed once per pair instead of once
// per frame.
#pragma once

#include <cstdint>
#include <vector>

#include "bonestream/codec/bba_stream.hpp"
#include "bonestream/codec/euler.hpp"

namespace bonestream::codec::bba {

class FrameInterpolator {
 public:
  // a, b: the two complete key frames (kept by reference until the next Prepare).
  void Prepare(const BbaHeader& h, const BbaDecodedFrame& a, const BbaDecodedFrame& b);
  // The frame at t in [0, 1] between them (interpolated, concealed and frame_number are the
  // caller's).
  void Interpolate(double t, BbaDecodedFrame* out) const;

 private:
  struct Bone {
    SlerpPlan rotation;
    SlerpPlan scale_orientation;
    bool scale_orientation_moves = false;  // the two scaleOrientation quaternions differ
    bool zero = false;                     // every component 0 in both frames
    uint8_t order = 0;
  };
  const BbaDecodedFrame* a_ = nullptr;
  const BbaDecodedFrame* b_ = nullptr;
  std::vector<Bone> bones_;
};

}  // namespace bonestream::codec::bba
