// The BBA decoder, shaped like FFmpeg's send-packet / receive-frame API (conformance/SPEC.md
// §6; concealment §6.8):
//
//   BbaDecoder dec;  dec.Init(header);
//   BbaDecodedFrame frame;                       // caller-owned, reused
//   for each access unit u (or a loss):
//     dec.SendUnit(u)  /  dec.SendLost();
//     while (dec.ReceiveFrame(&frame) == BbaReceiveStatus::kFrame) show(frame);
//   dec.Flush();  while (dec.ReceiveFrame(&frame) == BbaReceiveStatus::kFrame) show(frame);
//
// One access unit gives 0..n frames: interpolated frames of a KeyFrameIndex gap, then the key
// frame (predictive mode); 1..16 frames (DCT mode). Frames come out in frame order.
//
// Buffers: ReceiveFrame swaps the decoded frame into *frame and keeps the caller's old buffer
// for a later frame, so once the buffers have the stream's shape nothing is allocated per
// frame. The decoder does no I/O, throws nothing and is a value: copying a decoder copies its
// whole state (the copy and the original decode independently).
//
// Loss and concealment (SPEC.md §6.8): SendLost() says one or more units are missing here
// (a unit with after_loss set, from the demuxer, says so too); a unit that fails to decode
// counts as lost too (SendUnit returns the error). Until the next intra unit, predicted units
// cannot be decoded, but each one's frame number is known: the frames up to and including it
// are emitted at once as concealed frames (concealed = true), and at the intra unit the
// frames before it that are still missing; the policy is
// BbaDecoderOptions::concealment: kHold repeats the last decoded pose, kExtrapolate continues
// the motion of the last two decoded frames for up to max_extrapolation frames, then holds.
// A loss at the end of the stream (no intra unit follows) conceals nothing: its frame count
// is unknown.
//
// Seek: Seek(frame) resets the decoder and drops output frames before `frame`; the caller
// then sends units from the intra unit at or before `frame` (BbaIndex::Lookup gives its byte
// offset; without an index, BbaDemuxer::Reset at any offset resynchronizes on the next
// intra unit).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "bonestream/codec/bba_mode_codec.hpp"
#include "bonestream/codec/bba_stream.hpp"
#include "bonestream/codec/status.hpp"

namespace bonestream::codec {

enum class BbaConcealment : uint8_t {
  kHold = 0,         // repeat the last decoded pose
  kExtrapolate = 1,  // continue the last two decoded frames' motion (then hold)
};

struct BbaDecoderOptions {
  BbaConcealment concealment = BbaConcealment::kHold;
  uint32_t max_extrapolation = 8;  // kExtrapolate: frames extrapolated before holding
  // Frames a single loss may conceal (a corrupt frame number could ask for billions): a gap
  // beyond it conceals nothing and is reported by ReceiveFrame's caller as lost.
  uint32_t max_concealed_frames = 1u << 20;
  // Keep the last two received frames for Sample() (one frame copy per received frame).
  bool keep_sample_history = false;
};

enum class BbaReceiveStatus : uint8_t {
  kFrame = 0,  // *frame holds the next frame
  kAgain = 1,  // send more input
  kEof = 2,    // flushed and drained
};

class BbaDecoder {
 public:
  BbaDecoder();
  ~BbaDecoder();
  BbaDecoder(const BbaDecoder& other);
  BbaDecoder& operator=(const BbaDecoder& other);
  BbaDecoder(BbaDecoder&&) noexcept;
  BbaDecoder& operator=(BbaDecoder&&) noexcept;

  Status Init(const BbaHeader& header, const BbaDecoderOptions& options = {});

  // Decodes one access unit. Units before the first intra unit (joining mid-stream, after
  // Seek or a loss) are skipped without error. An error means the unit was damaged: the
  // decoder treats it as lost (concealment) and continues at the next intra unit.
  Status SendUnit(const BbaUnitView& unit);
  Status SendUnit(const BbaAccessUnit& unit) { return SendUnit(ViewOf(unit)); }
  // One or more units are missing before the next unit sent.
  void SendLost();
  // End of stream: ReceiveFrame drains the queued frames, then says kEof.
  void Flush();
  BbaReceiveStatus ReceiveFrame(BbaDecodedFrame* frame);

  // Reset and drop every frame before `frame` (see the header comment).
  void Seek(uint32_t frame);
  // Back to the state after Init (keeps the header and options).
  void Reset();

  // The pose at `frame_time` (in frames; seconds = frame_time / header().frame_rate) from the
  // last two frames ReceiveFrame returned (needs keep_sample_history): between them,
  // interpolated as key frames are (SPEC.md §6.5); after the newest, the newest held
  // (concealed = true when it is more than one frame ahead); before the older one, error.
  Status Sample(double frame_time, BbaDecodedFrame* out) const;

  const BbaHeader& header() const { return header_; }
  const BbaDecoderOptions& options() const { return options_; }
  // Frames emitted as concealed since Init.
  uint64_t concealed_frames() const { return concealed_total_; }

 private:
  void Conceal(uint32_t up_to_frame);  // queue concealed frames last+1 .. up_to_frame-1
  void Enqueue(BbaFrameQueue& from);
  BbaHeader header_;
  BbaDecoderOptions options_;
  std::unique_ptr<BbaModeDecoder> mode_;
  BbaFrameQueue queue_;    // frames ready for ReceiveFrame
  BbaFrameQueue decoded_;  // scratch: what the mode decoder produced for one unit
  bool initialized_ = false;
  bool flushed_ = false;
  bool lost_ = false;            // waiting for an intra unit after a loss
  bool have_output_ = false;     // a frame was emitted
  uint32_t last_output_ = 0;     // its frame number
  BbaDecodedFrame last_;         // the last two emitted frames (concealment)
  BbaDecodedFrame before_last_;
  bool have_before_last_ = false;
  bool seeking_ = false;
  uint32_t seek_frame_ = 0;
  uint64_t concealed_total_ = 0;
  BbaDecodedFrame history_[2];  // Sample(): [0] older, [1] newer
  int history_count_ = 0;
};

// Convenience for whole-buffer callers: SendUnit, then every frame ReceiveFrame gives,
// appended to *out. Returns SendUnit's status (frames of a later intra unit still come).
Status DecodeUnitInto(BbaDecoder& decoder, const BbaAccessUnit& unit, std::vector<BbaDecodedFrame>* out);

}  // namespace bonestream::codec
