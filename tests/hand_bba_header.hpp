// The BBA stream header of SPEC.md §4 / §4.1 written field by field from the text, independently
// of the codec's writer (tests compare SerializeBbaHeader with it, and feed it wrong extensions):
// predictive mode, no muscles, then `extensions` after the muscle set.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "bonestream/codec/bba_stream.hpp"
#include "bonestream/codec/bit_writer.hpp"

namespace hand_header {

// One header extension: {type, ue(v) payload values, zero bits after them}; extension_bits is
// the payload's length unless `declared` >= 0 (a wrong length).
struct HandExtension {
  uint32_t type;
  std::vector<uint32_t> ue_values;
  int extra_bits = 0;
  int declared = -1;
};

inline std::vector<uint8_t> HandHeader(const bonestream::codec::BbaHeader& h, uint32_t version, const std::vector<HandExtension>& extensions) {
  bonestream::codec::BitWriter w;
  auto f64 = [&w](double v) {
    uint64_t u;
    std::memcpy(&u, &v, 8);
    w.WriteBits(static_cast<uint32_t>(u >> 32), 32);
    w.WriteBits(static_cast<uint32_t>(u), 32);
  };
  w.WriteBits(version, 8);
  f64(h.frame_rate);
  w.WriteBits(0, 2);  // predictive
  w.WriteBits(static_cast<uint32_t>(h.quant), 5);
  w.WriteBits(static_cast<uint32_t>(h.prediction_order), 2);
  w.WriteUe(h.intra_period);
  for (double s : h.step) f64(s);
  for (const auto& r : h.ranges) {
    w.WriteSe(static_cast<int32_t>(r.intra.min));
    w.WriteUe(static_cast<uint32_t>(r.intra.max - r.intra.min));
    w.WriteSe(static_cast<int32_t>(r.predicted.min));
    w.WriteUe(static_cast<uint32_t>(r.predicted.max - r.predicted.min));
  }
  w.WriteBits(static_cast<uint32_t>(h.bones.size()), 11);
  for (const auto& b : h.bones) {
    w.WriteBits(b.id, 10);
    w.WriteBits(b.rotation_order, 5);
  }
  w.WriteBits(0, 11);  // no muscles
  if (version == 2) {
    w.WriteUe(static_cast<uint32_t>(extensions.size()));
    for (const HandExtension& e : extensions) {
      // ue(v) of v is 2 floor(log2(v + 1)) + 1 bits
      uint32_t bits = static_cast<uint32_t>(e.extra_bits);
      for (uint32_t v : e.ue_values) bits += 2 * static_cast<uint32_t>(std::floor(std::log2(v + 1.0))) + 1;
      w.WriteUe(e.type);
      w.WriteUe(e.declared >= 0 ? static_cast<uint32_t>(e.declared) : bits);
      for (uint32_t v : e.ue_values) w.WriteUe(v);
      for (int i = 0; i < e.extra_bits; ++i) w.WriteBits(0, 1);
    }
  }
  w.AlignZero();
  return w.TakeBytes();
}

}  // namespace hand_header
