#include "bonestream/codec/fba_stream.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "bonestream/codec/arith_coder.hpp"
#include "bonestream/codec/bit_reader.hpp"
#include "bonestream/codec/bit_writer.hpp"
#include "bonestream/codec/quantizer.hpp"
#include "fba_syntax.hpp"

namespace bonestream::codec {
namespace {

using fba::Append;
using fba::BapLabel;
using fba::Bits;
using fba::Plane;
using fba::Put;
using fba::RangeField;
using fba::RangeLevels;
using fba::Reason;
constexpr int kLookAheadBits = 14;
constexpr int kZeroRunLimit = 22;

// The position where a byte-aligned look-ahead starts (fact sheet §3): one whole byte
// further when aligned, else the next byte boundary. It is also where next_start_code
// stuffing written at `p` ends.
size_t Slot(size_t p) { return (p % 8 == 0) ? p + 8 : (p + 7) / 8 * 8; }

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

bool IsBoundaryCode(uint32_t v) { return v == kFbaEndCode || v == kFbaPlaneStartCode || v == kFbaPlaneStartCodeOld; }

struct Ranges {
  std::array<int, kNumBaps> imax{}, imin{}, pmax{}, pmin{};  // 5-bit fields
};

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

void WriteMaskAndArrays(Bits* d, const std::array<uint8_t, kNumBaps>& mask, const Ranges& r) {
  WriteMasks(d, mask);
  Put(d, 0, 1);    // suggested_gender
  Put(d, 0, 1);    // coding_type 0: predictive
  Put(d, 0xF, 4);  // is_i_new_max, is_i_new_min, is_p_new_max, is_p_new_min
  for (const auto* arr : {&r.imax, &r.imin, &r.pmax, &r.pmin}) {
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

class PlanEncoder {
 public:
  PlanEncoder(const FbaEncodeOptions& o, const std::vector<BapFrame>& frames) : o_(o), frames_(frames) {
    scaler_ = RangeScaler(o.quant);
    for (int b = 1; b <= kNumBaps; ++b) {
      step_[static_cast<size_t>(b - 1)] = static_cast<int64_t>(BapStep(b, o.bqp)) * kBapPredScale[static_cast<size_t>(o.quant)];
    }
    max_levels_ = RangeLevels(kFbaMaxRangeField, scaler_);
  }

  // Codes every frame; `force` marks frames that must be intra.
  Status Run(const std::vector<Reason>& force, std::vector<Plane>* planes, std::vector<BapFrame>* recon) {
    planes->clear();
    recon->clear();
    const size_t n = frames_.size();
    size_t i = 0;
    while (i < n) {
      const BapFrame& f0 = frames_[i];
      const auto& mask = f0.mask;
      // intra levels
      std::array<int64_t, kNumBaps> rec{};
      std::array<int64_t, kNumBaps> level{};
      for (int b = 1; b <= kNumBaps; ++b) {
        const size_t k = static_cast<size_t>(b - 1);
        if (!mask[k]) continue;
        const int64_t L = FbaQuantize(f0.value[k], step_[k]);
        if (L > max_levels_ || L < -max_levels_) {
          std::string msg = "frame " + std::to_string(f0.number) + ": " + BapLabel(b) + " value " + std::to_string(f0.value[k]) +
                            " needs " + std::to_string(L) + " quantization levels; the FBA syntax carries at most ±" +
                            std::to_string(max_levels_) + " at bap_quant " + std::to_string(o_.quant);
          if (o_.quant == 0) msg += " (bap_quant 0 is lossless and limited to ±1860 raw units: use --q 1 or higher)";
          return MakeError(ErrorCode::kOutOfRange, msg);
        }
        level[k] = L;
        rec[k] = FbaDequantize(L, step_[k]);
      }
      // the reconstruction, frame by frame as the run is coded
      auto emit = [&](int number, const std::array<int64_t, kNumBaps>& values) -> Status {
        BapFrame out;
        out.number = number;
        out.mask = mask;
        for (size_t k = 0; k < static_cast<size_t>(kNumBaps); ++k) {
          if (!mask[k]) continue;
          if (values[k] > INT32_MAX || values[k] < INT32_MIN) {
            return MakeError(ErrorCode::kOutOfRange, "frame " + std::to_string(out.number) + ": " +
                                                         BapLabel(static_cast<int>(k) + 1) + " reconstruction leaves the 32-bit range");
          }
          out.value[k] = static_cast<int32_t>(values[k]);
        }
        recon->push_back(out);
        return Status::Ok();
      };
      BS_RETURN_IF_ERROR(emit(f0.number, rec));
      // the P frames that follow under this intra frame: their level differences, the masked
      // BAPs only (`stride` per frame, BAP k at pos[k]; within ±max_levels_, so 32 bits)
      std::array<size_t, kNumBaps> pos{};
      size_t stride = 0;
      for (size_t k = 0; k < static_cast<size_t>(kNumBaps); ++k) {
        if (mask[k]) pos[k] = stride++;
      }
      std::vector<int32_t> diffs;
      size_t runs = 0;  // P frames in `diffs`
      size_t j = i + 1;
      Reason next_reason = Reason::kNone;
      std::array<int64_t, kNumBaps> cur = rec;
      while (j < n) {
        if (force[j] != Reason::kNone) { next_reason = force[j]; break; }
        if (frames_[j].mask != mask) { next_reason = Reason::kMask; break; }
        if (o_.intra_period > 0 && j - i >= static_cast<size_t>(o_.intra_period)) { next_reason = Reason::kPeriod; break; }
        std::array<int64_t, kNumBaps> d{};
        bool fits = true;
        for (size_t k = 0; k < static_cast<size_t>(kNumBaps) && fits; ++k) {
          if (!mask[k]) continue;
          d[k] = FbaQuantize(static_cast<int64_t>(frames_[j].value[k]) - cur[k], step_[k]);
          fits = d[k] <= max_levels_ && d[k] >= -max_levels_;
        }
        if (!fits) { next_reason = Reason::kRange; break; }
        for (size_t k = 0; k < static_cast<size_t>(kNumBaps); ++k) {
          if (mask[k]) cur[k] += FbaDequantize(d[k], step_[k]);
        }
        for (size_t k = 0; k < static_cast<size_t>(kNumBaps); ++k) {
          if (mask[k]) diffs.push_back(static_cast<int32_t>(d[k]));
        }
        ++runs;
        BS_RETURN_IF_ERROR(emit(frames_[j].number, cur));
        ++j;
      }
      // ranges: intra from this frame, P from the whole run
      Ranges r;
      for (size_t k = 0; k < static_cast<size_t>(kNumBaps); ++k) {
        if (!mask[k]) continue;
        r.imax[k] = RangeField(std::max<int64_t>(level[k], 0), scaler_);
        r.imin[k] = RangeField(std::max<int64_t>(-level[k], 0), scaler_);
        int64_t hi = 0, lo = 0;
        for (size_t p = 0; p < runs; ++p) {
          hi = std::max<int64_t>(hi, diffs[p * stride + pos[k]]);
          lo = std::min<int64_t>(lo, diffs[p * stride + pos[k]]);
        }
        r.pmax[k] = RangeField(hi, scaler_);
        r.pmin[k] = RangeField(-lo, scaler_);
      }
      // intra plane
      Plane ip;
      ip.intra = true;
      ip.number = f0.number;
      ip.reason = reason_;
      Put(&ip.data, static_cast<uint32_t>(o_.quant), 5);
      WriteMaskAndArrays(&ip.data, mask, r);
      ip.seg_start = ip.data.size();
      {
        BitWriter w;
        ArithEncoder enc(&w);
        ForMasked(mask, [&](size_t k) {
          const int64_t lo = -RangeLevels(r.imin[k], scaler_);
          const int64_t hi = RangeLevels(r.imax[k], scaler_);
          enc.EncodeUniform(static_cast<uint32_t>(level[k] - lo), static_cast<uint32_t>(hi - lo + 1));
        });
        enc.Flush();
        Append(&ip.data, w);
      }
      planes->push_back(std::move(ip));
      // P planes
      std::array<FrequencyModel, kNumBaps> models;
      std::array<int64_t, kNumBaps> pmin_levels{};
      for (size_t k = 0; k < static_cast<size_t>(kNumBaps); ++k) {
        if (!mask[k]) continue;
        pmin_levels[k] = -RangeLevels(r.pmin[k], scaler_);
        models[k].Reset(static_cast<int>(RangeLevels(r.pmax[k], scaler_) - pmin_levels[k] + 1));
      }
      for (size_t p = 0; p < runs; ++p) {
        Plane pp;
        pp.number = frames_[i + 1 + p].number;
        BitWriter w;
        ArithEncoder enc(&w);
        ForMasked(mask, [&](size_t k) {
          const int s = static_cast<int>(diffs[p * stride + pos[k]] - pmin_levels[k]);
          enc.EncodeSymbol(s, models[k]);
          models[k].Update(s);
        });
        enc.Flush();
        Append(&pp.data, w);
        planes->push_back(std::move(pp));
      }
      reason_ = next_reason;
      i = j;
    }
    return Status::Ok();
  }

 private:
  template <typename Fn>
  static void ForMasked(const std::array<uint8_t, kNumBaps>& mask, Fn fn) {
    for (int g = 1; g <= kNumBapGroups; ++g) {
      for (int b : BapGroup(g)) {
        if (mask[static_cast<size_t>(b - 1)]) fn(static_cast<size_t>(b - 1));
      }
    }
  }

  const FbaEncodeOptions& o_;
  const std::vector<BapFrame>& frames_;
  int scaler_ = 1;
  int64_t max_levels_ = 0;
  std::array<int64_t, kNumBaps> step_{};
  Reason reason_ = Reason::kFirst;
};

// BAP indices (0-based) of the mask in coding order (groups 1..24, sheet §7).
std::vector<size_t> CodingOrder(const std::array<uint8_t, kNumBaps>& mask) {
  std::vector<size_t> out;
  for (int g = 1; g <= kNumBapGroups; ++g) {
    for (int b : BapGroup(g)) {
      if (mask[static_cast<size_t>(b - 1)]) out.push_back(static_cast<size_t>(b - 1));
    }
  }
  return out;
}

// DCT mode (SPEC-FBA §7): frames are cut into segments of up to 16 frames with one mask. A
// segment starts with an intra plane (first frame, mask change, intra period) whose DCT
// segments are intra, else with a P plane whose segments are inter (DC predicted); the
// segment's other planes carry no data.
Status RunDct(const FbaEncodeOptions& o, const std::vector<BapFrame>& frames, std::vector<Plane>* planes,
              std::vector<BapFrame>* recon, int* segments) {
  planes->clear();
  recon->clear();
  *segments = 0;
  const size_t n = frames.size();
  std::vector<DctTrackEncoder> tracks(kNumBaps, DctTrackEncoder(DctSteps{}));
  std::array<uint8_t, kNumBaps> cur_mask{};
  size_t since_intra = 0;
  size_t i = 0;
  while (i < n) {
    const auto& mask = frames[i].mask;
    Reason reason = Reason::kNone;
    if (i == 0) {
      reason = Reason::kFirst;
    } else if (mask != cur_mask) {
      reason = Reason::kMask;
    } else if (o.intra_period > 0 && since_intra >= static_cast<size_t>(o.intra_period)) {
      reason = Reason::kPeriod;
    }
    const bool intra = reason != Reason::kNone;
    if (intra) since_intra = 0;
    size_t cap = kDctSegmentLength;
    if (o.intra_period > 0) cap = std::min(cap, static_cast<size_t>(o.intra_period) - since_intra);
    size_t len = 1;
    while (len < cap && i + len < n && frames[i + len].mask == mask) ++len;
    const std::vector<size_t> order = CodingOrder(mask);
    Plane head;
    head.intra = intra;
    head.number = frames[i].number;
    head.reason = reason;
    if (intra) {
      Put(&head.data, static_cast<uint32_t>(o.quant), 5);
      WriteMasks(&head.data, mask);
      Put(&head.data, 0, 1);  // suggested_gender
      Put(&head.data, 1, 1);  // coding_type 1: DCT
      for (size_t k : order) tracks[k] = DctTrackEncoder(FbaDctSteps(static_cast<int>(k) + 1, o.quant, o.bqp));
    }
    Put(&head.data, static_cast<uint32_t>(len - 1), 4);  // dct_segment_length_minus1
    head.seg_start = head.data.size();
    std::vector<BapFrame> out(len);
    for (size_t t = 0; t < len; ++t) {
      out[t].number = frames[i + t].number;
      out[t].mask = mask;
    }
    BitWriter w;
    for (size_t k : order) {
      std::array<int32_t, kDctSegmentLength> x{};
      for (size_t t = 0; t < len; ++t) x[t] = frames[i + t].value[k];
      auto rec = tracks[k].Encode(x.data(), static_cast<int>(len), intra, &w);
      if (!rec.ok()) {
        return MakeError(rec.error().code, "frames " + std::to_string(frames[i].number) + ".." +
                                               std::to_string(frames[i + len - 1].number) + ": " +
                                               BapLabel(static_cast<int>(k) + 1) + ": " + rec.error().message);
      }
      for (size_t t = 0; t < len; ++t) {
        out[t].value[k] = (*rec)[t];
        if (o.quant == 0 && out[t].value[k] != x[t]) {
          return MakeError(ErrorCode::kOutOfRange,
                           "frame " + std::to_string(out[t].number) + ": " + BapLabel(static_cast<int>(k) + 1) + " value " +
                               std::to_string(x[t]) + " is not reproduced exactly by DCT mode at bap_quant 0 (exact " +
                               "within ±65536 units only): use predictive mode for lossless coding");
        }
      }
    }
    Append(&head.data, w);
    planes->push_back(std::move(head));
    ++*segments;
    for (size_t t = 1; t < len; ++t) {
      Plane p;
      p.number = frames[i + t].number;
      planes->push_back(std::move(p));
    }
    recon->insert(recon->end(), out.begin(), out.end());
    cur_mask = mask;
    since_intra += len;
    i += len;
  }
  return Status::Ok();
}

struct Assembly {
  Bits bits;
  std::vector<size_t> seg_begin, frame_end;
};

// The temporal fields sit at the same place whether they belong to the FAP or the BAP side.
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

Assembly Assemble(const std::vector<Plane>& planes, uint32_t object_mask, const std::vector<bool>& psc, bool explicit_last,
                  uint32_t rate, uint32_t sixteenths) {
  Assembly a;
  Put(&a.bits, kFbaObjectStartCode, 32);
  for (size_t k = 0; k < planes.size(); ++k) {
    if (psc[k]) {
      Stuff(&a.bits);
      Put(&a.bits, kFbaPlaneStartCode, 32);
    }
    WriteHeader(&a.bits, planes[k], object_mask, explicit_last && k + 1 == planes.size(), rate, sixteenths);
    a.seg_begin.push_back(a.bits.size() + planes[k].seg_start);
    a.bits.insert(a.bits.end(), planes[k].data.begin(), planes[k].data.end());
    a.frame_end.push_back(a.bits.size());
  }
  Stuff(&a.bits);
  Put(&a.bits, kFbaEndCode, 32);
  return a;
}

// True when the decoder's zero-run counter, continued from the end of the segment
// [begin, end) into the 14 look-ahead bits, reaches 22 inside them (then the bit after the
// run is taken as a stuffing bit, fact sheet §10.6 / §21.6).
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

}  // namespace

DctSteps FbaDctSteps(int bap, int quant, BqpTable table) {
  if (quant <= 0) return DctSteps{1, 1};
  const int64_t dc = std::max<int64_t>(1, int64_t{16} * BapStep(bap, table) * kBapPredScale[static_cast<size_t>(std::min(quant, kMaxQuant))]);
  return DctSteps{dc, std::max<int64_t>(1, (dc + 1) / 3)};
}

Result<FbaEncoded> FbaEncoder::Encode(const BapSequence& sequence) const { return EncodeAny(nullptr, &sequence); }
Result<FbaEncoded> FbaEncoder::Encode(const FapSequence& face) const { return EncodeAny(&face, nullptr); }
Result<FbaEncoded> FbaEncoder::Encode(const FapSequence& face, const BapSequence& body) const { return EncodeAny(&face, &body); }

Result<FbaEncoded> FbaEncoder::EncodeAny(const FapSequence* face, const BapSequence* body) const {
  const FbaEncodeOptions& o = options_;
  if (o.quant < 0 || o.quant > kMaxQuant) {
    return MakeError(ErrorCode::kInvalidArgument, "bap_quant " + std::to_string(o.quant) + " is outside 0..31");
  }
  if (o.fap_quant < 0 || o.fap_quant > kMaxQuant) {
    return MakeError(ErrorCode::kInvalidArgument, "fap_quant " + std::to_string(o.fap_quant) + " is outside 0..31");
  }
  if (o.intra_period < 0) return MakeError(ErrorCode::kInvalidArgument, "the intra period must be >= 0");
  if (face && o.dct) return MakeError(ErrorCode::kUnsupported, "FAP data cannot be coded in DCT mode (coding_type 1 is BAP-only here)");
  if ((!face || face->frames.empty()) && (!body || body->frames.empty())) {
    return MakeError(ErrorCode::kInvalidArgument, "no frames to encode");
  }
  const uint32_t object_mask = (face ? 1u : 0u) | (body ? 2u : 0u);
  const double fps = o.frame_rate > 0 ? o.frame_rate : face ? face->fps : body->fps;
  if (!(fps > 0) || fps >= 256) {
    return MakeError(ErrorCode::kInvalidArgument, "frame rate " + std::to_string(fps) + " is outside (0, 256) frames/s");
  }
  uint32_t rate = static_cast<uint32_t>(std::floor(fps));
  uint32_t sixteenths = static_cast<uint32_t>(std::lround((fps - rate) * 16));
  if (sixteenths == 16) {
    ++rate;
    sixteenths = 0;
  }
  if (rate > 255) {
    rate = 255;
    sixteenths = 15;
  }
  // One plane per frame number of either sequence (SPEC-FBA §9.6).
  auto check_order = [](const auto& list) -> Status {
    for (size_t i = 0; i < list.size(); ++i) {
      if (list[i].number < 0) return MakeError(ErrorCode::kInvalidArgument, "negative frame number");
      if (i > 0 && list[i].number <= list[i - 1].number) {
        return MakeError(ErrorCode::kInvalidArgument, "frame numbers must increase: frame " + std::to_string(list[i].number) +
                                                          " follows frame " + std::to_string(list[i - 1].number));
      }
    }
    return Status::Ok();
  };
  std::vector<int> numbers;
  if (body) {
    BS_RETURN_IF_ERROR(check_order(body->frames));
    for (const BapFrame& f : body->frames) numbers.push_back(f.number);
  }
  if (face) {
    BS_RETURN_IF_ERROR(check_order(face->frames));
    for (const FapFrame& f : face->frames) numbers.push_back(f.number);
  }
  std::sort(numbers.begin(), numbers.end());
  numbers.erase(std::unique(numbers.begin(), numbers.end()), numbers.end());
  FbaEncodeStats stats;
  if (numbers.front() > 0) {
    numbers.insert(numbers.begin(), 0);  // SPEC-FBA §5.1: frame 0 with nothing set carries the gap
    stats.placeholder_frames = 1;
  }
  // The BAP frame of every plane. A BAP-only clip without placeholder frame or union mask is
  // coded from the caller's frames as they are (no copy of the clip).
  const bool direct = body && !face && !stats.placeholder_frames && !o.union_mask;
  std::vector<BapFrame> slots(direct ? 0 : numbers.size());
  std::vector<FapFrame> faces(face ? numbers.size() : 0);
  for (size_t k = 0; k < slots.size(); ++k) slots[k].number = numbers[k];
  for (size_t k = 0; k < faces.size(); ++k) faces[k].number = numbers[k];
  auto slot = [&](int number) {
    return static_cast<size_t>(std::lower_bound(numbers.begin(), numbers.end(), number) - numbers.begin());
  };
  if (body && !direct) {
    for (const BapFrame& f : body->frames) slots[slot(f.number)] = f;
  }
  if (face) {
    for (const FapFrame& f : face->frames) faces[slot(f.number)] = f;
  }
  if (o.union_mask && body) {
    std::array<uint8_t, kNumBaps> all{};
    for (const BapFrame& f : slots) {
      for (size_t k = 0; k < all.size(); ++k) all[k] = static_cast<uint8_t>(all[k] | f.mask[k]);
    }
    std::array<int32_t, kNumBaps> held{};
    for (BapFrame& f : slots) {
      if (stats.placeholder_frames && &f == &slots.front()) continue;  // stays empty
      for (size_t k = 0; k < all.size(); ++k) {
        if (f.mask[k]) held[k] = f.value[k];
        f.value[k] = all[k] ? held[k] : 0;
      }
      f.mask = all;
    }
  }
  const std::vector<BapFrame>& frames = direct ? body->frames : slots;
  const size_t n = frames.size();
  std::vector<Reason> force(n, Reason::kNone);
  std::vector<Plane> planes;
  FbaEncoded out;
  for (int round = 0;; ++round) {
    if (o.dct) {
      BS_RETURN_IF_ERROR(RunDct(o, frames, &planes, &out.recon, &stats.dct_segments));
    } else {
      // FAP+BAP: a plane is intra for both parts; the parts' own reasons are added to `force`
      // until both agree (each round only adds intra frames, so this ends).
      std::vector<Reason> both = force;
      std::vector<Plane> fap_planes;
      for (;;) {
        if (body) {
          PlanEncoder enc(o, frames);
          BS_RETURN_IF_ERROR(enc.Run(both, &planes, &out.recon));
        }
        if (!face) break;
        std::vector<Reason> fap_force = both;
        for (size_t k = 0; k < n && body; ++k) {
          if (planes[k].intra && fap_force[k] == Reason::kNone) fap_force[k] = planes[k].reason == Reason::kNone ? Reason::kMask : planes[k].reason;
        }
        BS_RETURN_IF_ERROR(fba::EncodeFapPlanes(o, faces, fap_force, &fap_planes, &out.face_recon));
        bool grew = false;
        for (size_t k = 1; k < n && body; ++k) {
          if (fap_planes[k].intra && !planes[k].intra) {
            both[k] = fap_planes[k].reason;
            grew = true;
          }
        }
        if (!grew) break;
      }
      if (face && !body) {
        planes = std::move(fap_planes);
        out.recon.assign(n, BapFrame{});
        for (size_t k = 0; k < n; ++k) out.recon[k].number = numbers[k];
      } else if (face) {
        for (size_t k = 0; k < n; ++k) {
          Plane& p = planes[k];
          p.seg_start += fap_planes[k].data.size();
          p.data.insert(p.data.begin(), fap_planes[k].data.begin(), fap_planes[k].data.end());
        }
      }
    }
    for (size_t k = 0; k < n; ++k) planes[k].skip = k + 1 < n ? frames[k + 1].number - frames[k].number - 1 : 0;
    // start-code emulation and the lost last frame: fixed point over the assembled stream
    std::vector<bool> psc(n, false);
    bool explicit_last = false;
    Assembly a;
    for (int it = 0; it < 4 * static_cast<int>(n) + 8; ++it) {
      a = Assemble(planes, object_mask, psc, explicit_last, rate, sixteenths);
      bool changed = false;
      uint32_t v = 0;
      if (!psc[0] && Peek32(a.bits, Slot(32), &v) && (v == kFbaPlaneStartCode || v == kFbaPlaneStartCodeOld)) {
        psc[0] = changed = true;
      }
      for (size_t k = 0; k + 1 < n && !changed; ++k) {
        const size_t s = Slot(a.frame_end[k]);
        if (psc[k + 1] || !Peek32(a.bits, s, &v) || !IsBoundaryCode(v)) continue;
        if (k + 2 == n && v == kFbaEndCode && s == Slot(a.frame_end[k + 1]) && !explicit_last) {
          explicit_last = true;  // §21.4: the real end code, reached too early
        } else {
          psc[k + 1] = true;     // §21.5: emulation inside the next frame
        }
        changed = true;
      }
      if (!changed) break;
    }
    // the 14-bit rewind edge (§21.6): a zero run that crosses a segment end
    bool reencode = false;
    int hazards = 0;
    for (size_t k = 0; k < n && !o.dct; ++k) {  // DCT planes have no arithmetic-coded segment
      if (!RewindHazard(a.bits, a.seg_begin[k], a.frame_end[k])) continue;
      if (k + 1 < n && !planes[k + 1].intra && round < 8) {
        force[k + 1] = Reason::kRewind;
        reencode = true;
      } else {
        ++hazards;
      }
    }
    if (reencode) continue;
    stats.planes = static_cast<int>(n);
    for (const Plane& p : planes) {
      if (!p.intra) continue;
      ++stats.intra_frames;
      switch (p.reason) {
        case Reason::kFirst: ++stats.intra_first; break;
        case Reason::kMask: ++stats.intra_mask_change; break;
        case Reason::kRange: ++stats.intra_forced_range; break;
        case Reason::kPeriod: ++stats.intra_period; break;
        case Reason::kRewind: ++stats.intra_rewind_guard; break;
        case Reason::kNone: break;
      }
    }
    for (bool b : psc) stats.plane_start_codes += b ? 1 : 0;
    stats.explicit_last_skip = explicit_last ? 1 : 0;
    stats.rewind_hazards_left = hazards;
    stats.bits = a.bits.size();
    out.bytes.assign(a.bits.size() / 8, 0);
    for (size_t i = 0; i < a.bits.size(); ++i) out.bytes[i / 8] = static_cast<uint8_t>(out.bytes[i / 8] | (a.bits[i] << (7 - i % 8)));
    out.stats = stats;
    return out;
  }
}

}  // namespace bonestream::codec
