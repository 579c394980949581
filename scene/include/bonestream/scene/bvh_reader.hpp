// A BVH file read frame by frame: Open reads the HIERARCHY and the MOTION header ("Frames:",
// "Frame Time:"), then Next() parses one data row at a time, pulling text from the source in
// 64 KiB chunks, so a long clip is never held whole (bap_encode's streaming path). Same
// syntax, same decisions and the same line-numbered errors and warnings as ParseBvh (bvh.hpp),
// which is built on it.
#pragma once

#include <cstdio>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "bonestream/codec/status.hpp"
#include "bonestream/scene/skeleton.hpp"

namespace bonestream::scene {

class BvhReader {
 public:
  // `in` is read from its current position and not closed (the caller owns it). `name` is
  // used in messages ("name:LINE: ...").
  static Result<BvhReader> Open(std::FILE* in, const std::string& name);
  // Over text in memory (not copied: `text` must outlive the reader).
  static Result<BvhReader> Open(std::string_view text, const std::string& name);

  BvhReader(BvhReader&&) noexcept;
  BvhReader& operator=(BvhReader&&) noexcept;
  ~BvhReader();

  const Skeleton& skeleton() const;
  double frame_time() const;
  size_t declared_frames() const;  // "Frames: N"

  // The next frame (one pose per bone, values in radians / model units) into *pose, reusing
  // its storage: true when a frame was read, false after the last declared frame (then
  // warnings() and decimals() are final). An error names the line.
  Result<bool> Next(Pose* pose);
  size_t frames_read() const;

  // The most decimals any motion value was written with (final after the last frame).
  int decimals() const;
  const std::vector<std::string>& warnings() const;

 private:
  class Parser;
  explicit BvhReader(std::unique_ptr<Parser> parser);
  std::unique_ptr<Parser> parser_;
};

}  // namespace bonestream::scene
