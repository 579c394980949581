// The MP4 / DASH paths of the tools: read a BBA stream from a .bba or an MP4 file (by
// content), write a BBA stream as MP4 (progressive or fragmented), package it as DASH (init
// segment, media segments, static MPD). Errors name the file.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "bonestream/codec/bba_container.hpp"
#include "bonestream/codec/mp4_muxer.hpp"
#include "bonestream/codec/status.hpp"

namespace bonestream::tools {

// Which container a stream file is.
enum class StreamContainer { kBba, kMp4 };

struct StreamFile {
  codec::BbaFile file;
  StreamContainer container = StreamContainer::kBba;
  uint64_t bytes = 0;  // size of the file read
};

// A .bba file, or an MP4 file / DASH init segment + media segments concatenated (by content:
// the first box).
Result<StreamFile> ReadStreamFile(const std::string& path);
inline Result<codec::BbaFile> ReadBbaOrMp4File(const std::string& path) {
  BS_ASSIGN_OR_RETURN(StreamFile f, ReadStreamFile(path));
  return std::move(f.file);
}
bool IsMp4Name(const std::string& path);  // .mp4, .m4s, .m4a... : the extensions we write

// The frame after the last frame `file` decodes to (DCT: the end of the last segment).
Result<uint32_t> EndFrame(const codec::BbaFile& file);

// MP4 bytes of a BBA stream (end_frame 0: computed by decoding).
Result<std::vector<uint8_t>> BbaToMp4(const codec::BbaFile& file, uint32_t end_frame, const codec::Mp4WriteOptions& options);

// FBA tracks (SPEC-FBA §10). True when `path` is an MP4 file whose track is an FBA track
// (false for any other file, or an MP4 file that does not parse: its reader reports that).
bool IsFbaMp4File(const std::string& path);
// The fba_object of a stream file's bytes: an .fba as it is, or an MP4 FBA track's DSI +
// samples + end code. Errors name `name` (an MP4 BBA track: "not an FBA track").
// *first_frame (when not null): the frame number of the first sample (0 for an .fba, or an MP4
// file read from its start; a DASH join at a later segment starts later, while the fba_object
// numbers its planes from 0: add it to the decoded frame numbers).
Result<std::vector<uint8_t>> FbaBytesOf(std::vector<uint8_t> bytes, const std::string& name, uint32_t* first_frame = nullptr);
// MP4 bytes of an .fba stream (one FBA track, a sample per plane).
Result<std::vector<uint8_t>> FbaToMp4(const std::vector<uint8_t>& fba, const codec::Mp4WriteOptions& options);

struct DashPackage {
  std::vector<uint8_t> init;                   // init.mp4
  std::vector<std::vector<uint8_t>> segments;  // seg-1.m4s, seg-2.m4s, ...
  std::string mpd;                             // stream.mpd
};
inline constexpr const char* kDashInitName = "init.mp4";
inline constexpr const char* kDashMpdName = "stream.mpd";
std::string DashSegmentName(size_t number);  // "seg-1.m4s" (numbers from 1)
// Segments of at least `segment_seconds` (each starting at an intra unit; 0: one per intra unit).
Result<DashPackage> PackageDash(const codec::BbaFile& file, uint32_t end_frame, double segment_seconds);
// The same for any track (BBA or FBA) and its samples.
Result<DashPackage> PackageDashTrack(const codec::Mp4TrackInfo& track, const std::vector<codec::Mp4Sample>& samples, double segment_seconds);

}  // namespace bonestream::tools
