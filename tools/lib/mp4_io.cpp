#include "mp4_io.hpp"

#include <algorithm>

#include "bonestream/codec/dash_mpd.hpp"
#include "bonestream/codec/fba_mp4_track.hpp"
#include "bonestream/codec/file_io.hpp"
#include "bonestream/codec/mp4_demuxer.hpp"
#include "tool_common.hpp"

namespace bonestream::tools {

bool IsMp4Name(const std::string& path) {
  const std::string ext = Extension(path);
  return ext == "mp4" || ext == "m4s";
}

Result<StreamFile> ReadStreamFile(const std::string& path) {
  BS_ASSIGN_OR_RETURN(std::vector<uint8_t> bytes, ReadFileBytes(path));
  StreamFile out;
  out.bytes = bytes.size();
  if (codec::LooksLikeMp4(bytes.data(), bytes.size())) {
    out.container = StreamContainer::kMp4;
    BS_ASSIGN_OR_RETURN(out.file, codec::ReadBbaFromMp4(bytes.data(), bytes.size(), path));
    if (out.file.units.empty()) return MakeError(ErrorCode::kCorrupt, path + ": the BBA track has no samples");
    return out;
  }
  if (IsMp4Name(path)) {
    return MakeError(ErrorCode::kCorrupt, path + ": byte 0: not an MP4 file (the first box is not ftyp, styp, moov or moof)");
  }
  BS_ASSIGN_OR_RETURN(out.file, codec::ParseBbaFile(bytes.data(), bytes.size(), path));
  return out;
}

Result<uint32_t> EndFrame(const codec::BbaFile& file) {
  if (file.units.empty()) return 0u;
  if (file.header.mode == codec::BbaCodingMode::kPredictive) return file.units.back().frame_number + 1;
  BS_ASSIGN_OR_RETURN(auto frames, codec::DecodeBbaUnits(file, file.SeekUnit(file.units.back().frame_number)));
  return frames.empty() ? file.units.back().frame_number + 1 : frames.back().frame_number + 1;
}

Result<std::vector<uint8_t>> BbaToMp4(const codec::BbaFile& file, uint32_t end_frame, const codec::Mp4WriteOptions& options) {
  if (end_frame == 0) {
    BS_ASSIGN_OR_RETURN(end_frame, EndFrame(file));
  }
  BS_ASSIGN_OR_RETURN(const codec::Mp4TrackInfo track, codec::BbaTrackInfo(file));
  return codec::WriteMp4(track, codec::BbaSamples(file, end_frame), options);
}

bool IsFbaMp4File(const std::string& path) {
  auto bytes = ReadFileBytes(path);
  if (!bytes.ok() || !codec::LooksLikeMp4(bytes->data(), bytes->size())) return false;
  auto t = codec::ReadMp4Track(bytes->data(), bytes->size(), path);
  return t.ok() && t->track.kind == codec::Mp4StreamKind::kFba;
}

Result<std::vector<uint8_t>> FbaBytesOf(std::vector<uint8_t> bytes, const std::string& name, uint32_t* first_frame) {
  if (first_frame) *first_frame = 0;
  if (!codec::LooksLikeMp4(bytes.data(), bytes.size())) return bytes;
  BS_ASSIGN_OR_RETURN(codec::Mp4TrackSamples t, codec::ReadMp4Track(bytes.data(), bytes.size(), name));
  if (t.track.kind != codec::Mp4StreamKind::kFba) {
    return MakeError(ErrorCode::kUnsupported, name + ": track " + std::to_string(t.track.track_id) + " is a BBA track (mp4s, AFX), not an FBA track");
  }
  if (first_frame && !t.samples.empty()) *first_frame = t.samples.front().frame_number;
  std::vector<std::vector<uint8_t>> samples;
  samples.reserve(t.samples.size());
  for (auto& s : t.samples) samples.push_back(std::move(s.bytes));
  return codec::JoinFbaSamples(t.track.decoder_specific_info, samples);
}

Result<std::vector<uint8_t>> FbaToMp4(const std::vector<uint8_t>& fba, const codec::Mp4WriteOptions& options) {
  BS_ASSIGN_OR_RETURN(const codec::FbaMp4Track t, codec::SplitFbaForMp4(fba.data(), fba.size()));
  return codec::WriteMp4(t.track, t.samples, options);
}

std::string DashSegmentName(size_t number) { return "seg-" + std::to_string(number) + ".m4s"; }

Result<DashPackage> PackageDash(const codec::BbaFile& file, uint32_t end_frame, double segment_seconds) {
  if (end_frame == 0) {
    BS_ASSIGN_OR_RETURN(end_frame, EndFrame(file));
  }
  BS_ASSIGN_OR_RETURN(const codec::Mp4TrackInfo track, codec::BbaTrackInfo(file));
  return PackageDashTrack(track, codec::BbaSamples(file, end_frame), segment_seconds);
}

Result<DashPackage> PackageDashTrack(const codec::Mp4TrackInfo& track, const std::vector<codec::Mp4Sample>& samples, double segment_seconds) {
  BS_ASSIGN_OR_RETURN(const codec::Mp4Timing timing, codec::Mp4TimingFor(track.frame_rate));
  DashPackage out;
  codec::Mp4FragmentWriter writer;
  BS_RETURN_IF_ERROR(writer.Start(track, &out.init, true));
  codec::DashMpdInfo mpd;
  mpd.timescale = timing.timescale;
  mpd.codecs = codec::Mp4CodecsString(track.kind);
  mpd.init_name = kDashInitName;
  mpd.media_template = "seg-$Number$.m4s";
  mpd.representation_id = track.kind == codec::Mp4StreamKind::kFba ? "fba" : "bba";
  double peak = 0;
  for (const auto& group : codec::GroupSamples(samples, track.frame_rate, segment_seconds)) {
    out.segments.emplace_back();
    BS_RETURN_IF_ERROR(writer.WriteFragment(group, true, &out.segments.back()));
    const uint32_t frames = group.back().frame_number + group.back().duration_frames - group.front().frame_number;
    mpd.segments.push_back({static_cast<uint64_t>(group.front().frame_number - track.first_frame) * timing.frame_duration,
                            static_cast<uint64_t>(frames) * timing.frame_duration});
    peak = std::max(peak, static_cast<double>(out.segments.back().size()) * 8.0 * track.frame_rate / frames);
  }
  mpd.bandwidth = static_cast<uint64_t>(peak + 0.5);
  mpd.min_buffer_s = std::max(1.0, segment_seconds);
  out.mpd = codec::WriteDashMpd(mpd);
  return out;
}

}  // namespace bonestream::tools
