// Key-frame interpolation with per-pair precomputation (SPEC.md §6.5); the per-t arithmetic
// is that of InterpolateBoneValues / bba::InterpolateFrame (bba_decoder.cpp), operation for
// operation.
#include "bba_frame_interpolator.hpp"
#include "bba_syntax.hpp"

#include <array>
#include <cmath>
#include <cstring>

namespace bonestream::codec::bba {
namespace {

bool AllZero(const BoneValues& v) {
  for (double c : v) {
    if (c != 0.0 || std::signbit(c)) return false;
  }
  return true;
}

}  // namespace

void FrameInterpolator::Prepare(const BbaHeader& h, const BbaDecodedFrame& a, const BbaDecodedFrame& b) {
  a_ = &a;
  b_ = &b;
  linear_ = h.interpolation == BbaInterpolation::kLinear;
  if (linear_) return;  // nothing per gap: every component is the lerp (LerpBones)
  bones_.resize(b.bones.size());
  last_b_.resize(b.bones.size());
  for (size_t i = 0; i < b.bones.size(); ++i) {
    const BoneValues& x = a.bones[i];
    const BoneValues& y = b.bones[i];
    Bone& p = bones_[i];
    KeyQuats& kq = last_b_[i];
    p.order = h.bones[i].rotation_order;
    p.zero = AllZero(x) && AllZero(y);
    if (p.zero) {
      kq.valid = false;
      continue;
    }
    // a's quaternions: those of the last pair's b when a holds the same values
    const bool same_rotation = kq.valid && kq.order == p.order && std::memcmp(kq.euler, &x[kRa], sizeof kq.euler) == 0;
    const bool same_so = kq.valid && std::memcmp(kq.axis_angle, &x[kSoX], sizeof kq.axis_angle) == 0;
    const Quat qa = same_rotation ? kq.rotation : EulerToQuat({x[kRa], x[kRb], x[kRc]}, p.order);
    const Quat sa = same_so ? kq.scale_orientation : AxisAngleToQuat(x[kSoX], x[kSoY], x[kSoZ], x[kSoAngle]);
    const Quat qb = EulerToQuat({y[kRa], y[kRb], y[kRc]}, p.order);
    const Quat sb = AxisAngleToQuat(y[kSoX], y[kSoY], y[kSoZ], y[kSoAngle]);
    p.rotation = PlanSlerp(qa, qb);
    p.scale_orientation_moves = sa != sb;
    if (p.scale_orientation_moves) p.scale_orientation = PlanSlerp(sa, sb);
    kq.valid = true;
    std::memcpy(kq.euler, &y[kRa], sizeof kq.euler);
    kq.order = p.order;
    kq.rotation = qb;
    std::memcpy(kq.axis_angle, &y[kSoX], sizeof kq.axis_angle);
    kq.scale_orientation = sb;
  }
}

void FrameInterpolator::Interpolate(double t, BbaDecodedFrame* out) const {
  const BbaDecodedFrame& a = *a_;
  const BbaDecodedFrame& b = *b_;
  out->bones.resize(b.bones.size());
  if (linear_) {
    LerpBones(a.bones.data(), b.bones.data(), t, b.bones.size(), out->bones.data());
    InterpolateMuscles(a, b, t, out);
    return;
  }
  // bones that are 0 in both frames: the same result for every such bone of one rotation
  // order, computed once per order and t
  std::array<bool, kEulerOrders> zero_done{};
  std::array<BoneValues, kEulerOrders> zero_value;
  for (size_t i = 0; i < b.bones.size(); ++i) {
    const Bone& p = bones_[i];
    BoneValues& r = out->bones[i];
    if (p.zero) {
      if (!zero_done[p.order]) {
        zero_value[p.order] = InterpolateBoneValues(a.bones[i], b.bones[i], t, p.order);
        zero_done[p.order] = true;
      }
      r = zero_value[p.order];
      continue;
    }
    const BoneValues& x = a.bones[i];
    const BoneValues& y = b.bones[i];
    for (int c = 0; c < kBoneComponents; ++c) r[c] = x[c] + (y[c] - x[c]) * t;
    const Euler e = QuatToEuler(Slerp(p.rotation, t), p.order);
    r[kRa] = e[0];
    r[kRb] = e[1];
    r[kRc] = e[2];
    if (p.scale_orientation_moves) {
      const auto aa = QuatToAxisAngle(Slerp(p.scale_orientation, t));
      r[kSoX] = aa[0];
      r[kSoY] = aa[1];
      r[kSoZ] = aa[2];
      r[kSoAngle] = aa[3];
    } else {
      for (int c = kSoX; c <= kSoAngle; ++c) r[c] = x[c];
    }
  }
  InterpolateMuscles(a, b, t, out);  // as bba::InterpolateFrame
}

}  // namespace bonestream::codec::bba
