// The MPEG-4 FBA quantizer and its bap_pred_scale table (fact sheet §8), shared by the FBA
// and BBA codecs.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace bonestream::codec {

// bap_pred_scale[Q], Q = the 5-bit global quantizer (0..31). Scale 0 at Q = 0 means
// "lossless": values pass unchanged and ranges are not scaled.
inline constexpr std::array<int32_t, 32> kBapPredScale = {
    0,  1,  2,  3,  5,  7,  9,  11, 14, 17,  20,  23,  27,  31,  35,  39,
    43, 47, 52, 57, 62, 67, 72, 77, 82, 88, 94, 100, 106, 113, 120, 127};

inline constexpr int kMaxQuant = 31;

// quant(x, q) of fact sheet §8.3, implemented as the formula (not the prose; §21.7):
// q = 0 -> x; |x| <= floor(q/2) -> 0; else sign(x) * floor((|x| + floor(q/2)) / q).
int64_t FbaQuantize(int64_t x, int64_t q);
// dequant(L, q) = L * q, or L when q = 0.
inline int64_t FbaDequantize(int64_t level, int64_t q) { return q == 0 ? level : level * q; }

// The scale used for range arithmetic: bap_pred_scale[Q], or 1 when Q = 0.
inline int32_t RangeScaler(int quant) { return quant == 0 ? 1 : kBapPredScale[static_cast<std::size_t>(quant)]; }

}  // namespace bonestream::codec
