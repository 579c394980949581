// The project's copy of the CMU 01_01 clip (data/cmu_01_01.bvh), loaded once per test program.
#pragma once

#include <gtest/gtest.h>

#include "bba_jobs.hpp"

namespace test_data {

inline const bonestream::tools::SkeletalClip& CmuClip() {
  static const bonestream::tools::SkeletalClip clip = [] {
    auto c = bonestream::tools::LoadSkeletalClip(BONESTREAM_SOURCE_DIR "/data/cmu_01_01.bvh");
    EXPECT_TRUE(c.ok()) << c.error().ToString();
    return c.ok() ? *c : bonestream::tools::SkeletalClip{};
  }();
  return clip;
}

// Its first 200 frames (5 intra periods of 40 frames in EncodeCmuPeriods).
inline const bonestream::tools::SkeletalClip& CmuClip200() {
  static const bonestream::tools::SkeletalClip clip = [] {
    bonestream::tools::SkeletalClip cut = CmuClip();
    if (cut.motion.frames.size() > 200) cut.motion.frames.resize(200);
    return cut;
  }();
  return clip;
}

// CmuClip200 encoded with intra units every 40 frames (DCT at Q 8).
inline bonestream::codec::BbaFile EncodeCmuPeriods(bonestream::codec::BbaCodingMode mode, double keyframe_tolerance = 0.0) {
  bonestream::tools::BbaEncodeSettings s;
  s.mode = mode;
  s.intra_period = 40;
  s.keyframe_tolerance = keyframe_tolerance;
  if (mode == bonestream::codec::BbaCodingMode::kDct) s.quant = 8;
  auto r = bonestream::tools::EncodeClipToBba(CmuClip200(), s);
  EXPECT_TRUE(r.ok()) << r.error().ToString();
  return r.ok() ? r->file : bonestream::codec::BbaFile{};
}

}  // namespace test_data
