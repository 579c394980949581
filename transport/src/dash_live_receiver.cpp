#include "bonestream/transport/dash_live_receiver.hpp"

#include <algorithm>
#include <cmath>

namespace bonestream::transport {

const DashTimelineSegment* DashLiveReceiver::Listed(uint64_t number) const {
  if (mpd_.segments.empty() || number < mpd_.segments.front().number || number > mpd_.segments.back().number) return nullptr;
  return &mpd_.segments[number - mpd_.segments.front().number];
}

Status DashLiveReceiver::FetchMpd(uint64_t now_us) {
  bool found = false;
  BS_ASSIGN_OR_RETURN(const std::vector<uint8_t> bytes, fetcher_->Fetch(mpd_name_, &found));
  ++stats_.mpd_fetches;
  mpd_at_us_ = now_us;
  if (!found) return Status::Ok();  // not published yet (or for a moment): the old view stays
  auto parsed = ParseDashMpd(std::string(bytes.begin(), bytes.end()));
  if (!parsed.ok()) return MakeError(parsed.error().code, mpd_name_ + ": " + parsed.error().message);
  if (have_mpd_ && joined_ && parsed->initialization != mpd_.initialization)
    return MakeError(ErrorCode::kUnsupported, mpd_name_ + ": the initialization segment changed (a new stream): not followed");
  mpd_ = std::move(*parsed);
  have_mpd_ = true;
  return Status::Ok();
}

Status DashLiveReceiver::Join() {
  bool found = false;
  BS_ASSIGN_OR_RETURN(init_, fetcher_->Fetch(mpd_.initialization, &found));
  if (!found) return MakeError(ErrorCode::kIo, mpd_.initialization + ": the initialization segment the MPD names is not there");
  demuxer_ = codec::Mp4Demuxer();
  demuxer_.Push(init_.data(), init_.size());
  codec::Mp4DemuxEvent ev;
  BS_ASSIGN_OR_RETURN(const codec::Mp4DemuxStatus st, demuxer_.Next(&ev));
  if (st != codec::Mp4DemuxStatus::kEvent || ev.type != codec::Mp4DemuxEventType::kTrack)
    return MakeError(ErrorCode::kCorrupt, mpd_.initialization + ": no BBA track in the initialization segment");
  const auto& dsi = demuxer_.track().decoder_specific_info;
  if (dsi.size() < 2) return MakeError(ErrorCode::kCorrupt, mpd_.initialization + ": no BBA header in the esds");
  auto header = codec::ParseBbaHeader(dsi.data() + 1, dsi.size() - 1);
  if (!header.ok()) return MakeError(header.error().code, mpd_.initialization + ": " + header.error().message);
  BS_RETURN_IF_ERROR(decoder_.Init(*header, options_.decoder));
  model_.type = demuxer_.track().model_type;
  model_.bytes = demuxer_.track().model;
  // live: the newest segment (it starts at an intra unit); a static MPD (bba_package): the first
  next_ = mpd_.dynamic ? mpd_.segments.back().number : mpd_.segments.front().number;
  stats_.join_number = next_;
  joined_ = true;
  return Status::Ok();
}

Status DashLiveReceiver::DecodeSegment(const std::vector<uint8_t>& bytes) {
  demuxer_.Push(bytes.data(), bytes.size());
  codec::Mp4DemuxEvent ev;
  bool first = true;
  while (true) {
    auto r = demuxer_.Next(&ev);
    if (!r.ok()) return r.status();
    if (*r != codec::Mp4DemuxStatus::kEvent) break;
    if (ev.type != codec::Mp4DemuxEventType::kSample) continue;
    if (first && stats_.segments == 0) stats_.join_frame = ev.sample.frame_number;
    if (first) seg_first_frame_ = ev.sample.frame_number;
    first = false;
    if (lost_) {
      decoder_.SendLost();
      lost_ = false;
    }
    codec::BbaUnitView u{};
    u.frame_number = ev.sample.frame_number;
    u.intra = ev.sample.sync;
    u.data = ev.sample.data;
    u.size = ev.sample.size;
    ++stats_.units;
    stats_.unit_bytes += ev.sample.size;
    if (!decoder_.SendUnit(u).ok()) ++stats_.units_failed;  // concealed up to the next intra unit
    last_end_frame_ = ev.sample.frame_number + ev.sample.duration_frames;
  }
  if (first) return MakeError(ErrorCode::kCorrupt, "no sample in the segment");
  return Status::Ok();
}

Result<double> DashLiveReceiver::Step(uint64_t now_us) {
  if (ended_) return 1.0;
  if (!have_mpd_ || !joined_) {
    BS_RETURN_IF_ERROR(FetchMpd(now_us));
    if (!have_mpd_ || mpd_.segments.empty()) return options_.mpd_retry_s;
    BS_RETURN_IF_ERROR(Join());
    next_due_us_ = now_us;
  }
  const double fps = decoder_.header().frame_rate;
  if (!mpd_.ended() && now_us >= mpd_at_us_ + static_cast<uint64_t>(std::max(mpd_.minimum_update_period_s, 0.05) * 1e6))
    BS_RETURN_IF_ERROR(FetchMpd(now_us));
  if (!mpd_.segments.empty() && next_ < mpd_.segments.front().number) {  // fell behind the buffer
    stats_.segments_lost += mpd_.segments.front().number - next_;
    next_ = mpd_.segments.front().number;
    lost_ = true;
  }
  if (mpd_.ended() && (mpd_.segments.empty() || next_ > mpd_.segments.back().number)) {
    decoder_.Flush();
    ended_ = true;
    return 0.0;
  }
  if (!Listed(next_) && now_us < next_due_us_) return static_cast<double>(next_due_us_ - now_us) / 1e6;
  const std::string name = mpd_.MediaName(next_);
  bool found = false;
  BS_ASSIGN_OR_RETURN(const std::vector<uint8_t> bytes, fetcher_->Fetch(name, &found));
  if (found) {
    Status st = DecodeSegment(bytes);
    if (!st.ok()) {
      // a damaged segment: lost like a missing one; the demuxer starts again from the init segment
      ++stats_.segments_lost;
      lost_ = true;
      demuxer_ = codec::Mp4Demuxer();
      demuxer_.Push(init_.data(), init_.size());
      codec::Mp4DemuxEvent ev;
      (void)demuxer_.Next(&ev);
    } else {
      ++stats_.segments;
      stats_.segment_bytes += bytes.size();
    }
    if (st.ok() && last_end_frame_ > seg_first_frame_) last_duration_frames_ = last_end_frame_ - seg_first_frame_;
    ++next_;
    // the next one ends about one segment length after this one (segments start at intra units)
    const double due_s = static_cast<double>(last_end_frame_ + std::max<uint32_t>(last_duration_frames_, 1)) / fps;
    next_due_us_ = mpd_.availability_start_us + static_cast<uint64_t>(due_s * 1e6);
    return 0.0;
  }
  ++stats_.not_found;
  if (Listed(next_)) {  // the MPD names it but the server has it no more (or never had): lost
    ++stats_.segments_lost;
    lost_ = true;
    ++next_;
    return 0.0;
  }
  if (!mpd_.ended() && now_us >= mpd_at_us_ + static_cast<uint64_t>(options_.mpd_retry_s * 1e6)) {
    BS_RETURN_IF_ERROR(FetchMpd(now_us));
    if (Listed(next_) || (!mpd_.segments.empty() && next_ < mpd_.segments.front().number) || mpd_.ended()) return 0.0;
  }
  next_due_us_ = now_us + static_cast<uint64_t>(options_.retry_s * 1e6);
  return options_.retry_s;
}

bool DashLiveReceiver::ReceiveFrame(codec::BbaDecodedFrame* frame, LiveFrameInfo* info) {
  if (!joined_ || decoder_.ReceiveFrame(frame) != codec::BbaReceiveStatus::kFrame) return false;
  if (info && !mpd_.dynamic) *info = {};  // a file: no capture clock
  if (info && mpd_.dynamic) {
    const double fps = decoder_.header().frame_rate;
    info->capture_us = mpd_.availability_start_us + static_cast<uint64_t>(std::llround(static_cast<double>(frame->frame_number) * 1e6 / fps));
  }
  return true;
}

}  // namespace bonestream::transport
