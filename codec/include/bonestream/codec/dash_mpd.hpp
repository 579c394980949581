// A DASH media presentation description (ISO/IEC 23009-1) for one BBA representation
// packaged as an init segment and numbered media segments (SegmentTemplate with a
// SegmentTimeline: segments start at intra units, so their durations differ). `static` for a
// file; `dynamic` (availabilityStartTime, timeShiftBufferDepth, minimumUpdatePeriod) for a
// live publisher that rewrites the MPD as segments appear. Codecs string and MIME type:
// conformance/SPEC.md §"MP4 files and DASH segments".
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "bonestream/codec/mp4_track.hpp"

namespace bonestream::codec {

struct DashSegmentTime {
  uint64_t start = 0;     // in the timescale (the segment's tfdt)
  uint64_t duration = 0;
};

struct DashMpdInfo {
  bool dynamic = false;
  uint32_t timescale = 1;
  std::vector<DashSegmentTime> segments;   // in order; segment k is number start_number + k
  uint32_t start_number = 1;
  std::string init_name = "init.mp4";
  std::string media_template = "seg-$Number$.m4s";
  std::string codecs;                      // Mp4CodecsString
  uint64_t bandwidth = 0;                  // bits per second (peak over segments)
  std::string representation_id = "anim";
  // dynamic only
  std::string availability_start_time;     // "2026-12-16T18:00:00Z"
  double time_shift_buffer_s = 30;
  double minimum_update_period_s = 1;
  double min_buffer_s = 1;
  // dynamic: the publisher has written its last segment; the MPD gets mediaPresentationDuration
  // and no minimumUpdatePeriod (23009-1 §5.4: the MPD will not change any more)
  bool ended = false;
};

// "mp4s.05.07" (BBA): RFC 6381 form, the objectTypeIndication in hex, then the AFX object
// code (as mp4a.40.N carries the audio object type).
std::string Mp4CodecsString(Mp4StreamKind kind);
// The MIME type of the segments: "application/mp4" (RFC 4337: MP4 content that is neither
// audio nor video).
inline constexpr const char* kDashMimeType = "application/mp4";

std::string WriteDashMpd(const DashMpdInfo& info);

// ISO 8601 duration "PT12.345S".
std::string IsoDuration(double seconds);

}  // namespace bonestream::codec
