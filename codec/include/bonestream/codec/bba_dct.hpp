// DCT coding mode of the BBA stream (header coding mode 1; conformance/SPEC-DCT.md §4): the
// frames are cut into segments of up to 16 consecutive frames, every value track of a
// segment is coded by the DCT segment coder (dct_segment_coder.hpp), one access unit per
// segment. The encoder/decoder pair is MakeBbaDctEncoder / MakeBbaDctDecoder
// (bba_mode_codec.hpp); this header keeps what bba_info reads of a DCT unit.
//
// Decisions (SPEC-DCT.md §4.3): every frame is a key frame (KeyFrameIndex is not sent; key-
// frame dropping is a predictive-mode tool, and frame numbers must be consecutive); the mask
// is fixed per segment (the union of its frames' masks, less the tracks that stay at their
// held value); values not in a segment's mask hold their last value, and an intra segment
// resets every value to 0 first, like an intra frame; intra segments recur every
// intra_period frames rounded up to whole segments (and at force_intra frames, which also
// end the running segment); a track's context restarts at an intra segment and when the
// track was not in the previous segment. An access unit's frame_number is the segment's
// FIRST frame (so that seeking to a frame lands in the intra segment holding it). Latency:
// up to 16 frames.
#pragma once

#include <cstdint>
#include <vector>

#include "bonestream/codec/bba_stream.hpp"
#include "bonestream/codec/status.hpp"

namespace bonestream::codec {

// What the fixed-length part of a DCT access unit says (bba_info), without decoding it.
struct BbaDctUnitInfo {
  bool intra = false;
  uint32_t first_frame = 0;
  int frames = 0;            // 1..16
  bool mask_repeat = false;  // inter segments: the mask of the previous segment
  bool has_mask = false;
  BbaFrameMask mask;         // when has_mask
  uint64_t bits = 0;         // the unit's size in bits (byte aligned)
};
Result<BbaDctUnitInfo> InspectBbaDctUnit(const BbaHeader& header, const BbaUnitView& unit);
inline Result<BbaDctUnitInfo> InspectBbaDctUnit(const BbaHeader& header, const BbaAccessUnit& unit) {
  return InspectBbaDctUnit(header, ViewOf(unit));
}

}  // namespace bonestream::codec
