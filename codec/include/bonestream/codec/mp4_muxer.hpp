// Writes a BBA track as MP4 (ISO/IEC 14496-12 + 14496-14): a progressive file (moov
// first by default: `faststart`), a fragmented file (moov with mvex, then moof/mdat pairs,
// each fragment starting at a sync sample), and the pieces of a DASH representation (an init
// segment, then media segments: styp + moof + mdat). Bytes go into caller-owned vectors; no
// file I/O. Box layout: conformance/SPEC.md §"MP4 files and DASH segments".
//
// Live writer (one segment at a time, e.g. a DASH publisher):
//   Mp4FragmentWriter w;
//   w.Start(track, &init_segment);              // ftyp + moov (mvex): write init.mp4 once
//   for each group of units starting at an intra unit:
//     w.WriteFragment(samples, /*segment=*/true, &segment);   // styp + moof + mdat
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "bonestream/codec/mp4_track.hpp"
#include "bonestream/codec/status.hpp"

namespace bonestream::codec {

struct Mp4WriteOptions {
  bool faststart = true;         // progressive: moov before mdat (a reader can stream it)
  double fragment_seconds = 0;   // > 0: fragmented file, a new fragment at the first sync
                                 // sample once this much media time has gathered
};

// A whole file. Errors: no samples, a first sample that is not sync, frame numbers that do
// not increase, a zero duration.
Result<std::vector<uint8_t>> WriteMp4(const Mp4TrackInfo& track, const std::vector<Mp4Sample>& samples, const Mp4WriteOptions& options = {});

// Groups samples into fragments / segments: a new group at the first sync sample once
// `seconds` of media (to the nearest frame) have gathered in the current one (seconds <= 0:
// one group per sync sample).
std::vector<std::vector<Mp4Sample>> GroupSamples(const std::vector<Mp4Sample>& samples, double frame_rate, double seconds);

class Mp4FragmentWriter {
 public:
  // The init segment (ftyp + moov with mvex and empty sample tables) into *out (append).
  // `dash`: brands for a DASH init segment.
  Status Start(const Mp4TrackInfo& track, std::vector<uint8_t>* out, bool dash = false);
  // One fragment (moof + mdat; with `segment`, preceded by an styp box: a DASH media
  // segment). The first sample must be sync; frame numbers continue the previous fragment's.
  Status WriteFragment(const std::vector<Mp4Sample>& samples, bool segment, std::vector<uint8_t>* out);
  uint32_t fragments() const { return sequence_; }

 private:
  Mp4TrackInfo track_;
  Mp4Timing timing_;
  bool started_ = false;
  uint32_t sequence_ = 0;
  bool have_last_ = false;
  uint32_t next_frame_ = 0;  // frame after the previous fragment's last sample
};

}  // namespace bonestream::codec
