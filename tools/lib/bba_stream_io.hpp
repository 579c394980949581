// The streaming paths of bap_encode and bba_decode: `-` for standard input / output, the
// .bba stream read through the demuxer in small chunks (never whole), and damaged input
// decoded as far as it is intact (concealing the rest, SPEC.md §6.8).
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "bba_jobs.hpp"
#include "motion_sink.hpp"
#include "bonestream/codec/bba_stream.hpp"
#include "bonestream/codec/status.hpp"

namespace bonestream::tools {

// Exit code of bba_decode when the input was damaged or cut short and the output holds
// every intact unit plus concealed frames (README: "recovered from damaged input").
inline constexpr int kExitRecovered = 4;

inline bool IsStdio(const std::string& path) { return path == "-"; }

// Whole standard input or a file ("-" = standard input).
Result<std::vector<uint8_t>> ReadInputBytes(const std::string& path);
// Standard output ("-") or an atomic file write.
Status WriteOutputBytes(const std::string& path, const std::string& bytes);
Status WriteOutputBytes(const std::string& path, const std::vector<uint8_t>& bytes);

// A motion source for bap_encode: "-" is BVH text on standard input.
Result<SkeletalClip> LoadSkeletalClipOrStdin(const std::string& path, double gltf_fps);

struct StreamDecodeOptions {
  bool strict = false;         // the first damaged unit is an error
  uint32_t from_frame = 0;     // start at the last intra unit at or before this frame
  // With a sink, every output frame goes to it as it is decoded (Begin when the model is
  // read; the caller calls End) and report.clip.motion stays empty.
  MotionSink* sink = nullptr;
  int bvh_decimals = -1;       // for the sink; -1: from the header's steps (bvh_precision.hpp)
};

struct StreamDecodeReport {
  DecodedClip clip;
  bool recovered = false;                // damage, loss or truncation was met (and survived)
  std::vector<std::string> messages;     // damage and lost frame ranges, for stderr
  uint64_t bytes = 0;                    // stream bytes read
  uint64_t concealed_frames = 0;
  codec::BbaHeader header;               // the stream's header (its steps choose the BVH precision)
  uint32_t last_frame = 0;               // the number of the last frame the stream holds
};

// Decodes a .bba stream from `in` (read in 64 KiB chunks) into a skeleton and motion.
// Version-1 files are read whole (their single UNIT chunk cannot be streamed).
Result<StreamDecodeReport> DecodeBbaStream(std::FILE* in, const std::string& name, const StreamDecodeOptions& options);
// The BBA track of an MP4 file (progressive, fragmented, or a DASH init segment followed by
// media segments), read whole and strictly, decoded from the last intra unit at or before
// `from_frame` (frames to options.sink as for DecodeBbaStream; options.strict is implied).
Result<StreamDecodeReport> DecodeMp4File(const std::string& path, const StreamDecodeOptions& options);

}  // namespace bonestream::tools
