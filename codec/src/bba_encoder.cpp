// The BBA encoder (predictive mode): SPEC.md §5 and §7.
#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <unordered_map>

#include "bba_syntax.hpp"
#include "number_text.hpp"
#include "bonestream/codec/bba_dct.hpp"
#include "bonestream/codec/bba_stream.hpp"

namespace bonestream::codec {
namespace {

using bba::kMaxLevel;

bool IsAngleKey(uint32_t key) {
  if (key >= bba::kMuscleKeyBase) return false;
  const int c = static_cast<int>(key % 16u);
  return (c >= kRa && c <= kRc) || c == kSoAngle;
}

// The value a key names in a dense source frame; false when the frame lacks it.
bool ValueOf(const BbaSourceFrame& f, uint32_t key, double* out) {
  if (key < bba::kMuscleKeyBase) {
    const size_t b = key / 16u;
    if (b >= f.bones.size()) return false;
    *out = f.bones[b][key % 16u];
    return true;
  }
  const uint32_t m = (key - bba::kMuscleKeyBase) / 512u;
  const uint32_t v = (key - bba::kMuscleKeyBase) % 512u;
  if (m >= f.muscles.size()) return false;
  const MuscleValues& mv = f.muscles[m];
  const std::vector<double>& arr = v < 189u ? mv.control_points : v < 252u ? mv.weights : mv.knots;
  const size_t i = v < 189u ? v : v < 252u ? v - 189u : v - 252u;
  if (i >= arr.size()) return false;
  *out = arr[i];
  return true;
}

// A frame with its carried mask and levels, before entropy coding.
struct PlannedFrame {
  uint32_t frame_number = 0;
  uint32_t key_frame_index = 0;
  bool intra = false;
  BbaFrameMask mask;
  std::vector<uint32_t> keys;
  std::vector<int64_t> levels;
};

BbaFrameMask UnionMask(const std::vector<BbaSourceFrame>& frames, size_t begin, size_t end) {
  std::map<uint16_t, BoneMask> bones;
  std::map<uint16_t, MuscleMask> muscles;
  for (size_t f = begin; f < end; ++f) {
    for (const auto& e : frames[f].mask.bones) bones[e.bone] = static_cast<BoneMask>(bones[e.bone] | e.mask);
    for (const auto& e : frames[f].mask.muscles) {
      MuscleMask& m = muscles[e.muscle];
      m.num_control_points = e.mask.num_control_points;
      m.num_knots = e.mask.num_knots;
      m.control_points |= e.mask.control_points;
      m.weights |= e.mask.weights;
      m.knots |= e.mask.knots;
    }
  }
  BbaFrameMask u;
  for (const auto& [b, m] : bones) {
    if (m) u.bones.push_back({b, m});
  }
  for (const auto& [m, mm] : muscles) {
    if (mm.control_points || mm.weights || mm.knots) u.muscles.push_back({m, mm});
  }
  return u;
}

// The range [lo, hi] holding all but `tail` of the sorted values at each end, widened to
// contain 0 and capped to `max_span` levels.
LevelRange CoverRange(std::vector<int64_t> v, double tail, uint64_t max_span) {
  if (v.empty()) return {0, 0};
  std::sort(v.begin(), v.end());
  const size_t cut = static_cast<size_t>(std::floor(tail * static_cast<double>(v.size())));
  LevelRange r{v[cut], v[v.size() - 1 - cut]};
  r.min = std::min<int64_t>(r.min, 0);
  r.max = std::max<int64_t>(r.max, 0);
  while (r.span() > max_span) {
    // shrink the longer side towards 0
    if (-r.min > r.max) ++r.min; else --r.max;
  }
  return r;
}

// Restricts a mask to the keys in `keep` (bone components and whole muscle entries).
BbaFrameMask RestrictMask(const BbaFrameMask& mask, const std::unordered_map<uint32_t, bool>& keep) {
  BbaFrameMask out;
  for (const auto& e : mask.bones) {
    BoneMask m = 0;
    for (int c = 0; c < kBoneComponents; ++c) {
      const uint32_t key = static_cast<uint32_t>(e.bone) * 16u + static_cast<uint32_t>(c);
      auto it = keep.find(key);
      if ((e.mask & (1u << c)) && it != keep.end() && it->second) m = static_cast<BoneMask>(m | (1u << c));
    }
    if (m) out.bones.push_back({e.bone, m});
  }
  out.muscles = mask.muscles;  // muscle entries stay whole: their counts shape the curve
  return out;
}

void RecomputeLevels(PlannedFrame& f, const std::unordered_map<uint32_t, int64_t>& level_of) {
  f.keys = bba::ValueKeys(f.mask);
  f.levels.resize(f.keys.size());
  for (size_t i = 0; i < f.keys.size(); ++i) f.levels[i] = level_of.at(f.keys[i]);
}

void OptimizeMasks(std::vector<PlannedFrame>& planned, size_t begin, size_t end) {
  PlannedFrame& intra = planned[begin];
  std::unordered_map<uint32_t, int64_t> intra_level;
  for (size_t i = 0; i < intra.keys.size(); ++i) intra_level[intra.keys[i]] = intra.levels[i];
  std::unordered_map<uint32_t, bool> changes;  // key -> differs from its intra level somewhere
  for (size_t f = begin + 1; f < end; ++f) {
    for (size_t i = 0; i < planned[f].keys.size(); ++i) {
      bool& c = changes[planned[f].keys[i]];
      c = c || planned[f].levels[i] != intra_level.at(planned[f].keys[i]);
    }
  }
  std::unordered_map<uint32_t, bool> keep_intra;
  for (size_t i = 0; i < intra.keys.size(); ++i) {
    keep_intra[intra.keys[i]] = intra.levels[i] != 0 || changes[intra.keys[i]] || intra.keys[i] >= bba::kMuscleKeyBase;
  }
  intra.mask = RestrictMask(intra.mask, keep_intra);
  RecomputeLevels(intra, intra_level);
  for (size_t f = begin + 1; f < end; ++f) {
    std::unordered_map<uint32_t, int64_t> level_of;
    for (size_t i = 0; i < planned[f].keys.size(); ++i) level_of[planned[f].keys[i]] = planned[f].levels[i];
    planned[f].mask = RestrictMask(planned[f].mask, changes);
    RecomputeLevels(planned[f], level_of);
  }
}

struct PeriodCode {
  std::vector<BbaAccessUnit> units;
  uint64_t bits = 0;
  size_t escapes = 0;
};

PeriodCode CodePeriod(const BbaHeader& h, const std::vector<PlannedFrame>& period, bba::ValueCoding coding) {
  const bool per_key_ranges = coding == bba::kCodingValueRanges;
  PeriodCode out;
  const PlannedFrame& intra = period.front();
  // positions of the intra keys; P frames look their keys up here
  std::unordered_map<uint32_t, size_t> position;
  for (size_t i = 0; i < intra.keys.size(); ++i) position[intra.keys[i]] = i;

  // per-key P ranges from the exact residuals of the period (prediction on levels)
  std::vector<LevelRange> key_ranges(intra.keys.size());
  if (per_key_ranges) {
    std::vector<bba::PredictedSlot> sim(intra.keys.size());
    std::vector<std::vector<int64_t>> residuals(intra.keys.size());
    for (size_t i = 0; i < intra.keys.size(); ++i) {
      sim[i].last = sim[i].before = intra.levels[i];
      sim[i].history = 1;
    }
    for (size_t f = 1; f < period.size(); ++f) {
      for (size_t i = 0; i < period[f].keys.size(); ++i) {
        bba::PredictedSlot& s = sim[position.at(period[f].keys[i])];
        residuals[position.at(period[f].keys[i])].push_back(period[f].levels[i] - s.Predict(h.prediction_order));
        s.Push(period[f].levels[i]);
      }
    }
    for (size_t i = 0; i < intra.keys.size(); ++i) key_ranges[i] = CoverRange(residuals[i], 0.0, 1024);
  } else {
    for (size_t i = 0; i < intra.keys.size(); ++i) {
      key_ranges[i] = h.ranges[static_cast<size_t>(bba::ClassOfKey(intra.keys[i]))].predicted;
    }
  }

  std::vector<bba::PredictedSlot> slots(intra.keys.size());
  bba::MagnitudeModels magnitude;
  if (coding == bba::kCodingMagnitude) magnitude.Reset();
  const BbaFrameMask* previous_mask = nullptr;
  for (const PlannedFrame& f : period) {
    BitWriter w;
    w.WriteBit(f.intra);
    w.WriteUe(f.key_frame_index);
    if (f.intra) {
      bba::WriteMask(w, h, f.mask);
      w.WriteBits(coding, 2);
      if (per_key_ranges) {
        for (const LevelRange& r : key_ranges) {
          w.WriteSe(static_cast<int32_t>(r.min));
          w.WriteUe(static_cast<uint32_t>(r.max - r.min));
        }
      }
    } else {
      const bool repeat = previous_mask && *previous_mask == f.mask;
      w.WriteBit(repeat);
      if (!repeat) bba::WriteMask(w, h, f.mask);
    }
    previous_mask = &f.mask;
    ArithEncoder e(&w);
    for (size_t i = 0; i < f.keys.size(); ++i) {
      const int64_t level = f.levels[i];
      if (f.intra) {
        bba::EncodeWide(e, level, h.ranges[static_cast<size_t>(bba::ClassOfKey(f.keys[i]))].intra);
        slots[i].Start(key_ranges[i], level);
        continue;
      }
      bba::PredictedSlot& s = slots[position.at(f.keys[i])];
      const int64_t residual = level - s.Predict(h.prediction_order);
      if (coding == bba::kCodingMagnitude) {
        s.magnitude_class = bba::EncodeMagnitude(e, magnitude.For(bba::ClassOfKey(f.keys[i]), s.magnitude_class), residual);
        s.Push(level);
        continue;
      }
      const int escape = static_cast<int>(s.range.span());
      const int symbol = s.range.Contains(residual) ? static_cast<int>(residual - s.range.min) : escape;
      e.EncodeSymbol(symbol, s.model);
      s.model.Update(symbol);
      if (symbol == escape) {
        bba::EncodeEscape(e, residual);
        ++out.escapes;
      }
      s.Push(level);
    }
    e.Flush();
    w.AlignZero();
    out.bits += w.bit_count();
    out.units.push_back({f.frame_number, f.intra, w.TakeBytes()});
  }
  return out;
}

}  // namespace

Result<std::vector<BbaAccessUnit>> BbaEncoder::Encode(BbaHeader* header, const std::vector<BbaSourceFrame>& frames) {
  stats_ = {};
  BbaHeader& h = *header;
  for (auto& r : h.ranges) r = {};
  BS_RETURN_IF_ERROR(h.Validate());
  if (h.mode == BbaCodingMode::kDct) {
    // DCT-HOOK: the DCT coding mode (bba_dct.hpp) plugs in here.
    return EncodeBbaDct(header, frames, options_, &stats_);
  }

  // 1. check the frames, unwrap angle tracks, plan periods and levels
  std::vector<PlannedFrame> planned(frames.size());
  std::vector<size_t> period_start;
  std::map<uint16_t, std::pair<int, int>> period_counts;  // muscle -> (control points, knots)
  uint32_t intra_frame_number = 0;
  for (size_t f = 0; f < frames.size(); ++f) {
    const BbaSourceFrame& src = frames[f];
    const std::string where = "frame " + std::to_string(src.frame_number) + ": ";
    if (f > 0 && src.frame_number <= frames[f - 1].frame_number) {
      return MakeError(ErrorCode::kInvalidArgument, where + "frame numbers must increase");
    }
    bool counts_changed = false;
    BS_RETURN_IF_ERROR(bba::CheckSourceFrame(h, src, where, period_counts, &counts_changed));
    const bool intra = f == 0 || src.force_intra || counts_changed ||
                       (h.intra_period > 0 && src.frame_number - intra_frame_number >= h.intra_period);
    if (intra) {
      period_start.push_back(f);
      intra_frame_number = src.frame_number;
      period_counts.clear();
    }
    for (const auto& e : src.mask.muscles) period_counts[e.muscle] = {e.mask.num_control_points, e.mask.num_knots};
    planned[f].frame_number = src.frame_number;
    planned[f].key_frame_index = f == 0 ? 0 : src.frame_number - frames[f - 1].frame_number - 1;
    planned[f].intra = intra;
  }
  period_start.push_back(frames.size());

  std::unordered_map<uint32_t, double> unwrap_previous;  // key -> previous unwrapped angle
  for (size_t p = 0; p + 1 < period_start.size(); ++p) {
    const size_t begin = period_start[p], end = period_start[p + 1];
    for (size_t f = begin; f < end; ++f) {
      PlannedFrame& pf = planned[f];
      pf.mask = f == begin ? UnionMask(frames, begin, end) : frames[f].mask;
      pf.keys = bba::ValueKeys(pf.mask);
      pf.levels.resize(pf.keys.size());
      for (size_t i = 0; i < pf.keys.size(); ++i) {
        double v = 0;
        if (!ValueOf(frames[f], pf.keys[i], &v)) {
          return MakeError(ErrorCode::kInvalidArgument, "frame " + std::to_string(pf.frame_number) +
                                                            ": a muscle's value arrays are shorter than its mask counts");
        }
        if (IsAngleKey(pf.keys[i])) {
          // unwrap: add multiples of 2 pi so that consecutive values differ by less than pi
          auto it = unwrap_previous.find(pf.keys[i]);
          if (it != unwrap_previous.end()) {
            v += 2 * std::numbers::pi * std::round((it->second - v) / (2 * std::numbers::pi));
          }
          unwrap_previous[pf.keys[i]] = v;
        }
        const double q = v / h.LevelStep(bba::ClassOfKey(pf.keys[i]));
        if (!std::isfinite(q) || std::fabs(q) > static_cast<double>(kMaxLevel)) {
          return MakeError(ErrorCode::kOutOfRange, "frame " + std::to_string(pf.frame_number) + ": value " + ShortNumber(v) +
                                                       " is more than 2^30 steps from 0; use a larger step or Q");
        }
        pf.levels[i] = std::llround(q);
      }
    }
  }

  // 1b. per period, drop the values that do not change (SPEC.md §7)
  if (!options_.keep_masks) {
    for (size_t p = 0; p + 1 < period_start.size(); ++p) OptimizeMasks(planned, period_start[p], period_start[p + 1]);
  }

  // 2. header ranges: intra ranges cover every level of the class; predicted ranges cover
  //    99% of the residuals (the rest escape)
  std::array<std::vector<int64_t>, kBbaClasses> residuals;
  std::array<LevelRange, kBbaClasses> intra_range;
  std::array<bool, kBbaClasses> seen{};
  for (size_t p = 0; p + 1 < period_start.size(); ++p) {
    std::unordered_map<uint32_t, bba::PredictedSlot> sim;
    for (size_t f = period_start[p]; f < period_start[p + 1]; ++f) {
      const PlannedFrame& pf = planned[f];
      for (size_t i = 0; i < pf.keys.size(); ++i) {
        const auto cls = static_cast<size_t>(bba::ClassOfKey(pf.keys[i]));
        if (!seen[cls]) intra_range[cls] = {pf.levels[i], pf.levels[i]};
        seen[cls] = true;
        intra_range[cls].min = std::min(intra_range[cls].min, pf.levels[i]);
        intra_range[cls].max = std::max(intra_range[cls].max, pf.levels[i]);
        bba::PredictedSlot& s = sim[pf.keys[i]];
        if (pf.intra) {
          s.last = s.before = pf.levels[i];
          s.history = 1;
        } else {
          residuals[cls].push_back(pf.levels[i] - s.Predict(h.prediction_order));
          s.Push(pf.levels[i]);
        }
      }
    }
  }
  for (int c = 0; c < kBbaClasses; ++c) {
    h.ranges[static_cast<size_t>(c)].intra = intra_range[static_cast<size_t>(c)];
    h.ranges[static_cast<size_t>(c)].predicted = CoverRange(residuals[static_cast<size_t>(c)], 0.005, 4095);
  }

  // 3. entropy coding, period by period, with the cheaper of the two range choices
  std::vector<BbaAccessUnit> units;
  units.reserve(frames.size());
  for (size_t p = 0; p + 1 < period_start.size(); ++p) {
    const std::vector<PlannedFrame> period(planned.begin() + static_cast<std::ptrdiff_t>(period_start[p]),
                                           planned.begin() + static_cast<std::ptrdiff_t>(period_start[p + 1]));
    PeriodCode best = CodePeriod(h, period, bba::kCodingClassRanges);
    if (!options_.header_ranges_only && period.size() > 1) {
      for (bba::ValueCoding c : {bba::kCodingValueRanges, bba::kCodingMagnitude}) {
        PeriodCode other = CodePeriod(h, period, c);
        if (other.bits < best.bits) best = std::move(other);
      }
    }
    stats_.intra_frames += 1;
    stats_.predicted_frames += period.size() - 1;
    stats_.escapes += best.escapes;
    stats_.bits += best.bits;
    for (auto& u : best.units) units.push_back(std::move(u));
  }
  return units;
}

}  // namespace bonestream::codec
