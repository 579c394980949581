// The receiving side of a live DASH presentation of a BBA stream (conformance/SPEC.md §11.4):
// reads the MPD, the init segment (the BBA header from the esds DSI, the model), joins at the
// newest segment listed (each starts at an intra unit; a static MPD: at the first) and follows the SegmentTemplate
// ($Number$ + 1, ...) as segments appear: a segment is asked for once the MPD lists it or once
// its expected availability (availabilityStartTime + the end of its media time, its length
// guessed from the previous segment) has passed; a 404 then is retried, and the MPD is read
// again every minimumUpdatePeriod (and while waiting). A segment that the MPD has passed
// (listed but gone, or before its startNumber) is lost: BbaDecoder::SendLost, the frames up
// to the next segment's intra unit come out concealed. Segments go through the codec's
// Mp4Demuxer and BbaDecoder. The fetching is the DashFetcher's (HTTP: dash_http_fetcher.hpp;
// tests: a folder). No clock but the one the caller passes.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "bonestream/codec/bba_container.hpp"
#include "bonestream/codec/bba_decoder.hpp"
#include "bonestream/codec/mp4_demuxer.hpp"
#include "bonestream/codec/status.hpp"
#include "bonestream/transport/dash_mpd_reader.hpp"
#include "bonestream/transport/live_receiver.hpp"

namespace bonestream::transport {

class DashFetcher {
 public:
  virtual ~DashFetcher() = default;
  // `name` relative to the MPD's location. *found = false when the server has no such
  // resource (404, 410): not written yet, or removed. Other failures are errors.
  virtual Result<std::vector<uint8_t>> Fetch(const std::string& name, bool* found) = 0;
  // Bytes the connection carried so far (headers included where known).
  virtual uint64_t wire_bytes() const = 0;
};

struct DashReceiverOptions {
  codec::BbaDecoderOptions decoder;
  double retry_s = 0.02;      // a segment due but not there yet: asked again after this
  double mpd_retry_s = 0.25;  // the MPD, at most this often while waiting for a segment
};

struct DashReceiverStats {
  uint64_t mpd_fetches = 0;
  uint64_t segments = 0;          // media segments decoded
  uint64_t segments_lost = 0;
  uint64_t not_found = 0;         // 404 answers (segments asked for too early)
  uint64_t segment_bytes = 0;     // media segment bodies
  uint64_t unit_bytes = 0;        // access units in them (the stream's own rate)
  uint64_t units = 0;
  uint64_t units_failed = 0;      // refused by the decoder (concealed)
  uint64_t join_number = 0;       // the segment joined at
  uint32_t join_frame = 0;
};

class DashLiveReceiver {
 public:
  DashLiveReceiver(DashFetcher* fetcher, std::string mpd_name, DashReceiverOptions options = {})
      : fetcher_(fetcher), mpd_name_(std::move(mpd_name)), options_(options) {}

  // Does what is due at `now_us` (wall clock, µs since the epoch): the MPD, the init
  // segment, the next media segments. Returns the seconds after which something is due
  // again (0: call again at once). Errors: a malformed MPD or segment, a failed fetch.
  Result<double> Step(uint64_t now_us);

  // The next decoded frame; info->capture_us = availabilityStartTime + the frame's media
  // time (the publisher's clock for that frame, SPEC.md §11.4).
  bool ReceiveFrame(codec::BbaDecodedFrame* frame, LiveFrameInfo* info);

  bool joined() const { return joined_; }
  bool ended() const { return ended_; }  // the final MPD was read and every segment in it (frames then drain)
  const codec::BbaHeader& header() const { return decoder_.header(); }
  const codec::BbaModelChunk& model() const { return model_; }
  const DashReceiverStats& stats() const { return stats_; }
  const DashMpdView& mpd() const { return mpd_; }
  uint64_t concealed_frames() const { return decoder_.concealed_frames(); }

 private:
  Status FetchMpd(uint64_t now_us);
  Status Join();
  Status DecodeSegment(const std::vector<uint8_t>& bytes);
  const DashTimelineSegment* Listed(uint64_t number) const;

  DashFetcher* fetcher_;
  std::string mpd_name_;
  DashReceiverOptions options_;
  DashMpdView mpd_;
  bool have_mpd_ = false;
  uint64_t mpd_at_us_ = 0;
  bool joined_ = false, ended_ = false, lost_ = false;
  uint64_t next_ = 0;               // the next segment number
  uint64_t next_due_us_ = 0;        // when it is expected (or asked for again)
  uint32_t seg_first_frame_ = 0;       // the last segment decoded: its first frame,
  uint32_t last_end_frame_ = 0;        // the frame after it,
  uint32_t last_duration_frames_ = 0;  // and its length in frames
  std::vector<uint8_t> init_;
  codec::Mp4Demuxer demuxer_;
  codec::BbaDecoder decoder_;
  codec::BbaModelChunk model_;
  DashReceiverStats stats_;
};

}  // namespace bonestream::transport
