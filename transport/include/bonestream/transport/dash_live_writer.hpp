// A live BBA stream as a DASH presentation in a folder that a web server (nginx) serves
// (conformance/SPEC.md §11.4): an init segment (ftyp + moov, written once), numbered media
// segments (styp + moof + mdat, each starting at an intra unit, at least
// `segment_seconds` long) and a dynamic MPD (availabilityStartTime = the wall-clock time of
// media time 0, SegmentTemplate with $Number$ and a SegmentTimeline, minimumUpdatePeriod,
// timeShiftBufferDepth) rewritten after every segment. Segments older than the buffer depth
// leave the MPD and, one segment later, the folder. Every file is written to a temporary name
// in the folder and renamed, so the server never hands out half a file. At the end the MPD
// loses minimumUpdatePeriod and gets mediaPresentationDuration: receivers stop.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <string>
#include <vector>

#include "bonestream/codec/bba_container.hpp"
#include "bonestream/codec/bba_stream.hpp"
#include "bonestream/codec/mp4_muxer.hpp"
#include "bonestream/codec/status.hpp"
#include "bonestream/transport/live_publisher.hpp"

namespace bonestream::transport {

struct DashLiveOptions {
  double segment_seconds = 1.0;       // a segment ends at the first intra unit after this much media
  double time_shift_buffer_s = 30.0;  // segments kept in the MPD (and the folder)
  double minimum_update_period_s = 1.0;
  std::string mpd_name = "live.mpd";
  std::string init_name = "init.mp4";
  std::string media_template = "seg-$Number$.m4s";  // $Number$ from 1
};

struct DashLiveStats {
  uint64_t units = 0;
  uint64_t unit_bytes = 0;       // access-unit payloads (the stream's own rate)
  uint64_t segments = 0;
  uint64_t segment_bytes = 0;    // media segments written
  uint64_t init_bytes = 0;
  uint64_t mpd_writes = 0;
  uint64_t mpd_bytes = 0;        // the last MPD's size
  uint64_t segments_removed = 0;
};

class DashLiveWriter {
 public:
  // Creates `dir` when missing; writes the init segment.
  Status Start(const std::string& dir, const codec::BbaHeader& header, const codec::BbaModelChunk& model, const DashLiveOptions& options = {});
  // One access unit (in order; the first is intra) and the wall-clock capture time of its
  // (first) frame (µs since the epoch; the first unit's fixes availabilityStartTime).
  Status AddUnit(const codec::BbaAccessUnit& unit, uint64_t capture_us);
  // The last segment (its last unit lasts up to `end_frame`; 0: one frame) and the final MPD.
  Status Finish(uint32_t end_frame);

  const DashLiveStats& stats() const { return stats_; }
  uint64_t availability_start_us() const { return ast_us_; }
  std::string SegmentName(uint64_t number) const;
  // Called after each media segment is in place: its number and first frame (tests).
  void set_segment_observer(std::function<void(uint64_t number, uint32_t first_frame)> f) { observer_ = std::move(f); }

 private:
  struct Listed {
    uint64_t number, start, duration;
  };
  Status CloseSegment(uint32_t next_frame);
  Status WriteMpd(bool ended);
  Status WriteAtomically(const std::string& name, const std::vector<uint8_t>& bytes);

  std::string dir_;
  DashLiveOptions options_;
  codec::Mp4TrackInfo track_;
  codec::Mp4Timing timing_;
  codec::Mp4FragmentWriter writer_;
  bool started_ = false, finished_ = false;
  uint64_t ast_us_ = 0;
  std::vector<codec::Mp4Sample> pending_;
  std::deque<Listed> listed_;
  std::deque<uint64_t> leaving_;  // out of the MPD, removed at the next segment
  uint64_t next_number_ = 1;
  double peak_bps_ = 0;
  DashLiveStats stats_;
  std::function<void(uint64_t, uint32_t)> observer_;
};

// A LivePublisher sink that writes the unit messages into a DashLiveWriter (join messages are
// of no use to DASH: every segment starts at an intra unit). The end message finishes the
// presentation with the end frame given by set_end_frame (0: one frame after the last unit).
class DashLiveSink : public LiveMessageSink {
 public:
  explicit DashLiveSink(DashLiveWriter* writer) : writer_(writer) {}
  Status Send(LiveMessageType type, const std::vector<uint8_t>& message) override;
  void set_end_frame(uint32_t f) { end_frame_ = f; }

 private:
  DashLiveWriter* writer_;
  uint32_t end_frame_ = 0;
};

}  // namespace bonestream::transport
