// The BBA stream at the scene level: header, key frames, error measures, decoded clips.
#include "bonestream/scene/bba_clip_codec.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "bonestream/codec/quantizer.hpp"
#include "bonestream/scene/armature_bake.hpp"
#include "bonestream/scene/sbm_io.hpp"
#include "bonestream/scene/skeleton_chunk.hpp"

namespace bonestream::scene {
namespace {

// Default base steps for Q >= 1 (SPEC.md §7): chosen so that Q = 1 keeps the CMU clip's
// joint error under 0.05 % of the skeleton height.
constexpr double kDefaultRotationStep = 2e-4;          // rad
constexpr double kDefaultTranslationFraction = 2e-5;   // of the skeleton height
constexpr double kDefaultScaleStep = 1e-4;

double AngleDifference(double a, double b) { return std::remainder(a - b, 2 * std::numbers::pi); }

bool IsAngle(int c) { return (c >= codec::kRa && c <= codec::kRc) || c == codec::kSoAngle; }

}  // namespace

Result<codec::BbaHeader> MakeBbaHeader(const Skeleton& skeleton, double frame_time, int decimals, const BbaEncodeSettings& settings) {
  BS_RETURN_IF_ERROR(skeleton.Validate());
  if (settings.quant < 0 || settings.quant > codec::kMaxQuant) {
    return MakeError(ErrorCode::kInvalidArgument, "--q must be 0..31, got " + std::to_string(settings.quant));
  }
  if (!(frame_time > 0)) return MakeError(ErrorCode::kInvalidArgument, "frame time must be > 0");
  codec::BbaHeader h;
  h.frame_rate = 1.0 / frame_time;
  h.mode = settings.mode;
  h.quant = settings.quant;
  h.prediction_order = settings.prediction_order;
  h.entropy_coder = settings.entropy_coder;
  h.interpolation = settings.interpolation;
  h.intra_period = settings.intra_period >= 0 ? static_cast<uint32_t>(settings.intra_period)
                                              : static_cast<uint32_t>(std::max(1.0, std::round(h.frame_rate)));
  const double height = std::max(skeleton.Height(), 1e-9);
  if (!(settings.step_scale > 0) || !std::isfinite(settings.step_scale)) {
    return MakeError(ErrorCode::kInvalidArgument, "the step scale must be > 0");
  }
  double rot = (settings.rotation_step > 0 ? settings.rotation_step : kDefaultRotationStep) * settings.step_scale;
  double trans = (settings.translation_step > 0 ? settings.translation_step : kDefaultTranslationFraction * height) * settings.step_scale;
  if (settings.quant == 0) {
    // lossless: one level = one unit of the source's last decimal
    const double unit = std::pow(10.0, -decimals);
    rot = unit * std::numbers::pi / 180.0;
    trans = unit;
  }
  h.step.fill(kDefaultScaleStep);
  h.step[codec::kClassTranslation] = trans;
  h.step[codec::kClassCenter] = trans;
  h.step[codec::kClassMuscleControlPoint] = trans;
  h.step[codec::kClassRotation] = rot;
  h.step[codec::kClassScaleOrientationAngle] = rot;
  for (const Bone& b : skeleton.bones) {
    h.bones.push_back({static_cast<uint16_t>(b.id), static_cast<uint8_t>(b.rotation_order)});
  }
  if (settings.allocation == BbaAllocation::kLever) h.bone_step_shift = LeverStepShifts(skeleton);
  if (!settings.bone_step_shift_delta.empty()) {
    if (settings.bone_step_shift_delta.size() != skeleton.bones.size()) {
      return MakeError(ErrorCode::kInvalidArgument, "bone step shift deltas: " + std::to_string(settings.bone_step_shift_delta.size()) +
                                                        " for " + std::to_string(skeleton.bones.size()) + " bones");
    }
    h.bone_step_shift.resize(skeleton.bones.size(), 0);
    for (size_t b = 0; b < skeleton.bones.size(); ++b) {
      const int s = h.bone_step_shift[b] + settings.bone_step_shift_delta[b];
      h.bone_step_shift[b] = static_cast<uint8_t>(std::clamp(s, 0, codec::kMaxBoneStepShift));
    }
  }
  BS_RETURN_IF_ERROR(h.Validate());
  return h;
}

std::vector<double> BoneLevers(const Skeleton& skeleton) {
  const std::vector<glm::dvec3> p = JointPositions(skeleton, RestPose(skeleton));
  std::vector<double> lever(skeleton.bones.size(), 0.0);
  for (size_t d = 0; d < skeleton.bones.size(); ++d) {
    for (int a = skeleton.bones[d].parent; a >= 0; a = skeleton.bones[static_cast<size_t>(a)].parent) {
      double& l = lever[static_cast<size_t>(a)];
      l = std::max(l, glm::distance(p[d], p[static_cast<size_t>(a)]));
    }
  }
  return lever;
}

std::vector<uint8_t> LeverStepShifts(const Skeleton& skeleton) {
  constexpr codec::BoneMask kLeverComponents =
      codec::BoneMask{(1u << codec::kRa) | (1u << codec::kRb) | (1u << codec::kRc) | (1u << codec::kSx) | (1u << codec::kSy) |
                      (1u << codec::kSz) | (1u << codec::kSoAngle)};
  const std::vector<double> lever = BoneLevers(skeleton);
  const double floor_lever = std::max(skeleton.Height(), 1e-9) / 64.0;
  double longest = 0.0;
  for (size_t b = 0; b < lever.size(); ++b)
    if (skeleton.bones[b].animated & kLeverComponents) longest = std::max(longest, std::max(lever[b], floor_lever));
  std::vector<uint8_t> shift(skeleton.bones.size(), 0);
  for (size_t b = 0; b < lever.size(); ++b) {
    if (!(skeleton.bones[b].animated & kLeverComponents)) continue;
    const double ratio = longest / std::max(lever[b], floor_lever);
    const int s = static_cast<int>(std::lround(std::log2(ratio)));
    shift[b] = static_cast<uint8_t>(std::clamp(s, 0, codec::kMaxBoneStepShift));
  }
  return shift;
}

std::vector<size_t> SelectKeyFrames(const Skeleton& skeleton, const Motion& motion, double tolerance,
                                    size_t max_gap, KeyFrameSelection selection, codec::BbaInterpolation interpolation) {
  return SelectKeyFrames(skeleton, motion, motion, tolerance, max_gap, selection, interpolation);
}

namespace {

// Does interpolating keys_from's frames a and b (as the decoder does, with `interpolation`)
// keep every frame strictly between them within `tolerance` of the source's joint positions
// `truth`?
class GapCheck {
 public:
  GapCheck(const Skeleton& skeleton, const Motion& keys_from, const std::vector<std::vector<glm::dvec3>>& truth, double tolerance,
           codec::BbaInterpolation interpolation)
      : skeleton_(skeleton), keys_from_(keys_from), truth_(truth), tolerance_(tolerance), interpolation_(interpolation),
        pose_(skeleton.bones.size()) {}
  bool Fits(size_t a, size_t b) {
    for (size_t f = a + 1; f < b; ++f) {
      const double t = static_cast<double>(f - a) / static_cast<double>(b - a);
      for (size_t j = 0; j < pose_.size(); ++j) {
        const codec::BoneValues& from = keys_from_.frames[a][j];
        codec::BoneValues to = keys_from_.frames[b][j];
        if (interpolation_ == codec::BbaInterpolation::kLinear) {
          // the encoder unwraps each angle track against the last key sent (SPEC.md §7), so
          // the decoder lerps b's angle as the multiple of 2 pi nearest a's (a slerp does
          // not depend on it)
          for (int c : {codec::kRa, codec::kRb, codec::kRc, codec::kSoAngle}) to[c] = codec::UnwrapAngle(to[c], from[c]);
        }
        pose_[j] = codec::InterpolateBoneValues(from, to, t, skeleton_.bones[j].rotation_order, interpolation_);
      }
      const auto p = JointPositions(skeleton_, pose_);
      for (size_t j = 0; j < p.size(); ++j) {
        if (glm::distance(p[j], truth_[f][j]) > tolerance_) return false;
      }
    }
    return true;
  }

 private:
  const Skeleton& skeleton_;
  const Motion& keys_from_;
  const std::vector<std::vector<glm::dvec3>>& truth_;
  double tolerance_;
  codec::BbaInterpolation interpolation_;
  Pose pose_;
};

}  // namespace

std::vector<size_t> SelectKeyFrames(const Skeleton& skeleton, const Motion& motion, const Motion& keys_from, double tolerance,
                                    size_t max_gap, KeyFrameSelection selection, codec::BbaInterpolation interpolation) {
  const size_t n = std::min(motion.frames.size(), keys_from.frames.size());
  std::vector<size_t> keys;
  if (n == 0) return keys;
  max_gap = std::max<size_t>(max_gap, 1);
  std::vector<std::vector<glm::dvec3>> truth(n);
  for (size_t f = 0; f < n; ++f) truth[f] = JointPositions(skeleton, motion.frames[f]);
  GapCheck check(skeleton, keys_from, truth, tolerance, interpolation);
  if (selection == KeyFrameSelection::kGreedy) {
    size_t a = 0;
    keys.push_back(0);
    while (a + 1 < n) {
      size_t b = a + 1;
      while (b + 1 < n && b + 1 - a <= max_gap && check.Fits(a, b + 1)) ++b;
      keys.push_back(b);
      a = b;
    }
    return keys;
  }
  // kFewest: reach[a] = the farthest b (<= a + max_gap) such that every gap (a, b'] with
  // b' <= b fits, found as the greedy rule finds it from a; then the fewest keys from 0 to
  // n - 1 over those gaps (shortest path on a DAG, frames in order). The greedy chain is one
  // of these paths, so the result never has more keys than kGreedy. A frame whose own pose
  // in keys_from is beyond the tolerance (quantization) is not taken as a key when a path
  // around it exists: the dropped frame is interpolated within the tolerance instead.
  // Ties: the path whose gaps are evened out (smallest sum of squared gaps).
  std::vector<size_t> reach(n, 0);
  std::vector<bool> own_fits(n, true);
  for (size_t f = 0; f < n; ++f) {
    const auto p = JointPositions(skeleton, keys_from.frames[f]);
    for (size_t j = 0; j < p.size() && own_fits[f]; ++j) own_fits[f] = glm::distance(p[j], truth[f][j]) <= tolerance;
  }
  for (size_t a = 0; a + 1 < n; ++a) {
    size_t b = a + 1;
    while (b + 1 < n && b + 1 - a <= max_gap && check.Fits(a, b + 1)) ++b;
    reach[a] = b;
  }
  constexpr size_t kNone = static_cast<size_t>(-1);
  auto shortest = [&](bool only_fitting) {
    std::vector<size_t> count(n, kNone), prev(n, kNone), path;
    std::vector<double> spread(n, 0.0);
    count[0] = 1;
    for (size_t a = 0; a + 1 < n; ++a) {
      if (count[a] == kNone) continue;
      for (size_t b = a + 1; b <= reach[a]; ++b) {
        if (only_fitting && !own_fits[b]) continue;
        const double g = static_cast<double>(b - a);
        const size_t c = count[a] + 1;
        const double sp = spread[a] + g * g;
        if (count[b] == kNone || c < count[b] || (c == count[b] && sp < spread[b])) {
          count[b] = c;
          spread[b] = sp;
          prev[b] = a;
        }
      }
    }
    if (count[n - 1] == kNone) return path;
    for (size_t f = n - 1; f != kNone; f = prev[f]) {
      path.push_back(f);
      if (f == 0) break;
    }
    std::reverse(path.begin(), path.end());
    return path;
  };
  keys = shortest(true);
  if (keys.empty()) keys = shortest(false);  // every b in (a, a + 1] is in reach: always a path
  return keys;
}

void MotionErrorMeter::Add(const Pose& reference, const Pose& decoded) {
  const Skeleton& skeleton = *skeleton_;
  const auto a = JointPositions(skeleton, reference);
  const auto b = JointPositions(skeleton, decoded);
  for (size_t j = 0; j < a.size(); ++j) {
    const double d = glm::distance(a[j], b[j]);
    max_err_ = std::max(max_err_, d);
    sum_ += d;
    ++count_;
  }
  for (size_t j = 0; j < skeleton.bones.size(); ++j) {
    for (int c = 0; c < codec::kBoneComponents; ++c) {
      if (!(skeleton.bones[j].animated & (1u << c))) continue;
      const double x = reference[j][c], y = decoded[j][c];
      const double d = IsAngle(c) ? AngleDifference(x, y) : x - y;
      sq_ += d * d;
      ++params_;
    }
  }
}

MotionError MotionErrorMeter::Result() const {
  MotionError e;
  e.height = skeleton_->Height();
  e.max_err = max_err_;
  e.mean_err = count_ ? sum_ / static_cast<double>(count_) : 0.0;
  e.mse = params_ ? sq_ / static_cast<double>(params_) : 0.0;
  e.err_pct_height = e.height > 0 ? 100.0 * e.max_err / e.height : 0.0;
  return e;
}

MotionError CompareMotions(const Skeleton& skeleton, const Motion& reference, const Motion& decoded) {
  MotionErrorMeter meter(skeleton);
  const size_t n = std::min(reference.frames.size(), decoded.frames.size());
  for (size_t f = 0; f < n; ++f) meter.Add(reference.frames[f], decoded.frames[f]);
  return meter.Result();
}

Result<Skeleton> SkeletonOfBbaModel(codec::BbaModelType type, const uint8_t* data, size_t size) {
  if (type == codec::BbaModelType::kSkeleton) {
    auto skeleton = ParseSkeleton(data, size);
    if (!skeleton.ok()) return MakeError(skeleton.error().code, "model record: " + skeleton.error().message);
    return std::move(*skeleton);
  }
  if (type == codec::BbaModelType::kSbm) {
    auto model = DecodeSbm(std::vector<uint8_t>(data, data + size));
    if (!model.ok()) return MakeError(model.error().code, "model record (.sbm): " + model.error().message);
    Skeleton skeleton = SkeletonOf(*model);
    BakeArmature(ArmatureOf(*model, nullptr), &skeleton, nullptr);  // as the encoder did (armature_bake.hpp)
    return skeleton;
  }
  return MakeError(ErrorCode::kUnsupported, "the stream carries no model (the model travels elsewhere)");
}

Result<std::vector<int>> MapBbaBones(const codec::BbaHeader& header, const Skeleton& skeleton) {
  std::vector<int> target(header.bones.size(), -1);
  for (size_t i = 0; i < header.bones.size(); ++i) {
    target[i] = skeleton.IndexOfId(header.bones[i].id);
    if (target[i] < 0) {
      return MakeError(ErrorCode::kCorrupt, "the stream animates boneID " + std::to_string(header.bones[i].id) + " that the model does not have");
    }
  }
  return target;
}

codec::BbaFrameMask AnimatedMask(const Skeleton& skeleton) {
  codec::BbaFrameMask mask;
  for (size_t j = 0; j < skeleton.bones.size(); ++j) {
    if (skeleton.bones[j].animated) mask.bones.push_back({static_cast<uint16_t>(j), skeleton.bones[j].animated});
  }
  return mask;
}

codec::BbaSourceFrame BbaSourceFrameOf(const codec::BbaFrameMask& mask, const Pose& pose, uint32_t frame_number) {
  codec::BbaSourceFrame f;
  f.frame_number = frame_number;
  f.mask = mask;
  f.bones = pose;
  return f;
}

Result<DecodedClip> DecodeBbaToClip(const codec::BbaFile& file, size_t first_unit) {
  DecodedClip out;
  BS_ASSIGN_OR_RETURN(out.skeleton, SkeletonOfBbaModel(file.model.type, file.model.bytes.data(), file.model.bytes.size()));
  BS_ASSIGN_OR_RETURN(const std::vector<int> target, MapBbaBones(file.header, out.skeleton));
  BS_ASSIGN_OR_RETURN(auto frames, codec::DecodeBbaUnits(file, first_unit));
  out.motion.frame_time = 1.0 / file.header.frame_rate;
  out.motion.frames.reserve(frames.size());
  for (const auto& f : frames) {
    Pose pose = RestPose(out.skeleton);
    for (size_t i = 0; i < f.bones.size(); ++i) pose[static_cast<size_t>(target[i])] = f.bones[i];
    out.motion.frames.push_back(std::move(pose));
  }
  return out;
}

}  // namespace bonestream::scene
