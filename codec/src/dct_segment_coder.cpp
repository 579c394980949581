#include "bonestream/codec/dct_segment_coder.hpp"

#include <string>

#include "bonestream/codec/quantizer.hpp"

namespace bonestream::codec {
namespace {

uint32_t UeBits(uint32_t v) {
  // ue(v) of v takes 2 * floor(log2(v + 1)) + 1 bits.
  uint64_t x = uint64_t{v} + 1;
  int lg = 0;
  while (x > 1) {
    x >>= 1;
    ++lg;
  }
  return static_cast<uint32_t>(2 * lg + 1);
}

uint32_t SeCode(int64_t v) { return static_cast<uint32_t>(v > 0 ? 2 * v - 1 : -2 * v); }

int64_t Abs64(int64_t v) { return v < 0 ? -v : v; }

}  // namespace

Result<DctSteps> DctStepsForQuant(int quant) {
  if (quant < 0 || quant > kMaxQuant) {
    return MakeError(ErrorCode::kInvalidArgument, "DCT mode: Q = " + std::to_string(quant) + ", expected 0..31");
  }
  if (quant == 0) return DctSteps{1, 1};
  const int64_t s = kBapPredScale[static_cast<size_t>(quant)];
  return DctSteps{16 * s, (16 * s + 1) / 3};
}

DctLevels QuantizeDct(const DctCoefficients& coefficients, const DctSteps& steps) {
  DctLevels levels{};
  for (size_t k = 0; k < kDctSegmentLength; ++k) {
    levels[k] = static_cast<int32_t>(FbaQuantize(coefficients[k], k == 0 ? steps.dc : steps.ac));
  }
  return levels;
}

Result<DctCoefficients> DequantizeDct(const DctLevels& levels, const DctSteps& steps) {
  DctCoefficients out{};
  for (size_t k = 0; k < kDctSegmentLength; ++k) {
    const int64_t step = k == 0 ? steps.dc : steps.ac;
    // |level| < 2^31 and step <= 16 * 127, so the product fits in 64 bits.
    const int64_t c = int64_t{levels[k]} * step;
    if (Abs64(c) > kDctMaxCoefficient) {
      return MakeError(ErrorCode::kCorrupt, "DCT coefficient " + std::to_string(k) + ": level " +
                                                std::to_string(levels[k]) + " * step " + std::to_string(step) +
                                                " exceeds 2^31 (1/16 units)");
    }
    out[k] = c;
  }
  return out;
}

void WriteDctSegment(BitWriter* out, const DctLevels& levels, int32_t dc_prediction) {
  out->WriteUe(SeCode(int64_t{levels[0]} - dc_prediction));
  int last = 0;  // index of the last nonzero AC coefficient (0: none)
  for (int k = 1; k < kDctSegmentLength; ++k) {
    if (levels[static_cast<size_t>(k)] != 0) last = k;
  }
  int run = 0;
  for (int k = 1; k <= last; ++k) {
    const int32_t l = levels[static_cast<size_t>(k)];
    if (l == 0) {
      ++run;
      continue;
    }
    out->WriteUe(static_cast<uint32_t>(run + 1));
    out->WriteUe(static_cast<uint32_t>(Abs64(l) - 1));
    out->WriteBit(l < 0);
    run = 0;
  }
  if (last != kDctSegmentLength - 1) out->WriteUe(0);  // end of block
}

uint64_t DctSegmentBits(const DctLevels& levels, int32_t dc_prediction) {
  uint64_t bits = UeBits(SeCode(int64_t{levels[0]} - dc_prediction));
  int last = 0;
  for (int k = 1; k < kDctSegmentLength; ++k) {
    if (levels[static_cast<size_t>(k)] != 0) last = k;
  }
  int run = 0;
  for (int k = 1; k <= last; ++k) {
    const int32_t l = levels[static_cast<size_t>(k)];
    if (l == 0) {
      ++run;
      continue;
    }
    bits += UeBits(static_cast<uint32_t>(run + 1)) + UeBits(static_cast<uint32_t>(Abs64(l) - 1)) + 1;
    run = 0;
  }
  if (last != kDctSegmentLength - 1) bits += 1;
  return bits;
}

Result<DctLevels> ReadDctSegment(BitReader* in, int32_t dc_prediction) {
  DctLevels levels{};
  const std::string at = in->Where();
  auto dc_code = in->ReadUe();
  if (!dc_code.ok()) return dc_code.error();
  const int64_t k = *dc_code;
  const int64_t diff = (k & 1) ? (k + 1) / 2 : -(k / 2);
  const int64_t dc = diff + dc_prediction;
  if (dc > INT32_MAX || dc < -int64_t{INT32_MAX}) {
    return MakeError(ErrorCode::kCorrupt, at + "DCT segment: DC level " + std::to_string(dc) + " outside 32 bits");
  }
  levels[0] = static_cast<int32_t>(dc);
  int pos = 1;
  while (pos < kDctSegmentLength) {
    const std::string event_at = in->Where();
    auto run_code = in->ReadUe();
    if (!run_code.ok()) return run_code.error();
    if (*run_code == 0) break;  // end of block
    const uint32_t run = *run_code - 1;
    if (run > static_cast<uint32_t>(kDctSegmentLength - 1 - pos)) {
      return MakeError(ErrorCode::kCorrupt, event_at + "DCT segment: a run of " + std::to_string(run) +
                                                " zeros from AC coefficient " + std::to_string(pos) +
                                                " passes coefficient 15");
    }
    pos += static_cast<int>(run);
    auto mag = in->ReadUe();
    if (!mag.ok()) return mag.error();
    if (*mag >= static_cast<uint32_t>(INT32_MAX)) {
      return MakeError(ErrorCode::kCorrupt, event_at + "DCT segment: AC level outside 32 bits");
    }
    auto sign = in->ReadBit();
    if (!sign.ok()) return sign.error();
    const int32_t level = static_cast<int32_t>(*mag) + 1;
    levels[static_cast<size_t>(pos)] = *sign ? -level : level;
    ++pos;
  }
  return levels;
}

Result<DctSamples> DctTrackEncoder::Encode(const int32_t* samples, int length, bool intra, BitWriter* out) {
  if (length < 1 || length > kDctSegmentLength) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "DCT segment length " + std::to_string(length) + ", expected 1..16");
  }
  BS_ASSIGN_OR_RETURN(const DctCoefficients coefficients, ForwardDct(PadDctSegment(samples, length)));
  const DctLevels levels = QuantizeDct(coefficients, steps_);
  const int32_t prediction = intra ? 0 : prev_dc_;
  WriteDctSegment(out, levels, prediction);
  prev_dc_ = levels[0];
  BS_ASSIGN_OR_RETURN(const DctCoefficients dequantized, DequantizeDct(levels, steps_));
  return InverseDct(dequantized);
}

Result<DctSamples> DctTrackDecoder::Decode(BitReader* in, bool intra) {
  const std::string at = in->Where();
  BS_ASSIGN_OR_RETURN(const DctLevels levels, ReadDctSegment(in, intra ? 0 : prev_dc_));
  auto coefficients = DequantizeDct(levels, steps_);
  if (!coefficients.ok()) return MakeError(coefficients.error().code, at + coefficients.error().message);
  prev_dc_ = levels[0];
  return InverseDct(*coefficients);
}

}  // namespace bonestream::codec
