// The fast entropy coder of the BBA stream (entropy_coder 1, conformance/SPEC.md §10): rANS
// with a 32-bit state, byte-wise renormalization and a 15-bit probability scale, adaptive
// 16-symbol models whose totals are always 2^15 (no division on the decode path: a symbol
// is found by counting cumulative counts, the state is updated by one multiply), and
// uniform "raw" symbols of 1..15 bits coded through the same state.
//
// Two interleaved states share one byte stream: the symbols of value j of a segment (its
// token and raw bits) go through state j mod 2, so the decoder's two dependency chains
// state -> symbol -> state run side by side. The caller marks the value boundaries with
// NextValue() on both sides.
//
// rANS decodes in the reverse order of encoding: RansEncoder records the symbols of a
// segment in decoding order and codes them backwards in Finish.
//
// Chained states (entropy_coder 2, SPEC.md §10.2): a segment may start from the previous
// segment's final states instead of 8 explicit bytes, and end without returning to 2^23;
// the encoder then codes the segments of a chain last first, each from the next one's
// initial states (FinishChained), the decoder carries the states (Start / FinishCarry).
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

// The decoding loops keep the decoder's state in registers only when these are inlined.
#if defined(__GNUC__) || defined(__clang__)
#define BONESTREAM_RANS_INLINE [[gnu::always_inline]] inline
#else
#define BONESTREAM_RANS_INLINE inline
#endif

namespace bonestream::codec {

inline constexpr int kRansScaleBits = 15;
inline constexpr uint32_t kRansScale = 1u << kRansScaleBits;  // every model's total
inline constexpr uint32_t kRansLow = 1u << 23;                // state interval [2^23, 2^31)
inline constexpr int kRansSymbols = 16;                       // adaptive model alphabet
inline constexpr int kRansRate = 4;                           // adaptation shift
inline constexpr int kRansMaxRawBits = 15;
inline constexpr int kRansStates = 2;                         // interleaved states
inline constexpr size_t kRansHeadBytes = 4 * kRansStates;     // the initial states

// The adaptation targets of RansModel::Update: row s, lane i - 1 = t_i (i = 1..16).
struct RansTargets {
  alignas(16) uint16_t t[16][16];
};
inline constexpr RansTargets kTargets = [] {
  RansTargets r{};
  for (int s = 0; s < 16; ++s) {
    for (int i = 1; i <= 16; ++i) r.t[s][i - 1] = static_cast<uint16_t>(i <= s ? i : 32768 - 16 + i);
  }
  return r;
}();

// One adaptive model over the symbols 0..15: a cumulative array C[0..16], C[0] = 0,
// C[16] = 2^15, strictly increasing; symbol s occupies [C[s], C[s+1]).
// Aligned to a cache line: the decoder's two 16-byte loads and stores of C[1..16] (at bytes
// 2 and 18) then never straddle two lines (34-byte models in an array did for every other
// model).
struct alignas(64) RansModel {
  uint16_t cdf[kRansSymbols + 1];

  RansModel() { Reset(); }
  // Uniform: C[i] = 2048 i.
  void Reset() {
    static constexpr uint16_t kUniform[kRansSymbols + 1] = {0,     2048,  4096,  6144,  8192,  10240, 12288, 14336, 16384,
                                                            18432, 20480, 22528, 24576, 26624, 28672, 30720, 32768};
    std::memcpy(cdf, kUniform, sizeof cdf);
  }
  // The symbol whose interval holds `slot` (< 2^15): the number of i in 1..15 with
  // C[i] <= slot (C[16] = 2^15 never counts). Branch-free; SSE2 when the target has it.
  BONESTREAM_RANS_INLINE int Find(uint32_t slot) const {
#if defined(__SSE2__)
    const __m128i v = _mm_set1_epi16(static_cast<int16_t>(slot));
    const __m128i lo = _mm_loadu_si128(reinterpret_cast<const __m128i*>(cdf + 1));
    const __m128i hi = _mm_loadu_si128(reinterpret_cast<const __m128i*>(cdf + 9));
    const __m128i zero = _mm_setzero_si128();
    // C <= slot (unsigned)  <=>  saturating C - slot == 0
    const __m128i le_lo = _mm_cmpeq_epi16(_mm_subs_epu16(lo, v), zero);
    const __m128i le_hi = _mm_cmpeq_epi16(_mm_subs_epu16(hi, v), zero);
    // C is increasing: the lanes with C <= slot are a prefix, so s = the trailing ones
    const unsigned bits = static_cast<unsigned>(_mm_movemask_epi8(_mm_packs_epi16(le_lo, le_hi)));
    return std::countr_one(bits);
#else
    int s = 0;
    for (int i = 1; i < kRansSymbols; ++i) s += cdf[i] <= slot;
    return s;
#endif
  }
  // Find(slot), then Update(s), in one pass (the decoder's step): returns s and gives the
  // interval [*start, *start + *freq) of s before the update. With SSE2 the update's targets
  // come from Find's comparison itself (the lanes with C[i] <= slot are i = 1..s, which take
  // t_i = i), so the model's next state does not wait for s to reach an integer register and
  // come back: consecutive values of one model are not chained through that round trip.
  BONESTREAM_RANS_INLINE int FindAndUpdate(uint32_t slot, uint32_t* start, uint32_t* freq) {
#if defined(__SSE2__)
    const __m128i v = _mm_set1_epi16(static_cast<int16_t>(slot));
    __m128i* p_lo = reinterpret_cast<__m128i*>(cdf + 1);
    __m128i* p_hi = reinterpret_cast<__m128i*>(cdf + 9);
    const __m128i lo = _mm_loadu_si128(p_lo);
    const __m128i hi = _mm_loadu_si128(p_hi);
    const __m128i zero = _mm_setzero_si128();
    const __m128i le_lo = _mm_cmpeq_epi16(_mm_subs_epu16(lo, v), zero);
    const __m128i le_hi = _mm_cmpeq_epi16(_mm_subs_epu16(hi, v), zero);
    const unsigned bits = static_cast<unsigned>(_mm_movemask_epi8(_mm_packs_epi16(le_lo, le_hi)));
    const int s = std::countr_one(bits);
    *start = cdf[s];
    *freq = static_cast<uint32_t>(cdf[s + 1] - cdf[s]);
    // t_i = 2^15 - 16 + i, minus 2^15 - 16 in the lanes i <= s (= i)
    const __m128i far = _mm_set1_epi16(static_cast<int16_t>(kRansScale - kRansSymbols));
    const __m128i t_lo = _mm_sub_epi16(_mm_load_si128(reinterpret_cast<const __m128i*>(kTargets.t[0])), _mm_and_si128(le_lo, far));
    const __m128i t_hi = _mm_sub_epi16(_mm_load_si128(reinterpret_cast<const __m128i*>(kTargets.t[0]) + 1), _mm_and_si128(le_hi, far));
    _mm_storeu_si128(p_lo, _mm_add_epi16(lo, _mm_srai_epi16(_mm_sub_epi16(t_lo, lo), kRansRate)));
    _mm_storeu_si128(p_hi, _mm_add_epi16(hi, _mm_srai_epi16(_mm_sub_epi16(t_hi, hi), kRansRate)));
    return s;
#else
    const int s = Find(slot);
    *start = cdf[s];
    *freq = static_cast<uint32_t>(cdf[s + 1] - cdf[s]);
    Update(s);
    return s;
#endif
  }
  // After coding s: C[i] += (t_i - C[i]) >> 4 (arithmetic shift) for i = 1..15, with
  // t_i = i for i <= s and t_i = 2^15 - 16 + i for i > s. Keeps every interval >= 1.
  // (i = 16 has t = C[16] = 2^15: unchanged, so the vector form runs over 16 lanes.)
  BONESTREAM_RANS_INLINE void Update(int s) {
#if defined(__SSE2__)
    // t_1..t_16 of symbol s from a table (16 rows of 16 lanes): two loads instead of
    // building them from the lane indices
    const __m128i* t = reinterpret_cast<const __m128i*>(kTargets.t[s]);
    __m128i* p_lo = reinterpret_cast<__m128i*>(cdf + 1);
    __m128i* p_hi = reinterpret_cast<__m128i*>(cdf + 9);
    const __m128i c_lo = _mm_loadu_si128(p_lo);
    const __m128i c_hi = _mm_loadu_si128(p_hi);
    // t - c fits 16 bits (both in [1, 2^15], equal at i = 16)
    _mm_storeu_si128(p_lo, _mm_add_epi16(c_lo, _mm_srai_epi16(_mm_sub_epi16(_mm_load_si128(t), c_lo), kRansRate)));
    _mm_storeu_si128(p_hi, _mm_add_epi16(c_hi, _mm_srai_epi16(_mm_sub_epi16(_mm_load_si128(t + 1), c_hi), kRansRate)));
#else
    for (int i = 1; i < kRansSymbols; ++i) {
      const int c = cdf[i];
      const int t = i <= s ? i : static_cast<int>(kRansScale) - kRansSymbols + i;
      cdf[i] = static_cast<uint16_t>(c + ((t - c) >> kRansRate));
    }
#endif
  }
};

class RansEncoder {
 public:
  // Appends an adaptive symbol (the model is updated).
  void Put(int s, RansModel& model) {
    ops_.push_back({model.cdf[s], static_cast<uint16_t>(model.cdf[s + 1] - model.cdf[s]), lane_});
    model.Update(s);
  }
  // Appends `bits` (1..15) raw bits of `value`.
  void PutRaw(uint32_t value, int bits) {
    const int shift = kRansScaleBits - bits;
    ops_.push_back({static_cast<uint16_t>(value << shift), static_cast<uint16_t>(1u << shift), lane_});
  }
  // The next symbols belong to the next value: they go through the other state.
  void NextValue() { lane_ ^= 1; }
  // Appends n = 0..64 raw bits of `value`, most significant first, in chunks of 15 bits of
  // which the first takes ((n - 1) mod 15) + 1.
  void PutWide(uint64_t value, int n);
  // Codes the recorded symbols and appends the segment's bytes to *out; clears the encoder
  // (the next segment starts again with state 0).
  void Finish(std::vector<uint8_t>* out);
  // A segment of a chain (SPEC.md §10.2, entropy_coder 2): codes the recorded symbols from
  // the states[0..1] the decoder has after the segment's last symbol (2^23 for the last
  // segment of a chain, else the next segment's initial states) and leaves in states[] this
  // segment's initial decoder states; writes them as the 8 leading bytes if `explicit_start`
  // (the first segment of a chain), else not. Appends the segment to *out; clears the encoder.
  void FinishChained(uint32_t states[kRansStates], bool explicit_start, std::vector<uint8_t>* out);
  size_t symbols() const { return ops_.size(); }

 private:
  struct Op {
    uint16_t start;
    uint16_t freq;
    uint8_t lane;  // the state (0 or 1)
  };
  std::vector<Op> ops_;
  uint8_t lane_ = 0;
};

// Decodes one segment that fills [data, data + size). Bytes past the end read as 0 and are
// counted; Finish says whether the segment was exactly the data.
class RansDecoder {
 public:
  enum class End { kOk, kTruncated, kTrailing, kBadState };

  // false if the data is shorter than 8 bytes or an initial state is outside [2^23, 2^31).
  bool Start(const uint8_t* data, size_t size) { return Start(data, size, size); }
  // A chained segment (SPEC.md §10.2, entropy_coder 2): no explicit initial states, X[0] and
  // X[1] are `states` (the previous segment's final states: in [2^23, 2^31)).
  void StartChained(const uint8_t* data, size_t size, size_t readable, const uint32_t states[kRansStates]) {
    p_ = data;
    end_ = data + size;
    limit_ = data + readable;
    over_ = 0;
    x_ = states[0];
    y_ = states[1];
  }
  // The same segment in a buffer of `readable` >= size bytes whose bytes past `size` are 0
  // (a padded copy): the fast calls may then run up to the segment's end and past it (reading
  // those zeros, counted as bytes past the end like the checked calls count theirs).
  bool Start(const uint8_t* data, size_t size, size_t readable) {
    p_ = data;
    end_ = data + size;
    limit_ = data + readable;
    over_ = 0;
    if (size < kRansHeadBytes) return false;
    x_ = (uint32_t{data[0]} << 24) | (uint32_t{data[1]} << 16) | (uint32_t{data[2]} << 8) | data[3];
    y_ = (uint32_t{data[4]} << 24) | (uint32_t{data[5]} << 16) | (uint32_t{data[6]} << 8) | data[7];
    p_ += kRansHeadBytes;
    return x_ >= kRansLow && x_ < (1u << 31) && y_ >= kRansLow && y_ < (1u << 31);
  }
  // The next symbols belong to the next value: the other state becomes the current one.
  BONESTREAM_RANS_INLINE void NextValue() {
    const uint32_t t = x_;
    x_ = y_;
    y_ = t;
  }
  BONESTREAM_RANS_INLINE int Get(RansModel& model) {
    const uint32_t slot = x_ & (kRansScale - 1);
    uint32_t start, freq;
    const int s = model.FindAndUpdate(slot, &start, &freq);
    x_ = freq * (x_ >> kRansScaleBits) + slot - start;
    Renormalize();
    return s;
  }
  // `bits` 1..15 raw bits; 0 is accepted and gives 0 without touching the state (a symbol
  // of frequency 2^15), which lets a caller skip a branch.
  BONESTREAM_RANS_INLINE uint32_t GetRaw(int bits) {
    const uint32_t slot = x_ & (kRansScale - 1);
    const int shift = kRansScaleBits - bits;
    const uint32_t v = slot >> shift;
    x_ = ((x_ >> kRansScaleBits) << shift) + (slot & ((1u << shift) - 1));
    Renormalize();
    return v;
  }
  uint64_t GetWide(int n) {
    uint64_t v = 0;
    while (n > 0) {
      const int chunk = (n - 1) % kRansMaxRawBits + 1;
      n -= chunk;
      v = (v << chunk) | GetRaw(chunk);
    }
    return v;
  }

  // The same three, for when at least kRansFastMargin bytes of the segment are left
  // (fast_ok()): no end-of-data check per byte and a branch-free renormalization (the
  // decoded symbols and state are those of Get / GetRaw / GetWide).
  bool fast_ok() const { return limit_ - p_ >= kFastMargin; }
  BONESTREAM_RANS_INLINE int GetFast(RansModel& model) {
    const uint32_t slot = x_ & (kRansScale - 1);
    uint32_t start, freq;
    const int s = model.FindAndUpdate(slot, &start, &freq);
    x_ = freq * (x_ >> kRansScaleBits) + slot - start;
    RenormalizeFast();
    return s;
  }
  BONESTREAM_RANS_INLINE uint32_t GetRawFast(int bits) {
    const uint32_t slot = x_ & (kRansScale - 1);
    const int shift = kRansScaleBits - bits;
    const uint32_t v = slot >> shift;
    x_ = ((x_ >> kRansScaleBits) << shift) + (slot & ((1u << shift) - 1));
    RenormalizeFast();
    return v;
  }
  // A token of `model` and, unless it is `escape` (> 14), its `token` raw bits: the same
  // state, bytes and results as GetFast(model) then GetRawFast(token), with both
  // renormalizations taken from one 8-byte read. The raw step only removes `token` bits from
  // the state, so the second renormalization's byte count is known from the first's leading
  // zeros: clz(after raw) = clz(after the token's renormalization) + token; neither that count
  // nor the read position waits for the bytes read. *raw is set when the token is not
  // `escape`; on `escape` only the token's renormalization is done (as GetFast).
  BONESTREAM_RANS_INLINE int GetTokenAndRawFast(RansModel& model, int escape, uint32_t* raw) {
    const uint32_t slot = x_ & (kRansScale - 1);
    uint32_t start, freq;
    const int s = model.FindAndUpdate(slot, &start, &freq);
    const uint32_t xs = freq * (x_ >> kRansScaleBits) + slot - start;  // in [2^8, 2^31)
    if (s == escape) [[unlikely]] {
      x_ = xs;
      RenormalizeFast();
      return s;
    }
    const int z = Clz(xs);
    const int n1 = (z - 1) >> 3;               // bytes of the token's renormalization
    const int n2 = (z - 8 * n1 + s - 1) >> 3;  // and of the raw bits'
    const uint64_t w = Load64Be(p_);
    // (state : next 4 bytes) >> (32 - 8n): the state shifted up by n bytes, those bytes below
    const uint32_t x1 = static_cast<uint32_t>(((uint64_t{xs} << 32) | (w >> 32)) >> (32 - 8 * n1));
    const int shift = kRansScaleBits - s;
    *raw = (x1 & (kRansScale - 1)) >> shift;
    const uint32_t x2 = ((x1 >> kRansScaleBits) << shift) + (x1 & ((1u << shift) - 1));
    x_ = static_cast<uint32_t>(((uint64_t{x2} << 32) | ((w << (8 * n1)) >> 32)) >> (32 - 8 * n2));
    p_ += n1 + n2;
    return s;
  }
  // After the last symbol: both states must be back at 2^23 and every byte read, none past
  // the end.
  End Finish() const { return EndOfSegment(true); }
  // After the last symbol of a segment whose final states carry into the next one (chained,
  // SPEC.md §10.2): every byte read, none past the end; states[] = X[0], X[1] after `values`
  // values (each NextValue swapped the two).
  End FinishCarry(size_t values, uint32_t states[kRansStates]) const {
    states[0] = values % 2 == 0 ? x_ : y_;
    states[1] = values % 2 == 0 ? y_ : x_;
    return EndOfSegment(false);
  }
  // Bytes read so far from the start of the segment (for messages).
  size_t consumed(const uint8_t* data) const { return static_cast<size_t>(p_ - data) + over_; }

 private:
  // The end of a segment: read past its end (truncated) first, then (when `final_states`)
  // the states back at 2^23, then bytes left unread (SPEC.md §10.2).
  End EndOfSegment(bool final_states) const {
    if (over_ > 0 || p_ > end_) return End::kTruncated;
    if (final_states && (x_ != kRansLow || y_ != kRansLow)) return End::kBadState;
    if (p_ != end_) return End::kTrailing;
    return End::kOk;
  }
  BONESTREAM_RANS_INLINE uint32_t NextByte() {
    if (p_ < end_) return *p_++;  // (p_ may be past end_ after fast calls on padding)
    ++over_;
    return 0;
  }
  // One value (token, raw bits or an escape's 5 + up to 3 x 15 + 1 bits: 6 symbols) reads
  // at most 2 bytes a symbol.
  static constexpr ptrdiff_t kFastMargin = 16;
  BONESTREAM_RANS_INLINE static int Clz(uint32_t x) {
#if defined(__GNUC__) || defined(__clang__)
    return __builtin_clz(x);  // x != 0; a bsr without the zero test
#else
    return std::countl_zero(x);
#endif
  }
  BONESTREAM_RANS_INLINE static uint64_t Load64Be(const uint8_t* p) {
    uint64_t w;
    std::memcpy(&w, p, sizeof w);
    if constexpr (std::endian::native == std::endian::little) {
#if defined(__GNUC__) || defined(__clang__)
      w = __builtin_bswap64(w);
#else
      uint64_t r = 0;
      for (int i = 0; i < 8; ++i) r = (r << 8) | p[i];
      w = r;
#endif
    }
    return w;
  }
  BONESTREAM_RANS_INLINE void RenormalizeFast() {
    // x in [2^8, 2^31): n = 0, 1 or 2 bytes bring it back to [2^23, 2^31); with z leading
    // zeros (1..23), n = (z - 1) / 8. The next 4 bytes as a big-endian word w: the state
    // becomes x * 256^n + (the first n bytes of w).
    const int n = (Clz(x_) - 1) >> 3;
    const uint64_t w = (uint64_t{p_[0]} << 24) | (uint64_t{p_[1]} << 16) | (uint64_t{p_[2]} << 8) | p_[3];
    x_ = (x_ << (8 * n)) | static_cast<uint32_t>(w >> (32 - 8 * n));
    p_ += n;
  }
  BONESTREAM_RANS_INLINE void Renormalize() {
    // x >= 2^8 after any step, so at most two bytes
    if (x_ < kRansLow) {
      x_ = (x_ << 8) | NextByte();
      if (x_ < kRansLow) x_ = (x_ << 8) | NextByte();
    }
  }

  const uint8_t* p_ = nullptr;
  const uint8_t* end_ = nullptr;
  const uint8_t* limit_ = nullptr;  // end of the readable bytes (>= end_)
  size_t over_ = 0;
  uint32_t x_ = 0;  // the current value's state
  uint32_t y_ = 0;  // the other one
};

}  // namespace bonestream::codec
