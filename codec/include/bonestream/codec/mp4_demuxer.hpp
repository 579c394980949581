// Incremental MP4 reader for BBA and FBA tracks: push bytes in chunks of any size (one byte
// works), pull the track description and then one sample (access unit) at a time. It takes
//   * a progressive file (ftyp, moov, mdat; samples come out as their bytes arrive when moov
//     is first; with mdat first they come out once moov has arrived, so the mdat is held),
//   * a fragmented file (moov with mvex, then moof/mdat pairs),
//   * a DASH init segment followed by media segments (styp/moof/mdat), in order, starting at
//     any segment (sample times come from tfdt, so frame numbers are those of the stream).
// Only standard boxes are read (14496-12): files re-segmented by another packager work.
// Errors name the byte offset and the box path and are final.
//
//   Mp4Demuxer d;
//   d.Push(bytes, n);  ...  d.PushEnd();
//   Mp4DemuxEvent ev;
//   while (true) { auto r = d.Next(&ev); if (!r.ok()) fail; if (*r != kEvent) break; ... }
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "bonestream/codec/mp4_track.hpp"
#include "bonestream/codec/status.hpp"

namespace bonestream::codec {

enum class Mp4DemuxStatus : uint8_t {
  kEvent = 0,  // *event is filled
  kAgain = 1,  // more bytes are needed (Push), or PushEnd
  kEnd = 2,    // PushEnd was called and every sample was delivered
};

enum class Mp4DemuxEventType : uint8_t {
  kTrack = 0,   // track(): the BBA / FBA track (once, when moov has been read)
  kSample = 1,  // sample: one access unit (data valid until the next call)
};

struct Mp4SampleView {
  uint32_t frame_number = 0;
  uint32_t duration_frames = 0;
  bool sync = false;
  const uint8_t* data = nullptr;
  size_t size = 0;
  uint64_t offset = 0;  // file offset of the sample's first byte
};

struct Mp4DemuxEvent {
  Mp4DemuxEventType type = Mp4DemuxEventType::kTrack;
  Mp4SampleView sample;
};

class Mp4Demuxer {
 public:
  void Push(const uint8_t* data, size_t size);
  void PushEnd();
  Result<Mp4DemuxStatus> Next(Mp4DemuxEvent* event);

  bool have_track() const { return have_track_; }
  const Mp4TrackInfo& track() const { return track_; }
  bool fragmented() const { return fragmented_; }
  uint64_t offset() const { return base_ + buf_.size(); }  // bytes pushed so far

 private:
  struct Pending {
    uint64_t offset = 0;
    uint32_t size = 0;
    uint64_t dts = 0;
    uint32_t duration = 0;
    bool sync = false;
  };
  struct Trex {
    uint32_t duration = 0, size = 0, flags = 0;
  };
  Status ParseTopBox(uint32_t type, const uint8_t* payload, size_t size, uint64_t payload_offset, uint64_t box_offset);
  Status ParseMoov(const uint8_t* payload, size_t size, uint64_t offset);
  Status SetTiming(double frame_rate, uint64_t offset);
  Status ParseMoof(const uint8_t* payload, size_t size, uint64_t offset, uint64_t moof_offset);
  Error Fail(uint64_t offset, const std::string& what);
  void Compact();

  std::vector<uint8_t> buf_;
  uint64_t base_ = 0;  // file offset of buf_[0]
  uint64_t pos_ = 0;   // file offset of the next top-level box
  bool ended_ = false;
  bool have_track_ = false;
  bool track_reported_ = false;
  bool fragmented_ = false;
  bool any_box_ = false;
  Mp4TrackInfo track_;
  Mp4Timing timing_;
  Trex trex_;
  uint32_t media_timescale_ = 0, movie_timescale_ = 0;
  uint64_t media_duration_ = 0, empty_edit_ = 0;
  bool rate_pending_ = false;    // FBA: timing waits for the first sample (its frame rate)
  uint64_t next_dts_ = 0;        // fragmented: decode time after the last fragment
  uint64_t hold_from_ = ~0ull;   // progressive with mdat before moov: keep bytes from here
  std::deque<Pending> pending_;
  std::vector<Pending> table_;   // progressive: the sample table, sorted by offset
  std::string error_;
  bool failed_ = false;
  Error failure_;
};

// The whole of an MP4 file's BBA or FBA track: its description and every sample.
struct Mp4TrackSamples {
  Mp4TrackInfo track;
  std::vector<Mp4Sample> samples;
  bool fragmented = false;
};
Result<Mp4TrackSamples> ReadMp4Track(const uint8_t* data, size_t size, const std::string& name);

// The whole of an MP4 BBA track as a BbaFile (header from the DSI, model from the meta item,
// one unit per sample). `name` prefixes messages.
Result<BbaFile> ReadBbaFromMp4(const uint8_t* data, size_t size, const std::string& name);

// True when the bytes start like an ISO BMFF file or segment (ftyp, styp, moov, moof, ...).
bool LooksLikeMp4(const uint8_t* data, size_t size);

}  // namespace bonestream::codec
