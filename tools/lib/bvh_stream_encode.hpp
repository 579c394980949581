// bap_encode's streaming path for BVH input: the file is read frame by frame (BvhReader) into
// the BBA encoder and the muxer, the units are decoded back as they come out to measure the
// error frame by frame, and the .bba bytes go to the output as they are made. Memory: one
// intra period of frames (plus the decoder's), never the clip.
//
// * live (settings.live, --latency): one pass (Start / PushFrame / Finish);
// * whole-clip ranges (the default): two passes over the file (BbaEncoder::BeginScan ...
//   FinishScan, then StartWithRanges / PushFrame): the same bytes as the in-memory encode.
// Q = 0 needs the source precision before the header: one more pass (decimals).
// A live encode to standard output ("-" with --latency) writes every unit to the pipe as it
// comes out of the encoder (a failed run may leave part of a stream in the pipe; files are
// still staged and appear only after a successful run).
// Standard input cannot be read twice: BvhStreamEncodable says which inputs this path takes
// (the others use the whole-clip path, EncodeClipToBba).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "bba_jobs.hpp"
#include "bonestream/codec/bba_container.hpp"
#include "bonestream/scene/joint_limits.hpp"
#include "output_plan.hpp"

namespace bonestream::tools {

// What a pass over a motion source reports: its head (before the first frame) and, at the
// end, the source precision and its warnings.
struct MotionStreamHead {
  scene::Skeleton skeleton;
  double frame_time = 0;
  size_t declared_frames = 0;
};
struct MotionPassEnd {
  int decimals = 4;
  std::vector<std::string> warnings;
};
// One pass over a motion read frame by frame (called once per pass the encode needs):
// `head` once, then `frame` for every frame, numbered from 0.
using MotionPass = std::function<Result<MotionPassEnd>(const std::function<Status(const MotionStreamHead&)>& head,
                                                       const std::function<Status(size_t, const scene::Pose&)>& frame)>;

struct BvhStreamEncodeJob {
  std::string input;   // a .bvh file, or "-" (standard input: live, Q > 0 only)
  std::string output;  // registered in *outputs
  BbaEncodeSettings settings;
  codec::BbaMuxerOptions mux;
  const scene::JointModels* clamp = nullptr;  // --clamp-joints models, or none
  size_t* clamped = nullptr;                  // bone-frames clamped (with clamp)
  OutputPlan* outputs = nullptr;
  Progress* progress = nullptr;  // told the work done out of 3 x frames
  MotionPass source = nullptr;   // another frame source (BapMotionPass); empty: the BVH `input`
};

// Whether the job can run on this path: BVH input, no key-frame selection (it needs the
// whole clip), a re-readable file unless the encode is live with Q > 0.
bool BvhStreamEncodable(const std::string& input, const BbaEncodeSettings& settings);

// The hierarchy and the declared frame count of a BVH file (the motion rows are not read).
struct BvhHead {
  scene::Skeleton skeleton;
  size_t declared_frames = 0;
};
Result<BvhHead> ReadBvhHierarchy(const std::string& path);

// Encodes; report.file holds the header only (the units went to the output).
Result<BbaEncodeReport> EncodeBvhStream(const BvhStreamEncodeJob& job);

}  // namespace bonestream::tools
