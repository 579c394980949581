// The FAP part of an FBA plane, decoding side (SPEC-FBA §9): the mirror of
// fba_fap_encoder.cpp, run by FbaStreamDecoder::DecodeStep before the BAP part.
#include <string>

#include "bonestream/codec/arith_coder.hpp"
#include "bonestream/codec/fap_table.hpp"
#include "bonestream/codec/fba_stream_decoder.hpp"
#include "bonestream/codec/quantizer.hpp"
#include "fba_syntax.hpp"

namespace bonestream::codec {

using fba::RangeLevels;

Status FbaStreamDecoder::DecodeFapPart(BitReader& r, State& s, bool intra) {
  auto where = [&](const std::string& what) { return r.Where() + "frame " + std::to_string(s.planes) + ": " + what; };
  auto bits = [&](int n) -> Result<uint32_t> {
    auto v = r.ReadBits(n);
    if (!v.ok()) return MakeError(v.error().code, v.error().message + " (frame " + std::to_string(s.planes) + ")");
    return *v;
  };
  auto marker = [&](const std::string& what) -> Status {
    const std::string at = where("");
    BS_ASSIGN_OR_RETURN(uint32_t bit, bits(1));
    if (!bit) return MakeError(ErrorCode::kCorrupt, at + "marker bit " + what + " is 0, expected 1");
    return Status::Ok();
  };
  if (!intra && !s.have_fap_intra) return MakeError(ErrorCode::kCorrupt, where("a predictive FAP part before the first FAP intra frame"));
  ArithDecoder dec(&r);
  if (intra) {
    BS_ASSIGN_OR_RETURN(uint32_t q, bits(5));
    s.fap_quant = static_cast<int>(q);
    for (int g = 0; g < kNumFapGroups; ++g) {
      BS_RETURN_IF_ERROR(marker("before the mask type of FAP group " + std::to_string(g + 1)));
      BS_ASSIGN_OR_RETURN(uint32_t type, bits(2));
      for (int k = kFapGroupStart[static_cast<size_t>(g)]; k < kFapGroupStart[static_cast<size_t>(g + 1)]; ++k) {
        uint32_t bit = type == 3 ? 1 : 0;
        if (type == 1 || type == 2) {
          BS_ASSIGN_OR_RETURN(bit, bits(1));
        }
        s.fap_mask[static_cast<size_t>(k)] = static_cast<uint8_t>(bit);
      }
    }
    BS_RETURN_IF_ERROR(bits(1).status());  // suggested_gender
    {
      const std::string at = where("");
      BS_ASSIGN_OR_RETURN(uint32_t coding_type, bits(1));
      if (coding_type) return MakeError(ErrorCode::kUnsupported, at + "FAP coding_type 1 (DCT) is not supported; FAP data must be predictive");
    }
    BS_ASSIGN_OR_RETURN(uint32_t flags, bits(4));
    const int scaler = s.fap_quant < 1 ? 1 : s.fap_quant;
    std::array<int64_t, kNumFaps>* arrays[4] = {&s.fimax, &s.fimin, &s.fpmax, &s.fpmin};
    if (!s.fap_ranges_held) {  // the decoder's default ranges (fact sheet §16.3)
      const auto& def = FapDefaultRanges();
      for (int k = 2; k < kNumFaps; ++k) {
        const size_t u = static_cast<size_t>(k);
        const int fi = (def[u].intra + kFbaRangeDelta - 1) / kFbaRangeDelta, fp = (def[u].p + kFbaRangeDelta - 1) / kFbaRangeDelta;
        s.fimax[u] = RangeLevels(fi, scaler);
        s.fimin[u] = -RangeLevels(fi, scaler);
        s.fpmax[u] = RangeLevels(fp, scaler);
        s.fpmin[u] = -RangeLevels(fp, scaler);
      }
      s.fap_ranges_held = true;
    }
    for (int a = 0; a < 4; ++a) {
      if (!(flags & (8u >> a))) continue;
      for (int g = 1; g < kNumFapGroups; ++g) {
        const int first = kFapGroupStart[static_cast<size_t>(g)];
        for (int k = first; k < kFapGroupStart[static_cast<size_t>(g + 1)]; ++k) {
          if ((k - first) % 4 == 0) BS_RETURN_IF_ERROR(marker("in a FAP min/max array (before FAP " + std::to_string(k + 1) + ")"));
          const size_t u = static_cast<size_t>(k);
          if (!s.fap_mask[u]) continue;
          BS_ASSIGN_OR_RETURN(uint32_t v, bits(5));
          const int64_t levels = RangeLevels(static_cast<int>(v), scaler);
          (*arrays[a])[u] = (a % 2 == 0) ? levels : -levels;
        }
      }
    }
    for (int k = 2; k < kNumFaps; ++k) {
      const size_t u = static_cast<size_t>(k);
      if (s.fap_mask[u]) fap_models_.Touch(u, journal_).Reset(static_cast<int>(s.fpmax[u] - s.fpmin[u] + 1));
    }
    for (int t = 0; t < kNumFapHighFields; ++t) {
      if (s.fap_mask[t < 3 ? 0 : 1]) {
        fap_models_.Touch(static_cast<size_t>(kNumFaps + t), journal_).Reset(2 * FapHighLevels(t, s.fap_quant) + 1);
      }
    }
  }
  const int64_t hstep = FapHighStep(s.fap_quant);
  // The viseme (fields 0..2) and expression (3..6) segments, each followed by its flag bits.
  auto high_segment = [&](int first, int last) -> Status {
    BS_RETURN_IF_ERROR(dec.StartSegment());
    for (int t = first; t <= last; ++t) {
      const size_t u = static_cast<size_t>(t);
      const int levels = FapHighLevels(t, s.fap_quant);
      const int64_t unit = FapHighQuantized(t) ? hstep : 1;
      if (intra) {
        BS_ASSIGN_OR_RETURN(uint32_t sym, dec.DecodeUniform(static_cast<uint32_t>(levels + 1)));
        s.hprev[u] = int64_t{sym} * unit;
      } else {
        FrequencyModel& model = fap_models_.Touch(static_cast<size_t>(kNumFaps + t), journal_);
        BS_ASSIGN_OR_RETURN(int sym, dec.DecodeSymbol(model));
        model.Update(sym);
        s.hprev[u] += (int64_t{sym} - levels) * unit;
      }
    }
    return dec.EndSegment();
  };
  if (s.fap_mask[0]) {
    BS_RETURN_IF_ERROR(high_segment(0, 2));
    BS_ASSIGN_OR_RETURN(uint32_t def, bits(1));
    s.fap_flags[0] = static_cast<int32_t>(def);
  }
  if (s.fap_mask[1]) {
    BS_RETURN_IF_ERROR(high_segment(3, 6));
    BS_ASSIGN_OR_RETURN(uint32_t init, bits(1));
    BS_ASSIGN_OR_RETURN(uint32_t def, bits(1));
    s.fap_flags[1] = static_cast<int32_t>(init);
    s.fap_flags[2] = static_cast<int32_t>(def);
  }
  // The low-level FAP segment (always present, empty = 2 bits).
  BS_RETURN_IF_ERROR(dec.StartSegment());
  for (int k = 2; k < kNumFaps; ++k) {
    const size_t u = static_cast<size_t>(k);
    if (!s.fap_mask[u]) continue;
    const int64_t step = FapStep(k, s.fap_quant);
    if (intra) {
      BS_ASSIGN_OR_RETURN(uint32_t sym, dec.DecodeUniform(static_cast<uint32_t>(s.fimax[u] - s.fimin[u] + 1)));
      s.fprev[u] = FbaDequantize(int64_t{sym} + s.fimin[u], step);
    } else {
      FrequencyModel& model = fap_models_.Touch(u, journal_);
      BS_ASSIGN_OR_RETURN(int sym, dec.DecodeSymbol(model));
      model.Update(sym);
      s.fprev[u] += FbaDequantize(int64_t{sym} + s.fpmin[u], step);
    }
    if (s.fprev[u] > INT32_MAX || s.fprev[u] < INT32_MIN) {
      return MakeError(ErrorCode::kCorrupt, where("FAP " + std::to_string(k + 1) + " leaves the 32-bit range"));
    }
  }
  BS_RETURN_IF_ERROR(dec.EndSegment());
  if (intra) s.have_fap_intra = true;
  return Status::Ok();
}

}  // namespace bonestream::codec
