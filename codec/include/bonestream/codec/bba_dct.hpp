// DCT coding mode of the BBA stream (header coding mode 1; conformance/SPEC-DCT.md §4): the
// frames are cut into segments of up to 16 consecutive frames, every value track of a
// segment is coded by the DCT segment coder (dct_segment_coder.hpp), one access unit per
// segment. BbaEncoder / BbaDecoder call these when the header's mode is DCT.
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
#include <memory>
#include <vector>

#include "bonestream/codec/bba_stream.hpp"
#include "bonestream/codec/status.hpp"

namespace bonestream::codec {

// Encodes dense source frames in DCT mode. Fills header->ranges with zeros (DCT mode does not
// use them). stats: intra_frames = intra segments, predicted_frames = the other frames.
Result<std::vector<BbaAccessUnit>> EncodeBbaDct(BbaHeader* header, const std::vector<BbaSourceFrame>& frames,
                                                const BbaEncoderOptions& options, BbaEncodeStats* stats);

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
Result<BbaDctUnitInfo> InspectBbaDctUnit(const BbaHeader& header, const BbaAccessUnit& unit);

// Streaming decoder of DCT access units: each Decode appends the unit's frames (dense, like
// BbaDecoder). Units before the first intra unit are skipped; an error resets the decoder,
// which then waits for the next intra unit.
class BbaDctDecoder {
 public:
  Status Init(const BbaHeader& header);
  Status Decode(const BbaAccessUnit& unit, std::vector<BbaDecodedFrame>* out);
  void Reset();

 private:
  struct State;
  BbaHeader header_;
  std::shared_ptr<State> state_;
};

}  // namespace bonestream::codec
