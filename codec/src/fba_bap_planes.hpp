// The BAP planes of an FBA stream and the bits around them (private to codec/): one intra
// run of predictive BAP frames coded into planes (BapRunCoder), and the pieces of the plane
// layer that the encoders share (plane header, stuffing, look-ahead windows, the 14-bit
// rewind test of SPEC-FBA §5.4). Used by the streaming BAP encoder (fba_stream_encoder.cpp)
// and the whole-clip FAP+BAP encoder (fba_stream.cpp).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "bonestream/codec/bap_frame.hpp"
#include "bonestream/codec/fba_stream.hpp"
#include "bonestream/codec/status.hpp"
#include "fba_syntax.hpp"

namespace bonestream::codec::fba {

inline constexpr int kLookAheadBits = 14;
inline constexpr int kZeroRunLimit = 22;

// The position where a byte-aligned look-ahead starts (fact sheet §3): one whole byte
// further when aligned, else the next byte boundary. It is also where next_start_code
// stuffing written at `p` ends.
inline size_t Slot(size_t p) { return (p % 8 == 0) ? p + 8 : (p + 7) / 8 * 8; }

// next_start_code stuffing at the end of `out` (whose size is the absolute bit position mod 8).
void Stuff(Bits* out);
bool Peek32(const Bits& b, size_t pos, uint32_t* v);
inline bool IsBoundaryCode(uint32_t v) {
  return v == kFbaEndCode || v == kFbaPlaneStartCode || v == kFbaPlaneStartCodeOld;
}
// The plane header (the temporal fields sit at the same place for FAP and BAP planes).
void WriteHeader(Bits* out, const Plane& p, uint32_t object_mask, bool explicit_skip, uint32_t rate, uint32_t sixteenths);
// True when the decoder's zero-run counter, continued from the end of the segment
// [begin, end) into the 14 look-ahead bits, reaches 22 inside them (then the bit after the
// run is taken as a stuffing bit, fact sheet §10.6 / §21.6). Bits past the end read as 0.
bool RewindHazard(const Bits& bits, size_t begin, size_t end);
// The BAP masks (the 24 groups), as intra planes and DCT planes carry them.
void WriteMasks(Bits* d, const std::array<uint8_t, kNumBaps>& mask);
// BAP indices (0-based) of the mask in coding order (groups 1..24, sheet §7).
std::vector<size_t> CodingOrder(const std::array<uint8_t, kNumBaps>& mask);
// The frame rate as the intra header's 8-bit rate and 4-bit sixteenths; error outside (0, 256).
Status FrameRateFields(double fps, uint32_t* rate, uint32_t* sixteenths);

// One intra run of predictive BAP frames (SPEC-FBA §5): an intra frame and the P frames
// under it, one mask. The P ranges are those of the whole run, so the run is coded when it
// is complete: Begin at its intra frame, Extend with every following frame until one
// answers why it must be intra, then Code. Holds the run's level differences (the masked
// BAPs only), never its frames.
class BapRunCoder {
 public:
  explicit BapRunCoder(const FbaEncodeOptions& o);
  // Starts a run at its intra frame, coded for `reason`. kOutOfRange: a value needs more
  // levels than the syntax carries at this quant.
  Status Begin(const BapFrame& intra, Reason reason);
  // Takes `f` as the run's next P frame (kNone), or says why it must start a run instead:
  // a mask change, the intra period reached, a difference beyond the widest P range.
  Reason Extend(const BapFrame& f);
  size_t frames() const { return numbers_.size(); }
  int number(size_t i) const { return numbers_[i]; }
  Reason reason() const { return reason_; }
  const std::array<uint8_t, kNumBaps>& mask() const { return mask_; }
  // The planes of the run (intra first; skip fields left 0), appended to `planes`.
  void Code(std::vector<Plane>* planes) const;
  // What a decoder outputs for the run, frame by frame. kOutOfRange: a value leaves 32 bits.
  Status Reconstruct(const std::function<Status(const BapFrame&)>& emit) const;

 private:
  struct Ranges {
    std::array<int, kNumBaps> imax{}, imin{}, pmax{}, pmin{};  // 5-bit fields
  };
  FbaEncodeOptions o_;
  int scaler_ = 1;
  int64_t max_levels_ = 0;
  std::array<int64_t, kNumBaps> step_{};
  std::array<uint8_t, kNumBaps> mask_{};
  std::array<size_t, kNumBaps> pos_{};  // index of a masked BAP in a row of diffs_
  size_t stride_ = 0;
  Reason reason_ = Reason::kFirst;
  std::array<int64_t, kNumBaps> level_{}, rec_{}, cur_{};
  std::vector<int> numbers_;
  std::vector<int32_t> diffs_;  // per P frame, the masked BAPs' level differences
};

}  // namespace bonestream::codec::fba
