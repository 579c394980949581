#include "fba_bap_planes.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <string>

#include "bonestream/codec/arith_coder.hpp"
#include "bonestream/codec/bit_writer.hpp"
#include "bonestream/codec/quantizer.hpp"

namespace bonestream::codec::fba {
namespace {

void WriteMaskAndArrays(Bits* d, const std::array<uint8_t, kNumBaps>& mask, const std::array<int, kNumBaps>* const (&arrays)[4]) {
  WriteMasks(d, mask);
  Put(d, 0, 1);    // suggested_gender
  Put(d, 0, 1);    // coding_type 0: predictive
  Put(d, 0xF, 4);  // is_i_new_max, is_i_new_min, is_p_new_max, is_p_new_min
  for (const auto* arr : arrays) {
    for (int g = 1; g <= kNumBapGroups; ++g) {
      auto grp = BapGroup(g);
      for (size_t j = 0; j < grp.size(); ++j) {
        if (j % 4 == 0) Put(d, 1, 1);  // marker bit, whatever the mask
        const int b = grp[j];
        if (mask[static_cast<size_t>(b - 1)]) Put(d, static_cast<uint32_t>((*arr)[static_cast<size_t>(b - 1)]), 5);
      }
    }
  }
}

template <typename Fn>
void ForMasked(const std::array<uint8_t, kNumBaps>& mask, Fn fn) {
  for (int g = 1; g <= kNumBapGroups; ++g) {
    for (int b : BapGroup(g)) {
      if (mask[static_cast<size_t>(b - 1)]) fn(static_cast<size_t>(b - 1));
    }
  }
}

}  // namespace

void Stuff(Bits* out) {
  const size_t k = 8 - out->size() % 8;  // bits left in the byte (8 when aligned)
  if (k == 8) {
    Put(out, 0x7F, 8);
  } else {
    out->push_back(0);
    for (size_t i = 1; i < k; ++i) out->push_back(1);
  }
}

bool Peek32(const Bits& b, size_t pos, uint32_t* v) {
  if (pos + 32 > b.size()) return false;
  uint32_t x = 0;
  for (size_t i = 0; i < 32; ++i) x = (x << 1) | b[pos + i];
  *v = x;
  return true;
}

void WriteHeader(Bits* out, const Plane& p, uint32_t object_mask, bool explicit_skip, uint32_t rate, uint32_t sixteenths) {
  Put(out, p.intra ? 1 : 0, 1);
  Put(out, object_mask, 2);
  if (p.intra) {
    Put(out, 1, 1);  // is_frame_rate
    Put(out, rate, 8);
    Put(out, sixteenths, 4);
    Put(out, 0, 1);  // frequency_offset
    Put(out, 0, 1);  // is_time_code
  }
  if (p.skip > 0 || explicit_skip) {
    Put(out, 1, 1);
    int s = p.skip;
    while (s >= 15) {
      Put(out, 15, 4);
      s -= 15;
    }
    Put(out, static_cast<uint32_t>(s), 4);
  } else {
    Put(out, 0, 1);
  }
}

bool RewindHazard(const Bits& bits, size_t begin, size_t end) {
  int run = 0;
  for (size_t i = end; i > begin && bits[i - 1] == 0; --i) ++run;
  for (size_t i = 0; i < static_cast<size_t>(kLookAheadBits); ++i) {
    if (run == kZeroRunLimit) return true;
    const uint8_t bit = end + i < bits.size() ? bits[end + i] : 0;
    run = bit ? 0 : run + 1;
  }
  return false;
}

void WriteMasks(Bits* d, const std::array<uint8_t, kNumBaps>& mask) {
  for (int g = 1; g <= kNumBapGroups; ++g) {
    auto grp = BapGroup(g);
    size_t set = 0;
    for (int b : grp) set += mask[static_cast<size_t>(b - 1)] ? 1 : 0;
    const uint32_t type = set == 0 ? 0 : set == grp.size() ? 3 : 1;
    Put(d, 1, 1);  // marker
    Put(d, type, 2);
    if (type == 1) {
      for (int b : grp) Put(d, mask[static_cast<size_t>(b - 1)] ? 1 : 0, 1);
    }
  }
}

std::vector<size_t> CodingOrder(const std::array<uint8_t, kNumBaps>& mask) {
  std::vector<size_t> out;
  ForMasked(mask, [&](size_t k) { out.push_back(k); });
  return out;
}

Status FrameRateFields(double fps, uint32_t* rate, uint32_t* sixteenths) {
  if (!(fps > 0) || fps >= 256) {
    return MakeError(ErrorCode::kInvalidArgument, "frame rate " + std::to_string(fps) + " is outside (0, 256) frames/s");
  }
  *rate = static_cast<uint32_t>(std::floor(fps));
  *sixteenths = static_cast<uint32_t>(std::lround((fps - *rate) * 16));
  if (*sixteenths == 16) {
    ++*rate;
    *sixteenths = 0;
  }
  if (*rate > 255) {
    *rate = 255;
    *sixteenths = 15;
  }
  return Status::Ok();
}

BapRunCoder::BapRunCoder(const FbaEncodeOptions& o) : o_(o) {
  scaler_ = RangeScaler(o.quant);
  for (int b = 1; b <= kNumBaps; ++b) {
    step_[static_cast<size_t>(b - 1)] = static_cast<int64_t>(BapStep(b, o.bqp)) * kBapPredScale[static_cast<size_t>(o.quant)];
  }
  max_levels_ = RangeLevels(kFbaMaxRangeField, scaler_);
}

Status BapRunCoder::Begin(const BapFrame& f0, Reason reason) {
  mask_ = f0.mask;
  reason_ = reason;
  numbers_.assign(1, f0.number);
  diffs_.clear();
  level_ = {};
  rec_ = {};
  stride_ = 0;
  for (size_t k = 0; k < static_cast<size_t>(kNumBaps); ++k) {
    if (!mask_[k]) continue;
    pos_[k] = stride_++;
    const int b = static_cast<int>(k) + 1;
    const int64_t L = FbaQuantize(f0.value[k], step_[k]);
    if (L > max_levels_ || L < -max_levels_) {
      std::string msg = "frame " + std::to_string(f0.number) + ": " + BapLabel(b) + " value " + std::to_string(f0.value[k]) +
                        " needs " + std::to_string(L) + " quantization levels; the FBA syntax carries at most ±" +
                        std::to_string(max_levels_) + " at bap_quant " + std::to_string(o_.quant);
      if (o_.quant == 0) msg += " (bap_quant 0 is lossless and limited to ±1860 raw units: use --q 1 or higher)";
      return MakeError(ErrorCode::kOutOfRange, msg);
    }
    level_[k] = L;
    rec_[k] = FbaDequantize(L, step_[k]);
  }
  cur_ = rec_;
  return Status::Ok();
}

Reason BapRunCoder::Extend(const BapFrame& f) {
  if (f.mask != mask_) return Reason::kMask;
  if (o_.intra_period > 0 && numbers_.size() >= static_cast<size_t>(o_.intra_period)) return Reason::kPeriod;
  std::array<int64_t, kNumBaps> d{};
  for (size_t k = 0; k < static_cast<size_t>(kNumBaps); ++k) {
    if (!mask_[k]) continue;
    d[k] = FbaQuantize(static_cast<int64_t>(f.value[k]) - cur_[k], step_[k]);
    if (d[k] > max_levels_ || d[k] < -max_levels_) return Reason::kRange;
  }
  for (size_t k = 0; k < static_cast<size_t>(kNumBaps); ++k) {
    if (!mask_[k]) continue;
    cur_[k] += FbaDequantize(d[k], step_[k]);
    diffs_.push_back(static_cast<int32_t>(d[k]));
  }
  numbers_.push_back(f.number);
  return Reason::kNone;
}

void BapRunCoder::Code(std::vector<Plane>* planes) const {
  const size_t runs = numbers_.size() - 1;
  // ranges: intra from the intra frame, P from the whole run
  Ranges r;
  for (size_t k = 0; k < static_cast<size_t>(kNumBaps); ++k) {
    if (!mask_[k]) continue;
    r.imax[k] = RangeField(std::max<int64_t>(level_[k], 0), scaler_);
    r.imin[k] = RangeField(std::max<int64_t>(-level_[k], 0), scaler_);
    int64_t hi = 0, lo = 0;
    for (size_t p = 0; p < runs; ++p) {
      hi = std::max<int64_t>(hi, diffs_[p * stride_ + pos_[k]]);
      lo = std::min<int64_t>(lo, diffs_[p * stride_ + pos_[k]]);
    }
    r.pmax[k] = RangeField(hi, scaler_);
    r.pmin[k] = RangeField(-lo, scaler_);
  }
  Plane ip;
  ip.intra = true;
  ip.number = numbers_[0];
  ip.reason = reason_;
  Put(&ip.data, static_cast<uint32_t>(o_.quant), 5);
  const std::array<int, kNumBaps>* const arrays[4] = {&r.imax, &r.imin, &r.pmax, &r.pmin};
  WriteMaskAndArrays(&ip.data, mask_, arrays);
  ip.seg_start = ip.data.size();
  {
    BitWriter w;
    ArithEncoder enc(&w);
    ForMasked(mask_, [&](size_t k) {
      const int64_t lo = -RangeLevels(r.imin[k], scaler_);
      const int64_t hi = RangeLevels(r.imax[k], scaler_);
      enc.EncodeUniform(static_cast<uint32_t>(level_[k] - lo), static_cast<uint32_t>(hi - lo + 1));
    });
    enc.Flush();
    Append(&ip.data, w);
  }
  planes->push_back(std::move(ip));
  std::array<FrequencyModel, kNumBaps> models;
  std::array<int64_t, kNumBaps> pmin_levels{};
  for (size_t k = 0; k < static_cast<size_t>(kNumBaps); ++k) {
    if (!mask_[k]) continue;
    pmin_levels[k] = -RangeLevels(r.pmin[k], scaler_);
    models[k].Reset(static_cast<int>(RangeLevels(r.pmax[k], scaler_) - pmin_levels[k] + 1));
  }
  for (size_t p = 0; p < runs; ++p) {
    Plane pp;
    pp.number = numbers_[1 + p];
    BitWriter w;
    ArithEncoder enc(&w);
    ForMasked(mask_, [&](size_t k) {
      const int s = static_cast<int>(diffs_[p * stride_ + pos_[k]] - pmin_levels[k]);
      enc.EncodeSymbol(s, models[k]);
      models[k].Update(s);
    });
    enc.Flush();
    Append(&pp.data, w);
    planes->push_back(std::move(pp));
  }
}

Status BapRunCoder::Reconstruct(const std::function<Status(const BapFrame&)>& emit) const {
  BapFrame out;
  out.mask = mask_;
  std::array<int64_t, kNumBaps> cur = rec_;
  for (size_t p = 0; p < numbers_.size(); ++p) {
    out.number = numbers_[p];
    for (size_t k = 0; k < static_cast<size_t>(kNumBaps); ++k) {
      if (!mask_[k]) continue;
      if (p > 0) cur[k] += FbaDequantize(diffs_[(p - 1) * stride_ + pos_[k]], step_[k]);
      if (cur[k] > INT32_MAX || cur[k] < INT32_MIN) {
        return MakeError(ErrorCode::kOutOfRange, "frame " + std::to_string(out.number) + ": " +
                                                     BapLabel(static_cast<int>(k) + 1) + " reconstruction leaves the 32-bit range");
      }
      out.value[k] = static_cast<int32_t>(cur[k]);
    }
    BS_RETURN_IF_ERROR(emit(out));
  }
  return Status::Ok();
}

}  // namespace bonestream::codec::fba
