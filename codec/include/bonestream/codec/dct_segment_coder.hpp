// The DCT segment coder of DCT coding mode (paper §3.3; conformance/SPEC-DCT.md §3): one
// 16-sample segment of one component track -> 16 DCT coefficients -> levels (DC with the
// global Q step, AC with a third of it) -> bits: the DC level as is (intra segment) or
// predicted from the previous segment's DC level (inter segment), then the index of the
// last nonzero AC coefficient (an end-of-block position, predicted from the previous
// segment's), then the AC levels in frequency order up to it. Every code is an adaptive
// Exp-Golomb-Rice code whose parameter follows the track's recent magnitudes at that
// frequency (SPEC-DCT.md §3.4), restarted at every intra segment.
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
//   Q = 0:  dc = ac = 1 (1/16 of a sample: lossless whenever every sample of the segment is
//           within +-2^16, SPEC-DCT.md §3.1).
// kInvalidArgument for Q outside 0..31.
Result<DctSteps> DctStepsForQuant(int quant);

using DctLevels = std::array<int32_t, kDctSegmentLength>;  // [0] = DC, [1..15] = AC

// The encoder's quantizer: FbaQuantize (quantizer.hpp) of each coefficient by its step,
// i.e. rounding to the nearest level, exact halves toward zero.
DctLevels QuantizeDct(const DctCoefficients& coefficients, const DctSteps& steps);
// The normative dequantizer: X[0] = L[0] * dc, X[k] = L[k] * ac. kCorrupt when a product
// exceeds kDctMaxCoefficient.
Result<DctCoefficients> DequantizeDct(const DctLevels& levels, const DctSteps& steps);

// The signed -> unsigned mapping of se(v): v > 0 -> 2v - 1, v <= 0 -> -2v.
inline uint64_t DctSignedCode(int64_t v) { return v > 0 ? static_cast<uint64_t>(2 * v - 1) : static_cast<uint64_t>(-2 * v); }
inline int64_t DctSignedValue(uint64_t u) {
  return (u & 1) ? static_cast<int64_t>((u + 1) / 2) : -static_cast<int64_t>(u / 2);
}

// The adaptive state of one component track (SPEC-DCT.md §3.4). Reset() at every intra
// segment; Update() after every segment, by encoder and decoder alike.
struct DctTrackContext {
  int32_t dc = 0;                          // DC level of the previous segment
  int last = kDctSegmentLength - 1;        // end-of-block position of the previous segment
  std::array<uint64_t, kDctSegmentLength> mean{};  // 16 x running mean of each code value

  void Reset() { *this = DctTrackContext{}; }
  // The Rice parameter of coefficient k: the smallest r (0..31) with 16 * 2^r >= mean[k].
  int RiceParameter(int k) const;
  void Update(const DctLevels& levels);
};

// The index of the last nonzero AC level (1..15), or 0 when every AC level is 0.
int DctLastNonzero(const DctLevels& levels);

// dct_segment() coded in `context` (which is not changed).
void WriteDctSegment(BitWriter* out, const DctLevels& levels, const DctTrackContext& context);
// Reads one dct_segment(). Errors (never a crash) on truncation, an end-of-block position
// outside 0..15, a zero level at the end-of-block position, or a level outside 32 bits;
// messages carry the bit offset.
Result<DctLevels> ReadDctSegment(BitReader* in, const DctTrackContext& context);
// The number of bits WriteDctSegment would write.
uint64_t DctSegmentBits(const DctLevels& levels, const DctTrackContext& context);

// The encoder of one component track.
class DctTrackEncoder {
 public:
  explicit DctTrackEncoder(DctSteps steps) : steps_(steps) {}
  // Codes one segment of `length` samples (1..16; a shorter one is padded by repeating its
  // last sample). An intra segment restarts the context (DC coded as is). Returns the
  // decoder's reconstruction of all 16 (padded) samples.
  Result<DctSamples> Encode(const int32_t* samples, int length, bool intra, BitWriter* out);

 private:
  DctSteps steps_;
  DctTrackContext context_;
};

// The decoder of one component track (the mirror of DctTrackEncoder).
class DctTrackDecoder {
 public:
  explicit DctTrackDecoder(DctSteps steps) : steps_(steps) {}
  // Decodes one segment; returns its 16 samples (the caller keeps the first `length`).
  Result<DctSamples> Decode(BitReader* in, bool intra);

 private:
  DctSteps steps_;
  DctTrackContext context_;
};

}  // namespace bonestream::codec
