// The FBA encoder for body animation (BAP-only streams, fba_object_mask 2), frame by frame:
// Start, PushFrame per frame, Finish; the stream's bytes come out as they are final. It is
// the BAP encoder of FbaEncoder::Encode(BapSequence) too (which pushes every frame), so a
// whole clip and a pushed one give the same bytes.
//
// Memory and latency (SPEC-FBA §5.4, §5.5, §5.7): predictive mode holds one intra run (an intra
// frame and the P frames under it: their P ranges come from the whole run), at most
// options.intra_period frames when it is set (a run also ends at a mask change or a
// difference beyond the widest P range; with intra_period 0 a run lasts as long as neither
// happens). DCT mode holds one segment (at most 16 frames). Plus the planes not yet
// written: those of the last run, and about 1 kbit behind them for the start-code checks.
// held_frames() is the number of frames pushed whose planes are not yet coded.
#pragma once

#include <array>
#include <bitset>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "bonestream/codec/bap_frame.hpp"
#include "bonestream/codec/fba_stream.hpp"
#include "bonestream/codec/status.hpp"

namespace bonestream::codec {

namespace fba {
class BapRunCoder;
struct Plane;
enum class Reason;
}  // namespace fba

// How far a reconstruction is from the frames pushed: every BAP each pushed frame sets
// (not the placeholder frame 0, not the values --union-mask holds), in BAP units.
struct FbaEncodeError {
  uint64_t values = 0;
  double max_err = 0;
  double sum_err = 0;
  double sum_sq_err = 0;
};

class FbaStreamEncoder {
 public:
  explicit FbaStreamEncoder(FbaEncodeOptions options = {});
  ~FbaStreamEncoder();
  FbaStreamEncoder(FbaStreamEncoder&&) noexcept;
  FbaStreamEncoder& operator=(FbaStreamEncoder&&) noexcept;

  // `fps`: the frame rate sent (options.frame_rate wins when > 0). With options.union_mask,
  // `union_mask` is the OR of the masks of every frame that will be pushed (a first pass
  // over the clip); a frame setting a BAP outside it is an error.
  Status Start(double fps, const std::array<uint8_t, kNumBaps>* union_mask = nullptr);
  // Frames with increasing numbers (a gap is a skip; a first number above 0 puts a
  // placeholder frame 0 first, SPEC-FBA §5.1). Appends the stream bytes that are final to
  // *bytes and, when `recon` is not null, the decoder's output for the frames whose planes
  // are final. Errors: order, a value the syntax cannot carry at this quant (kOutOfRange).
  Status PushFrame(const BapFrame& frame, std::vector<uint8_t>* bytes, std::vector<BapFrame>* recon = nullptr);
  // Codes what is held, writes the end code. Error when no frame was pushed.
  Status Finish(std::vector<uint8_t>* bytes, std::vector<BapFrame>* recon = nullptr);

  size_t held_frames() const;
  const FbaEncodeStats& stats() const { return stats_; }  // complete after Finish
  const FbaEncodeError& error() const { return error_; }

 private:
  struct Held;
  struct Pending;
  struct DctState;
  Held MakeHeld(const BapFrame& f, const std::array<uint8_t, kNumBaps>& source) const;
  BapFrame FrameOf(const Held& h) const;
  Status Take(const BapFrame& f, const std::array<uint8_t, kNumBaps>& source);
  Status CloseRuns(int next_number);
  Result<size_t> CodeRun(int next_number, bool tail);
  Status TakeDct(const BapFrame& f, const std::array<uint8_t, kNumBaps>& source);
  Status CodeDctSegment(int next_number, bool tail);
  Status Emit(const BapFrame& recon, const Held& source);
  void WritePlane(Pending* p);
  void AppendPlane(fba::Plane plane);
  void AppendTail();
  void Reassemble(size_t from);
  void Truncate(size_t planes);
  Status FixStartCodes(bool final);
  Status Commit(bool final, std::vector<uint8_t>* bytes);

  FbaEncodeOptions options_;
  bool started_ = false, finished_ = false;
  uint32_t rate_ = 0, sixteenths_ = 0;
  std::array<uint8_t, kNumBaps> union_mask_{};
  std::array<int32_t, kNumBaps> held_values_{};  // union mask: the last value of every BAP
  int last_number_ = -1;
  FbaEncodeStats stats_;
  FbaEncodeError error_;
  std::vector<BapFrame>* recon_ = nullptr;  // during a call

  // the open intra run (predictive) or segment (DCT): its frames, the masked BAPs only
  std::vector<Held> held_;
  std::array<uint8_t, kNumBaps> held_mask_{};
  std::unique_ptr<fba::BapRunCoder> coder_;
  fba::Reason next_reason_{};  // why the frame after the open run is intra
  // DCT mode
  std::unique_ptr<DctState> dct_;

  // planes written but not final (start-code emulation checks), as assembled bits
  std::vector<Pending> pending_;
  std::vector<uint8_t> abits_;      // one bit a byte, from absolute bit position abase_
  size_t abase_ = 0;
  size_t committed_end_ = 32;       // end of the last final plane (32: the object start code)
  bool any_committed_ = false;
  bool explicit_last_ = false;
  bool tail_ = false;               // the final stuffing and end code are in abits_
  struct Recent {
    size_t end;
    bool next_psc;
  };
  std::vector<Recent> recent_;      // final planes whose look-ahead reaches non-final bits
};

}  // namespace bonestream::codec
