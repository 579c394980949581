// The 16-point DCT-II of DCT coding mode and its inverse, in exact integer arithmetic so
// that every decoder reproduces the same samples bit for bit (conformance/SPEC-DCT.md §2).
//
// Samples are integers (a component's levels on its fine quantization grid). Coefficients
// are integers in units of 1/16 of a sample (kDctFractionBits = 4). The basis is the
// orthonormal DCT-II matrix scaled by 2^24 and rounded half away from zero:
//   kDctBasis[k][n] = round(2^24 * c_k * cos(pi * (2n + 1) * k / 32)),
//   c_0 = sqrt(1/16), c_k = sqrt(2/16) for k >= 1,
// written out below as literals so that no platform's cos() is involved.
//   forward  X[k] = (sum_n B[k][n] * x[n] + 2^19) >> 20           (1/16 sample units)
//   inverse  x[n] = (sum_k B[k][n] * X[k] + 2^27) >> 28
// with 64-bit sums and arithmetic (floor) shifts. The forward transform is the encoder's;
// only the inverse is normative.
#pragma once

#include <array>
#include <cstdint>

#include "bonestream/codec/status.hpp"

namespace bonestream::codec {

inline constexpr int kDctSegmentLength = 16;
inline constexpr int kDctBasisBits = 24;
inline constexpr int kDctFractionBits = 4;  // coefficients in 1/16 of a sample
// |x| <= kDctMaxSample for every sample the forward transform accepts (so that every DC
// level and every DC difference fits in 32 bits).
inline constexpr int32_t kDctMaxSample = int32_t{1} << 23;
// |X| <= kDctMaxCoefficient for every coefficient the inverse transform accepts (keeps the
// 64-bit sums exact and the output within 32 bits). A legal stream never exceeds it.
inline constexpr int64_t kDctMaxCoefficient = int64_t{1} << 31;

using DctSamples = std::array<int32_t, kDctSegmentLength>;
using DctCoefficients = std::array<int64_t, kDctSegmentLength>;

// kDctBasis[k][n]: row k = frequency, column n = sample.
inline constexpr std::array<std::array<int32_t, kDctSegmentLength>, kDctSegmentLength> kDctBasis = {{
    {4194304, 4194304, 4194304, 4194304, 4194304, 4194304, 4194304, 4194304, 4194304, 4194304, 4194304, 4194304, 4194304, 4194304, 4194304, 4194304},
    {5903079, 5676227, 5231241, 4585221, 3762994, 2796156, 1721865, 581403, -581403, -1721865, -2796156, -3762994, -4585221, -5231241, -5676227, -5903079},
    {5817667, 4931980, 3295444, 1157206, -1157206, -3295444, -4931980, -5817667, -5817667, -4931980, -3295444, -1157206, 1157206, 3295444, 4931980, 5817667},
    {5676227, 3762994, 581403, -2796156, -5231241, -5903079, -4585221, -1721865, 1721865, 4585221, 5903079, 5231241, 2796156, -581403, -3762994, -5676227},
    {5480122, 2269941, -2269941, -5480122, -5480122, -2269941, 2269941, 5480122, 5480122, 2269941, -2269941, -5480122, -5480122, -2269941, 2269941, 5480122},
    {5231241, 581403, -4585221, -5676227, -1721865, 3762994, 5903079, 2796156, -2796156, -5903079, -3762994, 1721865, 5676227, 4585221, -581403, -5231241},
    {4931980, -1157206, -5817667, -3295444, 3295444, 5817667, 1157206, -4931980, -4931980, 1157206, 5817667, 3295444, -3295444, -5817667, -1157206, 4931980},
    {4585221, -2796156, -5676227, 581403, 5903079, 1721865, -5231241, -3762994, 3762994, 5231241, -1721865, -5903079, -581403, 5676227, 2796156, -4585221},
    {4194304, -4194304, -4194304, 4194304, 4194304, -4194304, -4194304, 4194304, 4194304, -4194304, -4194304, 4194304, 4194304, -4194304, -4194304, 4194304},
    {3762994, -5231241, -1721865, 5903079, -581403, -5676227, 2796156, 4585221, -4585221, -2796156, 5676227, 581403, -5903079, 1721865, 5231241, -3762994},
    {3295444, -5817667, 1157206, 4931980, -4931980, -1157206, 5817667, -3295444, -3295444, 5817667, -1157206, -4931980, 4931980, 1157206, -5817667, 3295444},
    {2796156, -5903079, 3762994, 1721865, -5676227, 4585221, 581403, -5231241, 5231241, -581403, -4585221, 5676227, -1721865, -3762994, 5903079, -2796156},
    {2269941, -5480122, 5480122, -2269941, -2269941, 5480122, -5480122, 2269941, 2269941, -5480122, 5480122, -2269941, -2269941, 5480122, -5480122, 2269941},
    {1721865, -4585221, 5903079, -5231241, 2796156, 581403, -3762994, 5676227, -5676227, 3762994, -581403, -2796156, 5231241, -5903079, 4585221, -1721865},
    {1157206, -3295444, 4931980, -5817667, 5817667, -4931980, 3295444, -1157206, -1157206, 3295444, -4931980, 5817667, -5817667, 4931980, -3295444, 1157206},
    {581403, -1721865, 2796156, -3762994, 4585221, -5231241, 5676227, -5903079, 5903079, -5676227, 5231241, -4585221, 3762994, -2796156, 1721865, -581403},
}};

// (a + 2^(s-1)) >> s with a floor shift: rounds to nearest, halves toward +infinity.
constexpr int64_t DctRoundShift(int64_t a, int s) { return (a + (int64_t{1} << (s - 1))) >> s; }

// The encoder's forward transform. kOutOfRange if a sample exceeds kDctMaxSample.
Result<DctCoefficients> ForwardDct(const DctSamples& x);
// The normative inverse transform. kCorrupt if a coefficient exceeds kDctMaxCoefficient.
Result<DctSamples> InverseDct(const DctCoefficients& coefficients);

// The samples of a partial segment (1 <= length <= 16) padded to 16 by repeating the last
// one (SPEC-DCT.md §2.3): a constant tail adds no new frequencies, so the padded samples cost
// little, and the decoder simply drops them.
DctSamples PadDctSegment(const int32_t* samples, int length);

}  // namespace bonestream::codec
