#include "bonestream/codec/fba_stream_encoder.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "bonestream/codec/bit_writer.hpp"
#include "bonestream/codec/dct_segment_coder.hpp"
#include "bonestream/codec/quantizer.hpp"
#include "fba_bap_planes.hpp"

namespace bonestream::codec {

using fba::Bits;
using fba::Plane;
using fba::Put;
using fba::Reason;

namespace {
// A plane is final once this many bits follow it: its look-ahead windows (at most 40 bits)
// and those of the planes before it can no longer change (a start code switched on later
// changes only bits after its own plane's predecessor, SPEC-FBA §5.4).
constexpr size_t kCommitMargin = 1024;
// Rewind-guard cuts of one intra run (SPEC-FBA §5.4); beyond them a hazard is left.
constexpr int kMaxGuardCuts = 8;
constexpr uint32_t kObjectMaskBap = 2;
}  // namespace

struct FbaStreamEncoder::Held {
  int number = 0;
  std::vector<int32_t> values;   // the BAPs of held_mask_, in BAP order
  std::bitset<kNumBaps> source;  // the BAPs the pushed frame set (the error measure)
};

struct FbaStreamEncoder::Pending {
  Plane plane;
  bool psc = false;            // a plane start code precedes it
  bool explicit_skip = false;  // the last plane's '1 0000' (SPEC-FBA §5.4)
  size_t start = 0, seg = 0, end = 0;  // absolute bit positions: stuffing/header, last segment, end
};

struct FbaStreamEncoder::DctState {
  std::vector<DctTrackEncoder> tracks = std::vector<DctTrackEncoder>(kNumBaps, DctTrackEncoder(DctSteps{}));
  std::array<uint8_t, kNumBaps> cur_mask{};
  size_t since_intra = 0;
  bool first = true;
  Reason reason = Reason::kNone;  // of the open segment (kNone: an inter segment)
  size_t cap = 0;                 // the open segment's longest length
};

FbaStreamEncoder::FbaStreamEncoder(FbaEncodeOptions options) : options_(options) {}
FbaStreamEncoder::~FbaStreamEncoder() = default;
FbaStreamEncoder::FbaStreamEncoder(FbaStreamEncoder&&) noexcept = default;
FbaStreamEncoder& FbaStreamEncoder::operator=(FbaStreamEncoder&&) noexcept = default;

size_t FbaStreamEncoder::held_frames() const { return held_.size(); }

Status FbaStreamEncoder::Start(double fps, const std::array<uint8_t, kNumBaps>* union_mask) {
  const FbaEncodeOptions& o = options_;
  if (started_) return MakeError(ErrorCode::kInvalidArgument, "the FBA encoder was started already");
  if (o.quant < 0 || o.quant > kMaxQuant) {
    return MakeError(ErrorCode::kInvalidArgument, "bap_quant " + std::to_string(o.quant) + " is outside 0..31");
  }
  if (o.intra_period < 0) return MakeError(ErrorCode::kInvalidArgument, "the intra period must be >= 0");
  BS_RETURN_IF_ERROR(fba::FrameRateFields(o.frame_rate > 0 ? o.frame_rate : fps, &rate_, &sixteenths_));
  if (o.union_mask) {
    if (!union_mask) return MakeError(ErrorCode::kInvalidArgument, "the union mask needs the OR of the clip's masks at Start");
    union_mask_ = *union_mask;
  }
  coder_ = std::make_unique<fba::BapRunCoder>(options_);
  if (o.dct) dct_ = std::make_unique<DctState>();
  next_reason_ = Reason::kFirst;
  Put(&abits_, kFbaObjectStartCode, 32);
  started_ = true;
  return Status::Ok();
}

BapFrame FbaStreamEncoder::FrameOf(const Held& h) const {
  BapFrame f;
  f.number = h.number;
  f.mask = held_mask_;
  size_t j = 0;
  for (size_t k = 0; k < static_cast<size_t>(kNumBaps); ++k) {
    if (held_mask_[k]) f.value[k] = h.values[j++];
  }
  return f;
}

Status FbaStreamEncoder::PushFrame(const BapFrame& frame, std::vector<uint8_t>* bytes, std::vector<BapFrame>* recon) {
  if (!started_ || finished_) return MakeError(ErrorCode::kInvalidArgument, "PushFrame needs a started, unfinished FBA encoder");
  if (frame.number < 0) return MakeError(ErrorCode::kInvalidArgument, "negative frame number");
  if (last_number_ >= 0 && frame.number <= last_number_) {
    return MakeError(ErrorCode::kInvalidArgument, "frame numbers must increase: frame " + std::to_string(frame.number) +
                                                      " follows frame " + std::to_string(last_number_));
  }
  recon_ = recon;
  if (last_number_ < 0 && frame.number > 0) {
    BapFrame placeholder;  // SPEC-FBA §5.1: frame 0 with nothing set carries the gap
    stats_.placeholder_frames = 1;
    BS_RETURN_IF_ERROR(Take(placeholder, placeholder.mask));
  }
  last_number_ = frame.number;
  Status st;
  if (options_.union_mask) {
    BapFrame held = frame;
    for (size_t k = 0; k < static_cast<size_t>(kNumBaps); ++k) {
      if (frame.mask[k] && !union_mask_[k]) {
        return MakeError(ErrorCode::kInvalidArgument, "frame " + std::to_string(frame.number) + ": " + fba::BapLabel(static_cast<int>(k) + 1) +
                                                          " is outside the union mask given at Start");
      }
      if (frame.mask[k]) held_values_[k] = frame.value[k];
      held.value[k] = union_mask_[k] ? held_values_[k] : 0;
    }
    held.mask = union_mask_;
    st = Take(held, frame.mask);
  } else {
    st = Take(frame, frame.mask);
  }
  BS_RETURN_IF_ERROR(st);
  st = Commit(false, bytes);
  recon_ = nullptr;
  return st;
}

Status FbaStreamEncoder::Finish(std::vector<uint8_t>* bytes, std::vector<BapFrame>* recon) {
  if (!started_ || finished_) return MakeError(ErrorCode::kInvalidArgument, "Finish needs a started, unfinished FBA encoder");
  if (held_.empty()) return MakeError(ErrorCode::kInvalidArgument, "no frames to encode");
  recon_ = recon;
  Status st = dct_ ? CodeDctSegment(-1, true) : CloseRuns(-1);
  if (st.ok()) st = Commit(true, bytes);
  recon_ = nullptr;
  finished_ = true;
  return st;
}

FbaStreamEncoder::Held FbaStreamEncoder::MakeHeld(const BapFrame& f, const std::array<uint8_t, kNumBaps>& source) const {
  Held h;
  h.number = f.number;
  for (size_t k = 0; k < static_cast<size_t>(kNumBaps); ++k) {
    if (held_mask_[k]) h.values.push_back(f.value[k]);
    if (source[k]) h.source.set(k);
  }
  return h;
}

Status FbaStreamEncoder::Take(const BapFrame& f, const std::array<uint8_t, kNumBaps>& source) {
  if (dct_) return TakeDct(f, source);
  for (;;) {
    if (held_.empty()) {
      BS_RETURN_IF_ERROR(coder_->Begin(f, next_reason_));
      held_mask_ = f.mask;
      held_.push_back(MakeHeld(f, source));
      return Status::Ok();
    }
    const Reason r = coder_->Extend(f);
    if (r == Reason::kNone) {
      held_.push_back(MakeHeld(f, source));
      return Status::Ok();
    }
    next_reason_ = r;
    BS_RETURN_IF_ERROR(CloseRuns(f.number));  // then `f` is tried again on what is left open
  }
}

// The coder holds held_[0, L): a complete run, ended by held_[L] (why: next_reason_) or, when
// L is every held frame, by the frame numbered `next_number` (-1: the end of the stream).
Status FbaStreamEncoder::CloseRuns(int next_number) {
  for (;;) {
    const size_t L = coder_->frames();
    const bool tail = next_number < 0 && L == held_.size();
    BS_ASSIGN_OR_RETURN(const size_t c, CodeRun(next_number, tail));
    held_.erase(held_.begin(), held_.begin() + static_cast<std::ptrdiff_t>(c));
    if (held_.empty()) return Status::Ok();
    // a new run from held_[0]: an intra frame the rewind guard forced, or the one that ended the run
    BS_RETURN_IF_ERROR(coder_->Begin(FrameOf(held_[0]), c < L ? Reason::kRewind : next_reason_));
    size_t t = 1;
    for (; t < held_.size(); ++t) {
      const Reason r = coder_->Extend(FrameOf(held_[t]));
      if (r != Reason::kNone) {
        next_reason_ = r;
        break;
      }
    }
    if (t == held_.size() && next_number >= 0) return Status::Ok();  // the run stays open
  }
}

// Codes the coder's run (SPEC-FBA §5.4, the rewind guard per run): its planes go to the
// pending bits; when the 14-bit rewind after a P plane's segment would reach 22 zeros inside
// the next P plane of the run, the run is cut before that plane (it becomes an intra frame,
// kRewind) and coded again, at most kMaxGuardCuts times. The bits after the run are taken
// as the next intra plane's intra flag (1), or the stream's end (`tail`). Returns the
// frames coded; their reconstruction is emitted.
Result<size_t> FbaStreamEncoder::CodeRun(int next_number, bool tail) {
  const size_t base = pending_.size();
  const Reason reason = coder_->reason();
  size_t c = coder_->frames();
  for (int cuts = 0;; ++cuts) {
    std::vector<Plane> planes;
    coder_->Code(&planes);
    for (size_t t = 0; t < c; ++t) {
      const int next = t + 1 < c ? held_[t + 1].number : c < held_.size() ? held_[c].number : next_number;
      planes[t].skip = next >= 0 ? next - held_[t].number - 1 : 0;
    }
    for (Plane& p : planes) AppendPlane(std::move(p));
    const bool with_tail = tail && c == held_.size();
    if (with_tail) AppendTail();
    BS_RETURN_IF_ERROR(FixStartCodes(with_tail));
    size_t hazard = c;
    if (!with_tail) abits_.push_back(1);  // the intra flag of the plane after the run
    for (size_t t = 0; t + 1 < c; ++t) {
      const Pending& p = pending_[base + t];
      if (fba::RewindHazard(abits_, p.seg - abase_, p.end - abase_)) {
        hazard = t;
        break;
      }
    }
    if (!with_tail) abits_.pop_back();
    if (hazard == c || cuts == kMaxGuardCuts) break;
    Truncate(base);
    c = hazard + 1;
    BS_RETURN_IF_ERROR(coder_->Begin(FrameOf(held_[0]), reason));
    for (size_t t = 1; t < c; ++t) coder_->Extend(FrameOf(held_[t]));  // taken before, so taken again
  }
  size_t i = 0;
  BS_RETURN_IF_ERROR(coder_->Reconstruct([&](const BapFrame& f) { return Emit(f, held_[i++]); }));
  return c;
}

Status FbaStreamEncoder::TakeDct(const BapFrame& f, const std::array<uint8_t, kNumBaps>& source) {
  DctState& d = *dct_;
  if (!held_.empty() && (f.mask != held_mask_ || held_.size() >= d.cap)) BS_RETURN_IF_ERROR(CodeDctSegment(f.number, false));
  if (held_.empty()) {
    Reason reason = Reason::kNone;
    if (d.first) {
      reason = Reason::kFirst;
    } else if (f.mask != d.cur_mask) {
      reason = Reason::kMask;
    } else if (options_.intra_period > 0 && d.since_intra >= static_cast<size_t>(options_.intra_period)) {
      reason = Reason::kPeriod;
    }
    if (reason != Reason::kNone) d.since_intra = 0;
    d.cap = kDctSegmentLength;
    if (options_.intra_period > 0) d.cap = std::min(d.cap, static_cast<size_t>(options_.intra_period) - d.since_intra);
    d.reason = reason;
    d.first = false;
    held_mask_ = f.mask;
  }
  held_.push_back(MakeHeld(f, source));
  return Status::Ok();
}

// One DCT segment (SPEC-FBA §7): the held frames, one mask, at most 16. It starts with an
// intra plane (first frame, mask change, intra period) whose DCT segments are intra, else
// with a P plane whose segments are inter (DC predicted); its other planes carry no data.
Status FbaStreamEncoder::CodeDctSegment(int next_number, bool tail) {
  DctState& d = *dct_;
  const FbaEncodeOptions& o = options_;
  const size_t len = held_.size();
  const auto& mask = held_mask_;
  const bool intra = d.reason != Reason::kNone;
  const std::vector<size_t> order = fba::CodingOrder(mask);
  std::array<size_t, kNumBaps> pos{};
  for (size_t k = 0, j = 0; k < static_cast<size_t>(kNumBaps); ++k) {
    if (mask[k]) pos[k] = j++;
  }
  Plane head;
  head.intra = intra;
  head.number = held_[0].number;
  head.reason = d.reason;
  if (intra) {
    Put(&head.data, static_cast<uint32_t>(o.quant), 5);
    fba::WriteMasks(&head.data, mask);
    Put(&head.data, 0, 1);  // suggested_gender
    Put(&head.data, 1, 1);  // coding_type 1: DCT
    for (size_t k : order) d.tracks[k] = DctTrackEncoder(FbaDctSteps(static_cast<int>(k) + 1, o.quant, o.bqp));
  }
  Put(&head.data, static_cast<uint32_t>(len - 1), 4);  // dct_segment_length_minus1
  head.seg_start = head.data.size();
  std::vector<BapFrame> out(len);
  for (size_t t = 0; t < len; ++t) {
    out[t].number = held_[t].number;
    out[t].mask = mask;
  }
  BitWriter w;
  for (size_t k : order) {
    std::array<int32_t, kDctSegmentLength> x{};
    for (size_t t = 0; t < len; ++t) x[t] = held_[t].values[pos[k]];
    auto rec = d.tracks[k].Encode(x.data(), static_cast<int>(len), intra, &w);
    if (!rec.ok()) {
      return MakeError(rec.error().code, "frames " + std::to_string(held_[0].number) + ".." + std::to_string(held_[len - 1].number) +
                                             ": " + fba::BapLabel(static_cast<int>(k) + 1) + ": " + rec.error().message);
    }
    for (size_t t = 0; t < len; ++t) {
      out[t].value[k] = (*rec)[t];
      if (o.quant == 0 && out[t].value[k] != x[t]) {
        return MakeError(ErrorCode::kOutOfRange,
                         "frame " + std::to_string(out[t].number) + ": " + fba::BapLabel(static_cast<int>(k) + 1) + " value " +
                             std::to_string(x[t]) + " is not reproduced exactly by DCT mode at bap_quant 0 (exact " +
                             "within ±65536 units only): use predictive mode for lossless coding");
      }
    }
  }
  fba::Append(&head.data, w);
  auto skip = [&](size_t t) {
    const int next = t + 1 < len ? held_[t + 1].number : next_number;
    return next >= 0 ? next - held_[t].number - 1 : 0;
  };
  head.skip = skip(0);
  AppendPlane(std::move(head));
  for (size_t t = 1; t < len; ++t) {
    Plane p;
    p.number = held_[t].number;
    p.skip = skip(t);
    AppendPlane(std::move(p));
  }
  if (tail) AppendTail();
  BS_RETURN_IF_ERROR(FixStartCodes(tail));
  ++stats_.dct_segments;
  for (size_t t = 0; t < len; ++t) BS_RETURN_IF_ERROR(Emit(out[t], held_[t]));
  d.cur_mask = mask;
  d.since_intra += len;
  held_.clear();
  return Status::Ok();
}

Status FbaStreamEncoder::Emit(const BapFrame& recon, const Held& source) {
  size_t j = 0;
  for (size_t k = 0; k < static_cast<size_t>(kNumBaps); ++k) {
    if (!held_mask_[k]) continue;
    const int32_t v = source.values[j++];
    if (!source.source[k]) continue;
    const double e = std::fabs(static_cast<double>(recon.value[k]) - v);
    error_.max_err = std::max(error_.max_err, e);
    error_.sum_err += e;
    error_.sum_sq_err += e * e;
    ++error_.values;
  }
  if (recon_) recon_->push_back(recon);
  return Status::Ok();
}

void FbaStreamEncoder::WritePlane(Pending* p) {
  p->start = abase_ + abits_.size();
  if (p->psc) {
    fba::Stuff(&abits_);
    Put(&abits_, kFbaPlaneStartCode, 32);
  }
  fba::WriteHeader(&abits_, p->plane, kObjectMaskBap, p->explicit_skip, rate_, sixteenths_);
  p->seg = abase_ + abits_.size() + p->plane.seg_start;
  abits_.insert(abits_.end(), p->plane.data.begin(), p->plane.data.end());
  p->end = abase_ + abits_.size();
}

void FbaStreamEncoder::AppendPlane(Plane plane) {
  Pending p;
  p.plane = std::move(plane);
  WritePlane(&p);
  pending_.push_back(std::move(p));
}

void FbaStreamEncoder::AppendTail() {
  fba::Stuff(&abits_);
  Put(&abits_, kFbaEndCode, 32);
  tail_ = true;
}

void FbaStreamEncoder::Reassemble(size_t from) {
  const bool tail = tail_;
  abits_.resize(pending_[from].start - abase_);
  for (size_t q = from; q < pending_.size(); ++q) WritePlane(&pending_[q]);
  tail_ = false;
  if (tail) AppendTail();
}

void FbaStreamEncoder::Truncate(size_t planes) {
  abits_.resize(pending_[planes].start - abase_);
  for (size_t q = planes; q < pending_.size(); ++q) {
    if (pending_[q].explicit_skip) explicit_last_ = false;
  }
  pending_.resize(planes);
  tail_ = false;
}

// Start-code emulation and the lost last frame (SPEC-FBA §5.4): a plane start code goes
// before a plane when the byte-aligned 32-bit look-ahead after the plane before it reads a
// boundary code (the last plane: '1 0000' instead, when it is the real end code reached too
// early). Decided plane by plane from the first, each time on the bits as assembled; a
// window that reaches bits not yet made waits (unless `final`). Windows of final planes that
// reach into the pending bits are checked too (a change there would need a final plane
// rewritten: reported as an error, never written wrong).
Status FbaStreamEncoder::FixStartCodes(bool final) {
  for (;;) {
    bool changed = false;
    const size_t end = abase_ + abits_.size();
    for (size_t q = 0; q < pending_.size() && !changed; ++q) {
      Pending& p = pending_[q];
      if (p.psc) continue;
      const size_t s = fba::Slot(q == 0 ? committed_end_ : pending_[q - 1].end);
      if (s + 32 > end) {
        if (final) continue;
        break;
      }
      uint32_t v = 0;
      fba::Peek32(abits_, s - abase_, &v);
      const bool first = q == 0 && !any_committed_;
      if (first ? !(v == kFbaPlaneStartCode || v == kFbaPlaneStartCodeOld) : !fba::IsBoundaryCode(v)) continue;
      if (final && !first && q + 1 == pending_.size() && v == kFbaEndCode && s == fba::Slot(p.end) && !explicit_last_) {
        explicit_last_ = p.explicit_skip = true;  // the real end code, reached too early
      } else {
        p.psc = true;  // emulation inside this plane
      }
      Reassemble(q);
      changed = true;
    }
    if (!changed) break;
  }
  for (const Recent& r : recent_) {
    uint32_t v = 0;
    const size_t s = fba::Slot(r.end);
    if (!r.next_psc && s >= abase_ && fba::Peek32(abits_, s - abase_, &v) && fba::IsBoundaryCode(v)) {
      return MakeError(ErrorCode::kLimit, "a start-code emulation reaches back more than " + std::to_string(kCommitMargin) +
                                              " bits, into planes already written (not expected in practice; please report the clip)");
    }
  }
  return Status::Ok();
}

// Planes with kCommitMargin bits after them (all when `final`) are final: counted, and their
// whole bytes written.
Status FbaStreamEncoder::Commit(bool final, std::vector<uint8_t>* bytes) {
  const size_t end = abase_ + abits_.size();
  size_t n = 0;
  while (n < pending_.size() && (final || pending_[n].end + kCommitMargin <= end)) {
    const Pending& p = pending_[n];
    ++stats_.planes;
    if (p.psc) ++stats_.plane_start_codes;
    if (p.plane.intra) {
      ++stats_.intra_frames;
      switch (p.plane.reason) {
        case Reason::kFirst: ++stats_.intra_first; break;
        case Reason::kMask: ++stats_.intra_mask_change; break;
        case Reason::kRange: ++stats_.intra_forced_range; break;
        case Reason::kPeriod: ++stats_.intra_period; break;
        case Reason::kRewind: ++stats_.intra_rewind_guard; break;
        case Reason::kNone: break;
      }
    }
    // DCT planes have no arithmetic-coded segment
    if (!dct_ && fba::RewindHazard(abits_, p.seg - abase_, p.end - abase_)) ++stats_.rewind_hazards_left;
    if (any_committed_) recent_.push_back({committed_end_, p.psc});
    committed_end_ = p.end;
    any_committed_ = true;
    ++n;
  }
  pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(n));
  std::erase_if(recent_, [&](const Recent& r) { return fba::Slot(r.end) + 32 <= committed_end_; });
  size_t keep = end;
  if (!final) {
    keep = committed_end_;
    for (const Recent& r : recent_) keep = std::min(keep, r.end);
    keep = keep / 8 * 8;
  } else {
    stats_.bits = end;
    stats_.explicit_last_skip = explicit_last_ ? 1 : 0;
  }
  const size_t count = keep - abase_;
  for (size_t i = 0; i + 8 <= count; i += 8) {
    uint8_t b = 0;
    for (size_t k = 0; k < 8; ++k) b = static_cast<uint8_t>((b << 1) | abits_[i + k]);
    bytes->push_back(b);
  }
  abits_.erase(abits_.begin(), abits_.begin() + static_cast<std::ptrdiff_t>(count));
  abase_ = keep;
  return Status::Ok();
}

}  // namespace bonestream::codec
