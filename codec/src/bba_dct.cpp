// The DCT coding mode of the BBA stream: conformance/SPEC-DCT.md §4.
#include "bonestream/codec/bba_dct.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <string>
#include <unordered_map>
#include <unordered_set>

#include "bba_syntax.hpp"
#include "number_text.hpp"
#include "bonestream/codec/bit_reader.hpp"
#include "bonestream/codec/bit_writer.hpp"
#include "bonestream/codec/dct_segment_coder.hpp"

namespace bonestream::codec {
namespace {

std::string FrameWhere(uint32_t frame) { return "frame " + std::to_string(frame) + ": "; }

bool IsAngleKey(uint32_t key) {
  if (key >= bba::kMuscleKeyBase) return false;
  const int c = static_cast<int>(key % 16u);
  return (c >= kRa && c <= kRc) || c == kSoAngle;
}

// The array and index a muscle key names (control point 3p+axis, weight 189+p, knot 252+k).
struct MuscleSlot {
  uint32_t muscle = 0;
  int array = 0;  // 0 control points, 1 weights, 2 knots
  size_t index = 0;
};
MuscleSlot MuscleSlotOf(uint32_t key) {
  const uint32_t m = (key - bba::kMuscleKeyBase) / 512u;
  const uint32_t v = (key - bba::kMuscleKeyBase) % 512u;
  if (v < 189u) return {m, 0, v};
  if (v < 252u) return {m, 1, v - 189u};
  return {m, 2, v - 252u};
}
std::vector<double>& ArrayOf(MuscleValues& mv, int array) {
  return array == 0 ? mv.control_points : array == 1 ? mv.weights : mv.knots;
}

bool ValueOf(const BbaSourceFrame& f, uint32_t key, double* out) {
  if (key < bba::kMuscleKeyBase) {
    const size_t b = key / 16u;
    if (b >= f.bones.size()) return false;
    *out = f.bones[b][key % 16u];
    return true;
  }
  const MuscleSlot s = MuscleSlotOf(key);
  if (s.muscle >= f.muscles.size()) return false;
  const MuscleValues& mv = f.muscles[s.muscle];
  const std::vector<double>& arr = s.array == 0 ? mv.control_points : s.array == 1 ? mv.weights : mv.knots;
  if (s.index >= arr.size()) return false;
  *out = arr[s.index];
  return true;
}

void SetValue(BbaDecodedFrame& f, uint32_t key, double v) {
  if (key < bba::kMuscleKeyBase) {
    f.bones[key / 16u][key % 16u] = v;
    return;
  }
  const MuscleSlot s = MuscleSlotOf(key);
  ArrayOf(f.muscles[s.muscle], s.array)[s.index] = v;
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

// The union of the masks of frames [begin, end): bones and muscles in order of first
// appearance, component flags OR'ed; muscle counts from the first frame (a segment never
// spans a count change).
BbaFrameMask UnionMask(const std::vector<BbaSourceFrame>& frames, size_t begin, size_t end) {
  BbaFrameMask u;
  std::map<uint16_t, size_t> bone_at, muscle_at;
  for (size_t f = begin; f < end; ++f) {
    for (const auto& e : frames[f].mask.bones) {
      auto [it, fresh] = bone_at.try_emplace(e.bone, u.bones.size());
      if (fresh) u.bones.push_back({e.bone, 0});
      u.bones[it->second].mask = static_cast<BoneMask>(u.bones[it->second].mask | e.mask);
    }
    for (const auto& e : frames[f].mask.muscles) {
      auto [it, fresh] = muscle_at.try_emplace(e.muscle, u.muscles.size());
      if (fresh) u.muscles.push_back({e.muscle, e.mask});
      MuscleMask& m = u.muscles[it->second].mask;
      m.control_points = m.control_points || e.mask.control_points;
      m.weights = m.weights || e.mask.weights;
      m.knots = m.knots || e.mask.knots;
    }
  }
  // entries that carry nothing are not sent
  std::erase_if(u.bones, [](const BoneMaskEntry& e) { return e.mask == 0; });
  return u;
}

// The mask without the keys in `drop` (bone entries left empty disappear; a muscle entry
// keeps its counts and loses the flag of an array only when every value of it is dropped).
BbaFrameMask DropKeys(const BbaFrameMask& mask, const std::unordered_set<uint32_t>& drop) {
  BbaFrameMask out;
  for (const auto& e : mask.bones) {
    BoneMask m = e.mask;
    for (int c = 0; c < kBoneComponents; ++c) {
      if ((m & (1u << c)) && drop.count(static_cast<uint32_t>(e.bone) * 16u + static_cast<uint32_t>(c))) {
        m = static_cast<BoneMask>(m & ~(1u << c));
      }
    }
    if (m != 0) out.bones.push_back({e.bone, m});
  }
  for (const auto& e : mask.muscles) {
    MuscleMaskEntry m = e;
    const uint32_t base = bba::kMuscleKeyBase + static_cast<uint32_t>(e.muscle) * 512u;
    auto all_dropped = [&](uint32_t first, int count) {
      for (int i = 0; i < count; ++i) {
        if (!drop.count(first + static_cast<uint32_t>(i))) return false;
      }
      return true;
    };
    if (m.mask.control_points && all_dropped(base, 3 * m.mask.num_control_points)) m.mask.control_points = false;
    if (m.mask.weights && all_dropped(base + 189u, m.mask.num_control_points)) m.mask.weights = false;
    if (m.mask.knots && all_dropped(base + 252u, m.mask.num_knots)) m.mask.knots = false;
    out.muscles.push_back(m);
  }
  return out;
}

struct SegmentPlan {
  size_t begin = 0;
  size_t end = 0;
  bool intra = false;
};

void WriteUnitHead(BitWriter& w, bool intra, int count, bool repeat) {
  w.WriteBit(intra);
  w.WriteBits(static_cast<uint32_t>(count - 1), 4);
  if (!intra) w.WriteBit(repeat);
}

struct UnitHead {
  bool intra = false;
  int count = 0;
  bool repeat = false;
};

Result<UnitHead> ReadUnitHead(BitReader& r) {
  UnitHead h;
  BS_ASSIGN_OR_RETURN(h.intra, r.ReadBit());
  BS_ASSIGN_OR_RETURN(const uint32_t count_minus1, r.ReadBits(4));
  h.count = static_cast<int>(count_minus1) + 1;
  if (!h.intra) {
    BS_ASSIGN_OR_RETURN(h.repeat, r.ReadBit());
  }
  return h;
}

}  // namespace

Result<std::vector<BbaAccessUnit>> EncodeBbaDct(BbaHeader* header, const std::vector<BbaSourceFrame>& frames,
                                                const BbaEncoderOptions& options, BbaEncodeStats* stats) {
  BbaHeader& h = *header;
  for (auto& r : h.ranges) r = {};
  BS_RETURN_IF_ERROR(h.Validate());
  if (h.mode != BbaCodingMode::kDct) return MakeError(ErrorCode::kInvalidArgument, "EncodeBbaDct: the header's mode is not DCT");
  BS_ASSIGN_OR_RETURN(const DctSteps steps, DctStepsForQuant(h.quant));

  // 1. check the frames and plan the segments
  std::vector<SegmentPlan> plan;
  uint32_t last_intra_first = 0;
  std::map<uint16_t, std::pair<int, int>> segment_counts;  // muscle -> (control points, knots)
  for (size_t f = 0; f < frames.size(); ++f) {
    const BbaSourceFrame& src = frames[f];
    const std::string where = FrameWhere(src.frame_number);
    if (f > 0 && src.frame_number != frames[f - 1].frame_number + 1) {
      return MakeError(ErrorCode::kInvalidArgument,
                       where + "DCT mode codes every frame: frame numbers must be consecutive (key-frame dropping is "
                               "predictive-mode only); the previous frame was " + std::to_string(frames[f - 1].frame_number));
    }
    bool counts_changed = false;
    BS_RETURN_IF_ERROR(bba::CheckSourceFrame(h, src, where, segment_counts, &counts_changed));
    const bool full = !plan.empty() && f - plan.back().begin == static_cast<size_t>(kDctSegmentLength);
    if (plan.empty() || full || counts_changed || src.force_intra) {
      if (!plan.empty()) plan.back().end = f;
      SegmentPlan s;
      s.begin = f;
      s.intra = plan.empty() || src.force_intra ||
                (h.intra_period > 0 && src.frame_number - last_intra_first >= h.intra_period);
      if (s.intra) last_intra_first = src.frame_number;
      plan.push_back(s);
      segment_counts.clear();
    }
    for (const auto& e : src.mask.muscles) segment_counts[e.muscle] = {e.mask.num_control_points, e.mask.num_knots};
  }
  if (!plan.empty()) plan.back().end = frames.size();

  // 2. code the segments
  std::vector<BbaAccessUnit> units;
  units.reserve(plan.size());
  std::unordered_map<uint32_t, DctTrackContext> contexts;  // the tracks of the previous segment
  std::unordered_map<uint32_t, int64_t> held;              // the decoder's value of every key (levels)
  std::unordered_map<uint32_t, double> unwrap_previous;    // key -> previous unwrapped angle
  BbaFrameMask previous_mask;
  BbaEncodeStats st;
  for (const SegmentPlan& s : plan) {
    const int count = static_cast<int>(s.end - s.begin);
    const BbaFrameMask wanted = UnionMask(frames, s.begin, s.end);
    const std::vector<uint32_t> wanted_keys = bba::ValueKeys(wanted);
    if (s.intra) held.clear();  // an intra segment resets every value to 0

    // the level tracks of the segment
    std::vector<std::vector<int32_t>> tracks(wanted_keys.size(), std::vector<int32_t>(static_cast<size_t>(count)));
    std::unordered_set<uint32_t> drop;
    for (size_t i = 0; i < wanted_keys.size(); ++i) {
      const uint32_t key = wanted_keys[i];
      const double step = h.LevelStep(bba::ClassOfKey(key));
      for (int n = 0; n < count; ++n) {
        const BbaSourceFrame& src = frames[s.begin + static_cast<size_t>(n)];
        double v = 0;
        if (!ValueOf(src, key, &v)) {
          return MakeError(ErrorCode::kInvalidArgument, FrameWhere(src.frame_number) + "a muscle's value arrays are shorter than its mask counts");
        }
        if (IsAngleKey(key)) {
          auto it = unwrap_previous.find(key);
          if (it != unwrap_previous.end()) v += 2 * std::numbers::pi * std::round((it->second - v) / (2 * std::numbers::pi));
          unwrap_previous[key] = v;
        }
        const double q = v / step;
        if (!std::isfinite(q) || std::fabs(q) > static_cast<double>(kDctMaxSample)) {
          return MakeError(ErrorCode::kOutOfRange, FrameWhere(src.frame_number) + "value " + ShortNumber(v) +
                                                       " is more than 2^23 steps from 0, the DCT mode's limit; use a larger step");
        }
        tracks[i][static_cast<size_t>(n)] = static_cast<int32_t>(std::llround(q));
      }
      if (!options.keep_masks) {
        auto it = held.find(key);
        const int64_t hv = it == held.end() ? 0 : it->second;
        if (std::all_of(tracks[i].begin(), tracks[i].end(), [hv](int32_t x) { return x == hv; })) drop.insert(key);
      }
    }
    const BbaFrameMask mask = drop.empty() ? wanted : DropKeys(wanted, drop);
    const std::vector<uint32_t> keys = bba::ValueKeys(mask);

    BitWriter w;
    const bool repeat = !s.intra && mask == previous_mask;
    WriteUnitHead(w, s.intra, count, repeat);
    if (!repeat) bba::WriteMask(w, h, mask);
    std::unordered_map<uint32_t, DctTrackContext> next_contexts;
    size_t t = 0;  // index into wanted_keys / tracks (keys is an ordered subset)
    for (const uint32_t key : keys) {
      while (wanted_keys[t] != key) ++t;
      DctTrackContext ctx;
      if (!s.intra) {
        auto it = contexts.find(key);
        if (it != contexts.end()) ctx = it->second;
      }
      BS_ASSIGN_OR_RETURN(const DctCoefficients c, ForwardDct(PadDctSegment(tracks[t].data(), count)));
      const DctLevels levels = QuantizeDct(c, steps);
      WriteDctSegment(&w, levels, ctx);
      ctx.Update(levels);
      next_contexts[key] = ctx;
      BS_ASSIGN_OR_RETURN(const DctCoefficients dq, DequantizeDct(levels, steps));
      BS_ASSIGN_OR_RETURN(const DctSamples recon, InverseDct(dq));
      held[key] = recon[static_cast<size_t>(count - 1)];
    }
    w.AlignZero();
    st.bits += w.bit_count();
    if (s.intra) {
      st.intra_frames += 1;
      st.predicted_frames += static_cast<size_t>(count - 1);
    } else {
      st.predicted_frames += static_cast<size_t>(count);
    }
    units.push_back({frames[s.begin].frame_number, s.intra, w.TakeBytes()});
    contexts = std::move(next_contexts);
    previous_mask = mask;
  }
  if (stats) *stats = st;
  return units;
}

Result<BbaDctUnitInfo> InspectBbaDctUnit(const BbaHeader& header, const BbaAccessUnit& unit) {
  BitReader r(unit.bytes.data(), unit.bytes.size());
  auto head = ReadUnitHead(r);
  if (!head.ok()) return head.error();
  BbaDctUnitInfo info;
  info.intra = head->intra;
  info.first_frame = unit.frame_number;
  info.frames = head->count;
  info.mask_repeat = head->repeat;
  info.bits = static_cast<uint64_t>(unit.bytes.size()) * 8;
  if (!head->repeat) {
    BS_ASSIGN_OR_RETURN(info.mask, bba::ReadMask(r, header));
    info.has_mask = true;
  }
  return info;
}

struct BbaDctDecoder::State {
  bool have_intra = false;
  uint32_t next_frame = 0;  // the frame the next segment must start at
  BbaFrameMask mask;        // of the previous segment
  std::unordered_map<uint32_t, DctTrackContext> contexts;  // the tracks of the previous segment
  BbaDecodedFrame current;  // the state after the last decoded frame
};

Status BbaDctDecoder::Init(const BbaHeader& header) {
  BS_RETURN_IF_ERROR(header.Validate());
  if (header.mode != BbaCodingMode::kDct) return MakeError(ErrorCode::kInvalidArgument, "BbaDctDecoder: the header's mode is not DCT");
  header_ = header;
  Reset();
  return Status::Ok();
}

void BbaDctDecoder::Reset() {
  state_ = std::make_shared<State>();
  state_->current.bones.assign(header_.bones.size(), BoneValues{});
  state_->current.muscles.assign(header_.muscles.size(), MuscleValues{});
}

Status BbaDctDecoder::Decode(const BbaAccessUnit& unit, std::vector<BbaDecodedFrame>* out) {
  if (!state_) return MakeError(ErrorCode::kInvalidArgument, "BbaDctDecoder::Decode before Init");
  State& s = *state_;
  const std::string where = "segment at " + FrameWhere(unit.frame_number);
  auto fail = [&](const Error& e) {
    Reset();  // the contexts are unusable: wait for the next intra segment
    return Status(MakeError(e.code, where + e.message));
  };
  BitReader r(unit.bytes.data(), unit.bytes.size());
  auto head = ReadUnitHead(r);
  if (!head.ok()) return fail(head.error());
  if (!head->intra && !s.have_intra) return Status::Ok();  // joining mid-stream: skip to an intra segment
  if (s.have_intra && unit.frame_number != s.next_frame) {
    return fail(MakeError(ErrorCode::kCorrupt, "the segment starts at frame " + std::to_string(unit.frame_number) +
                                                   ", the previous one ended before frame " + std::to_string(s.next_frame)));
  }
  if (static_cast<uint64_t>(unit.frame_number) + static_cast<uint64_t>(head->count) > uint64_t{0xffffffff}) {
    return fail(MakeError(ErrorCode::kCorrupt, "the segment's frames pass frame number 2^32 - 1"));
  }
  BbaFrameMask mask;
  if (head->repeat) {
    mask = s.mask;
  } else {
    auto m = bba::ReadMask(r, header_);
    if (!m.ok()) return fail(m.error());
    mask = std::move(*m);
  }
  const DctSteps steps = *DctStepsForQuant(header_.quant);
  const std::vector<uint32_t> keys = bba::ValueKeys(mask);
  std::unordered_map<uint32_t, DctTrackContext> contexts;
  std::vector<DctSamples> samples(keys.size());
  for (size_t i = 0; i < keys.size(); ++i) {
    DctTrackContext ctx;
    if (!head->intra) {
      auto it = s.contexts.find(keys[i]);
      if (it != s.contexts.end()) ctx = it->second;
    }
    auto at = [i] { return "value " + std::to_string(i) + ": "; };
    auto levels = ReadDctSegment(&r, ctx);
    if (!levels.ok()) return fail(MakeError(levels.error().code, at() + levels.error().message));
    auto coefficients = DequantizeDct(*levels, steps);
    if (!coefficients.ok()) return fail(MakeError(coefficients.error().code, at() + coefficients.error().message));
    auto x = InverseDct(*coefficients);
    if (!x.ok()) return fail(MakeError(x.error().code, at() + x.error().message));
    samples[i] = *x;
    ctx.Update(*levels);
    contexts[keys[i]] = ctx;
  }
  if (r.bits_left() >= 8) {
    return fail(MakeError(ErrorCode::kCorrupt, r.Where() + std::to_string(r.bits_left()) + " bits of unexpected data after the segment"));
  }
  auto pad = r.ReadBits(static_cast<int>(r.bits_left()));
  if (!pad.ok() || *pad != 0) return fail(MakeError(ErrorCode::kCorrupt, r.Where() + "non-zero padding after the segment"));

  // commit
  if (head->intra) {
    s.current.bones.assign(header_.bones.size(), BoneValues{});
    s.current.muscles.assign(header_.muscles.size(), MuscleValues{});
  }
  SizeMuscles(s.current, mask);
  std::vector<double> step(keys.size());
  for (size_t i = 0; i < keys.size(); ++i) step[i] = header_.LevelStep(bba::ClassOfKey(keys[i]));
  for (int n = 0; n < head->count; ++n) {
    for (size_t i = 0; i < keys.size(); ++i) {
      SetValue(s.current, keys[i], static_cast<double>(samples[i][static_cast<size_t>(n)]) * step[i]);
    }
    s.current.frame_number = unit.frame_number + static_cast<uint32_t>(n);
    s.current.interpolated = false;
    out->push_back(s.current);
  }
  s.have_intra = true;
  s.next_frame = unit.frame_number + static_cast<uint32_t>(head->count);
  s.mask = std::move(mask);
  s.contexts = std::move(contexts);
  return Status::Ok();
}

}  // namespace bonestream::codec
