// The CMU clip of data/ (600 frames at 120 fps) as a live source: its header, model and the
// encoder's source frames (tools/lib: the choices bba_live makes).
#pragma once

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "bba_jobs.hpp"
#include "bonestream/scene/bba_clip_codec.hpp"

namespace transport_test {

struct LiveClip {
  bonestream::codec::BbaHeader header;
  bonestream::codec::BbaModelChunk model;
  std::vector<bonestream::codec::BbaSourceFrame> frames;
};

inline std::string CmuClipPath() { return std::string(BONESTREAM_SOURCE_DIR) + "/data/cmu_01_01.bvh"; }

inline LiveClip LoadLiveClip() {
  LiveClip c;
  auto clip = bonestream::tools::LoadSkeletalClip(CmuClipPath());
  EXPECT_TRUE(clip.ok());
  if (!clip.ok()) return c;
  bonestream::tools::BbaEncodeSettings settings;
  c.header = *bonestream::tools::MakeBbaHeader(*clip, settings);
  c.model = *bonestream::tools::ModelChunkOf(*clip, settings);
  const auto mask = bonestream::scene::AnimatedMask(clip->skeleton);
  for (size_t f = 0; f < clip->motion.frames.size(); ++f)
    c.frames.push_back(bonestream::scene::BbaSourceFrameOf(mask, clip->motion.frames[f], static_cast<uint32_t>(f)));
  return c;
}

}  // namespace transport_test
