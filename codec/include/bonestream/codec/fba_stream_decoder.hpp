// The FBA (BAP) decoder as a push decoder, shaped like FFmpeg's send/receive: the caller
// sends the bytes of an fba_object as they arrive, in chunks of any size (one byte works),
// and receives one decoded plane (frame) at a time, into a frame it owns, as soon as the
// plane's bits are complete. FbaDecoder::Decode (fba_stream.hpp) is this decoder fed the
// whole buffer at once. Behaviour (when a plane counts as complete, errors, memory):
// conformance/SPEC-FBA.md §8.
//
//   FbaStreamDecoder dec;
//   while (read some bytes) {
//     dec.Send(bytes, n);
//     while (true) {
//       auto r = dec.Receive(&frame);
//       if (!r.ok()) { report r.error(); stop; }
//       if (*r != FbaReceive::kFrame) break;   // kAgain: send more bytes
//       use(frame);
//     }
//   }
//   dec.Flush();  then Receive until kEndOfStream (or an error).
//
// The decoder is a plain value: a copy continues independently from the same point (no
// shared state). One decoder must not be used from two threads at once; distinct decoders
// may be used concurrently.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "bonestream/codec/arith_coder.hpp"
#include "bonestream/codec/bap_frame.hpp"
#include "bonestream/codec/bit_reader.hpp"
#include "bonestream/codec/dct_segment_coder.hpp"
#include "bonestream/codec/fap_table.hpp"
#include "bonestream/codec/fba_stream.hpp"
#include "bonestream/codec/status.hpp"

namespace bonestream::codec {

enum class FbaReceive {
  kFrame,        // *frame (and *info) hold the next decoded plane
  kAgain,        // the next plane is not complete yet: Send more bytes (or Flush)
  kEndOfStream,  // the end code was read (or the stream was flushed after it): no more frames
};

class FbaStreamDecoder {
 public:
  explicit FbaStreamDecoder(FbaDecodeOptions options = {});

  // Appends bytes (size 0 is allowed). Bytes after the fba_object end code are counted and
  // ignored. Error: kInvalidArgument after Flush() (call Reset() for a new stream).
  Status Send(const uint8_t* data, size_t size);
  Status Send(const std::vector<uint8_t>& bytes) { return Send(bytes.data(), bytes.size()); }
  // End of the input: no more bytes will come, so the remaining planes are decoded against
  // the end of the data (a stream that stops inside a plane is then kTruncated).
  void Flush();
  // Decodes the next plane into *frame (every field written: number, mask, values; values
  // of BAPs the mask does not set are 0) and *info when not null. On kAgain, kEndOfStream
  // or an error, *frame and *info hold unspecified contents. A damaged plane returns an
  // error whose message starts "bit N: frame K:" (N from the first byte sent); the error is
  // final: later calls return it again (an fba_object has no resynchronization point).
  Result<FbaReceive> Receive(BapFrame* frame, FbaPlaneInfo* info = nullptr) { return Receive(frame, nullptr, info); }
  // The same with the plane's FAP part (SPEC-FBA §9) in *face when not null: every field
  // written; an empty mask when the plane carries no FAPs. Receive(frame, info) decodes the
  // FAP part as well and drops it.
  Result<FbaReceive> Receive(BapFrame* frame, FapFrame* face, FbaPlaneInfo* info = nullptr);
  // Back to the state of a new decoder with the same options.
  void Reset();

  // The stream as decoded so far (FbaDecoded's fields of the same names).
  double fps() const { return state_.fps; }
  int planes() const { return state_.planes; }
  int intra_frames() const { return state_.intra_frames; }
  int quant() const { return state_.quant; }
  int coding_type() const { return state_.coding_type; }
  int dct_segments() const { return state_.dct_segments; }
  int object_mask() const { return state_.object_mask; }  // OR of the planes' fba_object_mask
  int fap_quant() const { return state_.fap_quant; }
  // Bytes sent so far, bytes still held (not yet consumed by a completed plane), and the
  // stream bit position where the next plane starts.
  uint64_t bytes_sent() const { return bytes_sent_; }
  size_t buffered_bytes() const { return buffer_.size() - std::min(buffer_.size(), static_cast<size_t>(state_.pos_bits / 8)); }
  uint64_t bit_position() const { return origin_bytes_ * 8 + state_.pos_bits; }
  bool flushed() const { return flushed_; }
  bool ended() const { return state_.ended; }
  uint64_t ignored_bytes() const { return ignored_bytes_; }  // sent after the end code

 private:
  // What the decoding of the next plane depends on, in two parts. A plane is decoded on a
  // copy of the small part (scratch_) that replaces state_ only when the plane did not need
  // bytes not yet sent; the per-BAP models and DCT contexts (large) are saved one by one
  // before their first change in an attempt (journal) and put back when it needed more bytes.
  struct State {
    uint64_t pos_bits = 0;       // next plane, relative to buffer_[0]
    bool started = false;        // the object start code has been read
    bool ended = false;
    double fps = 30.0;
    int planes = 0;
    int intra_frames = 0;
    int quant = 0;
    int coding_type = 0;
    int dct_segments = 0;
    bool have_intra = false;
    bool dct_mode = false;
    int64_t number = 0;
    size_t seg_len = 0, seg_pos = 0;
    std::array<uint8_t, kNumBaps> mask{};
    std::array<int64_t, kNumBaps> imax{}, imin{}, pmax{}, pmin{}, prev{}, step{};
    int object_mask = 0;
    // FAP part (SPEC-FBA §9): ranges in levels, the last decoded values and flag bits.
    bool have_fap_intra = false;
    bool fap_ranges_held = false;
    int fap_quant = 0;
    std::array<uint8_t, kNumFaps> fap_mask{};
    std::array<int64_t, kNumFaps> fimax{}, fimin{}, fpmax{}, fpmin{}, fprev{};
    std::array<int64_t, kNumFapHighFields> hprev{};
    std::array<int32_t, 3> fap_flags{};  // viseme_def, init_face, expression_def
  };
  // Per-BAP state changed by an attempt, saved item by item before its first change
  // (Touch) so that an attempt that needed more bytes can be undone (Rollback). Allocated
  // on first use (a predictive stream never allocates the DCT tracks; a whole-buffer decode
  // never journals).
  template <typename T>
  struct Journaled {
    std::vector<T> items;
    std::vector<T> saved;  // saved[k] valid when flag[k]
    std::vector<uint8_t> flag;
    std::vector<size_t> list;
    T& Touch(size_t k, bool journal) {
      if (items.empty()) items.resize(kNumBaps);
      if (journal && saved.empty()) {
        saved.resize(kNumBaps);
        flag.assign(kNumBaps, 0);
      }
      if (journal && !flag[k]) {
        saved[k] = items[k];  // reuses saved[k]'s capacity after the first time
        flag[k] = 1;
        list.push_back(k);
      }
      return items[k];
    }
    void Rollback() {
      for (size_t k : list) std::swap(items[k], saved[k]);
      Commit();
    }
    void Commit() {
      for (size_t k : list) flag[k] = 0;
      list.clear();
    }
  };
  struct DctTrack {
    DctTrackDecoder decoder{DctSteps{}};
    DctSamples samples{};  // the current segment
  };
  enum class Step { kFrame, kProgress, kEnd };
  Result<Step> DecodeStep(BitReader& r, State& s, BapFrame* frame, FapFrame* face, FbaPlaneInfo* info);
  Status DecodeFapPart(BitReader& r, State& s, bool intra);  // fba_fap_decoder.cpp
  void Compact();

  FbaDecodeOptions options_;
  std::vector<uint8_t> buffer_;  // bytes from origin_bytes_ on
  uint64_t origin_bytes_ = 0;
  uint64_t bytes_sent_ = 0;
  uint64_t ignored_bytes_ = 0;   // sent after the end code
  bool flushed_ = false;
  uint64_t tried_at_ = ~uint64_t{0};  // bytes_sent() when an attempt last needed more bytes
  State state_;
  State scratch_;
  Journaled<FrequencyModel> models_;  // predictive mode: the P model of each BAP
  Journaled<DctTrack> dct_;           // DCT mode: each BAP's track context and segment
  Journaled<FrequencyModel> fap_models_;  // P models: low-level FAP index i at i, field t at kNumFaps + t
  bool journal_ = false;
  std::optional<Error> error_;
};

}  // namespace bonestream::codec
