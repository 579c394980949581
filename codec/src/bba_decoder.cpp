// The BBA decoder (predictive mode) and key-frame interpolation: SPEC.md §5 and §6.
#include <unordered_map>

#include "bba_syntax.hpp"
#include "bonestream/codec/bba_dct.hpp"
#include "bonestream/codec/bba_stream.hpp"
#include "bonestream/codec/euler.hpp"

namespace bonestream::codec {

struct BbaDecoder::State {
  std::shared_ptr<BbaDctDecoder> dct;  // DCT-HOOK: the DCT mode's decoder (bba_dct.hpp)
  bool have_intra = false;
  bool have_previous = false;
  uint32_t last_frame_number = 0;
  BbaFrameMask previous_mask;
  std::vector<uint32_t> keys;     // of previous_mask, in mask order
  std::vector<int> classes;       // class of each key
  std::vector<size_t> slot_of;    // slot of each key
  std::vector<int64_t> levels;    // scratch
  std::unordered_map<uint32_t, size_t> position;  // intra key -> slot
  std::vector<bba::PredictedSlot> slots;
  BbaDecodedFrame current;                         // the state after the last key frame
  bba::ValueCoding coding = bba::kCodingClassRanges;
  bba::MagnitudeModels magnitude;
};

namespace {

void SetValue(BbaDecodedFrame& f, uint32_t key, double v) {
  if (key < bba::kMuscleKeyBase) {
    f.bones[key / 16u][key % 16u] = v;
    return;
  }
  const uint32_t m = (key - bba::kMuscleKeyBase) / 512u;
  const uint32_t i = (key - bba::kMuscleKeyBase) % 512u;
  MuscleValues& mv = f.muscles[m];
  if (i < 189u) mv.control_points[i] = v;
  else if (i < 252u) mv.weights[i - 189u] = v;
  else mv.knots[i - 252u] = v;
}

// Muscle value arrays take the sizes the mask entry gives (new entries 0).
void SizeMuscles(BbaDecodedFrame& f, const BbaFrameMask& mask) {
  for (const auto& e : mask.muscles) {
    MuscleValues& mv = f.muscles[e.muscle];
    mv.control_points.resize(3 * static_cast<size_t>(e.mask.num_control_points), 0.0);
    mv.weights.resize(static_cast<size_t>(e.mask.num_control_points), 0.0);
    mv.knots.resize(static_cast<size_t>(e.mask.num_knots), 0.0);
  }
}

}  // namespace

BoneValues InterpolateBoneValues(const BoneValues& a, const BoneValues& b, double t, int order) {
  BoneValues r{};
  for (int c = 0; c < kBoneComponents; ++c) r[c] = a[c] + (b[c] - a[c]) * t;
  const Quat qa = EulerToQuat({a[kRa], a[kRb], a[kRc]}, order);
  const Quat qb = EulerToQuat({b[kRa], b[kRb], b[kRc]}, order);
  const Euler e = QuatToEuler(Slerp(qa, qb, t), order);
  r[kRa] = e[0];
  r[kRb] = e[1];
  r[kRc] = e[2];
  const Quat sa = AxisAngleToQuat(a[kSoX], a[kSoY], a[kSoZ], a[kSoAngle]);
  const Quat sb = AxisAngleToQuat(b[kSoX], b[kSoY], b[kSoZ], b[kSoAngle]);
  if (sa != sb) {
    const auto aa = QuatToAxisAngle(Slerp(sa, sb, t));
    r[kSoX] = aa[0];
    r[kSoY] = aa[1];
    r[kSoZ] = aa[2];
    r[kSoAngle] = aa[3];
  } else {
    for (int c = kSoX; c <= kSoAngle; ++c) r[c] = a[c];
  }
  return r;
}

namespace {

MuscleValues InterpolateMuscle(const MuscleValues& a, const MuscleValues& b, double t) {
  if (a.control_points.size() != b.control_points.size() || a.knots.size() != b.knots.size()) return b;
  MuscleValues r = b;
  auto lerp = [t](const std::vector<double>& x, const std::vector<double>& y, std::vector<double>& out) {
    for (size_t i = 0; i < out.size(); ++i) out[i] = x[i] + (y[i] - x[i]) * t;
  };
  lerp(a.control_points, b.control_points, r.control_points);
  lerp(a.weights, b.weights, r.weights);
  lerp(a.knots, b.knots, r.knots);
  return r;
}

}  // namespace

Status BbaDecoder::Init(const BbaHeader& header) {
  BS_RETURN_IF_ERROR(header.Validate());
  header_ = header;
  Reset();
  return Status::Ok();
}

void BbaDecoder::Reset() {
  state_ = std::make_shared<State>();
  state_->current.bones.assign(header_.bones.size(), BoneValues{});
  state_->current.muscles.assign(header_.muscles.size(), MuscleValues{});
}

Status BbaDecoder::Decode(const BbaAccessUnit& unit, std::vector<BbaDecodedFrame>* out) {
  if (!state_) return MakeError(ErrorCode::kInvalidArgument, "BbaDecoder::Decode before Init");
  if (header_.mode == BbaCodingMode::kDct) {
    // DCT-HOOK: the DCT coding mode (bba_dct.hpp) plugs in here.
    if (!state_->dct) {
      state_->dct = std::make_shared<BbaDctDecoder>();
      BS_RETURN_IF_ERROR(state_->dct->Init(header_));
    }
    return state_->dct->Decode(unit, out);
  }
  State& s = *state_;
  BitReader r(unit.bytes.data(), unit.bytes.size());
  auto fail = [&](const Error& e) {
    Reset();  // the state is unusable: wait for the next intra frame
    return Status(MakeError(e.code, "frame " + std::to_string(unit.frame_number) + ": " + e.message));
  };

  auto intra_bit = r.ReadBit();
  if (!intra_bit.ok()) return fail(intra_bit.error());
  const bool intra = *intra_bit;
  if (!intra && !s.have_intra) return Status::Ok();  // joining mid-stream: skip to an intra frame
  auto kfi = r.ReadUe();
  if (!kfi.ok()) return fail(kfi.error());
  if (s.have_previous && static_cast<uint64_t>(unit.frame_number) != static_cast<uint64_t>(s.last_frame_number) + *kfi + 1) {
    return fail(MakeError(ErrorCode::kCorrupt, "KeyFrameIndex " + std::to_string(*kfi) + " does not lead from frame " +
                                                   std::to_string(s.last_frame_number) + " to this frame"));
  }

  BbaFrameMask mask;
  bool repeated = false;
  bool per_key_ranges = false;
  std::vector<LevelRange> key_ranges;
  if (intra) {
    auto m = bba::ReadMask(r, header_);
    if (!m.ok()) return fail(m.error());
    mask = std::move(*m);
    auto coding = r.ReadBits(2);
    if (!coding.ok()) return fail(coding.error());
    if (*coding > bba::kCodingMagnitude) return fail(MakeError(ErrorCode::kCorrupt, r.Where() + "reserved value_coding 3"));
    s.coding = static_cast<bba::ValueCoding>(*coding);
    per_key_ranges = s.coding == bba::kCodingValueRanges;
    if (s.coding == bba::kCodingMagnitude) s.magnitude.Reset();
    const size_t n = mask.ValueCount();
    if (per_key_ranges) {
      if (n * 2 > r.bits_left()) return fail(MakeError(ErrorCode::kTruncated, r.Where() + "the per-value ranges do not fit in the frame"));
      key_ranges.resize(n);
      for (auto& kr : key_ranges) {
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
      mask = std::move(*m);
    }
  }

  // keys and slots of the mask; a repeated mask reuses those of the previous frame
  if (!repeated) {
    s.keys = bba::ValueKeys(mask);
    s.classes.resize(s.keys.size());
    for (size_t i = 0; i < s.keys.size(); ++i) s.classes[i] = bba::ClassOfKey(s.keys[i]);
    s.slot_of.resize(s.keys.size());
    if (intra) {
      s.position.clear();
      s.slots.assign(s.keys.size(), bba::PredictedSlot{});
      for (size_t i = 0; i < s.keys.size(); ++i) {
        s.position[s.keys[i]] = i;
        s.slot_of[i] = i;
      }
    } else {
      for (size_t i = 0; i < s.keys.size(); ++i) {
        auto it = s.position.find(s.keys[i]);
        if (it == s.position.end()) {
          return fail(MakeError(ErrorCode::kCorrupt, "the frame mask carries a value that the last intra frame did not"));
        }
        s.slot_of[i] = it->second;
      }
    }
  }
  const std::vector<uint32_t>& keys = s.keys;
  const std::vector<size_t>& slot_of = s.slot_of;
  std::vector<int64_t>& levels = s.levels;
  levels.resize(keys.size());
  ArithDecoder d(&r);
  Status st = d.StartSegment();
  if (!st.ok()) return fail(st.error());
  for (size_t i = 0; i < keys.size(); ++i) {
    const int cls = s.classes[i];
    if (intra) {
      auto level = bba::DecodeWide(d, header_.ranges[static_cast<size_t>(cls)].intra);
      if (!level.ok()) return fail(level.error());
      levels[i] = *level;
      s.slots[i].Start(per_key_ranges ? key_ranges[i] : header_.ranges[static_cast<size_t>(cls)].predicted, *level);
      continue;
    }
    bba::PredictedSlot& slot = s.slots[slot_of[i]];
    if (s.coding == bba::kCodingMagnitude) {
      int k = 0;
      auto residual = bba::DecodeMagnitude(d, s.magnitude.For(cls, slot.magnitude_class), &k);
      if (!residual.ok()) return fail(residual.error());
      slot.magnitude_class = k;
      const int64_t level = slot.Predict(header_.prediction_order) + *residual;
      if (level > bba::kMaxLevel || level < -bba::kMaxLevel) return fail(MakeError(ErrorCode::kCorrupt, "a decoded level beyond 2^30"));
      slot.Push(level);
      levels[i] = level;
      continue;
    }
    auto symbol = d.DecodeSymbol(slot.model);
    if (!symbol.ok()) return fail(symbol.error());
    slot.model.Update(*symbol);
    int64_t residual;
    if (*symbol == static_cast<int>(slot.range.span())) {
      auto esc = bba::DecodeEscape(d);
      if (!esc.ok()) return fail(esc.error());
      residual = *esc;
    } else {
      residual = slot.range.min + *symbol;
    }
    const int64_t level = slot.Predict(header_.prediction_order) + residual;
    if (level > bba::kMaxLevel || level < -bba::kMaxLevel) {
      return fail(MakeError(ErrorCode::kCorrupt, "a decoded level beyond 2^30"));
    }
    slot.Push(level);
    levels[i] = level;
  }
  st = d.EndSegment();
  if (!st.ok()) return fail(st.error());
  if (r.bits_left() >= 8) {
    return fail(MakeError(ErrorCode::kCorrupt, r.Where() + std::to_string(r.bits_left()) + " bits of unexpected data after the frame"));
  }
  auto pad = r.ReadBits(static_cast<int>(r.bits_left()));
  if (!pad.ok() || *pad != 0) return fail(MakeError(ErrorCode::kCorrupt, r.Where() + "non-zero padding after the frame"));

  // commit: the new key frame state
  const BbaFrameMask& frame_mask = repeated ? s.previous_mask : mask;
  std::vector<double> level_step(kBbaClasses);
  for (int c = 0; c < kBbaClasses; ++c) level_step[static_cast<size_t>(c)] = header_.LevelStep(c);
  const bool interpolate = s.have_previous && *kfi > 0;
  BbaDecodedFrame previous;
  if (interpolate) previous = s.current;
  BbaDecodedFrame& next = s.current;
  if (intra) {
    for (auto& b : next.bones) b = BoneValues{};
    for (auto& m : next.muscles) m = MuscleValues{};
  }
  SizeMuscles(next, frame_mask);
  for (size_t i = 0; i < keys.size(); ++i) {
    SetValue(next, keys[i], static_cast<double>(levels[i]) * level_step[static_cast<size_t>(s.classes[i])]);
  }
  next.frame_number = unit.frame_number;
  next.interpolated = false;

  if (interpolate) {
    for (uint32_t k = 1; k <= *kfi; ++k) {
      const double t = static_cast<double>(k) / static_cast<double>(*kfi + 1);
      BbaDecodedFrame f;
      f.frame_number = s.last_frame_number + k;
      f.interpolated = true;
      f.bones.resize(next.bones.size());
      for (size_t b = 0; b < next.bones.size(); ++b) {
        f.bones[b] = InterpolateBoneValues(previous.bones[b], next.bones[b], t, header_.bones[b].rotation_order);
      }
      f.muscles.resize(next.muscles.size());
      for (size_t m = 0; m < next.muscles.size(); ++m) f.muscles[m] = InterpolateMuscle(previous.muscles[m], next.muscles[m], t);
      out->push_back(std::move(f));
    }
  }
  out->push_back(next);
  s.have_intra = true;
  s.have_previous = true;
  s.last_frame_number = unit.frame_number;
  if (!repeated) s.previous_mask = std::move(mask);
  return Status::Ok();
}

Result<BbaUnitSummary> InspectBbaUnit(const BbaHeader& header, const BbaAccessUnit& unit) {
  BbaUnitSummary out;
  out.bits = static_cast<uint64_t>(unit.bytes.size()) * 8;
  if (header.mode == BbaCodingMode::kDct) {
    // DCT-HOOK: segment summaries of the DCT mode
    BS_ASSIGN_OR_RETURN(const BbaDctUnitInfo info, InspectBbaDctUnit(header, unit));
    out.intra = info.intra;
    out.mask_repeat = info.mask_repeat;
    out.has_mask = info.has_mask;
    out.mask = info.mask;
    return out;
  }
  BitReader r(unit.bytes.data(), unit.bytes.size());
  BS_ASSIGN_OR_RETURN(out.intra, r.ReadBit());
  BS_ASSIGN_OR_RETURN(out.key_frame_index, r.ReadUe());
  if (!out.intra) {
    BS_ASSIGN_OR_RETURN(out.mask_repeat, r.ReadBit());
  }
  if (out.intra || !out.mask_repeat) {
    BS_ASSIGN_OR_RETURN(out.mask, bba::ReadMask(r, header));
    out.has_mask = true;
  }
  if (out.intra) {
    BS_ASSIGN_OR_RETURN(out.value_coding, r.ReadBits(2));
  }
  return out;
}

}  // namespace bonestream::codec
