// BbaDecoder: send/receive around the decoder of the header's coding mode, loss,
// concealment, seek and sampling (SPEC.md §6.5, §6.8); key-frame interpolation.
#include "bonestream/codec/bba_decoder.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "bba_syntax.hpp"
#include "bonestream/codec/euler.hpp"

namespace bonestream::codec {

BoneValues InterpolateBoneValues(const BoneValues& a, const BoneValues& b, double t, int order, BbaInterpolation interpolation) {
  BoneValues r{};
  for (int c = 0; c < kBoneComponents; ++c) r[c] = a[c] + (b[c] - a[c]) * t;
  if (interpolation == BbaInterpolation::kLinear) return r;  // SPEC.md §6.5: every component the lerp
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

namespace bba {

void InterpolateFrame(const BbaHeader& h, const BbaDecodedFrame& a, const BbaDecodedFrame& b, double t, BbaDecodedFrame* out) {
  out->bones.resize(b.bones.size());
  if (h.interpolation == BbaInterpolation::kLinear) {
    LerpBones(a.bones.data(), b.bones.data(), t, b.bones.size(), out->bones.data());
  } else {
    for (size_t i = 0; i < b.bones.size(); ++i) out->bones[i] = InterpolateBoneValues(a.bones[i], b.bones[i], t, h.bones[i].rotation_order);
  }
  InterpolateMuscles(a, b, t, out);
}

void LerpBones(const BoneValues* __restrict a, const BoneValues* __restrict b, double t, size_t n, BoneValues* __restrict out) {
  // one straight loop over 16 doubles a bone: the compiler vectorizes it (no contraction:
  // the codec is compiled with -ffp-contract=off, so each step stays one rounded operation)
  for (size_t i = 0; i < n; ++i) {
    const double* x = a[i].data();
    const double* y = b[i].data();
    double* r = out[i].data();
    for (int c = 0; c < kBoneComponents; ++c) r[c] = x[c] + (y[c] - x[c]) * t;
  }
}

void InterpolateMuscles(const BbaDecodedFrame& a, const BbaDecodedFrame& b, double t, BbaDecodedFrame* out) {
  out->muscles.resize(b.muscles.size());
  for (size_t m = 0; m < b.muscles.size(); ++m) {
    const MuscleValues& x = a.muscles[m];
    const MuscleValues& y = b.muscles[m];
    MuscleValues& r = out->muscles[m];
    r = y;
    if (x.control_points.size() != y.control_points.size() || x.knots.size() != y.knots.size()) continue;
    auto lerp = [t](const std::vector<double>& p, const std::vector<double>& q, std::vector<double>& o) {
      for (size_t i = 0; i < o.size(); ++i) o[i] = p[i] + (q[i] - p[i]) * t;
    };
    lerp(x.control_points, y.control_points, r.control_points);
    lerp(x.weights, y.weights, r.weights);
    lerp(x.knots, y.knots, r.knots);
  }
}

}  // namespace bba

Result<BbaUnitSummary> InspectBbaUnit(const BbaHeader& header, const BbaUnitView& unit) {
  auto mode = MakeBbaModeDecoder(header.mode);
  if (!mode) return MakeError(ErrorCode::kUnsupported, "coding mode " + std::to_string(static_cast<int>(header.mode)));
  BS_RETURN_IF_ERROR(mode->Init(header));
  return mode->Inspect(unit);
}

BbaDecoder::BbaDecoder() = default;
BbaDecoder::~BbaDecoder() = default;
BbaDecoder::BbaDecoder(BbaDecoder&&) noexcept = default;
BbaDecoder& BbaDecoder::operator=(BbaDecoder&&) noexcept = default;

BbaDecoder::BbaDecoder(const BbaDecoder& o)
    : header_(o.header_),
      options_(o.options_),
      mode_(o.mode_ ? o.mode_->Clone() : nullptr),
      queue_(o.queue_),
      decoded_(),
      initialized_(o.initialized_),
      flushed_(o.flushed_),
      lost_(o.lost_),
      have_output_(o.have_output_),
      last_output_(o.last_output_),
      last_(o.last_),
      before_last_(o.before_last_),
      have_before_last_(o.have_before_last_),
      seeking_(o.seeking_),
      seek_frame_(o.seek_frame_),
      concealed_total_(o.concealed_total_),
      history_{o.history_[0], o.history_[1]},
      history_count_(o.history_count_) {}

BbaDecoder& BbaDecoder::operator=(const BbaDecoder& o) {
  if (this != &o) {
    BbaDecoder copy(o);
    *this = std::move(copy);
  }
  return *this;
}

Status BbaDecoder::Init(const BbaHeader& header, const BbaDecoderOptions& options) {
  BS_RETURN_IF_ERROR(header.Validate());
  auto mode = MakeBbaModeDecoder(header.mode);
  if (!mode) return MakeError(ErrorCode::kUnsupported, "coding mode " + std::to_string(static_cast<int>(header.mode)));
  header_ = header;
  options_ = options;
  mode_ = std::move(mode);
  initialized_ = true;
  Reset();
  return Status::Ok();
}

void BbaDecoder::Reset() {
  if (!initialized_) return;
  (void)mode_->Init(header_);  // validated in Init
  queue_.Clear();
  decoded_.Clear();
  flushed_ = lost_ = have_output_ = have_before_last_ = seeking_ = false;
  history_count_ = 0;
}

void BbaDecoder::Seek(uint32_t frame) {
  Reset();
  seeking_ = true;
  seek_frame_ = frame;
}

void BbaDecoder::SendLost() {
  if (!initialized_) return;
  lost_ = true;
  mode_->Resync();
}

void BbaDecoder::Flush() { flushed_ = true; }

Status BbaDecoder::SendUnit(const BbaUnitView& unit) {
  if (!initialized_) return MakeError(ErrorCode::kInvalidArgument, "BbaDecoder::SendUnit before Init");
  if (flushed_) return MakeError(ErrorCode::kInvalidArgument, "BbaDecoder::SendUnit after Flush (Reset or Seek first)");
  if (unit.after_loss && !unit.intra && !lost_) SendLost();  // the demuxer saw the loss
  // the pose to hold (kExtrapolate keeps last_ up to date itself)
  if (lost_ && (options_.concealment == BbaConcealment::kHold || !have_output_)) last_ = mode_->state();
  if (lost_ && !unit.intra) {
    // nothing to predict from until the next intra unit, but the unit's frame number is
    // known: the frames up to it are concealed now, not when the intra unit comes (§6.8)
    Conceal(unit.frame_number == UINT32_MAX ? UINT32_MAX : unit.frame_number + 1);
    return Status::Ok();
  }
  decoded_.Clear();
  const Status st = mode_->Decode(unit, &decoded_);
  if (!st.ok()) {
    SendLost();  // a damaged unit is a lost unit
    return st;
  }
  if (decoded_.empty()) return Status::Ok();  // skipped: waiting for an intra unit
  if (lost_) {
    Conceal(decoded_.Front().frame_number);
    lost_ = false;
  }
  Enqueue(decoded_);
  return Status::Ok();
}

void BbaDecoder::Enqueue(BbaFrameQueue& from) {
  while (!from.empty()) {
    BbaDecodedFrame& f = from.Front();
    if (seeking_ && f.frame_number < seek_frame_) {
      from.DropFront();
      continue;
    }
    seeking_ = false;
    if (options_.concealment == BbaConcealment::kExtrapolate) {
      // the last two frames, for extrapolation (one copy per frame in this mode only)
      if (have_output_) {
        std::swap(before_last_, last_);
        have_before_last_ = true;
      }
      last_ = f;
    }
    have_output_ = true;
    last_output_ = f.frame_number;
    from.MoveFrontTo(&queue_);
  }
}

void BbaDecoder::Conceal(uint32_t up_to_frame) {
  const uint32_t first = have_output_ ? last_output_ + 1 : 0;
  if (up_to_frame <= first || up_to_frame - first > options_.max_concealed_frames) return;
  // last_: the last decoded frame (kHold: the mode decoder's state before the intra unit)
  const BbaDecodedFrame& hold = last_;
  const bool extrapolate = options_.concealment == BbaConcealment::kExtrapolate && have_before_last_ &&
                           last_.frame_number > before_last_.frame_number;
  for (uint32_t n = first; n < up_to_frame; ++n) {
    if (seeking_ && n < seek_frame_) continue;
    BbaDecodedFrame& f = queue_.PushBack(hold.bones.size(), hold.muscles.size());
    const uint32_t ahead = n - last_.frame_number;
    if (extrapolate && ahead <= options_.max_extrapolation) {
      const double t = 1.0 + static_cast<double>(ahead) / static_cast<double>(last_.frame_number - before_last_.frame_number);
      bba::InterpolateFrame(header_, before_last_, last_, t, &f);
    } else if (extrapolate) {
      const double t = 1.0 + static_cast<double>(options_.max_extrapolation) / static_cast<double>(last_.frame_number - before_last_.frame_number);
      bba::InterpolateFrame(header_, before_last_, last_, t, &f);
    } else {
      f.bones = hold.bones;
      f.muscles = hold.muscles;
    }
    f.frame_number = n;
    f.interpolated = false;
    f.concealed = true;
    ++concealed_total_;
  }
  if (up_to_frame > 0) {
    have_output_ = true;
    last_output_ = up_to_frame - 1;
  }
}

BbaReceiveStatus BbaDecoder::ReceiveFrame(BbaDecodedFrame* frame) {
  if (queue_.empty()) return flushed_ ? BbaReceiveStatus::kEof : BbaReceiveStatus::kAgain;
  queue_.PopInto(frame);
  if (options_.keep_sample_history) {
    if (history_count_ == 2) std::swap(history_[0], history_[1]);
    history_[history_count_ == 2 ? 1 : history_count_] = *frame;
    history_count_ = std::min(history_count_ + 1, 2);
  }
  return BbaReceiveStatus::kFrame;
}

Status BbaDecoder::Sample(double frame_time, BbaDecodedFrame* out) const {
  if (!options_.keep_sample_history) return MakeError(ErrorCode::kInvalidArgument, "BbaDecoder::Sample needs keep_sample_history");
  if (history_count_ == 0) return MakeError(ErrorCode::kInvalidArgument, "BbaDecoder::Sample before any frame was received");
  if (!std::isfinite(frame_time)) return MakeError(ErrorCode::kInvalidArgument, "BbaDecoder::Sample: time is not finite");
  const BbaDecodedFrame& newest = history_[history_count_ - 1];
  const BbaDecodedFrame& older = history_[0];
  if (frame_time >= static_cast<double>(newest.frame_number)) {
    *out = newest;
    out->frame_number = static_cast<uint32_t>(std::min(std::floor(frame_time), 4294967295.0));
    out->concealed = newest.concealed || frame_time > static_cast<double>(newest.frame_number) + 1.0;
    return Status::Ok();
  }
  if (history_count_ < 2 || frame_time < static_cast<double>(older.frame_number)) {
    return MakeError(ErrorCode::kInvalidArgument, "BbaDecoder::Sample: time " + std::to_string(frame_time) +
                                                      " is before the last two received frames");
  }
  const double span = static_cast<double>(newest.frame_number - older.frame_number);
  const double t = (frame_time - static_cast<double>(older.frame_number)) / span;
  bba::InterpolateFrame(header_, older, newest, t, out);
  out->frame_number = static_cast<uint32_t>(std::floor(frame_time));
  out->interpolated = t > 0.0;
  out->concealed = older.concealed || newest.concealed;
  return Status::Ok();
}

Status DecodeUnitInto(BbaDecoder& decoder, const BbaAccessUnit& unit, std::vector<BbaDecodedFrame>* out) {
  const Status st = decoder.SendUnit(unit);
  BbaDecodedFrame frame;
  while (decoder.ReceiveFrame(&frame) == BbaReceiveStatus::kFrame) out->push_back(std::move(frame));
  return st;
}

}  // namespace bonestream::codec
