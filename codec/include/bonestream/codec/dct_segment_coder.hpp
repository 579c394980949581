// The DCT segment coder of DCT coding mode (paper §3.3; conformance/SPEC-DCT.md §3): one
// 16-sample segment of one component track -> 16 DCT coefficients -> levels (DC with the
// global Q step, AC with a third of it) -> bits (DC intra or predicted from the previous
// segment's DC level; AC in frequency order as run-length events of Exp-Golomb codes with
// an end-of-block code).
#pragma once

#include <array>
#include <cstdint>

#include "bonestream/codec/bit_reader.hpp"
#include "bonestream/codec/bit_writer.hpp"
#include "bonestream/codec/dct.hpp"
#include "bonestream/codec/status.hpp"

namespace bonestream::codec {

// Quantizer steps in 1/16 of a sample (the coefficient unit of dct.hpp). Both >= 1.
struct DctSteps {
  int64_t dc = 16;
  int64_t ac = 5;
  bool operator==(const DctSteps&) const = default;
};

// The steps for the global quantizer Q (0..31), S = bap_pred_scale[Q]:
//   Q >= 1: dc = 16 * S, ac = (16 * S + 1) / 3 (integer division: S/3 to the nearest 1/16);
//   Q = 0:  dc = ac = 1 (1/16 of a sample: near-lossless; exact when every sample of the
//           segment is within +-2^16, see SPEC-DCT.md §3.1).
// kInvalidArgument for Q outside 0..31.
Result<DctSteps> DctStepsForQuant(int quant);

using DctLevels = std::array<int32_t, kDctSegmentLength>;  // [0] = DC, [1..15] = AC

// The encoder's quantizer: FbaQuantize (quantizer.hpp) of each coefficient by its step,
// i.e. rounding to the nearest level, exact halves toward zero.
DctLevels QuantizeDct(const DctCoefficients& coefficients, const DctSteps& steps);
// The normative dequantizer: X[0] = L[0] * dc, X[k] = L[k] * ac. kCorrupt when a product
// exceeds kDctMaxCoefficient.
Result<DctCoefficients> DequantizeDct(const DctLevels& levels, const DctSteps& steps);

// dct_segment(): se(v) DC level minus `dc_prediction` (0 for an intra segment), then the AC
// events. `dc_prediction` is the previous segment's DC level for inter segments.
void WriteDctSegment(BitWriter* out, const DctLevels& levels, int32_t dc_prediction);
// Reads one dct_segment(). Errors (never a crash) on truncation, a run past coefficient 15,
// or a level outside 32 bits; messages carry the bit offset.
Result<DctLevels> ReadDctSegment(BitReader* in, int32_t dc_prediction);
// The number of bits WriteDctSegment would write.
uint64_t DctSegmentBits(const DctLevels& levels, int32_t dc_prediction);

// The encoder of one component track: keeps the DC level of the previous segment.
class DctTrackEncoder {
 public:
  explicit DctTrackEncoder(DctSteps steps) : steps_(steps) {}
  // Codes one segment of `length` samples (1..16; a shorter one is padded by repeating its
  // last sample). An intra segment codes its DC as is and restarts the DC prediction.
  // Returns the decoder's reconstruction of all 16 (padded) samples.
  Result<DctSamples> Encode(const int32_t* samples, int length, bool intra, BitWriter* out);
  void Reset() { prev_dc_ = 0; }

 private:
  DctSteps steps_;
  int32_t prev_dc_ = 0;
};

// The decoder of one component track (the mirror of DctTrackEncoder).
class DctTrackDecoder {
 public:
  explicit DctTrackDecoder(DctSteps steps) : steps_(steps) {}
  // Decodes one segment; returns its 16 samples (the caller keeps the first `length`).
  Result<DctSamples> Decode(BitReader* in, bool intra);
  void Reset() { prev_dc_ = 0; }

 private:
  DctSteps steps_;
  int32_t prev_dc_ = 0;
};

}  // namespace bonestream::codec
