// Reading the DASH MPD (ISO/IEC 23009-1) of a live BBA stream, as far as a receiver needs it:
// MPD@type, availabilityStartTime, minimumUpdatePeriod, timeShiftBufferDepth,
// mediaPresentationDuration, and the first Representation's SegmentTemplate (timescale,
// initialization, media with $Number$ (and $RepresentationID$), startNumber) with its
// SegmentTimeline (S@t, @d, @r; a missing @t continues the previous S). Not a general XML
// parser: elements and attributes are found by name, comments and CDATA are not expected
// (WriteDashMpd's output and that of common packagers). Errors name the element.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "bonestream/codec/status.hpp"

namespace bonestream::transport {

struct DashTimelineSegment {
  uint64_t number = 0;
  uint64_t start = 0;     // in the timescale
  uint64_t duration = 0;
};

struct DashMpdView {
  bool dynamic = false;
  bool has_minimum_update_period = false;  // dynamic without it: the MPD will not change (ended)
  uint64_t availability_start_us = 0;      // µs since the Unix epoch
  double minimum_update_period_s = 0;
  double time_shift_buffer_s = 0;
  double media_presentation_duration_s = 0;
  std::string representation_id;
  uint32_t timescale = 1;
  std::string initialization;  // template filled ($RepresentationID$)
  std::string media;           // still holding $Number$
  uint64_t start_number = 1;
  std::vector<DashTimelineSegment> segments;  // expanded, in order

  // The media segment name of `number` ($Number$, $Number%0Nd$ filled).
  std::string MediaName(uint64_t number) const;
  // A dynamic MPD that will not be updated again: the publisher has finished.
  bool ended() const { return !dynamic || !has_minimum_update_period; }
};

Result<DashMpdView> ParseDashMpd(const std::string& xml);

// "2026-12-22T02:40:00.123Z" (UTC; also "+00:00") -> µs since the epoch; and back (ms precision).
Result<uint64_t> ParseIsoDateTime(const std::string& s);
std::string FormatIsoDateTime(uint64_t unix_us);
// "PT1H2M3.5S", "P1DT2S" -> seconds.
Result<double> ParseIsoDuration(const std::string& s);

}  // namespace bonestream::transport
