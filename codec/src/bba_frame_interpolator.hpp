// Internal: key-frame interpolation (SPEC.md §6.5) of many frames between the same two key
// frames, as the predictive decoder fills a KeyFrameIndex gap. Gives bit for bit what
// bba::InterpolateFrame gives for each t, with what depends only on the two key frames (the
// Euler -> quaternion conversions, the slerp angles) computed once per pair instead of once
// per frame. Under linear interpolation (header extension 6) a pair needs nothing but its
// two pointers.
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
  // The quaternions of the last pair's second key frame, per bone, with the values they
  // came from: a gap that starts at the key frame where the previous one ended (frames
  // dropped on both sides of it) takes them instead of converting the same values again
  // (reused only when the values are the same bits).
  struct KeyQuats {
    bool valid = false;
    double euler[3];
    uint8_t order;
    Quat rotation;
    double axis_angle[4];
    Quat scale_orientation;
  };
  const BbaDecodedFrame* a_ = nullptr;
  const BbaDecodedFrame* b_ = nullptr;
  bool linear_ = false;  // the header's interpolation is linear: no per-bone plan
  std::vector<Bone> bones_;
  std::vector<KeyQuats> last_b_;
};

}  // namespace bonestream::codec::bba
