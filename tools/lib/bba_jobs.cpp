#include "bba_jobs.hpp"

#include "armature_bake.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "bonestream/codec/quantizer.hpp"
#include "bonestream/scene/sbm_io.hpp"
#include "bonestream/scene/skeleton_chunk.hpp"

namespace bonestream::tools {
namespace {

// Default base steps for Q >= 1 (SPEC.md §7): chosen so that Q = 1 keeps the CMU clip's
// joint error under 0.05 % of the skeleton height.
constexpr double kDefaultRotationStep = 2e-4;          // rad
constexpr double kDefaultTranslationFraction = 2e-5;   // of the skeleton height
constexpr double kDefaultScaleStep = 1e-4;

double AngleDifference(double a, double b) { return std::remainder(a - b, 2 * std::numbers::pi); }

bool IsAngle(int c) { return (c >= codec::kRa && c <= codec::kRc) || c == codec::kSoAngle; }

}  // namespace

Result<codec::BbaHeader> MakeBbaHeader(const SkeletalClip& clip, const BbaEncodeSettings& settings) {
  BS_RETURN_IF_ERROR(clip.skeleton.Validate());
  if (settings.quant < 0 || settings.quant > codec::kMaxQuant) {
    return MakeError(ErrorCode::kInvalidArgument, "--q must be 0..31, got " + std::to_string(settings.quant));
  }
  if (!(clip.motion.frame_time > 0)) return MakeError(ErrorCode::kInvalidArgument, clip.source + ": frame time must be > 0");
  codec::BbaHeader h;
  h.frame_rate = 1.0 / clip.motion.frame_time;
  h.mode = settings.mode;
  h.quant = settings.quant;
  h.prediction_order = settings.prediction_order;
  h.intra_period = settings.intra_period >= 0 ? static_cast<uint32_t>(settings.intra_period)
                                              : static_cast<uint32_t>(std::max(1.0, std::round(h.frame_rate)));
  const double height = std::max(clip.skeleton.Height(), 1e-9);
  double rot = settings.rotation_step > 0 ? settings.rotation_step : kDefaultRotationStep;
  double trans = settings.translation_step > 0 ? settings.translation_step : kDefaultTranslationFraction * height;
  if (settings.quant == 0) {
    // lossless: one level = one unit of the source's last decimal
    const double unit = std::pow(10.0, -clip.decimals);
    rot = unit * std::numbers::pi / 180.0;
    trans = unit;
  }
  h.step.fill(kDefaultScaleStep);
  h.step[codec::kClassTranslation] = trans;
  h.step[codec::kClassCenter] = trans;
  h.step[codec::kClassMuscleControlPoint] = trans;
  h.step[codec::kClassRotation] = rot;
  h.step[codec::kClassScaleOrientationAngle] = rot;
  for (const scene::Bone& b : clip.skeleton.bones) {
    h.bones.push_back({static_cast<uint16_t>(b.id), static_cast<uint8_t>(b.rotation_order)});
  }
  BS_RETURN_IF_ERROR(h.Validate());
  return h;
}

std::vector<size_t> SelectKeyFrames(const scene::Skeleton& skeleton, const scene::Motion& motion, double tolerance,
                                    size_t max_gap) {
  const size_t n = motion.frames.size();
  std::vector<size_t> keys;
  if (n == 0) return keys;
  std::vector<std::vector<glm::dvec3>> truth(n);
  for (size_t f = 0; f < n; ++f) truth[f] = scene::JointPositions(skeleton, motion.frames[f]);
  auto fits = [&](size_t a, size_t b) {
    scene::Pose pose(skeleton.bones.size());
    for (size_t f = a + 1; f < b; ++f) {
      const double t = static_cast<double>(f - a) / static_cast<double>(b - a);
      for (size_t j = 0; j < pose.size(); ++j) {
        pose[j] = codec::InterpolateBoneValues(motion.frames[a][j], motion.frames[b][j], t, skeleton.bones[j].rotation_order);
      }
      const auto p = scene::JointPositions(skeleton, pose);
      for (size_t j = 0; j < p.size(); ++j) {
        if (glm::distance(p[j], truth[f][j]) > tolerance) return false;
      }
    }
    return true;
  };
  size_t a = 0;
  keys.push_back(0);
  while (a + 1 < n) {
    size_t b = a + 1;
    while (b + 1 < n && b + 1 - a <= max_gap && fits(a, b + 1)) ++b;
    keys.push_back(b);
    a = b;
  }
  return keys;
}

MotionError CompareMotions(const scene::Skeleton& skeleton, const scene::Motion& reference, const scene::Motion& decoded) {
  MotionError e;
  e.height = skeleton.Height();
  const size_t n = std::min(reference.frames.size(), decoded.frames.size());
  double sum = 0, sq = 0;
  size_t count = 0, params = 0;
  for (size_t f = 0; f < n; ++f) {
    const auto a = scene::JointPositions(skeleton, reference.frames[f]);
    const auto b = scene::JointPositions(skeleton, decoded.frames[f]);
    for (size_t j = 0; j < a.size(); ++j) {
      const double d = glm::distance(a[j], b[j]);
      e.max_err = std::max(e.max_err, d);
      sum += d;
      ++count;
    }
    for (size_t j = 0; j < skeleton.bones.size(); ++j) {
      for (int c = 0; c < codec::kBoneComponents; ++c) {
        if (!(skeleton.bones[j].animated & (1u << c))) continue;
        const double x = reference.frames[f][j][c], y = decoded.frames[f][j][c];
        const double d = IsAngle(c) ? AngleDifference(x, y) : x - y;
        sq += d * d;
        ++params;
      }
    }
  }
  e.mean_err = count ? sum / static_cast<double>(count) : 0.0;
  e.mse = params ? sq / static_cast<double>(params) : 0.0;
  e.err_pct_height = e.height > 0 ? 100.0 * e.max_err / e.height : 0.0;
  return e;
}

Result<DecodedClip> DecodeBbaToClip(const codec::BbaFile& file, size_t first_unit) {
  DecodedClip out;
  if (file.model.type == codec::BbaModelType::kSkeleton) {
    auto skeleton = scene::ParseSkeleton(file.model.bytes.data(), file.model.bytes.size());
    if (!skeleton.ok()) return MakeError(skeleton.error().code, "model chunk: " + skeleton.error().message);
    out.skeleton = std::move(*skeleton);
  } else if (file.model.type == codec::BbaModelType::kSbm) {
    auto model = scene::DecodeSbm(file.model.bytes);
    if (!model.ok()) return MakeError(model.error().code, "model chunk (.sbm): " + model.error().message);
    out.skeleton = scene::SkeletonOf(*model);
    BakeArmature(ArmatureOf(*model, nullptr), &out.skeleton, nullptr);  // as the encoder did (armature_bake.hpp)
  } else {
    return MakeError(ErrorCode::kUnsupported, "the .bba file carries no model chunk (the model travels elsewhere)");
  }
  // stream bone index -> skeleton bone index
  std::vector<int> target(file.header.bones.size(), -1);
  for (size_t i = 0; i < file.header.bones.size(); ++i) {
    target[i] = out.skeleton.IndexOfId(file.header.bones[i].id);
    if (target[i] < 0) {
      return MakeError(ErrorCode::kCorrupt, "the stream animates boneID " + std::to_string(file.header.bones[i].id) +
                                                " that the model chunk does not have");
    }
  }
  BS_ASSIGN_OR_RETURN(auto frames, codec::DecodeBbaUnits(file, first_unit));
  out.motion.frame_time = 1.0 / file.header.frame_rate;
  out.motion.frames.reserve(frames.size());
  for (const auto& f : frames) {
    scene::Pose pose = scene::RestPose(out.skeleton);
    for (size_t i = 0; i < f.bones.size(); ++i) pose[static_cast<size_t>(target[i])] = f.bones[i];
    out.motion.frames.push_back(std::move(pose));
  }
  return out;
}

Result<BbaEncodeReport> EncodeClipToBba(const SkeletalClip& clip, const BbaEncodeSettings& settings) {
  BS_ASSIGN_OR_RETURN(codec::BbaHeader header, MakeBbaHeader(clip, settings));
  const size_t n = clip.motion.frames.size();
  if (n == 0) return MakeError(ErrorCode::kInvalidArgument, clip.source + ": the clip has no frames");
  if (settings.keyframe_tolerance < 0) return MakeError(ErrorCode::kInvalidArgument, "--keyframe-tolerance must be >= 0");
  if (settings.keyframe_tolerance > 0 && settings.mode == codec::BbaCodingMode::kDct) {
    return MakeError(ErrorCode::kInvalidArgument, "--keyframe-tolerance works with the predictive mode only (DCT segments are dense)");
  }
  std::vector<size_t> keys;
  if (settings.keyframe_tolerance > 0) {
    const size_t max_gap = header.intra_period > 0 ? header.intra_period : 256;
    keys = SelectKeyFrames(clip.skeleton, clip.motion, settings.keyframe_tolerance, max_gap);
  } else {
    keys.resize(n);
    for (size_t f = 0; f < n; ++f) keys[f] = f;
  }
  codec::BbaFrameMask mask;
  for (size_t j = 0; j < clip.skeleton.bones.size(); ++j) {
    if (clip.skeleton.bones[j].animated) mask.bones.push_back({static_cast<uint16_t>(j), clip.skeleton.bones[j].animated});
  }
  std::vector<codec::BbaSourceFrame> frames(keys.size());
  for (size_t k = 0; k < keys.size(); ++k) {
    frames[k].frame_number = static_cast<uint32_t>(keys[k]);
    frames[k].mask = mask;
    frames[k].bones = clip.motion.frames[keys[k]];
  }
  codec::BbaEncoder encoder;
  BbaEncodeReport report;
  BS_ASSIGN_OR_RETURN(report.file.units, encoder.Encode(&header, frames));
  report.file.header = header;
  if (settings.embed_model) {
    if (!clip.model) return MakeError(ErrorCode::kInvalidArgument, clip.source + ": --embed-model needs a source with a skinned model (glTF)");
    BS_ASSIGN_OR_RETURN(report.file.model.bytes, scene::EncodeSbm(*clip.model));
    report.file.model.type = codec::BbaModelType::kSbm;
  } else {
    report.file.model.type = codec::BbaModelType::kSkeleton;
    report.file.model.bytes = scene::SerializeSkeleton(clip.skeleton);
  }
  report.stats = encoder.stats();

  BS_ASSIGN_OR_RETURN(DecodedClip decoded, DecodeBbaToClip(report.file));
  if (decoded.motion.frames.size() != n) {
    return MakeError(ErrorCode::kCorrupt, "internal: the decoder returned " + std::to_string(decoded.motion.frames.size()) +
                                              " frames for " + std::to_string(n));
  }
  report.error = CompareMotions(clip.skeleton, clip.motion, decoded.motion);
  report.frames = n;
  report.key_frames = keys.size();
  report.bytes = codec::SerializeBbaFile(report.file).size();
  for (const auto& u : report.file.units) report.stream_bytes += u.bytes.size();
  report.fps = header.frame_rate;
  report.duration_s = static_cast<double>(n) * clip.motion.frame_time;
  report.kbps = static_cast<double>(report.bytes) * 8.0 / report.duration_s / 1000.0;
  report.stream_kbps = static_cast<double>(report.stream_bytes) * 8.0 / report.duration_s / 1000.0;
  return report;
}

}  // namespace bonestream::tools
