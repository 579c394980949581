// A second, deliberately simple MPEG-4 FBA encoder (BAP and low-level FAP parts, predictive
// coding), written from ../shared/reference/fba-bitstream-facts.md and conformance/SPEC-FBA.md
// only: no code of codec/ is used (its own tables, bit string, arithmetic coder, quantizer and
// mask writing). Its streams are decoded by the codec's FbaDecoder in the conformance suite;
// the decoded values must equal this encoder's reconstruction exactly (conformance/README.md).
//
// Simple on purpose, unlike codec/'s FbaEncoder: every range field is 31 (the widest
// alphabet, no look-ahead), the last plane always writes its skip field, a plane start code
// is written only where a boundary would emulate one (found by assembling and looking).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "ref_tables.hpp"

namespace bonestream::conformance::reference_fba {

struct RefFrame {
  int number = 0;                           // frame number, increasing (gaps: skip_frames)
  std::array<uint8_t, kBaps> bap_mask{};    // index BAP - 1
  std::array<int32_t, kBaps> bap{};
  std::array<uint8_t, kFaps> fap_mask{};    // index FAP - 1
  std::array<int32_t, kFaps> fap{};         // FAPs 3..68
  std::array<int32_t, 4> viseme{};          // FAP 1: select1, select2, blend, viseme_def
  std::array<int32_t, 6> expression{};      // FAP 2: select1, intensity1, select2, intensity2, init_face, expression_def
  bool operator==(const RefFrame&) const = default;
};

struct RefOptions {
  int object_mask = 2;          // 1 FAPs, 2 BAPs, 3 both (every plane carries the parts of the mask)
  bool per_plane_mask = false;  // with 3: a plane carries only the parts its frame sets
                                // (fba_object_mask 1 or 2; a part left out keeps its state)
  int bap_quant = 1;            // 0..31
  int fap_quant = 1;            // 0..31
  int frame_rate = 25;          // 1..255 in the frame_rate field; 0: is_frame_rate = 0
  int frame_rate_sixteenths = 0;
  bool time_code = false;       // is_time_code = 1 in intra planes (h/m/s from number / frame_rate)
  int intra_period = 0;         // > 0: an intra plane at least every N planes
  bool explicit_mask_types = false;  // BAP mask type 1 even for a full group
  bool fap_mask_type_2 = false;      // FAP mask type 2 instead of 1 (mask bits, same meaning)
  bool keep_ranges = false;     // later intra planes send is_*_new_* = 0 when every coded
                                // parameter already has ranges
};

// Where a syntax element was written (bit offset in the stream) and its value, so that a
// checker can read it back from the bytes.
struct RefField {
  size_t bit = 0;
  int bits = 0;
  uint32_t value = 0;
  std::string what;             // e.g. "bap_mask_type g5"
};

struct RefPlane {
  int number = 0;
  bool intra = false;
  bool start_code = false;      // a plane start code precedes it
  int object_mask = 0;          // fba_object_mask of this plane
  int skip = 0;
  size_t bit = 0;               // first bit of the plane header in the stream
  std::vector<RefField> fields; // mask types, range flags, time code flag, skip field
};

struct RefOutput {
  std::string error;            // empty: ok
  std::vector<uint8_t> bytes;
  std::vector<RefFrame> recon;  // one per plane: the masks coded, the reconstructed values
  std::vector<RefPlane> planes;
};

RefOutput RefEncode(const std::vector<RefFrame>& frames, const RefOptions& options);

// The quantizer of sheet §8.3 and its inverse; step 0 is lossless.
int32_t RefQuant(int64_t x, int64_t step);
int64_t RefDequant(int64_t level, int64_t step);

}  // namespace bonestream::conformance::reference_fba
