// The 68 MPEG-4 Face Animation Parameters (FAPs) as the FBA bitstream codes them: the 10 FAP
// groups, the FAP_QP steps, the decoder's default min/max ranges and the ranges of the
// viseme (FAP 1) and expression (FAP 2) fields. Facts: ../shared/reference/
// fba-bitstream-facts.md §5.3 and §16.3; the syntax is in conformance/SPEC-FBA.md §9.
#pragma once

#include <array>
#include <cstdint>

#include "bonestream/codec/bap_frame.hpp"

namespace bonestream::codec {

inline constexpr int kNumFapGroups = 10;

// First FAP array index (0-based, FAP number - 1) of each group, plus the end (68).
inline constexpr std::array<int, kNumFapGroups + 1> kFapGroupStart = {0, 2, 18, 30, 38, 42, 47, 50, 60, 64, 68};

// FAP_QP by FAP array index (entries 0 and 1 unused). The intra and P tables are identical.
inline constexpr std::array<int32_t, kNumFaps> kFapQp = {
    1, 1, 4, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 1, 1, 1, 1,          //
    1, 1, 1, 1, 1, 128, 128, 128, 128, 1, 1, 1, 1, 2, 2, 2, 2,  //
    2, 2, 1, 1, 2, 2, 2, 2, 1, 1, 1, 1, 512, 170, 170, 170, 2,  //
    2, 2, 2, 2, 2, 2, 2, 2, 2, 1, 1, 1, 1, 1, 1, 1, 1};

// The quantization step of low-level FAP index i (2..67) at fap_quant q: FAP_QP[i] * q
// (0 at q = 0: lossless).
inline int64_t FapStep(int index, int quant) { return int64_t{kFapQp[static_cast<size_t>(index)]} * quant; }

// The seven viseme/expression fields coded by arithmetic symbols, in coding order:
// viseme_select1, viseme_select2, viseme_blend, expression_select1, intensity1,
// expression_select2, intensity2. Intra range 0..kFapHighMax[j]; P differences ±the same.
inline constexpr int kNumFapHighFields = 7;
inline constexpr std::array<int, kNumFapHighFields> kFapHighMax = {14, 14, 63, 6, 63, 6, 63};
// Blend and intensities (fields 2, 4, 6) are quantized by fap_quant: their range in levels
// is (63 + q/2) / q (q >= 1; 63 at q = 0), as the reference decoder computes it.
inline bool FapHighQuantized(int field) { return field == 2 || field == 4 || field == 6; }
inline int FapHighStep(int quant) { return quant < 1 ? 1 : quant; }
inline int FapHighLevels(int field, int quant) {
  if (!FapHighQuantized(field)) return kFapHighMax[static_cast<size_t>(field)];
  return quant < 1 ? 63 : (63 + quant / 2) / quant;
}

// The decoder's default ranges (used at the first intra frame when a stream sends no min/max
// arrays), in raw units by FAP array index: intra ±first, P ±second (0 for indices 0, 1).
struct FapDefaultRange {
  int32_t intra;
  int32_t p;
};
const std::array<FapDefaultRange, kNumFaps>& FapDefaultRanges();

}  // namespace bonestream::codec
