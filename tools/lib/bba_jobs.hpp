// The BBA jobs the tools share: load a skeletal clip (BVH, glTF, ...), encode it into a
// .bba file (steps, key frames, error measures), decode a .bba back into a skeleton and a
// motion. Each returns errors; only the tool mains print.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "bonestream/codec/bba_container.hpp"
#include "bonestream/codec/bba_stream.hpp"
#include "bonestream/codec/status.hpp"
#include "bonestream/scene/sb_nodes.hpp"
#include "bonestream/scene/skeleton.hpp"

namespace bonestream::tools {

// A skeleton with its motion, from any source the encoder takes.
struct SkeletalClip {
  std::string source;  // the file it came from
  scene::Skeleton skeleton;
  scene::Motion motion;
  int decimals = 6;  // precision of the source values (BVH text), for the lossless Q = 0
  std::vector<std::string> warnings;
  // The complete Skin&Bones model when the source has one (glTF): can travel in the .bba
  // file as an .sbm model chunk.
  std::shared_ptr<const scene::SBSkinnedModel> model;
};

// By extension: .bvh; .gltf/.glb (the first animation, sampled at `gltf_fps`).
Result<SkeletalClip> LoadSkeletalClip(const std::string& path, double gltf_fps = 30.0);

struct BbaEncodeSettings {
  int quant = 1;                    // Q 0..31 (0 = lossless at the source precision)
  int intra_period = -1;            // frames; -1 = one second
  double keyframe_tolerance = 0.0;  // model units; 0 = keep every frame
  int prediction_order = 1;         // 1 or 2
  codec::BbaCodingMode mode = codec::BbaCodingMode::kPredictive;
  double rotation_step = 0.0;       // base step in rad; 0 = default (SPEC.md §7)
  double translation_step = 0.0;    // base step in model units; 0 = default
  bool embed_model = false;         // model chunk = the clip's .sbm model (else the skeleton)
  // Encode as a live stream (BbaEncoder::Start / PushFrame, header fixed before the first
  // frame) with this latency; false: the whole-clip encoder (ranges from every frame).
  bool live = false;
  codec::BbaLatency latency = codec::BbaLatency::kNormal;
};

// Joint-position error of a decoded motion against the source (DESIGN.md §4).
struct MotionError {
  double max_err = 0.0;        // max over frames and joints of |p - p'| (model units)
  double mean_err = 0.0;       // mean over frames and joints
  double err_pct_height = 0.0; // max_err as a percentage of the skeleton height
  double mse = 0.0;            // the paper's eq. 5: mean squared error over the animated
                               // parameter vectors (rad for rotations, model units for the rest)
  double height = 0.0;
};

struct BbaEncodeReport {
  codec::BbaFile file;
  size_t frames = 0;       // source frames
  size_t key_frames = 0;   // frames sent (the rest are interpolated)
  size_t bytes = 0;        // size of the .bba file
  size_t stream_bytes = 0; // access units only (what a stream carries per frame)
  double fps = 0.0;
  double duration_s = 0.0;
  double kbps = 0.0;       // file size * 8 / duration / 1000
  double stream_kbps = 0.0;
  MotionError error;
  codec::BbaEncodeStats stats;
};

// The ID set, steps and frames of a clip as the BBA encoder takes them.
Result<codec::BbaHeader> MakeBbaHeader(const SkeletalClip& clip, const BbaEncodeSettings& settings);
// Encodes, decodes the result again with the real decoder, and measures the error.
Result<BbaEncodeReport> EncodeClipToBba(const SkeletalClip& clip, const BbaEncodeSettings& settings);

// The frames to keep so that interpolating the others (as the decoder does) stays within
// `tolerance` of every world joint position. Always keeps the first and last frame; no gap
// is longer than `max_gap` frames.
std::vector<size_t> SelectKeyFrames(const scene::Skeleton& skeleton, const scene::Motion& motion, double tolerance,
                                    size_t max_gap);

// The skeleton of a .bba file's model chunk (a skeleton record, or an .sbm model's
// skeleton), and the decoded motion (every frame,
// interpolated ones included) in skeleton bone order.
struct DecodedClip {
  scene::Skeleton skeleton;
  scene::Motion motion;
};
Result<DecodedClip> DecodeBbaToClip(const codec::BbaFile& file, size_t first_unit = 0);

MotionError CompareMotions(const scene::Skeleton& skeleton, const scene::Motion& reference, const scene::Motion& decoded);

}  // namespace bonestream::tools
// BBA-API-READY: LoadSkeletalClip / EncodeClipToBba / DecodeBbaToClip are stable.
