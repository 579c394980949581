#include "bba_jobs.hpp"

#include "bonestream/scene/sbm_io.hpp"
#include "bonestream/scene/skeleton_chunk.hpp"

namespace bonestream::tools {

Result<codec::BbaHeader> MakeBbaHeader(const SkeletalClip& clip, const BbaEncodeSettings& settings) {
  auto h = scene::MakeBbaHeader(clip.skeleton, clip.motion.frame_time, clip.decimals, settings);
  if (!h.ok()) return MakeError(h.error().code, clip.source + ": " + h.error().message);
  return h;
}

Result<codec::BbaModelChunk> ModelChunkOf(const SkeletalClip& clip, const BbaEncodeSettings& settings) {
  codec::BbaModelChunk model;
  if (settings.embed_model) {
    if (!clip.model) return MakeError(ErrorCode::kInvalidArgument, clip.source + ": --embed-model needs a source with a skinned model (glTF)");
    BS_ASSIGN_OR_RETURN(model.bytes, scene::EncodeSbm(*clip.model));
    model.type = codec::BbaModelType::kSbm;
  } else {
    model.type = codec::BbaModelType::kSkeleton;
    model.bytes = scene::SerializeSkeleton(clip.skeleton);
  }
  return model;
}

Result<BbaEncodeReport> EncodeClipToBba(const SkeletalClip& clip, const BbaEncodeSettings& settings, Progress* progress) {
  auto done = [&](size_t work) {
    if (progress) progress->Update(static_cast<long>(work));
  };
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
    if (settings.keyframes_on_decoded) {
      // every frame encoded and decoded with the same steps: the poses the kept frames will have
      BbaEncodeSettings dense = settings;
      dense.keyframe_tolerance = 0.0;
      dense.keyframes_on_decoded = false;
      BS_ASSIGN_OR_RETURN(BbaEncodeReport all, EncodeClipToBba(clip, dense));
      BS_ASSIGN_OR_RETURN(DecodedClip decoded, DecodeBbaToClip(all.file));
      keys = SelectKeyFrames(clip.skeleton, clip.motion, decoded.motion, settings.keyframe_tolerance, max_gap, settings.keyframe_selection,
                             header.interpolation);
    } else {
      keys = SelectKeyFrames(clip.skeleton, clip.motion, settings.keyframe_tolerance, max_gap, settings.keyframe_selection, header.interpolation);
    }
  } else {
    keys.resize(n);
    for (size_t f = 0; f < n; ++f) keys[f] = f;
  }
  const codec::BbaFrameMask mask = scene::AnimatedMask(clip.skeleton);
  std::vector<codec::BbaSourceFrame> frames;
  frames.reserve(keys.size());
  for (size_t k : keys) {
    frames.push_back(scene::BbaSourceFrameOf(mask, clip.motion.frames[k], static_cast<uint32_t>(k)));
    done(k + 1);
  }
  codec::BbaEncoderOptions encoder_options;
  encoder_options.latency = settings.latency;
  codec::BbaEncoder encoder(encoder_options);
  BbaEncodeReport report;
  if (settings.live) {
    BS_RETURN_IF_ERROR(encoder.Start(header));
    for (const auto& f : frames) {
      BS_RETURN_IF_ERROR(encoder.PushFrame(f, &report.file.units));
      done(n + f.frame_number + 1);
    }
    BS_RETURN_IF_ERROR(encoder.Finish(&report.file.units));
    header = encoder.header();
  } else {
    BS_ASSIGN_OR_RETURN(report.file.units, encoder.Encode(&header, frames));
  }
  report.file.header = header;
  BS_ASSIGN_OR_RETURN(report.file.model, ModelChunkOf(clip, settings));
  report.stats = encoder.stats();
  done(2 * n);

  BS_ASSIGN_OR_RETURN(DecodedClip decoded, DecodeBbaToClip(report.file));
  if (decoded.motion.frames.size() != n) {
    return MakeError(ErrorCode::kCorrupt, "internal: the decoder returned " + std::to_string(decoded.motion.frames.size()) +
                                              " frames for " + std::to_string(n));
  }
  report.error = CompareMotions(clip.skeleton, clip.motion, decoded.motion);
  done(3 * n);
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
