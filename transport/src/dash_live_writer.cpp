#include "bonestream/transport/dash_live_writer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <system_error>

#include "bonestream/codec/dash_mpd.hpp"
#include "bonestream/codec/file_io.hpp"
#include "bonestream/transport/dash_mpd_reader.hpp"
#include "bonestream/transport/live_message.hpp"

namespace bonestream::transport {

std::string DashLiveWriter::SegmentName(uint64_t number) const {
  std::string s = options_.media_template;
  const size_t p = s.find("$Number$");
  if (p != std::string::npos) s.replace(p, 8, std::to_string(number));
  return s;
}

// Temp file + rename (codec's WriteFileAtomic), so that nginx never serves half a file.
Status DashLiveWriter::WriteAtomically(const std::string& name, const std::vector<uint8_t>& bytes) {
  return WriteFileAtomic(dir_ + "/" + name, bytes);
}

Status DashLiveWriter::Start(const std::string& dir, const codec::BbaHeader& header, const codec::BbaModelChunk& model,
                             const DashLiveOptions& options) {
  if (started_) return MakeError(ErrorCode::kInvalidArgument, "DashLiveWriter::Start called twice");
  if (options.media_template.find("$Number$") == std::string::npos)
    return MakeError(ErrorCode::kInvalidArgument, "DASH media template \"" + options.media_template + "\" has no $Number$");
  if (options.segment_seconds < 0 || options.time_shift_buffer_s <= 0 || options.minimum_update_period_s <= 0)
    return MakeError(ErrorCode::kInvalidArgument, "DASH: segment length >= 0, buffer depth and update period > 0");
  dir_ = dir;
  options_ = options;
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  if (ec) return MakeError(ErrorCode::kIo, dir_ + ": cannot create the folder: " + ec.message());
  // an MPD left by an earlier stream would send receivers to its segments until ours is written
  std::filesystem::remove(dir_ + "/" + options_.mpd_name, ec);
  ec.clear();
  codec::BbaFile file;
  file.header = header;
  file.model = model;
  BS_ASSIGN_OR_RETURN(track_, codec::BbaTrackInfo(file));  // no units: the track starts at frame 0
  BS_ASSIGN_OR_RETURN(timing_, codec::Mp4TimingFor(track_.frame_rate));
  std::vector<uint8_t> init;
  BS_RETURN_IF_ERROR(writer_.Start(track_, &init, true));
  stats_.init_bytes = init.size();
  BS_RETURN_IF_ERROR(WriteAtomically(options_.init_name, init));
  started_ = true;
  return Status::Ok();
}

Status DashLiveWriter::AddUnit(const codec::BbaAccessUnit& unit, uint64_t capture_us) {
  if (!started_ || finished_) return MakeError(ErrorCode::kInvalidArgument, "DashLiveWriter::AddUnit outside Start..Finish");
  if (pending_.empty() && listed_.empty() && stats_.segments == 0) {
    if (!unit.intra) return MakeError(ErrorCode::kInvalidArgument, "DASH: the first unit (frame " + std::to_string(unit.frame_number) + ") is not intra");
    if (capture_us == 0) capture_us = WallClockMicros();
    const uint64_t offset = static_cast<uint64_t>(std::llround(static_cast<double>(unit.frame_number) * 1e6 / track_.frame_rate));
    ast_us_ = capture_us > offset ? capture_us - offset : 0;
  }
  if (!pending_.empty()) {
    auto& last = pending_.back();
    if (unit.frame_number <= last.frame_number)
      return MakeError(ErrorCode::kInvalidArgument, "DASH: unit of frame " + std::to_string(unit.frame_number) + " after frame " +
                                                        std::to_string(last.frame_number));
    last.duration_frames = unit.frame_number - last.frame_number;
    const double min_frames = std::max(1.0, std::round(options_.segment_seconds * track_.frame_rate));
    if (unit.intra && static_cast<double>(unit.frame_number - pending_.front().frame_number) >= min_frames)
      BS_RETURN_IF_ERROR(CloseSegment(unit.frame_number));
  }
  codec::Mp4Sample s;
  s.frame_number = unit.frame_number;
  s.sync = unit.intra;
  s.bytes = unit.bytes;
  pending_.push_back(std::move(s));
  ++stats_.units;
  stats_.unit_bytes += unit.bytes.size();
  return Status::Ok();
}

Status DashLiveWriter::CloseSegment(uint32_t next_frame) {
  auto& last = pending_.back();
  last.duration_frames = std::max<uint32_t>(1, next_frame > last.frame_number ? next_frame - last.frame_number : 1);
  std::vector<uint8_t> segment;
  BS_RETURN_IF_ERROR(writer_.WriteFragment(pending_, true, &segment));
  const uint64_t number = next_number_++;
  BS_RETURN_IF_ERROR(WriteAtomically(SegmentName(number), segment));
  const uint32_t first = pending_.front().frame_number;
  const uint32_t frames = last.frame_number + last.duration_frames - first;
  listed_.push_back({number, static_cast<uint64_t>(first) * timing_.frame_duration, static_cast<uint64_t>(frames) * timing_.frame_duration});
  peak_bps_ = std::max(peak_bps_, static_cast<double>(segment.size()) * 8.0 * track_.frame_rate / frames);
  ++stats_.segments;
  stats_.segment_bytes += segment.size();
  pending_.clear();
  // files that left the MPD one segment ago go now (a receiver that read the previous MPD
  // may still ask for them); then the window moves
  for (uint64_t n : leaving_) {
    std::error_code ec;
    if (std::filesystem::remove(dir_ + "/" + SegmentName(n), ec)) ++stats_.segments_removed;
  }
  leaving_.clear();
  const uint64_t end = listed_.back().start + listed_.back().duration;
  const uint64_t depth = static_cast<uint64_t>(options_.time_shift_buffer_s * timing_.timescale / timing_.frame_duration) * timing_.frame_duration;
  while (listed_.size() > 1 && listed_.front().start + listed_.front().duration + depth < end) {
    leaving_.push_back(listed_.front().number);
    listed_.pop_front();
  }
  BS_RETURN_IF_ERROR(WriteMpd(false));
  if (observer_) observer_(number, first);
  return Status::Ok();
}

Status DashLiveWriter::WriteMpd(bool ended) {
  codec::DashMpdInfo m;
  m.dynamic = true;
  m.ended = ended;
  m.timescale = timing_.timescale;
  for (const auto& l : listed_) m.segments.push_back({l.start, l.duration});
  m.start_number = listed_.empty() ? static_cast<uint32_t>(next_number_) : static_cast<uint32_t>(listed_.front().number);
  m.init_name = options_.init_name;
  m.media_template = options_.media_template;
  m.codecs = codec::Mp4CodecsString(track_.kind);
  m.bandwidth = static_cast<uint64_t>(peak_bps_ + 0.5);
  m.representation_id = "bba";
  m.availability_start_time = FormatIsoDateTime(ast_us_);
  m.time_shift_buffer_s = options_.time_shift_buffer_s;
  m.minimum_update_period_s = options_.minimum_update_period_s;
  m.min_buffer_s = std::max(0.5, options_.segment_seconds);
  const std::string xml = codec::WriteDashMpd(m);
  ++stats_.mpd_writes;
  stats_.mpd_bytes = xml.size();
  return WriteAtomically(options_.mpd_name, std::vector<uint8_t>(xml.begin(), xml.end()));
}

Status DashLiveWriter::Finish(uint32_t end_frame) {
  if (!started_ || finished_) return MakeError(ErrorCode::kInvalidArgument, "DashLiveWriter::Finish outside Start..Finish");
  if (!pending_.empty()) BS_RETURN_IF_ERROR(CloseSegment(std::max(end_frame, pending_.back().frame_number + 1)));
  finished_ = true;
  return WriteMpd(true);
}

Status DashLiveSink::Send(LiveMessageType type, const std::vector<uint8_t>& message) {
  if (type == LiveMessageType::kJoin) return Status::Ok();
  if (type == LiveMessageType::kEnd) return writer_->Finish(end_frame_);
  LiveMessage m;
  BS_RETURN_IF_ERROR(ParseLiveMessage(message.data(), message.size(), &m));
  codec::BbaAccessUnit u;
  u.frame_number = m.frame_number;
  u.intra = m.intra;
  u.bytes.assign(m.payload, m.payload + m.payload_size);
  return writer_->AddUnit(u, m.capture_us);
}

}  // namespace bonestream::transport
