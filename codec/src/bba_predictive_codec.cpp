// The predictive coding mode's encoder/decoder pair: SPEC.md §5 (syntax), §6 (decoding),
// §7 (encoder choices). The encoder takes frames one at a time (BbaModeEncoder).
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numbers>
#include <unordered_map>

#include "bba_fast_values.hpp"
#include "bba_frame_interpolator.hpp"
#include "bba_syntax.hpp"
#include "number_text.hpp"
#include "bonestream/codec/bba_mode_codec.hpp"
#include "bonestream/codec/bba_stream.hpp"
#include "bonestream/codec/bit_reader.hpp"

namespace bonestream::codec {
namespace {

using bba::kMaxLevel;

using bba::IsAngleKey;
using bba::ValueOf;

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
// [lo, hi] widened to hold 0, then narrowed towards 0 to at most max_span levels.
LevelRange CoverSpan(int64_t lo, int64_t hi, uint64_t max_span) {
  LevelRange r{lo, hi};
  r.min = std::min<int64_t>(r.min, 0);
  r.max = std::max<int64_t>(r.max, 0);
  while (r.span() > max_span) {
    // shrink the longer side towards 0
    if (-r.min > r.max) ++r.min; else --r.max;
  }
  return r;
}

LevelRange CoverRange(std::vector<int64_t> v, double tail, uint64_t max_span) {
  if (v.empty()) return {0, 0};
  std::sort(v.begin(), v.end());
  const size_t cut = static_cast<size_t>(std::floor(tail * static_cast<double>(v.size())));
  return CoverSpan(v[cut], v[v.size() - 1 - cut], max_span);
}

// The same range from a histogram (level -> count) of the values: the order statistics the
// sorted vector would give.
LevelRange CoverRange(const std::map<int64_t, uint64_t>& histogram, double tail, uint64_t max_span) {
  uint64_t total = 0;
  for (const auto& [level, count] : histogram) total += count;
  if (total == 0) return {0, 0};
  const auto cut = static_cast<uint64_t>(std::floor(tail * static_cast<double>(total)));
  auto at = [&](uint64_t rank) {  // the value at position `rank` of the sorted values
    for (const auto& [level, count] : histogram) {
      if (rank < count) return level;
      rank -= count;
    }
    return histogram.rbegin()->first;
  };
  return CoverSpan(at(cut), at(total - 1 - cut), max_span);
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

// Codes the frames of one intra period one at a time (SPEC.md §5): Begin with the intra
// frame's keys, then Code every frame of the period in order (the intra frame first).
class PeriodCoder {
 public:
  // `chain`: under entropy_coder 2, the rANS states run through the whole period (its units
  // are completed by FinishChain); otherwise (and always under low latency) every unit's
  // segment is complete when Code returns.
  void Begin(const BbaHeader& h, const PlannedFrame& intra, bba::ValueCoding coding, std::vector<LevelRange> key_ranges,
             bool chain = false) {
    h_ = &h;
    coding_ = coding;
    chain_ = chain && h.entropy_coder == BbaEntropyCoder::kRansChained;
    pending_.clear();
    key_ranges_ = std::move(key_ranges);
    position_.clear();
    for (size_t i = 0; i < intra.keys.size(); ++i) position_[intra.keys[i]] = i;
    slots_.assign(intra.keys.size(), bba::PredictedSlot{});
    if (IsRans(h.entropy_coder)) {
      fast_.Begin(intra.keys.size(), coding);
    } else if (coding == bba::kCodingMagnitude) {
      magnitude_.Reset();
    }
    have_previous_mask_ = false;
  }

  // A chained period (Begin with chain): codes the recorded segments of units[first ..]
  // (the units Code gave, in order) last first, each from the next one's initial states
  // (SPEC.md §10.2), appends them to the units, clears carry_states in the last unit, and
  // adds their bits to *bits.
  // `max_units` > 0: a chain runs through at most that many units (unit k of the period
  // starts one explicitly when k is a multiple of it).
  void FinishChain(std::vector<BbaAccessUnit>& units, size_t first, uint32_t max_units, uint64_t* bits) {
    uint32_t states[kRansStates] = {kRansLow, kRansLow};
    std::vector<uint8_t> segment;
    auto starts_chain = [&](size_t k) { return k == 0 || (max_units > 0 && k % max_units == 0); };
    for (size_t k = pending_.size(); k-- > 0;) {
      Pending& p = pending_[k];
      std::vector<uint8_t>& bytes = units[first + k].bytes;
      if (k + 1 == pending_.size() || starts_chain(k + 1)) {  // the last unit of a chain
        bytes[p.carry_bit / 8] = static_cast<uint8_t>(bytes[p.carry_bit / 8] & ~(0x80u >> (p.carry_bit % 8)));
        states[0] = states[1] = kRansLow;
      }
      segment.clear();
      p.encoder.FinishChained(states, starts_chain(k), &segment);
      bytes.insert(bytes.end(), segment.begin(), segment.end());
      *bits += segment.size() * 8;
    }
    pending_.clear();
  }
  bool Carries(uint32_t key) const { return position_.count(key) != 0; }

  BbaAccessUnit Code(const PlannedFrame& f, uint64_t* bits, size_t* escapes) {
    const BbaHeader& h = *h_;
    BitWriter w;
    w.WriteBit(f.intra);
    w.WriteUe(f.key_frame_index);
    if (f.intra) {
      bba::WriteMask(w, h, f.mask);
      w.WriteBits(coding_, 2);
      if (coding_ == bba::kCodingValueRanges) {
        for (const LevelRange& r : key_ranges_) {
          w.WriteSe(static_cast<int32_t>(r.min));
          w.WriteUe(static_cast<uint32_t>(r.max - r.min));
        }
      }
    } else {
      const bool repeat = have_previous_mask_ && previous_mask_ == f.mask;
      w.WriteBit(repeat);
      if (!repeat) bba::WriteMask(w, h, f.mask);
    }
    previous_mask_ = f.mask;
    have_previous_mask_ = true;
    if (IsRans(h.entropy_coder)) {
      CodeFast(f, w);
      *bits += w.bit_count();
      return {f.frame_number, f.intra, w.TakeBytes()};
    }
    ArithEncoder e(&w);
    for (size_t i = 0; i < f.keys.size(); ++i) {
      const int64_t level = f.levels[i];
      if (f.intra) {
        bba::EncodeWide(e, level, h.ranges[static_cast<size_t>(bba::ClassOfKey(f.keys[i]))].intra);
        slots_[i].Start(key_ranges_[i], level);
        continue;
      }
      bba::PredictedSlot& s = slots_[position_.at(f.keys[i])];
      const int64_t residual = level - s.Predict(h.prediction_order);
      if (coding_ == bba::kCodingMagnitude) {
        s.magnitude_class = bba::EncodeMagnitude(e, magnitude_.For(bba::ClassOfKey(f.keys[i]), s.magnitude_class), residual);
        s.Push(level);
        continue;
      }
      const int escape = static_cast<int>(s.range.span());
      const int symbol = s.range.Contains(residual) ? static_cast<int>(residual - s.range.min) : escape;
      e.EncodeSymbol(symbol, s.model);
      s.model.Update(symbol);
      if (symbol == escape) {
        bba::EncodeEscape(e, residual);
        ++*escapes;
      }
      s.Push(level);
    }
    e.Flush();
    w.AlignZero();
    *bits += w.bit_count();
    return {f.frame_number, f.intra, w.TakeBytes()};
  }

 private:
  // values() under the rANS coder (SPEC.md §10.3): carry_states under entropy_coder 2, byte
  // aligned, one rANS segment (in a chain: recorded, coded by FinishChain).
  void CodeFast(const PlannedFrame& f, BitWriter& w) {
    const uint64_t carry_bit = w.bit_count();
    if (h_->entropy_coder == BbaEntropyCoder::kRansChained) w.WriteBit(chain_);  // the last unit's is cleared by FinishChain
    w.AlignZero();
    classes_.resize(f.keys.size());
    slot_of_.resize(f.keys.size());
    for (size_t i = 0; i < f.keys.size(); ++i) {
      classes_[i] = bba::ClassOfKey(f.keys[i]);
      slot_of_[i] = position_.at(f.keys[i]);
    }
    RansEncoder e;
    if (f.intra) {
      fast_.EncodeIntra(e, *h_, classes_.data(), f.levels.data(), f.keys.size());
    } else {
      fast_.EncodePredicted(e, h_->prediction_order, classes_.data(), slot_of_.data(), f.levels.data(), f.keys.size());
    }
    if (chain_) {
      pending_.push_back({std::move(e), carry_bit});
      return;
    }
    std::vector<uint8_t> bytes;
    e.Finish(&bytes);
    w.WriteBytes(bytes.data(), bytes.size());
  }

  const BbaHeader* h_ = nullptr;
  bba::FastValueCoder fast_;
  // a chained period: the recorded segment of every unit coded so far, and where its
  // carry_states bit is
  struct Pending {
    RansEncoder encoder;
    uint64_t carry_bit;
  };
  bool chain_ = false;
  std::vector<Pending> pending_;
  std::vector<int> classes_;
  std::vector<size_t> slot_of_;
  bba::ValueCoding coding_ = bba::kCodingClassRanges;
  std::vector<LevelRange> key_ranges_;
  std::unordered_map<uint32_t, size_t> position_;
  std::vector<bba::PredictedSlot> slots_;
  bba::MagnitudeModels magnitude_;
  BbaFrameMask previous_mask_;
  bool have_previous_mask_ = false;
};

// The P ranges of the intra frame's keys: per-key ranges from the exact residuals of the
// period (prediction on levels) for value-range coding, the header's class ranges otherwise.
std::vector<LevelRange> KeyRanges(const BbaHeader& h, const std::vector<PlannedFrame>& period, bba::ValueCoding coding) {
  const PlannedFrame& intra = period.front();
  std::vector<LevelRange> key_ranges(intra.keys.size());
  if (coding != bba::kCodingValueRanges) {
    for (size_t i = 0; i < intra.keys.size(); ++i) {
      key_ranges[i] = h.ranges[static_cast<size_t>(bba::ClassOfKey(intra.keys[i]))].predicted;
    }
    return key_ranges;
  }
  std::unordered_map<uint32_t, size_t> position;
  for (size_t i = 0; i < intra.keys.size(); ++i) position[intra.keys[i]] = i;
  std::vector<bba::PredictedSlot> sim(intra.keys.size());
  std::vector<std::vector<int64_t>> residuals(intra.keys.size());
  for (size_t i = 0; i < intra.keys.size(); ++i) {
    sim[i].last = sim[i].before = intra.levels[i];
    sim[i].history = 1;
  }
  for (size_t f = 1; f < period.size(); ++f) {
    for (size_t i = 0; i < period[f].keys.size(); ++i) {
      const size_t at = position.at(period[f].keys[i]);
      residuals[at].push_back(period[f].levels[i] - sim[at].Predict(h.prediction_order));
      sim[at].Push(period[f].levels[i]);
    }
  }
  for (size_t i = 0; i < intra.keys.size(); ++i) key_ranges[i] = CoverRange(residuals[i], 0.0, 1024);
  return key_ranges;
}

PeriodCode CodePeriod(const BbaHeader& h, const std::vector<PlannedFrame>& period, bba::ValueCoding coding,
                      const BbaEncoderOptions& options) {
  PeriodCode out;
  PeriodCoder coder;
  coder.Begin(h, period.front(), coding, KeyRanges(h, period, coding), true);
  for (const PlannedFrame& f : period) out.units.push_back(coder.Code(f, &out.bits, &out.escapes));
  coder.FinishChain(out.units, 0, options.rans_chain_units, &out.bits);
  return out;
}

// The value coding of a live low-latency stream (one frame at a time: no choice).
bba::ValueCoding LiveCoding(const BbaHeader& h) {
  return IsRans(h.entropy_coder) ? bba::kCodingMagnitude : bba::kCodingClassRanges;
}

// The cheapest of the value codings for a whole period (SPEC.md §7; §10.4 for rANS).
PeriodCode CodePeriodBest(const BbaHeader& h, const std::vector<PlannedFrame>& period, const BbaEncoderOptions& options) {
  if (IsRans(h.entropy_coder)) {
    PeriodCode best = CodePeriod(h, period, bba::kCodingMagnitude, options);
    if (period.size() > 1) {
      PeriodCode other = CodePeriod(h, period, bba::kCodingMagnitudePerValue, options);
      if (other.bits < best.bits) best = std::move(other);
    }
    return best;
  }
  PeriodCode best = CodePeriod(h, period, bba::kCodingClassRanges, options);
  if (!options.header_ranges_only && period.size() > 1) {
    for (bba::ValueCoding c : {bba::kCodingValueRanges, bba::kCodingMagnitude}) {
      PeriodCode other = CodePeriod(h, period, c, options);
      if (other.bits < best.bits) best = std::move(other);
    }
  }
  return best;
}

// Checks the frames as they come and says which ones start an intra period.
struct PeriodTracker {
  std::map<uint16_t, std::pair<int, int>> counts;  // muscle -> (control points, knots)
  bool have_frame = false;
  uint32_t last_frame = 0;
  uint32_t intra_frame = 0;

  // Fills the frame's number, KeyFrameIndex and intra flag.
  Status Next(const BbaHeader& h, const BbaSourceFrame& src, bool force_intra, PlannedFrame* pf) {
    const std::string where = "frame " + std::to_string(src.frame_number) + ": ";
    if (have_frame && src.frame_number <= last_frame) return MakeError(ErrorCode::kInvalidArgument, where + "frame numbers must increase");
    bool counts_changed = false;
    BS_RETURN_IF_ERROR(bba::CheckSourceFrame(h, src, where, counts, &counts_changed));
    const bool intra = !have_frame || src.force_intra || force_intra || counts_changed ||
                       (h.intra_period > 0 && src.frame_number - intra_frame >= h.intra_period);
    if (intra) {
      intra_frame = src.frame_number;
      counts.clear();
    }
    for (const auto& e : src.mask.muscles) counts[e.muscle] = {e.mask.num_control_points, e.mask.num_knots};
    pf->frame_number = src.frame_number;
    pf->key_frame_index = have_frame ? src.frame_number - last_frame - 1 : 0;
    pf->intra = intra;
    have_frame = true;
    last_frame = src.frame_number;
    return Status::Ok();
  }
};

// The levels of the keys of pf->mask in the source frame (angles unwrapped).
Status PlanLevels(const BbaHeader& h, const BbaSourceFrame& src, std::map<uint32_t, double>& unwrap, PlannedFrame* pf) {
  pf->keys = bba::ValueKeys(pf->mask);
  pf->levels.resize(pf->keys.size());
  for (size_t i = 0; i < pf->keys.size(); ++i) {
    double v = 0;
    if (!ValueOf(src, pf->keys[i], &v)) {
      return MakeError(ErrorCode::kInvalidArgument, "frame " + std::to_string(pf->frame_number) +
                                                        ": a muscle's value arrays are shorter than its mask counts");
    }
    if (IsAngleKey(pf->keys[i])) v = bba::Unwrap(unwrap, pf->keys[i], v);
    const double q = v / bba::KeyStep(h, pf->keys[i]);
    if (!std::isfinite(q) || std::fabs(q) > static_cast<double>(kMaxLevel)) {
      return MakeError(ErrorCode::kOutOfRange, "frame " + std::to_string(pf->frame_number) + ": value " + ShortNumber(v) +
                                                   " is more than 2^30 steps from 0; use a larger step or Q");
    }
    pf->levels[i] = std::llround(q);
  }
  return Status::Ok();
}

// Plans a buffered period: the intra frame carries the union of the period's masks.
Status PlanPeriod(const BbaHeader& h, const std::vector<BbaSourceFrame>& frames, size_t begin, size_t end,
                  std::map<uint32_t, double>& unwrap, const BbaEncoderOptions& options, std::vector<PlannedFrame>* planned) {
  for (size_t f = begin; f < end; ++f) {
    PlannedFrame& pf = (*planned)[f];
    pf.mask = f == begin ? UnionMask(frames, begin, end) : frames[f].mask;
    BS_RETURN_IF_ERROR(PlanLevels(h, frames[f], unwrap, &pf));
  }
  if (!options.keep_masks) OptimizeMasks(*planned, begin, end);
  return Status::Ok();
}

class PredictiveEncoder final : public BbaModeEncoder {
 public:
  BbaCodingMode mode() const override { return BbaCodingMode::kPredictive; }
  const BbaHeader& header() const override { return h_; }
  const BbaEncodeStats& stats() const override { return stats_; }

  Status Start(const BbaHeader& header, const BbaEncoderOptions& options) override {
    return StartCoding(header, options, false);
  }

  Status StartWithRanges(const BbaHeader& header, const BbaEncoderOptions& options) override {
    BbaEncoderOptions o = options;
    o.latency = BbaLatency::kNormal;  // the scanned ranges are those of the whole-clip coder
    return StartCoding(header, o, true);
  }

  // Pass 1 of a whole clip, frame by frame: the periods planned as the coder will plan them,
  // the intra levels and predicted residuals of every class counted (SPEC.md §7).
  Status StartScan(const BbaHeader& header, const BbaEncoderOptions& options) override {
    scan_ = {};
    scan_.h = header;
    for (auto& r : scan_.h.ranges) r = {};
    BS_RETURN_IF_ERROR(scan_.h.Validate());
    scan_options_ = options;
    scanning_ = true;
    return Status::Ok();
  }

  Status ScanFrame(const BbaSourceFrame& frame) override {
    if (!scanning_) return MakeError(ErrorCode::kInvalidArgument, "BbaEncoder::ScanFrame before BeginScan");
    PlannedFrame pf;
    BS_RETURN_IF_ERROR(scan_.tracker.Next(scan_.h, frame, false, &pf));
    if (pf.intra && !scan_.period.empty()) BS_RETURN_IF_ERROR(ScanPeriod());
    scan_.period.push_back(frame);
    scan_.planned.push_back(std::move(pf));
    return Status::Ok();
  }

  // 2. header ranges: intra ranges cover every level of the class; predicted ranges cover
  //    99% of the residuals (the rest escape)
  Result<BbaHeader> FinishScan() override {
    if (!scanning_) return MakeError(ErrorCode::kInvalidArgument, "BbaEncoder::FinishScan before BeginScan");
    if (!scan_.period.empty()) BS_RETURN_IF_ERROR(ScanPeriod());
    scanning_ = false;
    BbaHeader h = scan_.h;
    for (int c = 0; c < kBbaClasses; ++c) {
      h.ranges[static_cast<size_t>(c)].intra = scan_.intra_range[static_cast<size_t>(c)];
      h.ranges[static_cast<size_t>(c)].predicted = CoverRange(scan_.residuals[static_cast<size_t>(c)], 0.005, 4095);
    }
    scan_ = {};
    return h;
  }

 private:
  Status StartCoding(const BbaHeader& header, const BbaEncoderOptions& options, bool header_ranges) {
    h_ = header;
    options_ = options;
    stats_ = {};
    // A live stream's header goes out before any frame is seen: every intra level is
    // codable, and the predicted class ranges are a fixed set (SPEC.md §7.1).
    for (auto& r : h_.ranges) {
      if (header_ranges) break;
      r.intra = {-kMaxLevel, kMaxLevel};
      r.predicted = {-kLivePredictedRange, kLivePredictedRange};
    }
    BS_RETURN_IF_ERROR(h_.Validate());
    if (h_.mode != BbaCodingMode::kPredictive) return MakeError(ErrorCode::kInvalidArgument, "the predictive encoder got a DCT header");
    tracker_ = {};
    unwrap_.clear();
    period_.clear();
    planned_.clear();
    started_ = true;
    return Status::Ok();
  }

 public:
  Status PushFrame(const BbaSourceFrame& frame, std::vector<BbaAccessUnit>* out) override {
    if (!started_) return MakeError(ErrorCode::kInvalidArgument, "BbaEncoder::PushFrame before Start");
    PlannedFrame pf;
    bool force = false;
    if (options_.latency == BbaLatency::kLow && tracker_.have_frame) {
      // a predicted frame may carry only keys of its intra frame
      for (uint32_t key : bba::ValueKeys(frame.mask)) force = force || !coder_.Carries(key);
    }
    BS_RETURN_IF_ERROR(tracker_.Next(h_, frame, force, &pf));
    if (options_.latency == BbaLatency::kLow) {
      pf.mask = frame.mask;
      BS_RETURN_IF_ERROR(PlanLevels(h_, frame, unwrap_, &pf));
      if (pf.intra) coder_.Begin(h_, pf, LiveCoding(h_), KeyRanges(h_, {pf}, LiveCoding(h_)));
      size_t escapes = 0;
      out->push_back(coder_.Code(pf, &stats_.bits, &escapes));
      stats_.escapes += escapes;
      (pf.intra ? stats_.intra_frames : stats_.predicted_frames) += 1;
      return Status::Ok();
    }
    if (pf.intra && !period_.empty()) BS_RETURN_IF_ERROR(CodeBuffered(out));
    period_.push_back(frame);
    planned_.push_back(std::move(pf));
    return Status::Ok();
  }

  Status Finish(std::vector<BbaAccessUnit>* out) override {
    if (!started_) return MakeError(ErrorCode::kInvalidArgument, "BbaEncoder::Finish before Start");
    if (!period_.empty()) BS_RETURN_IF_ERROR(CodeBuffered(out));
    started_ = false;
    return Status::Ok();
  }

  // The two passes of a whole clip: the ranges from every frame, then the periods coded.
  Result<std::vector<BbaAccessUnit>> EncodeClip(BbaHeader* header, const std::vector<BbaSourceFrame>& frames,
                                                const BbaEncoderOptions& options) override {
    BS_RETURN_IF_ERROR(StartScan(*header, options));
    for (const auto& f : frames) BS_RETURN_IF_ERROR(ScanFrame(f));
    BS_ASSIGN_OR_RETURN(const BbaHeader scanned, FinishScan());
    BS_RETURN_IF_ERROR(StartWithRanges(scanned, options));
    std::vector<BbaAccessUnit> units;
    units.reserve(frames.size());
    for (const auto& f : frames) BS_RETURN_IF_ERROR(PushFrame(f, &units));
    BS_RETURN_IF_ERROR(Finish(&units));
    *header = h_;
    return units;
  }

 private:
  static constexpr int64_t kLivePredictedRange = 31;

  void Emit(PeriodCode code, size_t frames, std::vector<BbaAccessUnit>* out) {
    stats_.intra_frames += 1;
    stats_.predicted_frames += frames - 1;
    stats_.escapes += code.escapes;
    stats_.bits += code.bits;
    for (auto& u : code.units) out->push_back(std::move(u));
  }

  // latency normal: code the buffered period with the cheapest value coding
  Status CodeBuffered(std::vector<BbaAccessUnit>* out) {
    BS_RETURN_IF_ERROR(PlanPeriod(h_, period_, 0, period_.size(), unwrap_, options_, &planned_));
    Emit(CodePeriodBest(h_, planned_, options_), planned_.size(), out);
    period_.clear();
    planned_.clear();
    return Status::Ok();
  }

  // One planned period of the scan: its class level ranges and residuals counted.
  Status ScanPeriod() {
    BS_RETURN_IF_ERROR(PlanPeriod(scan_.h, scan_.period, 0, scan_.period.size(), scan_.unwrap, scan_options_, &scan_.planned));
    std::unordered_map<uint32_t, bba::PredictedSlot> sim;
    for (const PlannedFrame& pf : scan_.planned) {
      for (size_t i = 0; i < pf.keys.size(); ++i) {
        const auto cls = static_cast<size_t>(bba::ClassOfKey(pf.keys[i]));
        LevelRange& range = scan_.intra_range[cls];
        if (!scan_.seen[cls]) range = {pf.levels[i], pf.levels[i]};
        scan_.seen[cls] = true;
        range.min = std::min(range.min, pf.levels[i]);
        range.max = std::max(range.max, pf.levels[i]);
        bba::PredictedSlot& slot = sim[pf.keys[i]];
        if (pf.intra) {
          slot.last = slot.before = pf.levels[i];
          slot.history = 1;
        } else {
          ++scan_.residuals[cls][pf.levels[i] - slot.Predict(scan_.h.prediction_order)];
          slot.Push(pf.levels[i]);
        }
      }
    }
    scan_.period.clear();
    scan_.planned.clear();
    return Status::Ok();
  }

  struct Scan {
    BbaHeader h;
    PeriodTracker tracker;
    std::map<uint32_t, double> unwrap;
    std::vector<BbaSourceFrame> period;
    std::vector<PlannedFrame> planned;
    std::array<std::map<int64_t, uint64_t>, kBbaClasses> residuals;  // level -> count
    std::array<LevelRange, kBbaClasses> intra_range{};
    std::array<bool, kBbaClasses> seen{};
  };
  Scan scan_;
  BbaEncoderOptions scan_options_;
  bool scanning_ = false;

  BbaHeader h_;
  BbaEncoderOptions options_;
  BbaEncodeStats stats_;
  bool started_ = false;
  PeriodTracker tracker_;
  std::map<uint32_t, double> unwrap_;
  std::vector<BbaSourceFrame> period_;  // latency normal: the running period's frames
  std::vector<PlannedFrame> planned_;
  PeriodCoder coder_;  // latency low
};
// The predictive decoder (SPEC.md §5, §6): closed-loop prediction on levels, key-frame
// interpolation for KeyFrameIndex gaps.
class PredictiveDecoder final : public BbaModeDecoder {
 public:
  std::unique_ptr<BbaModeDecoder> Clone() const override { return std::make_unique<PredictiveDecoder>(*this); }
  BbaCodingMode mode() const override { return BbaCodingMode::kPredictive; }
  bool synchronized() const override { return have_intra_; }
  const BbaDecodedFrame& state() const override { return current_; }

  Status Init(const BbaHeader& header) override {
    BS_RETURN_IF_ERROR(header.Validate());
    header_ = header;
    current_.bones.assign(header_.bones.size(), BoneValues{});
    current_.muscles.assign(header_.muscles.size(), MuscleValues{});
    Resync();
    return Status::Ok();
  }

  void Resync() override {
    have_intra_ = false;
    have_previous_ = false;
    carried_ = false;
  }

  Result<BbaUnitSummary> Inspect(const BbaUnitView& unit) const override {
    BbaUnitSummary out;
    out.bits = static_cast<uint64_t>(unit.size) * 8;
    BitReader r(unit.data, unit.size);
    BS_ASSIGN_OR_RETURN(out.intra, r.ReadBit());
    BS_ASSIGN_OR_RETURN(out.key_frame_index, r.ReadUe());
    out.frames = 1 + out.key_frame_index;
    if (!out.intra) {
      BS_ASSIGN_OR_RETURN(out.mask_repeat, r.ReadBit());
    }
    if (out.intra || !out.mask_repeat) {
      BS_ASSIGN_OR_RETURN(out.mask, bba::ReadMask(r, header_));
      out.has_mask = true;
    }
    if (out.intra) {
      BS_ASSIGN_OR_RETURN(out.value_coding, r.ReadBits(2));
    }
    return out;
  }

  Status Decode(const BbaUnitView& unit, BbaFrameQueue* out) override;
  BbaDecodeEvents events() const override { return events_; }

 private:
  bool fast() const { return IsRans(header_.entropy_coder); }
  Status DecodeArith(BitReader& r, bool intra, bool per_key_ranges);
  Status DecodeFast(BitReader& r, const BbaUnitView& unit, bool intra);
  // The decoded levels into current_: value = level * step (SPEC.md §6.2). Bone values go
  // straight to their component (key = bone * 16 + component); muscles by key.
  void StoreValues(const BbaFrameMask& mask) {
    BoneValues* bones = current_.bones.data();
    const uint32_t* keys = keys_.data();
    const int64_t* levels = levels_.data();
    const double* steps = steps_.data();
    if (have_values_) {
      const double* values = values_.data();
      for (size_t i = 0; i < bone_keys_; ++i) bones[keys[i] >> 4][keys[i] & 15u] = values[i];
    } else {
      for (size_t i = 0; i < bone_keys_; ++i) bones[keys[i] >> 4][keys[i] & 15u] = static_cast<double>(levels[i]) * steps[i];
    }
    if (mask.muscles.empty()) return;
    bba::SizeMuscles(current_, mask);
    for (size_t i = bone_keys_; i < keys_.size(); ++i) {
      bba::SetValue(current_, keys[i], have_values_ ? values_[i] : static_cast<double>(levels[i]) * steps[i]);
    }
  }

  BbaHeader header_;
  BbaDecodeEvents events_;
  bool have_intra_ = false;
  bool have_previous_ = false;
  uint32_t last_frame_number_ = 0;
  BbaFrameMask previous_mask_;
  BbaFrameMask mask_;                // scratch: the mask being read
  std::vector<uint32_t> keys_;       // of previous_mask_, in mask order
  std::vector<int> classes_;         // class of each key
  std::vector<double> steps_;        // level step of each key
  size_t bone_keys_ = 0;             // keys_[0 .. bone_keys_) are bone values
  std::vector<double> values_;       // scratch: level * step of each key (rANS predicted frames)
  std::vector<bba::FastValueKey> fast_keys_;  // slot, class models, step of each key (rANS)
  bool have_values_ = false;         // values_ holds this frame's values
  std::vector<size_t> slot_of_;      // slot of each key
  std::vector<int64_t> levels_;      // scratch
  std::vector<LevelRange> key_ranges_;  // scratch
  std::unordered_map<uint32_t, size_t> position_;  // intra key -> slot
  std::vector<bba::PredictedSlot> slots_;
  BbaDecodedFrame current_;  // the state after the last key frame
  BbaDecodedFrame previous_;  // scratch: the state before it (interpolation)
  bba::ValueCoding coding_ = bba::kCodingClassRanges;
  bba::MagnitudeModels magnitude_;
  bba::FastValueCoder fast_;  // rANS coder state (SPEC.md §10)
  // entropy_coder 2: the last unit said carry_states = 1 and decoded without error; its
  // final states are carry_ (the next predicted unit's initial states, SPEC.md §10.2)
  bool carried_ = false;
  uint32_t carry_[kRansStates] = {0, 0};
  bba::FrameInterpolator interpolator_;  // scratch: a KeyFrameIndex gap (points into previous_, current_)
};

// values() through the FBA arithmetic coder (SPEC.md §5.4), and the padding after it.
Status PredictiveDecoder::DecodeArith(BitReader& r, bool intra, bool per_key_ranges) {
  ArithDecoder d(&r);
  Status st = d.StartSegment();
  if (!st.ok()) return st.error();
  for (size_t i = 0; i < keys_.size(); ++i) {
    const int cls = classes_[i];
    if (intra) {
      auto level = bba::DecodeWide(d, header_.ranges[static_cast<size_t>(cls)].intra);
      if (!level.ok()) return level.error();
      levels_[i] = *level;
      slots_[i].Start(per_key_ranges ? key_ranges_[i] : header_.ranges[static_cast<size_t>(cls)].predicted, *level);
      continue;
    }
    bba::PredictedSlot& slot = slots_[slot_of_[i]];
    int64_t residual;
    if (coding_ == bba::kCodingMagnitude) {
      int k = 0;
      auto res = bba::DecodeMagnitude(d, magnitude_.For(cls, slot.magnitude_class), &k);
      if (!res.ok()) return res.error();
      slot.magnitude_class = k;
      residual = *res;
    } else {
      auto symbol = d.DecodeSymbol(slot.model);
      if (!symbol.ok()) return symbol.error();
      if (slot.model.Update(*symbol)) {
        ++events_.rescales;
        if (slot.model.size() == kArithMaxSymbols) ++events_.rescales_max_alphabet;
      }
      if (*symbol == static_cast<int>(slot.range.span())) {
        auto esc = bba::DecodeEscape(d);
        if (!esc.ok()) return esc.error();
        residual = *esc;
        if (residual > 0) ++events_.escapes_positive;
        if (residual < 0) ++events_.escapes_negative;
      } else {
        residual = slot.range.min + *symbol;
      }
    }
    const int64_t level = slot.Predict(header_.prediction_order) + residual;
    if (level > bba::kMaxLevel || level < -bba::kMaxLevel) return MakeError(ErrorCode::kCorrupt, "a decoded level beyond 2^30");
    slot.Push(level);
    levels_[i] = level;
  }
  st = d.EndSegment();
  if (!st.ok()) return st.error();
  events_.coder.stuffing_bits += d.events().stuffing_bits;
  events_.coder.lookahead_zero_runs += d.events().lookahead_zero_runs;
  if (r.bits_left() >= 8) {
    return MakeError(ErrorCode::kCorrupt, r.Where() + std::to_string(r.bits_left()) + " bits of unexpected data after the frame");
  }
  auto pad = r.ReadBits(static_cast<int>(r.bits_left()));
  if (!pad.ok() || *pad != 0) return MakeError(ErrorCode::kCorrupt, r.Where() + "non-zero padding after the frame");

  return Status::Ok();
}

// values() through the rANS coder (SPEC.md §10.3): zero bits to a byte boundary, then one
// rANS segment that ends with the unit.
Status PredictiveDecoder::DecodeFast(BitReader& r, const BbaUnitView& unit, bool intra) {
  // entropy_coder 2 (SPEC.md §10.2): a predicted unit after a unit with carry_states = 1
  // starts from its final states; this unit's carry_states says whether its own final states
  // carry into the next unit (then they are not checked against 2^23)
  bool carry = false;
  if (header_.entropy_coder == BbaEntropyCoder::kRansChained) {
    auto c = r.ReadBit();
    if (!c.ok()) return c.error();
    carry = *c;
  }
  const bool chained_in = !intra && carried_;
  carried_ = false;
  const int pad_bits = static_cast<int>(r.bits_left() % 8);
  auto pad = r.ReadBits(pad_bits);
  if (!pad.ok() || *pad != 0) return MakeError(ErrorCode::kCorrupt, r.Where() + "non-zero padding before the rANS segment");
  const size_t at = static_cast<size_t>(r.position() / 8);
  const uint8_t* data = unit.data + at;
  const size_t size = unit.size - at;
  // predicted frames: the values computed in the decoding loop (off its dependency chain)
  values_.resize(keys_.size());
  uint32_t* carry_out = carry ? carry_ : nullptr;
  Status st = intra ? fast_.DecodeIntra(data, size, header_, classes_.data(), levels_.data(), keys_.size(), carry_out)
                    : fast_.DecodePredicted(data, size, header_.prediction_order, fast_keys_.data(), values_.data(), keys_.size(),
                                            chained_in ? carry_ : nullptr, carry_out);
  have_values_ = !intra;
  if (!st.ok()) {
    return MakeError(st.error().code, "byte " + std::to_string(at) + " of the unit" + (chained_in ? " (chained states)" : "") + ": " +
                                          st.error().message);
  }
  carried_ = carry;
  return Status::Ok();
}

Status PredictiveDecoder::Decode(const BbaUnitView& unit, BbaFrameQueue* out) {
  BitReader r(unit.data, unit.size);
  auto fail = [&](const Error& e) {
    Resync();  // the state is unusable: wait for the next intra frame
    return Status(MakeError(e.code, "frame " + std::to_string(unit.frame_number) + ": " + e.message));
  };

  auto intra_bit = r.ReadBit();
  if (!intra_bit.ok()) return fail(intra_bit.error());
  const bool intra = *intra_bit;
  // checked first: an intra record whose unit says "predicted" is an error even before the
  // first intra unit (SPEC.md §9), not a predicted unit to skip
  if (intra != unit.intra) return fail(MakeError(ErrorCode::kCorrupt, "the unit's intra flag differs from its container record's"));
  if (!intra && !have_intra_) return Status::Ok();  // joining mid-stream: skip to an intra frame
  auto kfi = r.ReadUe();
  if (!kfi.ok()) return fail(kfi.error());
  if (have_previous_ && static_cast<uint64_t>(unit.frame_number) != static_cast<uint64_t>(last_frame_number_) + *kfi + 1) {
    return fail(MakeError(ErrorCode::kCorrupt, "KeyFrameIndex " + std::to_string(*kfi) + " does not lead from frame " +
                                                   std::to_string(last_frame_number_) + " to this frame"));
  }

  bool repeated = false;
  bool per_key_ranges = false;
  bba::ValueCoding coding = coding_;
  if (intra) {
    auto m = bba::ReadMask(r, header_);
    if (!m.ok()) return fail(m.error());
    mask_ = std::move(*m);
    auto c = r.ReadBits(2);
    if (!c.ok()) return fail(c.error());
    coding = static_cast<bba::ValueCoding>(*c);
    if (fast() && !fast_.Accepts(coding)) {
      return fail(MakeError(ErrorCode::kCorrupt, r.Where() + "value_coding " + std::to_string(*c) + " is not defined for the rANS coder"));
    }
    if (!fast() && coding > bba::kCodingMagnitude) return fail(MakeError(ErrorCode::kCorrupt, r.Where() + "reserved value_coding 3"));
    per_key_ranges = coding == bba::kCodingValueRanges;
    const size_t n = mask_.ValueCount();
    if (per_key_ranges) {
      if (n * 2 > r.bits_left()) return fail(MakeError(ErrorCode::kTruncated, r.Where() + "the per-value ranges do not fit in the frame"));
      key_ranges_.resize(n);
      for (auto& kr : key_ranges_) {
        auto min = r.ReadSe();
        if (!min.ok()) return fail(min.error());
        auto width = r.ReadUe();
        if (!width.ok()) return fail(width.error());
        kr.min = *min;
        kr.max = static_cast<int64_t>(*min) + *width;
        if (kr.span() > bba::kMaxPredictedSpan) {
          return fail(MakeError(ErrorCode::kCorrupt, r.Where() + "a predicted range wider than 16382 levels"));
        }
      }
    }
  } else {
    auto repeat = r.ReadBit();
    if (!repeat.ok()) return fail(repeat.error());
    if (*repeat) {
      repeated = true;
    } else {
      auto m = bba::ReadMask(r, header_);
      if (!m.ok()) return fail(m.error());
      mask_ = std::move(*m);
    }
  }

  // keys and slots of the mask; a repeated mask reuses those of the previous frame
  if (!repeated) {
    keys_ = bba::ValueKeys(mask_);
    classes_.resize(keys_.size());
    steps_.resize(keys_.size());
    for (size_t i = 0; i < keys_.size(); ++i) {
      classes_[i] = bba::ClassOfKey(keys_[i]);
      steps_[i] = bba::KeyStep(header_, keys_[i]);
    }
    // ValueKeys lists every bone value before the muscle values
    bone_keys_ = static_cast<size_t>(std::partition_point(keys_.begin(), keys_.end(), [](uint32_t k) { return k < bba::kMuscleKeyBase; }) -
                                     keys_.begin());
    slot_of_.resize(keys_.size());
    if (intra) {
      position_.clear();
      slots_.assign(keys_.size(), bba::PredictedSlot{});
      for (size_t i = 0; i < keys_.size(); ++i) {
        position_[keys_[i]] = i;
        slot_of_[i] = i;
      }
    } else {
      for (size_t i = 0; i < keys_.size(); ++i) {
        auto it = position_.find(keys_[i]);
        if (it == position_.end()) {
          return fail(MakeError(ErrorCode::kCorrupt, "the frame mask carries a value that the last intra frame did not"));
        }
        slot_of_[i] = it->second;
      }
    }
    if (fast()) {
      fast_keys_.resize(keys_.size());
      for (size_t i = 0; i < keys_.size(); ++i) {
        fast_keys_[i] = {steps_[i], static_cast<uint32_t>(slot_of_[i]), static_cast<uint32_t>(classes_[i]) * 16u};
      }
    }
  }
  if (intra) {
    coding_ = coding;
    if (fast()) {
      fast_.Begin(keys_.size(), coding_);
    } else if (coding_ == bba::kCodingMagnitude) {
      magnitude_.Reset();
    }
  }
  levels_.resize(keys_.size());
  have_values_ = false;
  if (fast()) {
    Status fs = DecodeFast(r, unit, intra);
    if (!fs.ok()) return fail(fs.error());
  } else {
    Status as = DecodeArith(r, intra, per_key_ranges);
    if (!as.ok()) return fail(as.error());
  }

  // commit: the new key frame state
  const bool interpolate = have_previous_ && *kfi > 0;
  if (interpolate) previous_ = current_;
  if (intra) {
    for (auto& b : current_.bones) b = BoneValues{};
    for (auto& m : current_.muscles) m = MuscleValues{};
  }
  StoreValues(repeated ? previous_mask_ : mask_);
  current_.frame_number = unit.frame_number;
  current_.interpolated = false;
  current_.concealed = false;

  if (interpolate) {
    interpolator_.Prepare(header_, previous_, current_);  // once per gap, not per frame
    for (uint32_t k = 1; k <= *kfi; ++k) {
      const double t = static_cast<double>(k) / static_cast<double>(*kfi + 1);
      BbaDecodedFrame& f = out->PushBack(current_.bones.size(), current_.muscles.size());
      f.frame_number = last_frame_number_ + k;
      f.interpolated = true;
      f.concealed = false;
      interpolator_.Interpolate(t, &f);
    }
  }
  BbaDecodedFrame& key = out->PushBack(current_.bones.size(), current_.muscles.size());
  key = current_;
  have_intra_ = true;
  have_previous_ = true;
  last_frame_number_ = unit.frame_number;
  if (!repeated) std::swap(previous_mask_, mask_);
  return Status::Ok();
}

}  // namespace

std::unique_ptr<BbaModeDecoder> MakeBbaPredictiveDecoder() { return std::make_unique<PredictiveDecoder>(); }
std::unique_ptr<BbaModeEncoder> MakeBbaPredictiveEncoder() { return std::make_unique<PredictiveEncoder>(); }

}  // namespace bonestream::codec
