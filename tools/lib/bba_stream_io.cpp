#include "bba_stream_io.hpp"

#include <algorithm>

#include <cerrno>
#include <optional>
#include <sys/stat.h>
#include <cstring>

#include "bonestream/codec/bba_container.hpp"
#include "bonestream/codec/bba_decoder.hpp"
#include "bonestream/codec/bba_demuxer.hpp"
#include "bonestream/codec/file_io.hpp"
#include "bonestream/scene/bvh.hpp"
#include "bvh_precision.hpp"
#include "mp4_io.hpp"

namespace bonestream::tools {
namespace {

Result<std::vector<uint8_t>> ReadAll(std::FILE* in, const std::string& name) {
  std::vector<uint8_t> bytes;
  uint8_t buf[65536];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, in)) > 0) bytes.insert(bytes.end(), buf, buf + n);
  if (std::ferror(in)) return MakeError(ErrorCode::kIo, name + ": read error: " + std::strerror(errno));
  return bytes;
}

Status WriteStdout(const void* data, size_t size) {
  if (std::fwrite(data, 1, size, stdout) != size || std::fflush(stdout) != 0) {
    return MakeError(ErrorCode::kIo, "standard output: write error: " + std::string(std::strerror(errno)));
  }
  return Status::Ok();
}

Status BeginSink(const StreamDecodeOptions& options, const StreamDecodeReport& report) {
  const int decimals = options.bvh_decimals >= 0 ? options.bvh_decimals : BvhDecimalsForHeader(report.header);
  return options.sink->Begin(report.clip.skeleton, 1.0 / report.header.frame_rate, decimals);
}

// The INDEX entry to start reading at to reach `frame` in a regular file (after a read of
// its first chunk; the position is restored), or none: no index, not a file, or the first
// intra unit already holds the frame.
std::optional<codec::BbaIndexEntry> SeekTarget(std::FILE* in, uint32_t frame) {
  struct stat st {};
  if (::fstat(fileno(in), &st) != 0 || !S_ISREG(st.st_mode)) return std::nullopt;
  const off_t here = ftello(in);
  const auto size = static_cast<uint64_t>(st.st_size);
  std::optional<codec::BbaIndexEntry> target;
  auto read_at = [&](uint64_t at, size_t count, std::vector<uint8_t>* out) {
    out->resize(count);
    return fseeko(in, static_cast<off_t>(at), SEEK_SET) == 0 && std::fread(out->data(), 1, count, in) == count;
  };
  std::vector<uint8_t> end, record;
  if (size >= codec::kBbaPreambleSize + codec::kBbaEndRecordSize && read_at(size - codec::kBbaEndRecordSize, codec::kBbaEndRecordSize, &end)) {
    auto index_offset = codec::ParseBbaEndRecord(end.data(), end.size());
    if (index_offset.ok() && *index_offset > 0 && *index_offset < size - codec::kBbaEndRecordSize &&
        read_at(*index_offset, static_cast<size_t>(size - codec::kBbaEndRecordSize - *index_offset), &record)) {
      auto index = codec::ParseBbaIndexRecord(record.data(), record.size());
      const codec::BbaIndexEntry* e = index.ok() ? index->Lookup(frame) : nullptr;
      if (e && e != &index->entries.front()) target = *e;
    }
  }
  fseeko(in, here, SEEK_SET);
  return target;
}

}  // namespace

Result<std::vector<uint8_t>> ReadInputBytes(const std::string& path) {
  if (IsStdio(path)) return ReadAll(stdin, "standard input");
  return ReadFileBytes(path);
}

Status WriteOutputBytes(const std::string& path, const std::string& bytes) {
  if (IsStdio(path)) return WriteStdout(bytes.data(), bytes.size());
  return WriteFileAtomic(path, bytes);
}

Status WriteOutputBytes(const std::string& path, const std::vector<uint8_t>& bytes) {
  if (IsStdio(path)) return WriteStdout(bytes.data(), bytes.size());
  return WriteFileAtomic(path, bytes);
}

Result<SkeletalClip> LoadSkeletalClipOrStdin(const std::string& path, double gltf_fps) {
  if (!IsStdio(path)) return LoadSkeletalClip(path, gltf_fps);
  BS_ASSIGN_OR_RETURN(auto bytes, ReadAll(stdin, "standard input"));
  const std::string text(bytes.begin(), bytes.end());
  BS_ASSIGN_OR_RETURN(scene::BvhData bvh, scene::ParseBvh(text, "standard input"));
  SkeletalClip clip;
  clip.source = "standard input";
  clip.skeleton = std::move(bvh.skeleton);
  clip.motion = std::move(bvh.motion);
  clip.decimals = bvh.decimals;
  clip.warnings = std::move(bvh.warnings);
  return clip;
}

Result<StreamDecodeReport> DecodeBbaStream(std::FILE* in, const std::string& name, const StreamDecodeOptions& options) {
  StreamDecodeReport report;
  codec::BbaDemuxer demux;
  codec::BbaDecoder decoder;
  bool have_skeleton = false;
  std::vector<int> target;  // stream bone -> skeleton bone
  codec::BbaDecodedFrame frame;
  uint32_t start_frame = 0;  // the last intra unit at or before from_frame
  std::vector<uint8_t> head;  // the first bytes, kept to read a version-1 file whole
  auto fail = [&](ErrorCode code, const std::string& message) { return MakeError(code, name + ": " + message); };
  std::optional<codec::BbaIndexEntry> seek;  // where --from-frame starts reading, once the model is known
  bool in_range = false;
  uint32_t range_first = 0, range_last = 0;
  auto close_range = [&]() {
    if (!in_range) return;
    report.messages.push_back("frames " + std::to_string(range_first) + "-" + std::to_string(range_last) + " lost: concealed (last pose held)");
    in_range = false;
  };
  scene::Pose pose;
  // --from-frame without a seek: frames from the last intra unit at or before it are held
  // until a later frame shows that no later intra unit can start there (one intra period)
  std::vector<scene::Pose> held;
  auto emit = [&](const scene::Pose& p) -> Status {
    if (!options.sink) {
      report.clip.motion.frames.push_back(p);
      return Status::Ok();
    }
    return options.sink->Frame(p);
  };
  auto release = [&]() -> Status {
    for (const auto& p : held) BS_RETURN_IF_ERROR(emit(p));
    held.clear();
    return Status::Ok();
  };
  auto output = [&]() -> Status {
    if (frame.frame_number <= options.from_frame && options.from_frame > 0) {
      held.push_back(pose);
      return Status::Ok();
    }
    BS_RETURN_IF_ERROR(release());
    return emit(pose);
  };
  auto take_frames = [&]() -> Status {
    while (decoder.ReceiveFrame(&frame) == codec::BbaReceiveStatus::kFrame) {
      if (frame.concealed) {
        if (!in_range) range_first = frame.frame_number;
        in_range = true;
        range_last = frame.frame_number;
      } else {
        close_range();
      }
      report.last_frame = std::max(report.last_frame, frame.frame_number);
      if (frame.frame_number < start_frame) continue;
      pose = scene::RestPose(report.clip.skeleton);
      for (size_t i = 0; i < frame.bones.size(); ++i) pose[static_cast<size_t>(target[i])] = frame.bones[i];
      BS_RETURN_IF_ERROR(output());
    }
    return Status::Ok();
  };
  uint32_t last_frame = 0;
  bool any_frame = false;
  auto drain = [&]() -> Status {
    codec::BbaDemuxEvent ev;
    while (demux.Next(&ev) == codec::BbaDemuxStatus::kEvent) {
      switch (ev.type) {
        case codec::BbaDemuxEventType::kHeader:
          BS_RETURN_IF_ERROR(decoder.Init(demux.header()).WithContext(name + ": "));
          report.header = demux.header();
          report.clip.motion.frame_time = 1.0 / demux.header().frame_rate;
          break;
        case codec::BbaDemuxEventType::kModel: {
          if (have_skeleton) break;  // repeated
          auto skeleton = scene::SkeletonOfBbaModel(ev.model_type, ev.data, ev.data_size);
          if (!skeleton.ok()) return fail(skeleton.error().code, skeleton.error().message);
          report.clip.skeleton = std::move(*skeleton);
          auto mapped = scene::MapBbaBones(demux.header(), report.clip.skeleton);
          if (!mapped.ok()) return fail(mapped.error().code, mapped.error().message);
          target = std::move(*mapped);
          have_skeleton = true;
          if (options.sink) BS_RETURN_IF_ERROR(BeginSink(options, report));
          if (seek) return Status::Ok();  // the rest is read from the seek target
          break;
        }
        case codec::BbaDemuxEventType::kUnit: {
          if (!have_skeleton) return fail(ErrorCode::kUnsupported, "the stream carries no model before its first unit");
          if (ev.unit.intra && ev.unit.frame_number <= options.from_frame) {
            start_frame = ev.unit.frame_number;
            held.clear();  // a later start
          }
          const Status st = decoder.SendUnit(ev.unit);
          if (!st.ok()) {
            if (options.strict) return fail(st.error().code, "byte " + std::to_string(ev.offset) + ": " + st.error().message);
            report.recovered = true;
            report.messages.push_back("byte " + std::to_string(ev.offset) + ": " + st.error().message + "; concealed to the next intra unit");
          }
          any_frame = true;
          last_frame = ev.unit.frame_number;
          break;
        }
        case codec::BbaDemuxEventType::kDamage:
          if (ev.error == ErrorCode::kUnsupported || !demux.have_header()) return fail(ev.error, ev.message);
          if (options.strict) return fail(ev.error, ev.message);
          report.recovered = true;
          report.messages.push_back(ev.message);
          break;
        case codec::BbaDemuxEventType::kUnitsLost:
          if (options.strict) return fail(ErrorCode::kCorrupt, "access units are missing after frame " + std::to_string(ev.last_frame));
          report.recovered = true;
          decoder.SendLost();
          report.messages.push_back(ev.have_last_frame ? "units lost after frame " + std::to_string(ev.last_frame) : "units lost at the start");
          break;
        default:
          break;
      }
      BS_RETURN_IF_ERROR(take_frames());
    }
    return Status::Ok();
  };
  uint8_t buf[65536];
  size_t n;
  bool legacy = false;
  if (options.from_frame > 0) seek = SeekTarget(in, options.from_frame);
  // before a seek, small reads: only the HEADER and MODEL records are wanted from the start
  while ((n = std::fread(buf, 1, seek ? 4096 : sizeof buf, in)) > 0) {
    report.bytes += n;
    if (report.bytes == n && n >= 9 && buf[8] == codec::kBbaFileVersionLegacy) legacy = true;
    if (legacy) {
      head.insert(head.end(), buf, buf + n);
      continue;
    }
    demux.Push(buf, n);
    BS_RETURN_IF_ERROR(drain());
    if (seek && have_skeleton) {
      // --from-frame through the INDEX: on to the last intra unit at or before it (SPEC.md §2.5)
      if (fseeko(in, static_cast<off_t>(seek->byte_offset), SEEK_SET) != 0) return fail(ErrorCode::kIo, std::string("seek failed: ") + std::strerror(errno));
      demux.Reset(seek->byte_offset);
      seek.reset();
    }
  }
  if (std::ferror(in)) return fail(ErrorCode::kIo, std::string("read error: ") + std::strerror(errno));
  if (legacy) {
    BS_ASSIGN_OR_RETURN(codec::BbaFile file, codec::ParseBbaFile(head.data(), head.size(), name));
    BS_ASSIGN_OR_RETURN(report.clip, DecodeBbaToClip(file, file.SeekUnit(options.from_frame)));
    report.header = file.header;
    if (!file.units.empty()) report.last_frame = file.units.back().frame_number;
    if (options.sink) {
      BS_RETURN_IF_ERROR(BeginSink(options, report));
      for (const auto& p : report.clip.motion.frames) BS_RETURN_IF_ERROR(options.sink->Frame(p));
      report.clip.motion.frames.clear();
    }
    return report;
  }
  demux.PushEnd();
  BS_RETURN_IF_ERROR(drain());
  if (!demux.have_header()) return fail(ErrorCode::kCorrupt, "no HEADER record");
  decoder.Flush();
  BS_RETURN_IF_ERROR(take_frames());
  BS_RETURN_IF_ERROR(release());
  close_range();
  if (demux.truncated()) {
    if (options.strict) return fail(ErrorCode::kTruncated, "the stream ends before its END record");
    report.recovered = true;
    report.messages.push_back("the stream ends before its END record (cut short after frame " + std::to_string(last_frame) + ")");
  }
  if (report.recovered && any_frame && decoder.concealed_frames() == 0 && demux.truncated()) {
    report.messages.push_back("frames after " + std::to_string(last_frame) + " lost (the stream is cut short; their number is unknown)");
  }
  report.concealed_frames = decoder.concealed_frames();
  return report;
}

Result<StreamDecodeReport> DecodeMp4File(const std::string& path, const StreamDecodeOptions& options) {
  BS_ASSIGN_OR_RETURN(StreamFile in, ReadStreamFile(path));
  StreamDecodeReport report;
  const size_t first = in.file.SeekUnit(options.from_frame);
  auto clip = DecodeBbaToClip(in.file, first);
  if (!clip.ok()) return MakeError(clip.error().code, path + ": " + clip.error().message);
  report.clip = std::move(*clip);
  report.header = in.file.header;
  report.bytes = in.bytes;
  if (!in.file.units.empty() && !report.clip.motion.frames.empty()) {
    report.last_frame = in.file.units[first].frame_number + static_cast<uint32_t>(report.clip.motion.frames.size()) - 1;
  }
  if (options.sink) {
    BS_RETURN_IF_ERROR(BeginSink(options, report));
    for (const auto& p : report.clip.motion.frames) BS_RETURN_IF_ERROR(options.sink->Frame(p));
    report.clip.motion.frames.clear();
  }
  return report;
}

}  // namespace bonestream::tools
