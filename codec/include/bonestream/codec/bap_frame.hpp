// One frame of body animation parameters (296 BAPs) and of face animation parameters
// (68 FAPs): what the .bap/.fap text files and the FBA bitstream carry.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "bonestream/codec/bap_table.hpp"

namespace bonestream::codec {

struct BapFrame {
  int number = 0;                        // frame number (0-based, increasing)
  std::array<uint8_t, kNumBaps> mask{};  // index = BAP number - 1; 1 = the frame sets it
  std::array<int32_t, kNumBaps> value{}; // 1e-5 rad (rotations), 1e-3 unit (181..183); 0 if unset

  bool has(int bap) const { return mask[static_cast<size_t>(bap - 1)] != 0; }
  int32_t at(int bap) const { return value[static_cast<size_t>(bap - 1)]; }
  void set(int bap, int32_t v) {
    mask[static_cast<size_t>(bap - 1)] = 1;
    value[static_cast<size_t>(bap - 1)] = v;
  }
  int CountSet() const {
    int n = 0;
    for (uint8_t m : mask) n += m ? 1 : 0;
    return n;
  }
  bool operator==(const BapFrame&) const = default;
};

struct BapSequence {
  double fps = 25.0;
  std::vector<BapFrame> frames;  // increasing frame numbers; gaps are missing frames
};

inline constexpr int kNumFaps = 68;

struct FapFrame {
  int number = 0;
  std::array<uint8_t, kNumFaps> mask{};   // index = FAP number - 1
  std::array<int32_t, kNumFaps> value{};  // FAPs 3..68 (1 and 2 use the fields below)
  // FAP 1 (viseme): viseme_select1, viseme_select2, viseme_blend, viseme_def.
  std::array<int32_t, 4> viseme{};
  // FAP 2 (expression): select1, intensity1, select2, intensity2, init_face, expression_def.
  std::array<int32_t, 6> expression{};
  bool operator==(const FapFrame&) const = default;
};

}  // namespace bonestream::codec
