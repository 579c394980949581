// The DCT coding mode's encoder/decoder pair (conformance/SPEC-DCT.md §4): segments of up
// to 16 frames, one access unit each. The encoder takes frames one at a time and codes a
// segment when it is complete (latency: 16 frames).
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
#include "bonestream/codec/bba_mode_codec.hpp"
#include "bonestream/codec/dct_segment_coder.hpp"

namespace bonestream::codec {
namespace {

std::string FrameWhere(uint32_t frame) { return "frame " + std::to_string(frame) + ": "; }

using bba::IsAngleKey;
using bba::SetValue;
using bba::SizeMuscles;
using bba::ValueOf;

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


class DctEncoder final : public BbaModeEncoder {
 public:
  BbaCodingMode mode() const override { return BbaCodingMode::kDct; }
  const BbaHeader& header() const override { return h_; }
  const BbaEncodeStats& stats() const override { return stats_; }

  Status Start(const BbaHeader& header, const BbaEncoderOptions& options) override {
    if (options.latency == BbaLatency::kLow) {
      return MakeError(ErrorCode::kUnsupported, "DCT mode codes 16-frame segments: latency low is a predictive-mode choice");
    }
    h_ = header;
    for (auto& r : h_.ranges) r = {};  // DCT mode does not use them
    BS_RETURN_IF_ERROR(h_.Validate());
    if (h_.mode != BbaCodingMode::kDct) return MakeError(ErrorCode::kInvalidArgument, "the DCT encoder got a header whose mode is not DCT");
    BS_ASSIGN_OR_RETURN(steps_, DctStepsForQuant(h_.quant));
    options_ = options;
    stats_ = {};
    segment_.clear();
    segment_counts_.clear();
    contexts_.clear();
    held_.clear();
    unwrap_.clear();
    previous_mask_ = {};
    have_frame_ = false;
    started_ = true;
    return Status::Ok();
  }

  Status PushFrame(const BbaSourceFrame& src, std::vector<BbaAccessUnit>* out) override {
    if (!started_) return MakeError(ErrorCode::kInvalidArgument, "BbaEncoder::PushFrame before Start");
    const std::string where = FrameWhere(src.frame_number);
    if (have_frame_ && src.frame_number != last_frame_ + 1) {
      return MakeError(ErrorCode::kInvalidArgument,
                       where + "DCT mode codes every frame: frame numbers must be consecutive (key-frame dropping is "
                               "predictive-mode only); the previous frame was " + std::to_string(last_frame_));
    }
    bool counts_changed = false;
    BS_RETURN_IF_ERROR(bba::CheckSourceFrame(h_, src, where, segment_counts_, &counts_changed));
    const bool full = segment_.size() == static_cast<size_t>(kDctSegmentLength);
    if (segment_.empty() || full || counts_changed || src.force_intra) {
      if (!segment_.empty()) BS_RETURN_IF_ERROR(CodeSegment(out));
      segment_intra_ = !have_frame_ || src.force_intra || (h_.intra_period > 0 && src.frame_number - last_intra_first_ >= h_.intra_period);
      if (segment_intra_) last_intra_first_ = src.frame_number;
      segment_counts_.clear();
    }
    for (const auto& e : src.mask.muscles) segment_counts_[e.muscle] = {e.mask.num_control_points, e.mask.num_knots};
    segment_.push_back(src);
    have_frame_ = true;
    last_frame_ = src.frame_number;
    return Status::Ok();
  }

  Status Finish(std::vector<BbaAccessUnit>* out) override {
    if (!started_) return MakeError(ErrorCode::kInvalidArgument, "BbaEncoder::Finish before Start");
    if (!segment_.empty()) BS_RETURN_IF_ERROR(CodeSegment(out));
    started_ = false;
    return Status::Ok();
  }

  Result<std::vector<BbaAccessUnit>> EncodeClip(BbaHeader* header, const std::vector<BbaSourceFrame>& frames,
                                                const BbaEncoderOptions& options) override {
    BbaEncoderOptions o = options;
    o.latency = BbaLatency::kNormal;  // a whole clip is coded exactly as a live stream is
    BS_RETURN_IF_ERROR(Start(*header, o));
    std::vector<BbaAccessUnit> units;
    for (const auto& f : frames) BS_RETURN_IF_ERROR(PushFrame(f, &units));
    BS_RETURN_IF_ERROR(Finish(&units));
    *header = h_;
    return units;
  }

 private:
  Status CodeSegment(std::vector<BbaAccessUnit>* out) {
    const BbaHeader& h = h_;
    const int count = static_cast<int>(segment_.size());
    const BbaFrameMask wanted = UnionMask(segment_, 0, segment_.size());
    const std::vector<uint32_t> wanted_keys = bba::ValueKeys(wanted);
    if (segment_intra_) held_.clear();  // an intra segment resets every value to 0

    // the level tracks of the segment
    std::vector<std::vector<int32_t>> tracks(wanted_keys.size(), std::vector<int32_t>(static_cast<size_t>(count)));
    std::unordered_set<uint32_t> drop;
    for (size_t i = 0; i < wanted_keys.size(); ++i) {
      const uint32_t key = wanted_keys[i];
      const double step = bba::KeyStep(h, key);
      for (int n = 0; n < count; ++n) {
        const BbaSourceFrame& src = segment_[static_cast<size_t>(n)];
        double v = 0;
        if (!ValueOf(src, key, &v)) {
          return MakeError(ErrorCode::kInvalidArgument, FrameWhere(src.frame_number) + "a muscle's value arrays are shorter than its mask counts");
        }
        if (IsAngleKey(key)) v = bba::Unwrap(unwrap_, key, v);
        const double q = v / step;
        if (!std::isfinite(q) || std::fabs(q) > static_cast<double>(kDctMaxSample)) {
          return MakeError(ErrorCode::kOutOfRange, FrameWhere(src.frame_number) + "value " + ShortNumber(v) +
                                                       " is more than 2^23 steps from 0, the DCT mode's limit; use a larger step");
        }
        tracks[i][static_cast<size_t>(n)] = static_cast<int32_t>(std::llround(q));
      }
      if (!options_.keep_masks) {
        auto it = held_.find(key);
        const int64_t hv = it == held_.end() ? 0 : it->second;
        if (std::all_of(tracks[i].begin(), tracks[i].end(), [hv](int32_t x) { return x == hv; })) drop.insert(key);
      }
    }
    const BbaFrameMask mask = drop.empty() ? wanted : DropKeys(wanted, drop);
    const std::vector<uint32_t> keys = bba::ValueKeys(mask);

    BitWriter w;
    const bool repeat = !segment_intra_ && mask == previous_mask_;
    WriteUnitHead(w, segment_intra_, count, repeat);
    if (!repeat) bba::WriteMask(w, h, mask);
    std::unordered_map<uint32_t, DctTrackContext> next_contexts;
    size_t t = 0;  // index into wanted_keys / tracks (keys is an ordered subset)
    for (const uint32_t key : keys) {
      while (wanted_keys[t] != key) ++t;
      DctTrackContext ctx;
      if (!segment_intra_) {
        auto it = contexts_.find(key);
        if (it != contexts_.end()) ctx = it->second;
      }
      BS_ASSIGN_OR_RETURN(const DctCoefficients c, ForwardDct(PadDctSegment(tracks[t].data(), count)));
      const DctLevels levels = QuantizeDct(c, steps_);
      WriteDctSegment(&w, levels, ctx);
      ctx.Update(levels);
      next_contexts[key] = ctx;
      BS_ASSIGN_OR_RETURN(const DctCoefficients dq, DequantizeDct(levels, steps_));
      BS_ASSIGN_OR_RETURN(const DctSamples recon, InverseDct(dq));
      held_[key] = recon[static_cast<size_t>(count - 1)];
    }
    w.AlignZero();
    stats_.bits += w.bit_count();
    if (segment_intra_) {
      stats_.intra_frames += 1;
      stats_.predicted_frames += static_cast<size_t>(count - 1);
    } else {
      stats_.predicted_frames += static_cast<size_t>(count);
    }
    out->push_back({segment_.front().frame_number, segment_intra_, w.TakeBytes()});
    contexts_ = std::move(next_contexts);
    previous_mask_ = mask;
    segment_.clear();
    return Status::Ok();
  }

  BbaHeader h_;
  BbaEncoderOptions options_;
  BbaEncodeStats stats_;
  DctSteps steps_{};
  bool started_ = false;
  bool have_frame_ = false;
  uint32_t last_frame_ = 0;
  uint32_t last_intra_first_ = 0;
  std::vector<BbaSourceFrame> segment_;  // the running segment (<= 16 frames)
  bool segment_intra_ = false;
  std::map<uint16_t, std::pair<int, int>> segment_counts_;  // muscle -> (control points, knots)
  std::unordered_map<uint32_t, DctTrackContext> contexts_;  // the tracks of the previous segment
  std::unordered_map<uint32_t, int64_t> held_;              // the decoder's value of every key (levels)
  std::map<uint32_t, double> unwrap_;                       // key -> previous unwrapped angle
  BbaFrameMask previous_mask_;
};

class DctDecoder final : public BbaModeDecoder {
 public:
  std::unique_ptr<BbaModeDecoder> Clone() const override { return std::make_unique<DctDecoder>(*this); }
  BbaCodingMode mode() const override { return BbaCodingMode::kDct; }
  bool synchronized() const override { return have_intra_; }
  const BbaDecodedFrame& state() const override { return current_; }

  Status Init(const BbaHeader& header) override {
    BS_RETURN_IF_ERROR(header.Validate());
    if (header.mode != BbaCodingMode::kDct) return MakeError(ErrorCode::kInvalidArgument, "the DCT decoder got a header whose mode is not DCT");
    header_ = header;
    steps_ = *DctStepsForQuant(header_.quant);
    current_.bones.assign(header_.bones.size(), BoneValues{});
    current_.muscles.assign(header_.muscles.size(), MuscleValues{});
    Resync();
    return Status::Ok();
  }
  void Resync() override { have_intra_ = false; }

  Result<BbaUnitSummary> Inspect(const BbaUnitView& unit) const override {
    BS_ASSIGN_OR_RETURN(const BbaDctUnitInfo info, InspectBbaDctUnit(header_, unit));
    BbaUnitSummary out;
    out.bits = info.bits;
    out.intra = info.intra;
    out.mask_repeat = info.mask_repeat;
    out.has_mask = info.has_mask;
    out.mask = info.mask;
    out.frames = static_cast<uint32_t>(info.frames);
    out.segment = true;
    return out;
  }

  Status Decode(const BbaUnitView& unit, BbaFrameQueue* out) override;

 private:
  BbaHeader header_;
  DctSteps steps_{};
  bool have_intra_ = false;
  uint32_t next_frame_ = 0;  // the frame the next segment must start at
  BbaFrameMask mask_;        // of the previous segment
  BbaFrameMask read_mask_;   // scratch
  std::unordered_map<uint32_t, DctTrackContext> contexts_;  // the tracks of the previous segment
  std::unordered_map<uint32_t, DctTrackContext> next_contexts_;  // scratch
  std::vector<uint32_t> keys_;
  std::vector<DctSamples> samples_;
  std::vector<double> step_;
  BbaDecodedFrame current_;  // the state after the last decoded frame
};

Status DctDecoder::Decode(const BbaUnitView& unit, BbaFrameQueue* out) {
  const std::string where = "segment at " + FrameWhere(unit.frame_number);
  auto fail = [&](const Error& e) {
    Resync();  // the contexts are unusable: wait for the next intra segment
    return Status(MakeError(e.code, where + e.message));
  };
  BitReader r(unit.data, unit.size);
  auto head = ReadUnitHead(r);
  if (!head.ok()) return fail(head.error());
  // checked first (SPEC.md §9.1): an intra record whose unit says "predicted" is an error
  if (head->intra != unit.intra) return fail(MakeError(ErrorCode::kCorrupt, "the unit's intra flag differs from its container record's"));
  if (!head->intra && !have_intra_) return Status::Ok();  // joining mid-stream: skip to an intra segment
  if (have_intra_ && unit.frame_number != next_frame_) {
    return fail(MakeError(ErrorCode::kCorrupt, "the segment starts at frame " + std::to_string(unit.frame_number) +
                                                   ", the previous one ended before frame " + std::to_string(next_frame_)));
  }
  if (static_cast<uint64_t>(unit.frame_number) + static_cast<uint64_t>(head->count) > uint64_t{0xffffffff}) {
    return fail(MakeError(ErrorCode::kCorrupt, "the segment's frames pass frame number 2^32 - 1"));
  }
  const BbaFrameMask* mask = &mask_;
  if (!head->repeat) {
    auto m = bba::ReadMask(r, header_);
    if (!m.ok()) return fail(m.error());
    read_mask_ = std::move(*m);
    mask = &read_mask_;
  }
  keys_ = bba::ValueKeys(*mask);
  next_contexts_.clear();
  samples_.resize(keys_.size());
  for (size_t i = 0; i < keys_.size(); ++i) {
    DctTrackContext ctx;
    if (!head->intra) {
      auto it = contexts_.find(keys_[i]);
      if (it != contexts_.end()) ctx = it->second;
    }
    auto at = [i] { return "value " + std::to_string(i) + ": "; };
    auto levels = ReadDctSegment(&r, ctx);
    if (!levels.ok()) return fail(MakeError(levels.error().code, at() + levels.error().message));
    auto coefficients = DequantizeDct(*levels, steps_);
    if (!coefficients.ok()) return fail(MakeError(coefficients.error().code, at() + coefficients.error().message));
    auto x = InverseDct(*coefficients);
    if (!x.ok()) return fail(MakeError(x.error().code, at() + x.error().message));
    samples_[i] = *x;
    ctx.Update(*levels);
    next_contexts_[keys_[i]] = ctx;
  }
  if (r.bits_left() >= 8) {
    return fail(MakeError(ErrorCode::kCorrupt, r.Where() + std::to_string(r.bits_left()) + " bits of unexpected data after the segment"));
  }
  auto pad = r.ReadBits(static_cast<int>(r.bits_left()));
  if (!pad.ok() || *pad != 0) return fail(MakeError(ErrorCode::kCorrupt, r.Where() + "non-zero padding after the segment"));

  // commit
  if (head->intra) {
    for (auto& b : current_.bones) b = BoneValues{};
    for (auto& m : current_.muscles) m = MuscleValues{};
  }
  SizeMuscles(current_, *mask);
  step_.resize(keys_.size());
  for (size_t i = 0; i < keys_.size(); ++i) step_[i] = bba::KeyStep(header_, keys_[i]);
  for (int n = 0; n < head->count; ++n) {
    for (size_t i = 0; i < keys_.size(); ++i) {
      SetValue(current_, keys_[i], static_cast<double>(samples_[i][static_cast<size_t>(n)]) * step_[i]);
    }
    current_.frame_number = unit.frame_number + static_cast<uint32_t>(n);
    current_.interpolated = false;
    current_.concealed = false;
    out->PushBack(current_.bones.size(), current_.muscles.size()) = current_;
  }
  have_intra_ = true;
  next_frame_ = unit.frame_number + static_cast<uint32_t>(head->count);
  if (!head->repeat) std::swap(mask_, read_mask_);
  std::swap(contexts_, next_contexts_);
  return Status::Ok();
}

}  // namespace

Result<BbaDctUnitInfo> InspectBbaDctUnit(const BbaHeader& header, const BbaUnitView& unit) {
  BitReader r(unit.data, unit.size);
  auto head = ReadUnitHead(r);
  if (!head.ok()) return head.error();
  BbaDctUnitInfo info;
  info.intra = head->intra;
  info.first_frame = unit.frame_number;
  info.frames = head->count;
  info.mask_repeat = head->repeat;
  info.bits = static_cast<uint64_t>(unit.size) * 8;
  if (!head->repeat) {
    BS_ASSIGN_OR_RETURN(info.mask, bba::ReadMask(r, header));
    info.has_mask = true;
  }
  return info;
}

std::unique_ptr<BbaModeDecoder> MakeBbaDctDecoder() { return std::make_unique<DctDecoder>(); }
std::unique_ptr<BbaModeEncoder> MakeBbaDctEncoder() { return std::make_unique<DctEncoder>(); }

}  // namespace bonestream::codec
