// Internal: FBA syntax pieces shared by the encoder (fba_stream.cpp) and the push decoder
// (fba_stream_decoder.cpp); SPEC-FBA.md.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "bonestream/codec/bit_writer.hpp"

#include "bonestream/codec/bap_table.hpp"
#include "bonestream/codec/fba_stream.hpp"
#include "bonestream/codec/status.hpp"

namespace bonestream::codec::fba {

inline constexpr int kMaskFap = 1;      // fba_object_mask bit: the plane carries FAPs
inline constexpr int kMaskBapOnly = 2;  // fba_object_mask value for "BAP only"

// Encoder side: a plane's bits, one element per bit, built before the stream is assembled.
using Bits = std::vector<uint8_t>;

inline void Put(Bits* out, uint32_t value, int count) {
  for (int i = count - 1; i >= 0; --i) out->push_back(static_cast<uint8_t>((value >> i) & 1u));
}

inline void Append(Bits* out, const BitWriter& w) {
  const auto& bytes = w.bytes();
  for (uint64_t i = 0; i < w.bit_count(); ++i) out->push_back(static_cast<uint8_t>((bytes[i >> 3] >> (7 - (i & 7))) & 1u));
}

// Why the encoder made a frame intra (kNone: a P frame / not forced).
enum class Reason { kNone, kFirst, kMask, kRange, kPeriod, kRewind };

struct Plane {
  bool intra = false;
  int number = 0;
  int skip = 0;
  Reason reason = Reason::kNone;
  Bits data;             // everything after the plane header
  size_t seg_start = 0;  // where the last arithmetic-coded segment starts in `data`
};

// The smallest 5-bit field whose range covers `levels` (>= 0), or -1.
inline int RangeField(int64_t levels, int scaler) {
  for (int v = 0; v <= kFbaMaxRangeField; ++v) {
    if (static_cast<int64_t>(v) * kFbaRangeDelta / scaler >= levels) return v;
  }
  return -1;
}

// The FAP part of every frame (SPEC-FBA §9): frames[k] is coded intra where force[k] is not
// kNone, where its mask differs from the previous frame's, where a P difference does not fit,
// and at the intra period. planes[k] gets intra, reason and data (seg_start: the low-level
// segment); recon[k] is what a decoder outputs.
Status EncodeFapPlanes(const FbaEncodeOptions& o, const std::vector<FapFrame>& frames, const std::vector<Reason>& force,
                       std::vector<Plane>* planes, std::vector<FapFrame>* recon);

// A 5-bit min/max field in quantization levels.
inline int64_t RangeLevels(int field, int scaler) { return static_cast<int64_t>(field) * kFbaRangeDelta / scaler; }

inline std::string BapLabel(int b) { return "BAP " + std::to_string(b) + " (" + std::string(Bap(b).name) + ")"; }

}  // namespace bonestream::codec::fba
