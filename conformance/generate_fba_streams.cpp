// FBA cases of generate_streams (generate_fba_streams.hpp):
//  * streams made by the reference FBA encoder (conformance/reference_fba/, written from the
//    fact sheet and SPEC-FBA.md, no codec/ code): the codec's decoder must give exactly the
//    reference's reconstruction, and every field the reference logged (mask types, range
//    flags, time code, skip chunks) is read back from the bytes;
//  * a DCT-mode stream (SPEC-FBA §7) made by the codec's encoder;
//  * negative FBA streams for conditions no other negative stream has, written bit by bit with
//    the reference's bit string and arithmetic coder.
#include "generate_fba_streams.hpp"

#include <cmath>

#include "bonestream/codec/bap_table.hpp"
#include "bonestream/codec/fba_stream.hpp"
#include "fba_reference_check.hpp"
#include "ref_arith_encoder.hpp"
#include "ref_fba_encoder.hpp"

namespace bonestream::conformance {
namespace {

using ref::RefFrame;
using ref::RefOptions;
using ref::RefOutput;

void SetBap(RefFrame& f, int bap, double v) {
  f.bap_mask[static_cast<size_t>(bap - 1)] = 1;
  f.bap[static_cast<size_t>(bap - 1)] = static_cast<int32_t>(std::lround(v));
}
void SetFap(RefFrame& f, int fap, double v) {
  f.fap_mask[static_cast<size_t>(fap - 1)] = 1;
  f.fap[static_cast<size_t>(fap - 1)] = static_cast<int32_t>(std::lround(v));
}

// Whether the reference logged the field `what` with the value `value` in some plane.
bool Logged(const RefOutput& out, const std::string& what, uint32_t value) {
  for (const auto& p : out.planes) {
    for (const auto& f : p.fields) {
      if (f.what == what && f.value == value) return true;
    }
  }
  return false;
}

// Encodes with the reference, decodes with the codec, compares (exactly) and reads the
// logged fields back; `must_log` lists fields (name, value) the stream must contain.
Result<Made> RefCase(const std::vector<RefFrame>& frames, const RefOptions& o, std::vector<std::string> required,
                     const std::vector<std::pair<std::string, uint32_t>>& must_log = {}) {
  const RefOutput out = ref::RefEncode(frames, o);
  if (!out.error.empty()) return MakeError(ErrorCode::kInvalidArgument, "reference encoder: " + out.error);
  auto d = codec::FbaDecoder().Decode(out.bytes);
  if (!d.ok()) return MakeError(d.error().code, "the codec cannot decode the reference stream: " + d.error().message);
  const std::string diff = CompareWithReference(out, o, *d);
  if (!diff.empty()) return MakeError(ErrorCode::kCorrupt, "codec decode vs reference: " + diff);
  for (const auto& [what, value] : must_log) {
    if (!Logged(out, what, value)) return MakeError(ErrorCode::kCorrupt, "the stream has no field " + what + " = " + std::to_string(value));
  }
  return Made{out.bytes, std::move(required)};
}

// BAP mask types 0/1/3 (groups 1, 2, 19 with the root translations), a placeholder frame 0
// (first frame 3), a mask change, a +-pi jump (forced intra, no escape), a gap of 20 frames
// (skip_frames in two chunks: 15, 5).
Result<Made> RefBapTypesSkip() {
  std::vector<RefFrame> frames;
  for (int n = 3; n <= 44; ++n) {
    if (n > 14 && n < 35) continue;
    RefFrame f;
    f.number = n;
    SetBap(f, 1, n < 38 ? 290000 : -290000);
    SetBap(f, 2, 120000 * std::sin(0.3 * n));
    SetBap(f, 3, -80000 * std::cos(0.2 * n));
    SetBap(f, 4, 150000 * std::sin(0.25 * n + 1));
    SetBap(f, 10, 90000 * std::cos(0.35 * n));
    for (int b = 181; b <= 183; ++b) SetBap(f, b, 3000 * std::sin(0.1 * n + b));
    for (int b = 184; b <= 186; ++b) SetBap(f, b, 200000 * std::sin(0.15 * n + b));
    if (n >= 9) {
      SetBap(f, 9, 60000 * std::sin(0.4 * n));
      SetBap(f, 13, -70000 * std::sin(0.3 * n));
    }
    frames.push_back(f);
  }
  RefOptions o;
  return RefCase(frames, o, {"fba", "q=1", "mask_type=0", "mask_type=1", "mask_type=3", "skip_frames", "skip_chunks"},
                 {{"bap_mask_type g19", 3}, {"bap_mask_type g2", 1}, {"skip_chunk", 15}, {"skip_chunk", 5}});
}

// Mask type 1 on full groups, range flags 0000 in later intra planes (the ranges held), time
// code, a fractional frame rate, intra_period 6, bap_quant 7.
Result<Made> RefBapExplicitKeepRanges() {
  std::vector<RefFrame> frames;
  for (int n = 0; n < 30; ++n) {
    RefFrame f;
    f.number = n;
    for (int b : {1, 2, 3}) SetBap(f, b, 100000 * std::sin(0.2 * n + b));
    for (int b : {32, 34, 36, 38, 42}) {
      if (b != 42 || n < 12) SetBap(f, b, 140000 * std::cos(0.15 * n + b));
    }
    for (int b : {48, 50, 61}) SetBap(f, b, 50000 * std::sin(0.3 * n - b));
    frames.push_back(f);
  }
  RefOptions o;
  o.bap_quant = 7;
  o.intra_period = 6;
  o.explicit_mask_types = true;
  o.keep_ranges = true;
  o.time_code = true;
  o.frame_rate = 24;
  o.frame_rate_sixteenths = 8;
  return RefCase(frames, o, {"fba", "q=7", "mask_type=1", "intra=5"},
                 {{"bap_mask_type g1", 1}, {"bap_range_flags", 0}, {"bap_range_flags", 15}, {"is_time_code", 1}});
}

// bap_quant 0 (lossless) with extension BAPs (groups 20 and 24, BQP 1).
Result<Made> RefBapQ0Extension() {
  std::vector<RefFrame> frames;
  for (int n = 0; n < 12; ++n) {
    RefFrame f;
    f.number = n;
    for (int b = 1; b <= 3; ++b) SetBap(f, b, 1500 * std::sin(0.5 * n + b));
    for (int b : {187, 190, 200}) SetBap(f, b, 1700 * std::cos(0.4 * n + b));
    for (int b = 275; b <= 296; ++b) SetBap(f, b, (n * 37 + b * 11) % 3001 - 1500);
    frames.push_back(f);
  }
  RefOptions o;
  o.bap_quant = 0;
  return RefCase(frames, o, {"fba", "q=0", "extension_baps", "mask_type=1", "mask_type=3"}, {{"bap_mask_type g24", 3}, {"bap_mask_type g20", 1}});
}

// bap_quant 31 and no frame-rate field (is_frame_rate 0: the decoder reports 30 fps).
Result<Made> RefBapQ31NoRate() {
  std::vector<RefFrame> frames;
  for (int n = 0; n < 10; ++n) {
    RefFrame f;
    f.number = n;
    for (int b : {24, 26, 28, 30, 40, 44, 46}) SetBap(f, b, 250000 * std::sin(0.5 * n + b));
    frames.push_back(f);
  }
  RefOptions o;
  o.bap_quant = 31;
  o.frame_rate = 0;
  return RefCase(frames, o, {"fba", "q=31", "mask_type=3"}, {{"is_frame_rate", 0}});
}

// FAP+BAP (fba_object_mask 3): low-level FAPs with mask types 2 and 3, a FAP mask change, a
// gap; fap_quant 2, bap_quant 3.
Result<Made> RefFaceBody() {
  std::vector<RefFrame> frames;
  for (int n = 0; n < 16; ++n) {
    if (n == 10 || n == 11) continue;
    RefFrame f;
    f.number = n;
    for (int k : {3, 4, 8}) SetFap(f, k, 400 * std::sin(0.3 * n + k));
    for (int k = 31; k <= 38; ++k) SetFap(f, k, 600 * std::cos(0.2 * n + k));
    if (n >= 8) {
      for (int k = 61; k <= 64; ++k) SetFap(f, k, 300 * std::sin(0.5 * n - k));
    }
    for (int b = 1; b <= 3; ++b) SetBap(f, b, 90000 * std::sin(0.25 * n + b));
    for (int b : {5, 11}) SetBap(f, b, 70000 * std::cos(0.3 * n + b));
    frames.push_back(f);
  }
  RefOptions o;
  o.object_mask = 3;
  o.fap_quant = 2;
  o.bap_quant = 3;
  o.fap_mask_type_2 = true;
  return RefCase(frames, o, {"fba", "object_mask=3", "fap_quant=2", "q=3", "fap_mask_type=1", "fap_mask_type=3", "skip_frames"},
                 {{"fap_mask_type g2", 2}, {"fap_mask_type g4", 3}, {"fba_object_mask", 3}});
}

// FAPs only (fba_object_mask 1), fap_quant 0 (lossless), range flags 0000 in later intra
// planes, time code, intra_period 4.
Result<Made> RefFaceOnlyQ0() {
  std::vector<RefFrame> frames;
  for (int n = 0; n < 24; ++n) {
    RefFrame f;
    f.number = n;
    for (int k : {19, 20, 25}) SetFap(f, k, 1200 * std::sin(0.3 * n + k));
    for (int k = 48; k <= 50; ++k) SetFap(f, k, 900 * std::cos(0.2 * n - k));
    frames.push_back(f);
  }
  RefOptions o;
  o.object_mask = 1;
  o.fap_quant = 0;
  o.keep_ranges = true;
  o.time_code = true;
  o.frame_rate = 10;
  o.intra_period = 4;
  return RefCase(frames, o, {"fba", "object_mask=1", "fap_quant=0", "fap_mask_type=1", "fap_mask_type=3"},
                 {{"fap_range_flags", 0}, {"is_time_code", 1}, {"fap_mask_type g3", 1}});
}

// FAPs only with FAP 1 (viseme) and FAP 2 (expression): their own segments and flag bits,
// blend and intensities quantized by fap_quant 3 (21 levels), a gap; low-level FAPs too.
Result<Made> RefVisemeExpression() {
  std::vector<RefFrame> frames;
  for (int n = 0; n < 15; ++n) {
    if (n == 7) continue;
    RefFrame f;
    f.number = n;
    f.fap_mask[0] = f.fap_mask[1] = 1;
    f.viseme = {(n * 2) % 15, (n + 5) % 15, (n * 11) % 64, n % 2};
    f.expression = {n % 7, (n * 7) % 64, (n + 2) % 7, 63 - (n * 5) % 64, n == 0 ? 1 : 0, (n / 4) % 2};
    for (int k : {19, 20}) SetFap(f, k, 500 * std::sin(0.3 * n + k));
    frames.push_back(f);
  }
  RefOptions o;
  o.object_mask = 1;
  o.fap_quant = 3;
  return RefCase(frames, o, {"fba", "object_mask=1", "fap_quant=3", "viseme", "expression", "skip_frames"}, {{"fap_mask_type g1", 3}});
}

// FAP+BAP with a per-plane fba_object_mask: planes with FAPs only (1), BAPs only (2) and both
// (3); a part left out keeps its state and its next P part continues from it (SPEC-FBA §9.5).
Result<Made> RefMixedObjectMasks() {
  std::vector<RefFrame> frames;
  for (int n = 0; n < 18; ++n) {
    RefFrame f;
    f.number = n;
    const int kind = n < 4 ? 3 : n % 3 == 0 ? 1 : n % 3 == 1 ? 2 : 3;
    if (kind & 1) {
      for (int k : {3, 5, 6}) SetFap(f, k, 350 * std::sin(0.3 * n + k));
    }
    if (kind & 2) {
      for (int b = 181; b <= 186; ++b) SetBap(f, b, (b <= 183 ? 2500 : 150000) * std::sin(0.2 * n + b));
    }
    frames.push_back(f);
  }
  RefOptions o;
  o.object_mask = 3;
  o.per_plane_mask = true;
  return RefCase(frames, o, {"fba", "object_mask=3", "fap_quant=1", "q=1", "mask_type=3"},
                 {{"fba_object_mask", 1}, {"fba_object_mask", 2}, {"fba_object_mask", 3}});
}

// The shortest run of constant frames (one BAP, bap_quant 31: a 29-symbol P model that soon
// codes the repeated difference 0 in under a bit) for which the reference puts a plane start
// code at a boundary: a last plane of at most 7 bits starting on a byte boundary would let the
// end code be seen one plane early (SPEC-FBA §5.3).
Result<Made> RefPlaneStartCode() {
  for (int count = 2; count < 400; ++count) {
    std::vector<RefFrame> frames;
    for (int n = 0; n < count; ++n) {
      RefFrame f;
      f.number = n;
      SetBap(f, 1, 100000);
      frames.push_back(f);
    }
    RefOptions o;
    o.bap_quant = 31;
    const RefOutput out = ref::RefEncode(frames, o);
    int start_codes = 0;
    for (const auto& p : out.planes) start_codes += p.start_code ? 1 : 0;
    if (out.error.empty() && start_codes > 0) {
      return RefCase(frames, o, {"fba", "q=31", "plane_start_codes=" + std::to_string(start_codes)});
    }
  }
  return MakeError(ErrorCode::kCorrupt, "no sequence needs a plane start code");
}

// DCT mode (coding_type 1, SPEC-FBA §7) from the codec's encoder: full and partial segments,
// a mask change (a new intra segment), a gap.
Result<Made> CodecDct() {
  codec::BapSequence seq;
  seq.fps = 25;
  for (int n = 0; n < 40; ++n) {
    if (n == 20 || n == 21) continue;
    codec::BapFrame f;
    f.number = n;
    for (int b : codec::BapGroup(1)) f.set(b, static_cast<int32_t>(120000 * std::sin(0.2 * n + b)));
    if (n >= 25) f.set(42, static_cast<int32_t>(80000 * std::cos(0.3 * n)));
    seq.frames.push_back(f);
  }
  codec::FbaEncodeOptions o;
  o.dct = true;
  o.quant = 4;
  BS_ASSIGN_OR_RETURN(codec::FbaEncoded e, codec::FbaEncoder(o).Encode(seq));
  BS_ASSIGN_OR_RETURN(codec::FbaDecoded d, codec::FbaDecoder().Decode(e.bytes));
  if (d.frames != e.recon) return MakeError(ErrorCode::kCorrupt, "FBA DCT decode differs from the encoder's reconstruction");
  return Made{e.bytes, {"fba", "coding_type=1", "dct_segments=" + std::to_string(e.stats.dct_segments), "intra=2", "skip_frames"}};
}

// ---------------------------------------------------------------------------------------
// Negative streams.

using ref::RefBits;

// fba_object start code and an intra BAP-only plane header with the fields given.
RefBits IntraHeader(uint32_t object_mask, bool time_code, bool marker) {
  RefBits w;
  w.Field(codec::kFbaObjectStartCode, 32);
  w.Bit(true);
  w.Field(object_mask, 2);
  w.Bit(false);  // is_frame_rate
  w.Bit(time_code);
  if (time_code) {
    w.Field(0, 5);
    w.Field(0, 6);
    w.Bit(marker);
    w.Field(0, 6);
  }
  w.Bit(false);  // skip_frames
  return w;
}

// bap_quant 1, group 1 all (type 3), the others none, gender, coding_type 0, flags 1111.
void BapIntraUpToRanges(RefBits& w) {
  w.Field(1, 5);
  for (int g = 1; g <= 24; ++g) {
    w.Bit(true);
    w.Field(g == 1 ? 3 : 0, 2);
  }
  w.Bit(false);
  w.Bit(false);
  w.Field(0xF, 4);
}

// One min/max array for group 1 fully coded: 83 marker bits and three 5-bit fields, the
// first marker `first_marker`.
void RangeArray(RefBits& w, bool first_marker) {
  for (size_t g = 0; g < 24; ++g) {
    const auto& members = codec::BapGroup(static_cast<int>(g) + 1);
    for (size_t j = 0; j < members.size(); ++j) {
      if (j % 4 == 0) w.Bit(g == 0 && j == 0 ? first_marker : true);
      if (g == 0) w.Field(31, 5);
    }
  }
}

std::vector<uint8_t> WithEnd(RefBits w) {
  w.StartCodeStuffing();
  w.Field(codec::kFbaEndCode, 32);
  return w.Bytes();
}

// Planes [first, last) of a codec stream, bit-exact (plane_info: bits from the end of the
// previous plane).
Result<std::vector<std::pair<uint64_t, uint64_t>>> PlaneSpans(const std::vector<uint8_t>& bytes) {
  BS_ASSIGN_OR_RETURN(codec::FbaDecoded d, codec::FbaDecoder().Decode(bytes));
  std::vector<std::pair<uint64_t, uint64_t>> spans;
  uint64_t at = 32;
  for (const auto& p : d.plane_info) {
    spans.push_back({at, at + p.bits});
    at += p.bits;
  }
  return spans;
}

void CopyBits(RefBits& w, const std::vector<uint8_t>& bytes, uint64_t from, uint64_t to) {
  for (uint64_t i = from; i < to; ++i) w.Bit(((bytes[i / 8] >> (7 - i % 8)) & 1u) != 0);
}

// A DCT stream of one 16-plane segment, re-assembled from its planes by `plan` (plane indices).
std::vector<uint8_t> DctSpliced(const std::vector<size_t>& plan) {
  codec::BapSequence seq;
  for (int n = 0; n < 16; ++n) {
    codec::BapFrame f;
    f.number = n;
    f.set(1, static_cast<int32_t>(50000 * std::sin(0.3 * n)));
    seq.frames.push_back(f);
  }
  codec::FbaEncodeOptions o;
  o.dct = true;
  auto e = codec::FbaEncoder(o).Encode(seq);
  if (!e.ok()) return {};
  auto spans = PlaneSpans(e->bytes);
  if (!spans.ok() || spans->size() != 16) return {};
  RefBits w;
  w.Field(codec::kFbaObjectStartCode, 32);
  for (size_t k : plan) CopyBits(w, e->bytes, (*spans)[k].first, (*spans)[k].second);
  return WithEnd(w);
}

}  // namespace

void AddFbaReferenceCases(std::vector<Case>& cases) {
  cases.push_back({"ref_fba_bap_types_skip.fba",
                   "second encoder: BAP mask types 0/1/3, placeholder frame 0, mask change, +-pi jump (forced intra), skip_frames 20 (chunks 15+5)",
                   RefBapTypesSkip});
  cases.push_back({"ref_fba_bap_explicit_keep_ranges.fba",
                   "second encoder: mask type 1 on full groups, is_*_new_* = 0000 (ranges held), time code, 24.5 fps, bap_quant 7, intra_period 6",
                   RefBapExplicitKeepRanges});
  cases.push_back({"ref_fba_bap_q0_extension.fba", "second encoder: bap_quant 0 (lossless), extension BAPs (groups 20, 24)", RefBapQ0Extension});
  cases.push_back({"ref_fba_bap_q31_no_rate.fba", "second encoder: bap_quant 31, is_frame_rate 0 (30 fps reported)", RefBapQ31NoRate});
  cases.push_back({"ref_fba_face_body.fba",
                   "second encoder: FAP+BAP (fba_object_mask 3), FAP mask types 2 and 3, FAP mask change, skip_frames; fap_quant 2, bap_quant 3",
                   RefFaceBody});
  cases.push_back({"ref_fba_face_q0.fba",
                   "second encoder: FAPs only, fap_quant 0 (lossless), FAP range flags 0000 (ranges held), time code, intra_period 4",
                   RefFaceOnlyQ0});
  cases.push_back({"ref_fba_face_visemes.fba",
                   "second encoder: FAP 1 (viseme) and FAP 2 (expression) segments and flag bits, fap_quant 3, skip_frames", RefVisemeExpression});
  cases.push_back({"ref_fba_mixed_object_masks.fba",
                   "second encoder: fba_object_mask 1, 2 and 3 in one stream (a part left out keeps its state)", RefMixedObjectMasks});
  cases.push_back({"ref_fba_plane_start_code.fba", "second encoder: a plane start code before the last plane (the end code would be seen one plane early)", RefPlaneStartCode});
  cases.push_back({"fba_dct.fba", "FBA DCT mode (coding_type 1): segments, a mask change (intra segment), skip_frames", CodecDct});
}

void AddFbaNegativeCases(std::vector<NegCase>& n) {
  n.push_back({"fba_object_mask_0.fba", "corrupt", "fba_object_mask 0 (neither FAPs nor BAPs)", "fba_object_mask 0", [] {
                 RefBits w = IntraHeader(0, false, true);
                 w.Field(0, 32);
                 return WithEnd(w);
               }});
  n.push_back({"fba_time_code_marker_zero.fba", "corrupt", "time code marker bit is 0, expected 1", "is_time_code 1, marker bit 0", [] {
                 RefBits w = IntraHeader(2, true, false);
                 w.Field(0, 32);
                 return WithEnd(w);
               }});
  n.push_back({"fba_range_marker_zero.fba", "corrupt", "marker bit in a min/max array is 0, expected 1", "first marker bit of the i_max array 0", [] {
                 RefBits w = IntraHeader(2, false, true);
                 BapIntraUpToRanges(w);
                 RangeArray(w, false);
                 w.Field(0, 32);
                 return WithEnd(w);
               }});
  n.push_back({"fba_zero_run_violation.fba", "corrupt", "zero-run stuffing error in an arithmetic-coded segment",
               "23 zeros inside the BAP intra segment (no stuffing 1 after 22)", [] {
                 RefBits w = IntraHeader(2, false, true);
                 BapIntraUpToRanges(w);
                 for (int a = 0; a < 4; ++a) RangeArray(w, true);
                 w.Field(0, 32);  // the segment: 32 zeros
                 w.Field(0xFFFFFFFF, 32);
                 return WithEnd(w);
               }});
  n.push_back({"fba_value_overflow.fba", "corrupt", "BAP 123 leaves the 32-bit range",
               "P planes adding the largest difference to BAP 123 (BQP 512) until it passes 2^31", [] {
                 // bap_quant 1: step 512, P range +-1860 levels; intra level 1860 then +1860 a plane
                 RefBits w;
                 w.Field(codec::kFbaObjectStartCode, 32);
                 w.Bit(true);
                 w.Field(2, 2);
                 w.Field(0, 3);  // no frame rate, no time code, no skip
                 w.Field(1, 5);
                 for (int g = 1; g <= 24; ++g) {
                   w.Bit(true);
                   w.Field(g == 17 ? 1 : 0, 2);
                   if (g == 17) {
                     for (int b : codec::BapGroup(17)) w.Bit(b == 123);
                   }
                 }
                 w.Field(0, 2);
                 w.Field(0xF, 4);
                 for (int a = 0; a < 4; ++a) {
                   for (int g = 1; g <= 24; ++g) {
                     const auto& members = codec::BapGroup(g);
                     for (size_t j = 0; j < members.size(); ++j) {
                       if (j % 4 == 0) w.Bit(true);
                       if (members[j] == 123) w.Field(31, 5);
                     }
                   }
                 }
                 const int n_symbols = 2 * 1860 + 1;
                 {
                   ref::RefArithEncoder coder(&w);
                   coder.Symbol(n_symbols - 1, ref::RefModel(n_symbols));
                   coder.Flush();
                 }
                 ref::RefModel p(n_symbols);
                 for (int k = 0; k < 2300; ++k) {  // 1860 * 512 per plane: 2^31 after ~2255 planes
                   w.Field(0b0100, 4);
                   ref::RefArithEncoder coder(&w);
                   coder.Symbol(n_symbols - 1, p);
                   p.Update(n_symbols - 1);
                   coder.Flush();
                 }
                 return WithEnd(w);
               }});
  n.push_back({"fba_dct_intra_inside_segment.fba", "corrupt", "an intra plane inside a DCT segment",
               "DCT segment of 16 planes with its intra plane repeated as the 3rd", [] { return DctSpliced({0, 1, 0, 2, 3}); }});
  n.push_back({"fba_dct_ends_inside_segment.fba", "corrupt", "the stream ends inside a DCT segment",
               "end code after 5 planes of a 16-plane DCT segment", [] { return DctSpliced({0, 1, 2, 3, 4}); }});
  n.push_back({"fba_no_end_code.fba", "truncated", "the data ends", "a valid stream without its end code", [] {
                 std::vector<RefFrame> frames(3);
                 for (int k = 0; k < 3; ++k) {
                   frames[static_cast<size_t>(k)].number = k;
                   SetBap(frames[static_cast<size_t>(k)], 1, 1000 * k);
                 }
                 auto out = ref::RefEncode(frames, RefOptions{});
                 if (out.bytes.size() < 8) return std::vector<uint8_t>{};
                 return std::vector<uint8_t>(out.bytes.begin(), out.bytes.end() - 4);
               }});
}

}  // namespace bonestream::conformance
