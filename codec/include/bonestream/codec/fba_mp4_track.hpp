// One MPEG-4 FBA object stream (.fba, SPEC-FBA.md) as an MP4 track and back: the
// fba_object is cut into byte-aligned samples, one per fba_object_plane, each starting with
// its plane start code; the decoder-specific info is what precedes the first plane. Joining
// DSI + samples + end code gives back an fba_object that decodes to the same frames. Layout,
// values and their source: conformance/SPEC-FBA.md §10.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "bonestream/codec/fba_stream.hpp"
#include "bonestream/codec/mp4_track.hpp"
#include "bonestream/codec/status.hpp"

namespace bonestream::codec {

// The fba_object end code as bytes: what follows the last sample (SPEC-FBA §1).
inline constexpr uint8_t kFbaEndCodeBytes[4] = {0x00, 0x00, 0x01, 0xB1};
// The decoder-specific info of an FBA track: the fba_object start code and the stuffing byte
// of next_start_code() before the first plane start code (SPEC-FBA §1.1, §1.2).
inline constexpr uint8_t kFbaDsiBytes[5] = {0x00, 0x00, 0x01, 0xBA, 0x7F};

inline constexpr double kFbaDefaultFrameRate = 30.0;

struct FbaMp4Track {
  Mp4TrackInfo track;            // kind kFba, frame_rate from the stream, DSI = kFbaDsiBytes
  std::vector<Mp4Sample> samples;
};

// Splits an fba_object into MP4 samples: decodes it (whole), cuts it at every plane, and
// puts a plane start code before each plane that has none (the plane's bits are copied
// behind it, then next_start_code() stuffing). The result is checked: DSI + samples + end
// code must decode to the same BAP and FAP frames, intra flags included (kUnsupported when a
// plane does not survive the move, kCorrupt etc. when the input does not decode).
// Sample times: the planes' frame numbers (skip_frames); the last plane lasts one frame. The
// track's rate is the first plane's; a stream whose intra planes change it is kUnsupported.
Result<FbaMp4Track> SplitFbaForMp4(const uint8_t* data, size_t size, const FbaDecodeOptions& options = {});

// DSI + samples + end code: the fba_object an FBA track carries.
std::vector<uint8_t> JoinFbaSamples(const std::vector<uint8_t>& dsi, const std::vector<std::vector<uint8_t>>& samples);

// The frame rate an intra plane sample carries (its frame_rate fields, as the decoder reads
// them: frame_rate + seconds / 16, x 1000/1001 with frequency_offset); one that carries none
// (is_frame_rate 0, or 0 + 0/16) has the decoder's default, 30 fps (SPEC-FBA §2). Error when
// the sample does not start with a plane start code or is not an intra plane.
Result<double> FbaSampleFrameRate(const uint8_t* data, size_t size);

// True when a decoder-specific info starts like an fba_object (its start code).
bool IsFbaDecoderSpecificInfo(const std::vector<uint8_t>& dsi);

}  // namespace bonestream::codec
