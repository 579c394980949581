// The FAP part of FBA planes (SPEC-FBA §9): masks, min/max arrays, the viseme, expression and
// low-level FAP arithmetic-coded segments, intra and predictive.
#include <algorithm>
#include <array>
#include <string>

#include "bonestream/codec/arith_coder.hpp"
#include "bonestream/codec/fap_table.hpp"
#include "bonestream/codec/quantizer.hpp"
#include "fba_syntax.hpp"

namespace bonestream::codec::fba {
namespace {

using Mask = std::array<uint8_t, kNumFaps>;
using Levels = std::array<int64_t, kNumFaps>;
using High = std::array<int64_t, kNumFapHighFields>;

// The seven arithmetic-coded viseme/expression fields of a frame, in coding order.
High HighFields(const FapFrame& f) {
  return {f.viseme[0], f.viseme[1], f.viseme[2], f.expression[0], f.expression[1], f.expression[2], f.expression[3]};
}

void WriteFapMasks(Bits* d, const Mask& mask) {
  for (int g = 0; g < kNumFapGroups; ++g) {
    const int a = kFapGroupStart[static_cast<size_t>(g)], b = kFapGroupStart[static_cast<size_t>(g + 1)];
    int set = 0;
    for (int i = a; i < b; ++i) set += mask[static_cast<size_t>(i)] ? 1 : 0;
    const uint32_t type = set == 0 ? 0 : set == b - a ? 3 : 1;
    Put(d, 1, 1);  // marker
    Put(d, type, 2);
    if (type == 1) {
      for (int i = a; i < b; ++i) Put(d, mask[static_cast<size_t>(i)] ? 1 : 0, 1);
    }
  }
}

// A flag bit of the text format (viseme_def, init_face, expression_def) must be 0 or 1.
Status CheckFlag(const FapFrame& f, int32_t v, const char* what) {
  if (v == 0 || v == 1) return Status::Ok();
  return MakeError(ErrorCode::kOutOfRange, "frame " + std::to_string(f.number) + ": FAP " + what + " is " +
                                               std::to_string(v) + ", expected 0 or 1");
}

const char* HighName(int j) {
  static const char* names[] = {"1 viseme_select1",    "1 viseme_select2",    "1 viseme_blend", "2 expression_select1",
                                "2 expression_intensity1", "2 expression_select2", "2 expression_intensity2"};
  return names[j];
}

bool HighMasked(const Mask& m, int j) { return m[j < 3 ? 0 : 1] != 0; }

}  // namespace

Status EncodeFapPlanes(const FbaEncodeOptions& o, const std::vector<FapFrame>& frames, const std::vector<Reason>& force,
                       std::vector<Plane>* planes, std::vector<FapFrame>* recon) {
  const int q = o.fap_quant;
  const int scaler = std::max(q, 1);
  const int64_t max_levels = RangeLevels(kFbaMaxRangeField, scaler);
  const int64_t hstep = FapHighStep(q);
  planes->assign(frames.size(), Plane{});
  recon->assign(frames.size(), FapFrame{});
  std::array<int64_t, kNumFaps> step{};
  for (int i = 2; i < kNumFaps; ++i) step[static_cast<size_t>(i)] = FapStep(i, q);
  size_t i = 0;
  Reason reason = Reason::kFirst;
  while (i < frames.size()) {
    const FapFrame& f0 = frames[i];
    const Mask& mask = f0.mask;
    // intra: low-level levels and the high-level fields
    Levels level{}, cur{};
    High hlevel{}, hcur{};
    for (int k = 2; k < kNumFaps; ++k) {
      const size_t u = static_cast<size_t>(k);
      if (!mask[u]) continue;
      level[u] = FbaQuantize(f0.value[u], step[u]);
      if (level[u] > max_levels || level[u] < -max_levels) {
        return MakeError(ErrorCode::kOutOfRange, "frame " + std::to_string(f0.number) + ": FAP " + std::to_string(k + 1) +
                                                     " value " + std::to_string(f0.value[u]) + " needs " +
                                                     std::to_string(level[u]) + " quantization levels; the FBA syntax carries at most ±" +
                                                     std::to_string(max_levels) + " at fap_quant " + std::to_string(q));
      }
      cur[u] = FbaDequantize(level[u], step[u]);
    }
    const High h0 = HighFields(f0);
    for (int j = 0; j < kNumFapHighFields; ++j) {
      if (!HighMasked(mask, j)) continue;
      const size_t u = static_cast<size_t>(j);
      const bool quantized = FapHighQuantized(j);
      if (h0[u] < 0 || h0[u] > kFapHighMax[u]) {
        return MakeError(ErrorCode::kOutOfRange, "frame " + std::to_string(f0.number) + ": FAP " + HighName(j) + " is " +
                                                     std::to_string(h0[u]) + ", expected 0.." + std::to_string(kFapHighMax[u]));
      }
      hlevel[u] = quantized ? FbaQuantize(h0[u], hstep) : h0[u];
      hcur[u] = quantized ? hlevel[u] * hstep : hlevel[u];
    }
    // the P frames under this intra frame
    std::vector<Levels> diffs;
    std::vector<High> hdiffs;
    std::vector<Levels> recs{cur};
    std::vector<High> hrecs{hcur};
    size_t j = i + 1;
    Reason next = Reason::kNone;
    while (j < frames.size()) {
      if (force[j] != Reason::kNone) { next = force[j]; break; }
      if (frames[j].mask != mask) { next = Reason::kMask; break; }
      if (o.intra_period > 0 && j - i >= static_cast<size_t>(o.intra_period)) { next = Reason::kPeriod; break; }
      Levels d{};
      bool fits = true;
      for (int k = 2; k < kNumFaps && fits; ++k) {
        const size_t u = static_cast<size_t>(k);
        if (!mask[u]) continue;
        d[u] = FbaQuantize(int64_t{frames[j].value[u]} - cur[u], step[u]);
        fits = d[u] <= max_levels && d[u] >= -max_levels;
      }
      const High hj = HighFields(frames[j]);
      High hd{};
      for (int t = 0; t < kNumFapHighFields && fits; ++t) {
        const size_t u = static_cast<size_t>(t);
        if (!HighMasked(mask, t)) continue;
        if (hj[u] < 0 || hj[u] > kFapHighMax[u]) {
          return MakeError(ErrorCode::kOutOfRange, "frame " + std::to_string(frames[j].number) + ": FAP " + HighName(t) + " is " +
                                                       std::to_string(hj[u]) + ", expected 0.." + std::to_string(kFapHighMax[u]));
        }
        hd[u] = FapHighQuantized(t) ? FbaQuantize(hj[u] - hcur[u], hstep) : hj[u] - hcur[u];
        const int64_t lim = FapHighLevels(t, q);
        fits = hd[u] <= lim && hd[u] >= -lim;
      }
      if (!fits) { next = Reason::kRange; break; }
      for (int k = 2; k < kNumFaps; ++k) {
        const size_t u = static_cast<size_t>(k);
        if (mask[u]) cur[u] += FbaDequantize(d[u], step[u]);
      }
      for (int t = 0; t < kNumFapHighFields; ++t) {
        const size_t u = static_cast<size_t>(t);
        if (HighMasked(mask, t)) hcur[u] += FapHighQuantized(t) ? hd[u] * hstep : hd[u];
      }
      diffs.push_back(d);
      hdiffs.push_back(hd);
      recs.push_back(cur);
      hrecs.push_back(hcur);
      ++j;
    }
    // ranges: intra from this frame, P from the run
    std::array<int, kNumFaps> imax{}, imin{}, pmax{}, pmin{};
    for (int k = 2; k < kNumFaps; ++k) {
      const size_t u = static_cast<size_t>(k);
      if (!mask[u]) continue;
      imax[u] = RangeField(std::max<int64_t>(level[u], 0), scaler);
      imin[u] = RangeField(std::max<int64_t>(-level[u], 0), scaler);
      int64_t hi = 0, lo = 0;
      for (const Levels& d : diffs) {
        hi = std::max(hi, d[u]);
        lo = std::min(lo, d[u]);
      }
      pmax[u] = RangeField(hi, scaler);
      pmin[u] = RangeField(-lo, scaler);
    }
    // the flag bits written after the viseme / expression segments
    for (size_t p = i; p < j; ++p) {
      const FapFrame& f = frames[p];
      if (mask[0]) BS_RETURN_IF_ERROR(CheckFlag(f, f.viseme[3], "1 viseme_def"));
      if (mask[1]) {
        BS_RETURN_IF_ERROR(CheckFlag(f, f.expression[4], "2 init_face"));
        BS_RETURN_IF_ERROR(CheckFlag(f, f.expression[5], "2 expression_def"));
      }
    }
    auto write_flags_vis = [&](Bits* d, const FapFrame& f) { Put(d, static_cast<uint32_t>(f.viseme[3]), 1); };
    auto write_flags_expr = [&](Bits* d, const FapFrame& f) {
      Put(d, static_cast<uint32_t>(f.expression[4]), 1);
      Put(d, static_cast<uint32_t>(f.expression[5]), 1);
    };
    // intra plane
    {
      Plane& ip = (*planes)[i];
      ip.intra = true;
      ip.number = f0.number;
      ip.reason = reason;
      Bits* d = &ip.data;
      Put(d, static_cast<uint32_t>(q), 5);
      WriteFapMasks(d, mask);
      Put(d, 0, 1);    // suggested_gender
      Put(d, 0, 1);    // coding_type 0: predictive
      Put(d, 0xF, 4);  // is_i_new_max, is_i_new_min, is_p_new_max, is_p_new_min
      for (const auto* arr : {&imax, &imin, &pmax, &pmin}) {
        for (int g = 1; g < kNumFapGroups; ++g) {
          const int a = kFapGroupStart[static_cast<size_t>(g)], b = kFapGroupStart[static_cast<size_t>(g + 1)];
          for (int k = a; k < b; ++k) {
            if ((k - a) % 4 == 0) Put(d, 1, 1);  // marker bit, whatever the mask
            if (mask[static_cast<size_t>(k)]) Put(d, static_cast<uint32_t>((*arr)[static_cast<size_t>(k)]), 5);
          }
        }
      }
      auto uniform_segment = [&](int first, int last) {
        BitWriter w;
        ArithEncoder enc(&w);
        for (int t = first; t <= last; ++t) {
          enc.EncodeUniform(static_cast<uint32_t>(hlevel[static_cast<size_t>(t)]), static_cast<uint32_t>(FapHighLevels(t, q) + 1));
        }
        enc.Flush();
        Append(d, w);
      };
      if (mask[0]) {
        uniform_segment(0, 2);
        write_flags_vis(d, f0);
      }
      if (mask[1]) {
        uniform_segment(3, 6);
        write_flags_expr(d, f0);
      }
      ip.seg_start = d->size();
      BitWriter w;
      ArithEncoder enc(&w);
      for (int k = 2; k < kNumFaps; ++k) {
        const size_t u = static_cast<size_t>(k);
        if (!mask[u]) continue;
        const int64_t lo = -RangeLevels(imin[u], scaler), hi = RangeLevels(imax[u], scaler);
        enc.EncodeUniform(static_cast<uint32_t>(level[u] - lo), static_cast<uint32_t>(hi - lo + 1));
      }
      enc.Flush();
      Append(d, w);
    }
    // P planes: adaptive models, reset at this intra frame
    std::array<FrequencyModel, kNumFaps> models;
    std::array<FrequencyModel, kNumFapHighFields> hmodels;
    for (int k = 2; k < kNumFaps; ++k) {
      const size_t u = static_cast<size_t>(k);
      if (mask[u]) models[u].Reset(static_cast<int>(RangeLevels(pmax[u], scaler) + RangeLevels(pmin[u], scaler) + 1));
    }
    for (int t = 0; t < kNumFapHighFields; ++t) {
      if (HighMasked(mask, t)) hmodels[static_cast<size_t>(t)].Reset(2 * FapHighLevels(t, q) + 1);
    }
    for (size_t p = 0; p < diffs.size(); ++p) {
      const FapFrame& f = frames[i + 1 + p];
      Plane& pp = (*planes)[i + 1 + p];
      pp.number = f.number;
      Bits* d = &pp.data;
      auto model_segment = [&](int first, int last) {
        BitWriter w;
        ArithEncoder enc(&w);
        for (int t = first; t <= last; ++t) {
          const size_t u = static_cast<size_t>(t);
          const int s = static_cast<int>(hdiffs[p][u] + FapHighLevels(t, q));
          enc.EncodeSymbol(s, hmodels[u]);
          hmodels[u].Update(s);
        }
        enc.Flush();
        Append(d, w);
      };
      if (mask[0]) {
        model_segment(0, 2);
        write_flags_vis(d, f);
      }
      if (mask[1]) {
        model_segment(3, 6);
        write_flags_expr(d, f);
      }
      pp.seg_start = d->size();
      BitWriter w;
      ArithEncoder enc(&w);
      for (int k = 2; k < kNumFaps; ++k) {
        const size_t u = static_cast<size_t>(k);
        if (!mask[u]) continue;
        const int s = static_cast<int>(diffs[p][u] + RangeLevels(pmin[u], scaler));
        enc.EncodeSymbol(s, models[u]);
        models[u].Update(s);
      }
      enc.Flush();
      Append(d, w);
    }
    // what the decoder outputs
    for (size_t p = 0; p < recs.size(); ++p) {
      const FapFrame& f = frames[i + p];
      FapFrame& out = (*recon)[i + p];
      out.number = f.number;
      out.mask = mask;
      for (int k = 2; k < kNumFaps; ++k) {
        const size_t u = static_cast<size_t>(k);
        if (mask[u]) out.value[u] = static_cast<int32_t>(recs[p][u]);
      }
      const High& h = hrecs[p];
      if (mask[0]) out.viseme = {static_cast<int32_t>(h[0]), static_cast<int32_t>(h[1]), static_cast<int32_t>(h[2]), f.viseme[3]};
      if (mask[1]) {
        out.expression = {static_cast<int32_t>(h[3]), static_cast<int32_t>(h[4]), static_cast<int32_t>(h[5]),
                          static_cast<int32_t>(h[6]), f.expression[4], f.expression[5]};
      }
    }
    reason = next;
    i = j;
  }
  return Status::Ok();
}

}  // namespace bonestream::codec::fba
