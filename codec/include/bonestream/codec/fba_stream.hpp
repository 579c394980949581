// The MPEG-4 FBA object bitstream (fba_object with BAP, FAP or FAP+BAP planes), laid out as
// the fact sheet ../shared/reference/fba-bitstream-facts.md describes the Visage|SDK codec:
// fba_object start code, bit-contiguous planes (header + BAP data: masks, min/max arrays,
// one arithmetic-coded segment; FAP data: masks, min/max arrays, the viseme, expression and
// low-level FAP segments, SPEC-FBA §9), stuffing and the end code. The syntax, the decoding
// process and every decision taken where the sheet is silent are in conformance/SPEC-FBA.md.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "bonestream/codec/bap_frame.hpp"
#include "bonestream/codec/bap_table.hpp"
#include "bonestream/codec/dct_segment_coder.hpp"
#include "bonestream/codec/status.hpp"

namespace bonestream::codec {

inline constexpr uint32_t kFbaObjectStartCode = 0x000001BA;
inline constexpr uint32_t kFbaObjectStartCodeOld = 0x00000101;
inline constexpr uint32_t kFbaPlaneStartCode = 0x000001BB;
inline constexpr uint32_t kFbaPlaneStartCodeOld = 0x00000103;
inline constexpr uint32_t kFbaEndCode = 0x000001B1;
inline constexpr int kFbaRangeDelta = 60;  // min/max fields are in units of 60
inline constexpr int kFbaMaxRangeField = 31;

// DCT mode (coding_type 1, SPEC-FBA.md §7): the samples of BAP b are its integer values; the
// DCT steps (1/16 of a unit) are those of SPEC-DCT §3.1 scaled by BQP[b]:
//   quant >= 1: dc = 16 * BQP[b] * bap_pred_scale[quant], ac = (dc + 1) / 3;  quant 0: dc = ac = 1.
DctSteps FbaDctSteps(int bap, int quant, BqpTable table);

struct FbaEncodeOptions {
  int quant = 1;                      // bap_quant 0..31 (0: lossless, values must be within ±1860)
  BqpTable bqp = BqpTable::kActive;
  int intra_period = 0;               // > 0: an intra frame at least every N coded frames
  double frame_rate = 0;              // 0: the sequence's fps; sent as 8-bit rate + 4-bit sixteenths
  // false: every frame is coded with its own mask (a mask change starts an intra frame).
  // true (Visage's "optimize"): one mask, the union over the clip; a BAP a frame does not
  // set is coded with the value it had before (0 before it is first set), so decoded frames
  // carry every BAP of the union. Far fewer intra frames; same poses under hold semantics.
  bool union_mask = false;
  // true: DCT mode (coding_type 1, SPEC-FBA.md §7): segments of up to 16 frames of one mask.
  // At quant 0 the encoder refuses a clip that it does not reproduce exactly (kOutOfRange).
  bool dct = false;
  int fap_quant = 1;                  // FAP streams: fap_quant 0..31 (step FAP_QP[i] * fap_quant; 0: lossless)
};

// Face animation to code: FAP frames (fap_table.hpp for the coded fields and ranges).
struct FapSequence {
  double fps = 25.0;
  std::vector<FapFrame> frames;  // increasing frame numbers; gaps are missing frames
};

struct FbaEncodeStats {
  int planes = 0;                 // coded frames (incl. a placeholder frame 0)
  int intra_frames = 0;
  int intra_first = 0;            // why intra frames were coded (a frame counts once, first reason)
  int intra_mask_change = 0;
  int intra_forced_range = 0;     // a P difference beyond the widest P range (no escape)
  int intra_period = 0;
  int intra_rewind_guard = 0;     // to keep the 14-bit rewind away from a zero run (SPEC-FBA §5.4)
  int placeholder_frames = 0;     // 0 or 1: frame 0 sent to carry a gap before the first frame
  int plane_start_codes = 0;      // written against start-code emulation
  int explicit_last_skip = 0;     // 1 when the last frame carries '1 0000' so it is not lost
  int rewind_hazards_left = 0;    // zero runs across a segment end that remain (decodable here)
  int dct_segments = 0;           // DCT mode: segments coded (intra and inter)
  uint64_t bits = 0;
};

struct FbaEncoded {
  std::vector<uint8_t> bytes;
  // What a decoder outputs, frame by frame (the placeholder frame 0 included).
  std::vector<BapFrame> recon;
  // FAP streams: what a decoder outputs as face frames, frame by frame (same numbering).
  std::vector<FapFrame> face_recon;
  FbaEncodeStats stats;
};

class FbaEncoder {
 public:
  explicit FbaEncoder(FbaEncodeOptions options = {}) : options_(options) {}
  // Frames must have increasing numbers; missing numbers become skip_frames. Errors: no
  // frames, bad options, a value that the syntax cannot carry at this quant (kOutOfRange).
  // BAP-only streams are coded by FbaStreamEncoder (fba_stream_encoder.hpp), every frame
  // pushed: the same bytes as a frame-by-frame encode.
  Result<FbaEncoded> Encode(const BapSequence& sequence) const;
  // FAP-only stream (fba_object_mask 1), fps from the sequence unless options.frame_rate.
  Result<FbaEncoded> Encode(const FapSequence& face) const;
  // FAP+BAP stream (fba_object_mask 3): a plane for every frame number of either sequence
  // (a number one of them lacks gets an empty mask there); the frame rate is face.fps unless
  // options.frame_rate. Not in DCT mode (kUnsupported).
  Result<FbaEncoded> Encode(const FapSequence& face, const BapSequence& body) const;

 private:
  Result<FbaEncoded> EncodeAny(const FapSequence* face, const BapSequence* body) const;
  Result<FbaEncoded> EncodeBody(const BapSequence& body) const;
  FbaEncodeOptions options_;
};

struct FbaDecodeOptions {
  BqpTable bqp = BqpTable::kActive;
  // kLimit beyond this many planes: 1 M frames (9 h at 30 fps) bounds the output to about
  // 1.5 GB even for a stream of empty 4-bit P planes; raise it for longer streams.
  size_t max_frames = 1'000'000;
};

struct FbaPlaneInfo {
  int number = 0;            // frame number
  bool intra = false;
  bool start_code = false;   // a plane start code preceded it
  int skip = 0;              // number_of_frames_to_skip after it
  int object_mask = 0;       // fba_object_mask: 1 FAP, 2 BAP, 3 both
  int baps = 0;              // BAPs coded
  int faps = 0;              // FAPs coded (FAP 1 and 2 count one each)
  bool dct_segment = false;  // DCT mode: this plane starts a segment (carries its data)
  uint64_t bits = 0;         // from the end of the previous plane to the end of this one
};

struct FbaDecoded {
  double fps = 30.0;               // from the last intra frame's frame_rate fields
  std::vector<BapFrame> frames;    // numbered by the skip_frames fields
  // Streams with FAPs: one per plane, like frames (empty masks where a plane has no FAPs);
  // empty for BAP-only streams.
  std::vector<FapFrame> face_frames;
  int object_mask = 0;             // OR of the planes' fba_object_mask (1 FAP, 2 BAP, 3 both)
  int fap_quant = 0;               // fap_quant of the last FAP intra frame
  int planes = 0;
  int intra_frames = 0;
  int quant = 0;                   // bap_quant of the last intra frame
  int coding_type = 0;             // of the last intra frame: 0 predictive, 1 DCT
  int dct_segments = 0;            // DCT segments decoded
  std::vector<FbaPlaneInfo> plane_info;
};

class FbaDecoder {
 public:
  explicit FbaDecoder(FbaDecodeOptions options = {}) : options_(options) {}
  Result<FbaDecoded> Decode(const uint8_t* data, size_t size) const;
  Result<FbaDecoded> Decode(const std::vector<uint8_t>& bytes) const { return Decode(bytes.data(), bytes.size()); }

 private:
  FbaDecodeOptions options_;
};

}  // namespace bonestream::codec
