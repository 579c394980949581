#include "bonestream/codec/dash_mpd.hpp"

#include <cstdio>

namespace bonestream::codec {

std::string Mp4CodecsString(Mp4StreamKind kind) {
  switch (kind) {
    case Mp4StreamKind::kBba: break;
    case Mp4StreamKind::kFba: return "mp4v.20";
  }
  return "mp4s.05.07";
}

std::string IsoDuration(double seconds) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "PT%.3fS", seconds);
  return buf;
}

std::string WriteDashMpd(const DashMpdInfo& m) {
  uint64_t total = 0;
  for (const auto& s : m.segments) total += s.duration;
  const double seconds = static_cast<double>(total) / m.timescale;
  std::string x = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  x += "<MPD xmlns=\"urn:mpeg:dash:schema:mpd:2011\" profiles=\"urn:mpeg:dash:profile:isoff-live:2011\"";
  if (m.dynamic) {
    x += " type=\"dynamic\" availabilityStartTime=\"" + m.availability_start_time + "\" timeShiftBufferDepth=\"" + IsoDuration(m.time_shift_buffer_s) + "\"";
    if (m.ended) {
      const double end_s = m.segments.empty() ? 0.0 : static_cast<double>(m.segments.back().start + m.segments.back().duration) / m.timescale;
      x += " mediaPresentationDuration=\"" + IsoDuration(end_s) + "\"";
    } else {
      x += " minimumUpdatePeriod=\"" + IsoDuration(m.minimum_update_period_s) + "\"";
    }
  } else {
    x += " type=\"static\" mediaPresentationDuration=\"" + IsoDuration(seconds) + "\"";
  }
  x += " minBufferTime=\"" + IsoDuration(m.min_buffer_s) + "\">\n";
  x += "  <Period id=\"0\" start=\"PT0S\">\n";
  x += "    <AdaptationSet id=\"0\" contentType=\"application\" mimeType=\"" + std::string(kDashMimeType) +
       "\" segmentAlignment=\"true\" startWithSAP=\"1\">\n";
  x += "      <Representation id=\"" + m.representation_id + "\" codecs=\"" + m.codecs + "\" bandwidth=\"" + std::to_string(m.bandwidth) + "\">\n";
  x += "        <SegmentTemplate timescale=\"" + std::to_string(m.timescale) + "\" initialization=\"" + m.init_name + "\" media=\"" +
       m.media_template + "\" startNumber=\"" + std::to_string(m.start_number) + "\">\n";
  x += "          <SegmentTimeline>\n";
  for (size_t i = 0; i < m.segments.size();) {
    size_t j = i + 1;  // runs of equal, contiguous durations: one S with r
    while (j < m.segments.size() && m.segments[j].duration == m.segments[i].duration &&
           m.segments[j].start == m.segments[j - 1].start + m.segments[j - 1].duration)
      ++j;
    x += "            <S t=\"" + std::to_string(m.segments[i].start) + "\" d=\"" + std::to_string(m.segments[i].duration) + "\"";
    if (j - i > 1) x += " r=\"" + std::to_string(j - i - 1) + "\"";
    x += "/>\n";
    i = j;
  }
  x += "          </SegmentTimeline>\n        </SegmentTemplate>\n      </Representation>\n    </AdaptationSet>\n  </Period>\n</MPD>\n";
  return x;
}

}  // namespace bonestream::codec
