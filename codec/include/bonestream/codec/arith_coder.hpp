// The syntax-based adaptive arithmetic coder of the MPEG-4 FBA codec (H.263 Annex E
// style), shared by the FBA/BAP and BBA streams. Facts: ../shared/reference/
// fba-bitstream-facts.md §10; the normative description is conformance/SPEC.md §3.
//
// 16-bit registers (low 0, high 65535, quarter points 16384 / 32768 / 49152), frequency
// models with a descending cumulative array (C[0] = total, C[n] = 0, symbol s occupies
// [C[s+1], C[s])), adaptive update with halving at a total of 16383, and zero-run stuffing:
// after 22 consecutive coded zeros the encoder inserts a 1 that the decoder checks and drops.
#pragma once

#include <cstdint>
#include <vector>

#include "bonestream/codec/bit_reader.hpp"
#include "bonestream/codec/bit_writer.hpp"
#include "bonestream/codec/status.hpp"

namespace bonestream::codec {

inline constexpr int kArithMaxFrequency = 16383;
// The largest alphabet a model may have: every symbol needs a count of at least 1 and the
// total must stay at or below kArithMaxFrequency.
inline constexpr int kArithMaxSymbols = kArithMaxFrequency;

// One adaptive frequency model over the symbols 0..n-1.
class FrequencyModel {
 public:
  FrequencyModel() = default;
  // Uniform initial state: every frequency 1, C[j] = n - j. 1 <= n <= kArithMaxSymbols.
  explicit FrequencyModel(int n) { Reset(n); }
  void Reset(int n);

  int size() const { return static_cast<int>(freq_.size()); }
  uint32_t total() const { return cum_[0]; }
  uint32_t cum(int j) const { return cum_[static_cast<size_t>(j)]; }

  // The update rule of fact sheet §10.3: halve (rounding up) when the total is already
  // kArithMaxFrequency, then add 1 to freq[s] and to C[0..s]. The total stays <= 16383, except
  // for n = kArithMaxSymbols (halving cannot lower n counts of 1): there it stays <= 16384,
  // still below the smallest renormalized range (16385), so every symbol remains codable.
  // Returns true when the update halved the frequencies (a rescale).
  bool Update(int s);

 private:
  std::vector<uint32_t> freq_;
  std::vector<uint32_t> cum_;  // size n + 1, descending
};

class ArithEncoder {
 public:
  explicit ArithEncoder(BitWriter* out) : out_(out) {}

  // Codes `symbol` with `model` (0 <= symbol < model.size()). Adaptive coding calls
  // model.Update(symbol) afterwards; EncodeSymbol does not update by itself.
  void EncodeSymbol(int symbol, const FrequencyModel& model);
  // Codes `symbol` from a uniform alphabet of n symbols (an intra model that is never
  // updated). n <= kArithMaxSymbols.
  void EncodeUniform(uint32_t symbol, uint32_t n);
  // Ends the segment: one more pending bit, then 0 if low < 16384 else 1, then the pending
  // bits inverted; resets the registers and the zero-run counter. 2 bits when nothing is
  // pending.
  void Flush();

 private:
  void EncodeInterval(uint32_t cum_hi, uint32_t cum_lo, uint32_t total);
  void EmitBit(int bit);        // one coded bit through the zero-run stuffing layer
  void EmitWithPending(int bit);

  BitWriter* out_;
  uint32_t low_ = 0;
  uint32_t high_ = 65535;
  uint32_t pending_ = 0;
  int zero_run_ = 0;
};

// What a decoder met in the segments it decoded (diagnostics: the conformance suite reads
// these back to show that a stream exercises the stuffing paths, SPEC.md §3).
struct ArithDecoderEvents {
  uint64_t stuffing_bits = 0;      // stuffing 1s removed inside segments
  uint64_t lookahead_zero_runs = 0;  // 22-zero runs completed in the 14 look-ahead bits beyond a segment
};

class ArithDecoder {
 public:
  explicit ArithDecoder(BitReader* in) : in_(in) {}

  // Starts a segment: resets registers and the zero-run counter and reads 16 bits of
  // look-ahead. Up to 16 look-ahead bits past the end of the data read as 0; EndSegment
  // reports truncation if the segment really needed them.
  Status StartSegment();
  Result<int> DecodeSymbol(const FrequencyModel& model);
  Result<uint32_t> DecodeUniform(uint32_t n);
  // Ends the segment: moves the reader back over the 14 look-ahead bits that follow the
  // encoder's 2 flush bits, counting stuffing bits correctly (fact sheet §21.6: rewinding
  // 14 decoded bits, not 14 raw bits). Fails if the segment ran past the end of the data.
  Status EndSegment();
  // Totals over the segments ended so far.
  const ArithDecoderEvents& events() const { return events_; }

 private:
  // Narrows the interval to [cum_lo, cum_hi) of `total` and renormalizes.
  void Narrow(uint32_t cum_hi, uint32_t cum_lo, uint32_t total);
  uint32_t Target(uint32_t total) const;  // the cumulative count the code value points at
  int NextBit();  // one coded bit through the stuffing layer (0 past the end)

  BitReader* in_;
  uint32_t low_ = 0;
  uint32_t high_ = 65535;
  uint32_t code_ = 0;
  int zero_run_ = 0;
  uint64_t virtual_bits_ = 0;     // look-ahead bits read past the end of the data
  uint64_t starts_[16] = {};      // raw start position of the last 16 coded bits (ring)
  uint64_t coded_bits_ = 0;       // coded bits read in this segment
  static constexpr uint64_t kNoViolation = ~uint64_t{0};
  uint64_t first_violation_ = kNoViolation;  // coded-bit index of a missing stuffing bit
  // Zero-run checks of this segment: stuffing bits dropped, and the coded-bit index of the
  // last check and whether it dropped a bit (checks are >= 22 coded bits apart, so at most
  // the last one can lie in the 14 look-ahead bits).
  uint64_t segment_drops_ = 0;
  uint64_t last_check_ = kNoViolation;
  bool last_check_dropped_ = false;
  ArithDecoderEvents events_;
};

}  // namespace bonestream::codec
