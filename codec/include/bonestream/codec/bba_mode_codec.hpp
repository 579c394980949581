// One encoder/decoder pair per BBA coding mode (the Draco pattern): BbaEncoder and
// BbaDecoder hold the pair their header's mode names and never branch on the mode
// themselves. A third coding mode is one new pair of files (codec/src/bba_<mode>_codec.cpp)
// plus one line in each factory below.
//
// Pairs today: predictive (bba_predictive_codec.cpp, SPEC.md §5) and DCT (bba_dct_codec.cpp,
// SPEC-DCT.md §4).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "bonestream/codec/arith_coder.hpp"
#include "bonestream/codec/bba_stream.hpp"
#include "bonestream/codec/status.hpp"

namespace bonestream::codec {

// A FIFO of decoded frames whose buffers are reused: Back() hands out the next free slot
// (keeping whatever capacity its vectors had), Pop() swaps the oldest frame into the
// caller's buffer. Steady state: no allocation.
class BbaFrameQueue {
 public:
  // A slot at the back, shaped for `bones` bones and `muscles` muscles; its old contents are
  // the caller's to overwrite.
  BbaDecodedFrame& PushBack(size_t bones, size_t muscles);
  // A slot at the back as it is (whatever frame and shape it held last).
  BbaDecodedFrame& PushBackAsIs();
  bool empty() const { return count_ == 0; }
  size_t size() const { return count_; }
  BbaDecodedFrame& Front() { return slots_[head_]; }
  BbaDecodedFrame& Back() { return slots_[(head_ + count_ - 1) % slots_.size()]; }
  // Swaps the front frame into *out (which gives its buffer back to the queue).
  void PopInto(BbaDecodedFrame* out);
  // Moves the front frame to the back of *to (swapping buffers: nothing is copied or
  // reshaped, so buffers keep their shape as they cycle).
  void MoveFrontTo(BbaFrameQueue* to);
  void DropFront();
  void Clear() { head_ = count_ = 0; }

 private:
  std::vector<BbaDecodedFrame> slots_;
  size_t head_ = 0;
  size_t count_ = 0;
};

// Coder paths a decoder went through in the units it decoded since Init (diagnostics: the
// conformance suite reads them back to show which paths a stream exercises).
struct BbaDecodeEvents {
  ArithDecoderEvents coder;
  uint64_t rescales = 0;               // adaptive value models (value_coding 0 / 1) halved
  uint64_t rescales_max_alphabet = 0;  // ... of those, models of 16383 symbols
  uint64_t escapes_positive = 0;       // escaped residuals > 0
  uint64_t escapes_negative = 0;       // escaped residuals < 0
};

// The decoder of one coding mode: access units in, frames (dense, complete state) out.
class BbaModeDecoder {
 public:
  virtual ~BbaModeDecoder() = default;
  virtual std::unique_ptr<BbaModeDecoder> Clone() const = 0;
  virtual BbaCodingMode mode() const = 0;
  virtual Status Init(const BbaHeader& header) = 0;
  // Appends the unit's frames to *out. A predicted unit before the first intra unit (or
  // after Resync) is skipped: nothing appended, Ok. On error nothing is appended and the
  // decoder waits for the next intra unit.
  virtual Status Decode(const BbaUnitView& unit, BbaFrameQueue* out) = 0;
  // Forget the prediction state: wait for an intra unit. The last decoded frame is kept.
  virtual void Resync() = 0;
  virtual bool synchronized() const = 0;  // decoded an intra unit since Init / Resync
  // The last decoded frame (all zero after Init): what concealment holds.
  virtual const BbaDecodedFrame& state() const = 0;
  // What the fixed-length part of a unit says (bba_info).
  virtual Result<BbaUnitSummary> Inspect(const BbaUnitView& unit) const = 0;
  // The coder paths met so far (a mode without them reports zeros).
  virtual BbaDecodeEvents events() const { return {}; }
};

// The encoder of one coding mode: frames in (one at a time), access units out.
class BbaModeEncoder {
 public:
  virtual ~BbaModeEncoder() = default;
  virtual BbaCodingMode mode() const = 0;
  // Fixes the stream header for a live stream (the ranges the latency asks for). After
  // Start, header() is the header every unit is coded with.
  virtual Status Start(const BbaHeader& header, const BbaEncoderOptions& options) = 0;
  // Appends the units this frame completes (latency: BbaLatency).
  virtual Status PushFrame(const BbaSourceFrame& frame, std::vector<BbaAccessUnit>* out) = 0;
  // Appends the remaining units.
  virtual Status Finish(std::vector<BbaAccessUnit>* out) = 0;
  // Whole clip in two passes without holding it: StartScan, ScanFrame per frame, FinishScan
  // gives the header (with the ranges) EncodeClip would choose; StartWithRanges(that header)
  // and PushFrame the same frames again then give EncodeClip's units. Modes whose whole-clip
  // coding needs no scan keep these defaults (the header unchanged, coded as a live stream of
  // normal latency).
  virtual Status StartScan(const BbaHeader& header, const BbaEncoderOptions& options) {
    (void)options;
    scan_header_ = header;
    return Status::Ok();
  }
  virtual Status ScanFrame(const BbaSourceFrame& frame) {
    (void)frame;
    return Status::Ok();
  }
  virtual Result<BbaHeader> FinishScan() { return scan_header_; }
  virtual Status StartWithRanges(const BbaHeader& header, const BbaEncoderOptions& options) {
    BbaEncoderOptions o = options;
    o.latency = BbaLatency::kNormal;
    return Start(header, o);
  }
  // Whole clip: ranges chosen from every frame (the best compression), then coded.
  virtual Result<std::vector<BbaAccessUnit>> EncodeClip(BbaHeader* header, const std::vector<BbaSourceFrame>& frames,
                                                        const BbaEncoderOptions& options) = 0;
  virtual const BbaHeader& header() const = 0;
  virtual const BbaEncodeStats& stats() const = 0;

 private:
  BbaHeader scan_header_;
};

std::unique_ptr<BbaModeDecoder> MakeBbaModeDecoder(BbaCodingMode mode);
std::unique_ptr<BbaModeEncoder> MakeBbaModeEncoder(BbaCodingMode mode);

// The pairs (for tests and for callers that name a mode).
std::unique_ptr<BbaModeDecoder> MakeBbaPredictiveDecoder();
std::unique_ptr<BbaModeEncoder> MakeBbaPredictiveEncoder();
std::unique_ptr<BbaModeDecoder> MakeBbaDctDecoder();
std::unique_ptr<BbaModeEncoder> MakeBbaDctEncoder();

}  // namespace bonestream::codec
