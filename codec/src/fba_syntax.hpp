// Internal: FBA syntax pieces shared by the encoder (fba_stream.cpp) and the push decoder
// (fba_stream_decoder.cpp); SPEC-FBA.md.
#pragma once

#include <cstdint>
#include <string>

#include "bonestream/codec/bap_table.hpp"
#include "bonestream/codec/fba_stream.hpp"

namespace bonestream::codec::fba {

inline constexpr int kMaskBapOnly = 2;  // fba_object_mask value for "BAP only"

// A 5-bit min/max field in quantization levels.
inline int64_t RangeLevels(int field, int scaler) { return static_cast<int64_t>(field) * kFbaRangeDelta / scaler; }

inline std::string BapLabel(int b) { return "BAP " + std::to_string(b) + " (" + std::string(Bap(b).name) + ")"; }

}  // namespace bonestream::codec::fba
