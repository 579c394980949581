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

}  // namespace test_data
