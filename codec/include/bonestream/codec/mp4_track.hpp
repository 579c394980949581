// One BBA elementary stream as an MP4 track (ISO/IEC 14496-12 / 14496-14): what the
// MP4 muxer (mp4_muxer.hpp) writes and the MP4 demuxer (mp4_demuxer.hpp) gives back. The box
// layout, the esds fields and the decoder-specific info are normative in conformance/SPEC.md
// §"MP4 files and DASH segments".
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "bonestream/codec/bba_container.hpp"
#include "bonestream/codec/status.hpp"

namespace bonestream::codec {

// The kinds of track written and read.
enum class Mp4StreamKind : uint8_t {
  kBba = 0,  // AFX bone-based animation: streamType 0x03, objectTypeIndication 0x05, DSI[0] = 0x07
  kFba = 1,  // MPEG-4 FBA object (SPEC-FBA §10): handler 'vide', 'mp4v', streamType 0x04, objectTypeIndication 0x20
};

// 14496-1 DecoderConfigDescriptor values (SPEC.md; GPAC constants.h names).
inline constexpr uint8_t kMp4StreamTypeScene = 0x03;    // GF_STREAM_SCENE
inline constexpr uint8_t kMp4ObjectTypeAfx = 0x05;      // GPAC_OTI_SCENE_AFX
inline constexpr uint8_t kAfxObjectCodeBba = 0x07;      // GPAC_AFX_BBA
inline constexpr uint8_t kMp4StreamTypeVisual = 0x04;   // GF_STREAM_VISUAL
inline constexpr uint8_t kMp4ObjectTypeVisual = 0x20;   // GPAC_OTI_VIDEO_MPEG4_PART2 (14496-2 Visual, FBA included)

// Media timescale and the duration of one frame in it: timescale / frame_duration is the
// frame rate when that is a ratio of small integers (120 -> 120/1, 29.97 -> 30000/1001);
// otherwise timescale = round(1000 * fps), frame_duration = 1000 (times then approximate
// the rate to 1e-3 frames/s; frame numbers stay exact: every duration is a whole number of
// frames). Readers recompute the same pair from the frame rate in the stream header.
struct Mp4Timing {
  uint32_t timescale = 0;
  uint32_t frame_duration = 0;
};
Result<Mp4Timing> Mp4TimingFor(double frame_rate);

// What a track carries besides its samples.
struct Mp4TrackInfo {
  Mp4StreamKind kind = Mp4StreamKind::kBba;
  double frame_rate = 30.0;      // BBA: the header's frame_rate; FBA: the first intra plane's
  uint32_t first_frame = 0;      // frame number of the first sample (an empty edit before it)
  std::vector<uint8_t> decoder_specific_info;  // BBA: 0x07 + SerializeBbaHeader bytes; FBA: kFbaDsiBytes
  BbaModelType model_type = BbaModelType::kNone;  // the model item (trak/meta)
  std::vector<uint8_t> model;
  // Filled by the demuxer: the track's ID, its handler and sample entry types.
  uint32_t track_id = 1;
  uint64_t duration_frames = 0;  // 0 when unknown (fragmented)
};

// One access unit as an MP4 sample.
struct Mp4Sample {
  uint32_t frame_number = 0;     // of the unit (BBA: BbaAccessUnit::frame_number)
  uint32_t duration_frames = 1;  // frames until the next unit (a KeyFrameIndex gap makes it longer)
  bool sync = false;             // an intra unit (stss / sample_is_non_sync_sample = 0)
  std::vector<uint8_t> bytes;
};

// The BBA track of a .bba stream: DSI = 0x07 + header, the model, one sample per unit;
// durations from the frame numbers, the last one ends at `end_frame` (0: one frame after the
// last unit's frame number).
Result<Mp4TrackInfo> BbaTrackInfo(const BbaFile& file);
std::vector<Mp4Sample> BbaSamples(const BbaFile& file, uint32_t end_frame = 0);

// MIME type of the model item, by model type ("application/x-bonestream-skeleton", ...).
const char* Mp4ModelContentType(BbaModelType type);

}  // namespace bonestream::codec
