// Whole-file BVH reading and writing (bvh.hpp), on the frame-by-frame reader and writer
// (bvh_reader.hpp, bvh_writer.hpp). Decisions are written down in scene/README.md, section
// "Rotation orders, skeletons and BVH".
#include "bonestream/scene/bvh.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "bonestream/scene/bvh_reader.hpp"
#include "bonestream/scene/bvh_writer.hpp"

namespace bonestream::scene {
namespace {

Result<BvhData> ReadAll(BvhReader reader) {
  BvhData data;
  data.motion.frame_time = reader.frame_time();
  data.motion.frames.reserve(reader.declared_frames() < (1u << 20) ? reader.declared_frames() : 0);
  Pose pose;
  for (;;) {
    BS_ASSIGN_OR_RETURN(const bool more, reader.Next(&pose));
    if (!more) break;
    data.motion.frames.push_back(pose);
  }
  data.skeleton = reader.skeleton();
  data.warnings = reader.warnings();
  data.decimals = reader.decimals();
  return data;
}

}  // namespace

Result<BvhData> ParseBvh(std::string_view text, const std::string& name) {
  BS_ASSIGN_OR_RETURN(BvhReader reader, BvhReader::Open(text, name));
  return ReadAll(std::move(reader));
}

Result<BvhData> ReadBvh(const std::string& path) {
  std::FILE* in = std::fopen(path.c_str(), "rb");
  if (!in) return MakeError(ErrorCode::kIo, path + ": cannot open: " + std::strerror(errno));
  auto reader = BvhReader::Open(in, path);
  Result<BvhData> data = reader.ok() ? ReadAll(std::move(*reader)) : Result<BvhData>(reader.error());
  std::fclose(in);
  return data;
}

std::string FormatBvh(const Skeleton& skeleton, const Motion& motion, int decimals) {
  const BvhWriter writer(skeleton, decimals);
  std::string out = writer.Header(motion.frames.size(), motion.frame_time);
  for (const Pose& pose : motion.frames) writer.AppendFrame(pose, &out);
  return out;
}

}  // namespace bonestream::scene
