#include "bvh_stream_encode.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <deque>
#include <functional>

#include "bba_stream_io.hpp"
#include "bonestream/codec/bba_decoder.hpp"
#include "bonestream/scene/bvh_reader.hpp"
#include "bonestream/scene/skeleton_chunk.hpp"

namespace bonestream::tools {
namespace {

constexpr size_t kFlushBytes = 1 << 20;  // output written in pieces of about 1 MiB

// One pass over the BVH source: `header` once the hierarchy and the MOTION header are read,
// then every frame (clamped when asked) handed to `frame`.
Result<MotionPassEnd> ReadPass(const BvhStreamEncodeJob& job, const std::function<Status(const MotionStreamHead&)>& header,
                               const std::function<Status(size_t, const scene::Pose&)>& frame) {
  if (job.source) return job.source(header, frame);
  const bool stdio = IsStdio(job.input);
  std::FILE* in = stdio ? stdin : std::fopen(job.input.c_str(), "rb");
  if (!in) return MakeError(ErrorCode::kIo, job.input + ": cannot open: " + std::strerror(errno));
  auto run = [&]() -> Result<MotionPassEnd> {
    BS_ASSIGN_OR_RETURN(scene::BvhReader reader, scene::BvhReader::Open(in, stdio ? "standard input" : job.input));
    BS_RETURN_IF_ERROR(header(MotionStreamHead{reader.skeleton(), reader.frame_time(), reader.declared_frames()}));
    scene::Motion one;  // --clamp-joints works on motions: one frame at a time
    one.frames.resize(1);
    for (size_t f = 0;; ++f) {
      BS_ASSIGN_OR_RETURN(const bool more, reader.Next(&one.frames[0]));
      if (!more) break;
      if (job.clamp) {
        const size_t n = scene::ClampMotion(reader.skeleton(), *job.clamp, &one);
        if (job.clamped) *job.clamped += n;
      }
      BS_RETURN_IF_ERROR(frame(f, one.frames[0]));
    }
    return MotionPassEnd{reader.decimals(), reader.warnings()};
  };
  Result<MotionPassEnd> end = run();
  if (!stdio) std::fclose(in);
  return end;
}

}  // namespace

Result<BvhHead> ReadBvhHierarchy(const std::string& path) {
  BvhStreamEncodeJob job;
  job.input = path;
  BvhHead head;
  bool stopped = false;
  auto stop = [&](const MotionStreamHead& reader) -> Status {
    head.skeleton = reader.skeleton;
    head.declared_frames = reader.declared_frames;
    stopped = true;
    return MakeError(ErrorCode::kInvalidArgument, "stopped after the header");  // the rows are not needed
  };
  auto pass = ReadPass(job, stop, [](size_t, const scene::Pose&) { return Status::Ok(); });
  if (!pass.ok() && !stopped) return pass.error();
  return head;
}

bool BvhStreamEncodable(const std::string& input, const BbaEncodeSettings& settings) {
  const bool bvh = IsStdio(input) || Extension(input) == "bvh";
  if (!bvh || settings.keyframe_tolerance > 0 || settings.embed_model) return false;
  return !IsStdio(input) || (settings.live && settings.quant > 0);
}

Result<BbaEncodeReport> EncodeBvhStream(const BvhStreamEncodeJob& job) {
  const BbaEncodeSettings& settings = job.settings;
  const std::string source = IsStdio(job.input) ? "standard input" : job.input;
  BvhStreamEncodeJob uncounted = job;  // the passes before the coding one clamp without counting
  uncounted.clamped = nullptr;
  auto done = [&](size_t work) {
    if (job.progress) job.progress->Update(static_cast<long>(work));
  };
  auto no_header = [](const MotionStreamHead&) { return Status::Ok(); };
  auto no_frame = [](size_t, const scene::Pose&) { return Status::Ok(); };

  // Q = 0: the steps are the source precision, known after a first pass
  int decimals = 6;
  if (settings.quant == 0) {
    BS_ASSIGN_OR_RETURN(const MotionPassEnd precision, ReadPass(uncounted, no_header, no_frame));
    decimals = precision.decimals;
  }
  codec::BbaEncoderOptions encoder_options;
  encoder_options.latency = settings.latency;
  codec::BbaEncoder encoder(encoder_options);
  codec::BbaHeader header;
  codec::BbaFrameMask mask;
  size_t n = 0;
  double frame_time = 0.0;
  auto make_header = [&](const MotionStreamHead& reader) -> Status {
    if (reader.declared_frames == 0) return MakeError(ErrorCode::kParse, source + ": the motion has no frames to encode");
    auto h = scene::MakeBbaHeader(reader.skeleton, reader.frame_time, decimals, settings);
    if (!h.ok()) return MakeError(h.error().code, source + ": " + h.error().message);
    header = *h;
    mask = scene::AnimatedMask(reader.skeleton);
    n = reader.declared_frames;
    frame_time = reader.frame_time;
    return Status::Ok();
  };
  // pass 1 (whole-clip ranges): every frame scanned, the ranges into the header
  if (!settings.live) {
    BS_RETURN_IF_ERROR(ReadPass(
        uncounted,
        [&](const MotionStreamHead& reader) -> Status {
          BS_RETURN_IF_ERROR(make_header(reader));
          return encoder.BeginScan(header);
        },
        [&](size_t f, const scene::Pose& pose) -> Status {
          done(f + 1);
          return encoder.ScanFrame(scene::BbaSourceFrameOf(mask, pose, static_cast<uint32_t>(f)));
        }).status());
    BS_ASSIGN_OR_RETURN(const codec::BbaHeader scanned, encoder.FinishScan());
    BS_RETURN_IF_ERROR(encoder.StartWithRanges(scanned));
  }

  // the coding pass: units into the muxer and back through the decoder
  BbaEncodeReport report;
  codec::BbaMuxer muxer(job.mux);
  codec::BbaDecoder decoder;
  scene::Skeleton skeleton, model_skeleton;
  std::vector<int> target;  // stream bone -> skeleton bone
  std::deque<std::pair<uint32_t, scene::Pose>> pending;  // source frames not decoded back yet
  std::unique_ptr<scene::MotionErrorMeter> meter;
  std::vector<uint8_t> out;
  std::vector<codec::BbaAccessUnit> units;
  codec::BbaDecodedFrame decoded;
  size_t decoded_frames = 0;
  size_t pushed = 0;  // frames read in the coding pass
  bool wrote = false;
  const bool live_stdout = IsStdio(job.output) && settings.live;
  auto flush = [&](bool last) -> Status {
    if (live_stdout) {  // every unit reaches the pipe as it is made (README "Memory")
      if (!out.empty() && (std::fwrite(out.data(), 1, out.size(), stdout) != out.size() || std::fflush(stdout) != 0)) {
        return MakeError(ErrorCode::kIo, std::string("standard output: write error: ") + std::strerror(errno));
      }
      out.clear();
      return Status::Ok();
    }
    if (!last && out.size() < kFlushBytes) return Status::Ok();
    const Status st = wrote ? job.outputs->Append(job.output, out.data(), out.size()) : job.outputs->Write(job.output, out);
    wrote = true;
    out.clear();
    return st;
  };
  auto receive = [&]() -> Status {
    while (decoder.ReceiveFrame(&decoded) == codec::BbaReceiveStatus::kFrame) {
      if (pending.empty() || pending.front().first != decoded.frame_number) {
        return MakeError(ErrorCode::kCorrupt, "internal: the decoder returned frame " + std::to_string(decoded.frame_number) +
                                                  " out of order");
      }
      scene::Pose pose = scene::RestPose(model_skeleton);
      for (size_t i = 0; i < decoded.bones.size(); ++i) pose[static_cast<size_t>(target[i])] = decoded.bones[i];
      meter->Add(pending.front().second, pose);
      pending.pop_front();
      done(2 * n + ++decoded_frames);
    }
    return Status::Ok();
  };
  auto send = [&]() -> Status {
    for (const auto& u : units) {
      BS_RETURN_IF_ERROR(muxer.WriteUnit(u, &out));
      report.stream_bytes += u.bytes.size();
      BS_RETURN_IF_ERROR(decoder.SendUnit(u).WithContext("internal: decoding the encoder's unit: "));
      BS_RETURN_IF_ERROR(receive());
    }
    units.clear();
    return flush(false);
  };
  BS_ASSIGN_OR_RETURN(
      const MotionPassEnd end,
      ReadPass(
          job,
          [&](const MotionStreamHead& reader) -> Status {
            if (settings.live) {
              BS_RETURN_IF_ERROR(make_header(reader));
              BS_RETURN_IF_ERROR(encoder.Start(header));
            } else if (reader.declared_frames != n) {
              return MakeError(ErrorCode::kIo, source + ": the file changed while it was read");
            }
            header = encoder.header();
            skeleton = reader.skeleton;
            meter = std::make_unique<scene::MotionErrorMeter>(skeleton);
            codec::BbaModelChunk model{codec::BbaModelType::kSkeleton, scene::SerializeSkeleton(skeleton)};
            BS_ASSIGN_OR_RETURN(model_skeleton, scene::SkeletonOfBbaModel(model.type, model.bytes.data(), model.bytes.size()));
            BS_ASSIGN_OR_RETURN(target, scene::MapBbaBones(header, model_skeleton));
            BS_RETURN_IF_ERROR(decoder.Init(header));
            return muxer.Start(header, model, &out);
          },
          [&](size_t f, const scene::Pose& pose) -> Status {
            pushed = f + 1;
            pending.emplace_back(static_cast<uint32_t>(f), pose);
            BS_RETURN_IF_ERROR(encoder.PushFrame(scene::BbaSourceFrameOf(mask, pose, static_cast<uint32_t>(f)), &units));
            done(n + f + 1);
            return send();
          }));
  BS_RETURN_IF_ERROR(encoder.Finish(&units));
  BS_RETURN_IF_ERROR(send());
  decoder.Flush();
  BS_RETURN_IF_ERROR(receive());
  if (decoded_frames != pushed) {
    return MakeError(ErrorCode::kCorrupt, "internal: the decoder returned " + std::to_string(decoded_frames) + " frames for " +
                                              std::to_string(pushed));
  }
  n = pushed;
  BS_RETURN_IF_ERROR(muxer.Finish(&out));
  BS_RETURN_IF_ERROR(flush(true));

  report.file.header = header;
  report.error = meter->Result();
  report.stats = encoder.stats();
  report.frames = n;
  report.key_frames = n;
  report.bytes = muxer.bytes_written();
  report.fps = header.frame_rate;
  report.duration_s = static_cast<double>(n) * frame_time;
  report.kbps = static_cast<double>(report.bytes) * 8.0 / report.duration_s / 1000.0;
  report.stream_kbps = static_cast<double>(report.stream_bytes) * 8.0 / report.duration_s / 1000.0;
  report.warnings = end.warnings;
  return report;
}

}  // namespace bonestream::tools
