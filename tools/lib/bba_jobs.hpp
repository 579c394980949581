// The BBA jobs the tools share: load a skeletal clip (BVH, glTF, ...), encode it into a
// .bba file (steps, key frames, error measures), decode a .bba back into a skeleton and a
// motion. Each returns errors; only the tool mains print.
#pragma once

#include "tool_common.hpp"

#include <memory>
#include <string>
#include <vector>

#include "bonestream/codec/bba_container.hpp"
#include "bonestream/codec/bba_stream.hpp"
#include "bonestream/codec/status.hpp"
#include "bonestream/scene/bba_clip_codec.hpp"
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

// The scene-level BBA job (scene/bba_clip_codec.hpp) under the names the tools use.
using scene::BbaEncodeSettings;
using scene::CompareMotions;
using scene::DecodeBbaToClip;
using scene::DecodedClip;
using scene::MotionError;
using scene::SelectKeyFrames;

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
  std::vector<std::string> warnings;  // of the source (a streaming encode learns them at its end)
};

// The ID set, steps and frames of a clip as the BBA encoder takes them (scene::MakeBbaHeader
// with the clip's frame time and precision; errors name the source).
Result<codec::BbaHeader> MakeBbaHeader(const SkeletalClip& clip, const BbaEncodeSettings& settings);
// The model record of a clip's stream: its .sbm model (settings.embed_model; glTF sources)
// or its skeleton record.
Result<codec::BbaModelChunk> ModelChunkOf(const SkeletalClip& clip, const BbaEncodeSettings& settings);
// Encodes, decodes the result again with the real decoder, and measures the error.
// `progress` (optional) is told the work done out of 3 x frames: the source frames built,
// encoded (frame by frame in a live encode, at once otherwise) and decoded back to measure
// the error.
Result<BbaEncodeReport> EncodeClipToBba(const SkeletalClip& clip, const BbaEncodeSettings& settings, Progress* progress = nullptr);

}  // namespace bonestream::tools
