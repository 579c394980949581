#include "bonestream/codec/dct_segment_coder.hpp"

#include <string>

#include "bonestream/codec/quantizer.hpp"

namespace bonestream::codec {
namespace {

constexpr uint64_t kMaxCode = 0xfffffffeull;  // the largest code value: |value| <= 2^31 - 1

int64_t Abs64(int64_t v) { return v < 0 ? -v : v; }

uint64_t UeBits(uint64_t v) {
  // ue(v) of v takes 2 * floor(log2(v + 1)) + 1 bits.
  uint64_t x = v + 1;
  uint64_t lg = 0;
  while (x > 1) {
    x >>= 1;
    ++lg;
  }
  return 2 * lg + 1;
}

// ueg(r): ue(u >> r), then the r low bits of u.
void WriteUeg(BitWriter* out, uint64_t u, int r) {
  out->WriteUe(static_cast<uint32_t>(u >> r));
  if (r > 0) out->WriteBits(static_cast<uint32_t>(u & ((uint64_t{1} << r) - 1)), r);
}
uint64_t UegBits(uint64_t u, int r) { return UeBits(u >> r) + static_cast<uint64_t>(r); }

std::string BitWhere(uint64_t pos) { return "bit " + std::to_string(pos) + ": "; }

Result<uint64_t> ReadUeg(BitReader* in, int r, const char* what) {
  const uint64_t at = in->position();
  auto high = in->ReadUe();
  if (!high.ok()) return high.error();
  uint64_t low = 0;
  if (r > 0) {
    auto bits = in->ReadBits(r);
    if (!bits.ok()) return bits.error();
    low = *bits;
  }
  const uint64_t u = (uint64_t{*high} << r) | low;
  if (u > kMaxCode) {
    return MakeError(ErrorCode::kCorrupt, BitWhere(at) + "DCT segment: " + std::string(what) + " code " + std::to_string(u) +
                                              " exceeds 2^32 - 2 (a value outside 32 bits)");
  }
  return u;
}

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

int DctTrackContext::RiceParameter(int k) const {
  const uint64_t m = mean[static_cast<size_t>(k)];
  int r = 0;
  while (r < 31 && (uint64_t{16} << r) < m) ++r;
  return r;
}

void DctTrackContext::Update(const DctLevels& levels) {
  for (size_t k = 0; k < kDctSegmentLength; ++k) {
    const uint64_t u = DctSignedCode(k == 0 ? int64_t{levels[0]} - dc : int64_t{levels[k]});
    mean[k] = (3 * mean[k] + 16 * u) >> 2;
  }
  dc = levels[0];
  last = DctLastNonzero(levels);
}

int DctLastNonzero(const DctLevels& levels) {
  for (int k = kDctSegmentLength - 1; k >= 1; --k) {
    if (levels[static_cast<size_t>(k)] != 0) return k;
  }
  return 0;
}

void WriteDctSegment(BitWriter* out, const DctLevels& levels, const DctTrackContext& context) {
  WriteUeg(out, DctSignedCode(int64_t{levels[0]} - context.dc), context.RiceParameter(0));
  const int last = DctLastNonzero(levels);
  out->WriteUe(static_cast<uint32_t>(DctSignedCode(last - context.last)));
  for (int k = 1; k <= last; ++k) {
    WriteUeg(out, DctSignedCode(levels[static_cast<size_t>(k)]), context.RiceParameter(k));
  }
}

uint64_t DctSegmentBits(const DctLevels& levels, const DctTrackContext& context) {
  uint64_t bits = UegBits(DctSignedCode(int64_t{levels[0]} - context.dc), context.RiceParameter(0));
  const int last = DctLastNonzero(levels);
  bits += UeBits(DctSignedCode(last - context.last));
  for (int k = 1; k <= last; ++k) bits += UegBits(DctSignedCode(levels[static_cast<size_t>(k)]), context.RiceParameter(k));
  return bits;
}

Result<DctLevels> ReadDctSegment(BitReader* in, const DctTrackContext& context) {
  DctLevels levels{};
  const uint64_t at = in->position();
  BS_ASSIGN_OR_RETURN(const uint64_t dc_code, ReadUeg(in, context.RiceParameter(0), "DC"));
  const int64_t dc = DctSignedValue(dc_code) + context.dc;
  if (dc > INT32_MAX || dc < -int64_t{INT32_MAX}) {
    return MakeError(ErrorCode::kCorrupt, BitWhere(at) + "DCT segment: DC level " + std::to_string(dc) + " outside 32 bits");
  }
  levels[0] = static_cast<int32_t>(dc);
  const uint64_t last_at = in->position();
  auto last_code = in->ReadUe();
  if (!last_code.ok()) return last_code.error();
  const int64_t last = DctSignedValue(*last_code) + context.last;
  if (last < 0 || last > kDctSegmentLength - 1) {
    return MakeError(ErrorCode::kCorrupt, BitWhere(last_at) + "DCT segment: end-of-block position " + std::to_string(last) +
                                              ", expected 0..15");
  }
  for (int k = 1; k <= last; ++k) {
    const uint64_t ac_at = in->position();
    BS_ASSIGN_OR_RETURN(const uint64_t code, ReadUeg(in, context.RiceParameter(k), "AC"));
    if (k == last && code == 0) {
      return MakeError(ErrorCode::kCorrupt, BitWhere(ac_at) + "DCT segment: AC level " + std::to_string(k) +
                                                " at the end-of-block position must not be 0");
    }
    levels[static_cast<size_t>(k)] = static_cast<int32_t>(DctSignedValue(code));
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
  if (intra) context_.Reset();
  WriteDctSegment(out, levels, context_);
  context_.Update(levels);
  BS_ASSIGN_OR_RETURN(const DctCoefficients dequantized, DequantizeDct(levels, steps_));
  return InverseDct(dequantized);
}

Result<DctSamples> DctTrackDecoder::Decode(BitReader* in, bool intra) {
  const uint64_t at = in->position();
  if (intra) context_.Reset();
  BS_ASSIGN_OR_RETURN(const DctLevels levels, ReadDctSegment(in, context_));
  auto coefficients = DequantizeDct(levels, steps_);
  if (!coefficients.ok()) return MakeError(coefficients.error().code, BitWhere(at) + coefficients.error().message);
  context_.Update(levels);
  return InverseDct(*coefficients);
}

}  // namespace bonestream::codec
