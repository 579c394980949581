// The BBA (AFX bone-based animation) elementary stream: header, frames (KeyFrameIndex,
// frame mask with the mask-repeat flag, bone masks, muscle masks), values coded
// predictively with the FBA arithmetic coder or (coding mode 1) by DCT over 16-frame
// segments. Normative text: conformance/SPEC.md §4–§6. DESIGN.md §4.
//
// Values are quantized to integer *levels*: level = round(value / qstep), qstep =
// step[class] * RangeScaler(Q); the decoder reconstructs value = level * qstep. Prediction
// runs on levels (closed loop: the encoder predicts from exactly what the decoder holds), so
// encoder and decoder reconstructions are identical.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "bonestream/codec/bba_values.hpp"
#include "bonestream/codec/status.hpp"

namespace bonestream::codec {

enum class BbaCodingMode : uint8_t { kPredictive = 0, kDct = 1 };

// The entropy coder of the predictive mode's values (SPEC.md §10, header extension field
// entropy_coder): the MPEG-4 FBA arithmetic coder (§3, the default; a header without the
// field) or the fast rANS profile (rans_coder.hpp; predictive mode only), with explicit
// initial states in every unit (1) or with states chained across the units of an intra
// period (2, §10.2).
enum class BbaEntropyCoder : uint8_t { kFba = 0, kRans = 1, kRansChained = 2 };
// entropy_coder 1 or 2: the values are rANS-coded (SPEC.md §10).
constexpr bool IsRans(BbaEntropyCoder c) { return c == BbaEntropyCoder::kRans || c == BbaEntropyCoder::kRansChained; }

// How the decoder fills a KeyFrameIndex gap, conceals by extrapolation and samples between
// frames (SPEC.md §6.5, header extension 6): the slerp of §6.5 (the default; a header
// without the extension) or the linear interpolation of every bone component (the fast
// profile: no library function, bit-exact on every platform).
enum class BbaInterpolation : uint8_t { kSlerp = 0, kLinear = 1 };

// The names tools and reports give them (bba_info and bap_encode --stats JSON, acl_compare).
constexpr const char* EntropyCoderName(BbaEntropyCoder c) {
  return c == BbaEntropyCoder::kRansChained ? "rans-chained" : c == BbaEntropyCoder::kRans ? "rans" : "fba";
}
constexpr const char* InterpolationName(BbaInterpolation i) { return i == BbaInterpolation::kLinear ? "linear" : "slerp"; }

// Quantization classes: one base step (and one default range) per class.
enum BbaClass : int {
  kClassTranslation = 0,
  kClassRotation,
  kClassScale,
  kClassScaleOrientationAxis,
  kClassScaleOrientationAngle,
  kClassCenter,
  kClassMuscleControlPoint,
  kClassMuscleWeight,
  kClassMuscleKnot,
  kBbaClasses  // = 9
};
int ClassOfBoneComponent(int component);

// A range of levels [min, max] (min <= 0 <= max is not required).
struct LevelRange {
  int64_t min = 0;
  int64_t max = 0;
  uint64_t span() const { return static_cast<uint64_t>(max - min) + 1; }
  bool Contains(int64_t v) const { return v >= min && v <= max; }
};

struct BbaClassRanges {
  LevelRange intra;      // intra levels
  LevelRange predicted;  // predicted residuals
};

// Version 1: the header of SPEC.md §4. Version 2: the same fields followed by a list of
// header extensions (SPEC.md §4.1); a writer uses version 2 only when it needs an extension.
inline constexpr uint32_t kBbaStreamVersion = 1;
inline constexpr uint32_t kBbaStreamVersionExtended = 2;
// Largest per-bone step shift (SPEC.md §4.1): a bone's lever-class steps are at most
// 2^20 times the class step.
inline constexpr int kMaxBoneStepShift = 20;

struct BbaBoneInfo {
  uint16_t id = 0;             // boneID 0..1023
  uint8_t rotation_order = 0;  // 0..23: how the 3 rotation values compose (interpolation)
};

struct BbaMuscleInfo {
  uint16_t id = 0;  // muscleID 0..1023
};

struct BbaHeader {
  uint32_t version = kBbaStreamVersion;
  double frame_rate = 30.0;  // frames per second, > 0
  BbaCodingMode mode = BbaCodingMode::kPredictive;
  int quant = 1;              // global Q, 0..31 (0 = lossless: steps are the source precision)
  uint32_t intra_period = 30; // an intra frame at least every N frames (0 = first frame only)
  int prediction_order = 1;   // 1: predict from the previous frame; 2: linear extrapolation
  std::array<double, kBbaClasses> step{};          // base step per class, > 0
  std::array<BbaClassRanges, kBbaClasses> ranges{};  // default ranges ("range estimates")
  std::vector<BbaBoneInfo> bones;      // the bone ID set, <= 1024 entries, unique IDs
  std::vector<BbaMuscleInfo> muscles;  // the muscle ID set, <= 1024 entries, unique IDs
  // Header extension 4 (SPEC.md §4.1, §10.1): written only when not kFba.
  BbaEntropyCoder entropy_coder = BbaEntropyCoder::kFba;
  // Header extension 6 (SPEC.md §4.1, §6.5): written only when not kSlerp.
  BbaInterpolation interpolation = BbaInterpolation::kSlerp;
  // Per-bone step shifts (header extension 2, SPEC.md §4.1), one per entry of `bones`, or
  // empty (all 0). Bone b's rotation, scale and scaleOrientation-angle values use the step
  // LevelStep(class) * 2^bone_step_shift[b]: an encoder coarsens the bones whose errors move
  // few joints (error-driven allocation, SPEC.md §7.2).
  std::vector<uint8_t> bone_step_shift;

  double QStep(int cls) const;  // step[cls] * RangeScaler(quant)
  // The step of one level: QStep in predictive mode; step[cls] in DCT mode (there Q
  // quantizes the transform coefficients, not the samples).
  double LevelStep(int cls) const;
  // The step of one level of a bone component: LevelStep(class of the component), times
  // 2^bone_step_shift[bone] for the lever classes (rotation, scale, scaleOrientation angle).
  double BoneLevelStep(size_t bone, int component) const;
  bool HasBoneStepShifts() const;  // any shift not 0
  // The version this header is written with: 2 when it needs an extension (bone step
  // shifts, an entropy coder other than the FBA coder, linear interpolation), else 1.
  uint32_t WrittenVersion() const;
  Status Validate() const;
};

// One entry of a frame mask for a bone: which of its 16 components the frame carries.
struct BoneMaskEntry {
  uint16_t bone = 0;  // index into BbaHeader::bones (the 10-bit boneID is what is coded)
  BoneMask mask = 0;
};
struct MuscleMaskEntry {
  uint16_t muscle = 0;  // index into BbaHeader::muscles
  MuscleMask mask;
};
struct BbaFrameMask {
  std::vector<BoneMaskEntry> bones;      // in coding order
  std::vector<MuscleMaskEntry> muscles;  // in coding order
  bool operator==(const BbaFrameMask& o) const;
  // Number of values the mask carries.
  size_t ValueCount() const;
};

// A frame as the caller gives it to the encoder: the complete state of every bone and
// muscle of the ID sets (dense), plus the mask of what this frame should carry.
struct BbaSourceFrame {
  uint32_t frame_number = 0;            // strictly increasing; a gap of g frames before this
                                        // one is sent as KeyFrameIndex = g
  BbaFrameMask mask;                    // what to carry (the encoder may carry more in intra)
  std::vector<BoneValues> bones;        // one per BbaHeader::bones
  std::vector<MuscleValues> muscles;    // one per BbaHeader::muscles (sizes = mask counts)
  bool force_intra = false;
};

// The quantized form of one key frame, shared by both coding modes: its mask and one
// integer level per carried value, in mask order (bones: components in index order;
// muscles: control points x y z..., then weights, then knots). Levels are absolute (not
// residuals); value = level * header.LevelStep(class).
struct BbaLevelFrame {
  uint32_t frame_number = 0;
  uint32_t key_frame_index = 0;  // frames dropped before this one (interpolated by the decoder)
  bool intra = false;
  BbaFrameMask mask;
  std::vector<int64_t> levels;
};
// The class of every value a mask carries, in mask order.
std::vector<int> ValueClasses(const BbaFrameMask& mask);

// One coded access unit: the bytes of one frame (predictive mode) or one segment (DCT mode).
struct BbaAccessUnit {
  uint32_t frame_number = 0;  // predictive: of the key frame it carries; DCT: of the
                              // segment's first frame
  bool intra = false;         // a random-access point
  std::vector<uint8_t> bytes;
};

// An access unit whose bytes the caller (or the demuxer) owns: what decoders take.
struct BbaUnitView {
  uint32_t frame_number = 0;
  bool intra = false;
  const uint8_t* data = nullptr;
  size_t size = 0;
  // A predicted unit that follows a loss (BbaDemuxer sets it; SPEC.md §2.4): it cannot be
  // decoded, and its frame number is a lower bound of the true one. BbaDecoder conceals the
  // frames up to it at once (SPEC.md §6.8).
  bool after_loss = false;
};
inline BbaUnitView ViewOf(const BbaAccessUnit& u) { return {u.frame_number, u.intra, u.bytes.data(), u.bytes.size()}; }

// A decoded output frame: the complete state (dense, like BbaSourceFrame) of every bone
// and muscle. Components never sent are 0 (the rest registration).
struct BbaDecodedFrame {
  uint32_t frame_number = 0;
  bool interpolated = false;  // emitted for a KeyFrameIndex gap (or by Sample between frames)
  bool concealed = false;     // not decoded: made up for a lost unit (SPEC.md §6.8)
  std::vector<BoneValues> bones;
  std::vector<MuscleValues> muscles;
};

// How long a live encoder holds frames before their units come out (SPEC.md §7.1).
enum class BbaLatency : uint8_t {
  kNormal = 0,  // one intra period: per-period mask optimization and value-coding choice
                // (predictive); 16 frames (DCT: a segment is coded when complete)
  kLow = 1,     // predictive: 0 frames (each unit out with its frame): class ranges fixed at
                // Start, escapes beyond them; DCT mode has no low-latency form (refused)
};

struct BbaEncoderOptions {
  // Bits-vs-rate choices the encoder makes on its own are documented in SPEC.md §7.
  bool header_ranges_only = false;  // never send per-component ranges (tests the default path)
  // Send the masks exactly as given. Otherwise (default) the encoder drops, per intra
  // period, the values that do not change: from predicted frames those equal to their
  // intra level, and from the intra frame those that stay 0 (the intra default).
  bool keep_masks = false;
  BbaLatency latency = BbaLatency::kNormal;  // live encoding (Start / PushFrame) only
  // entropy_coder 2 (SPEC.md §10.2): the most units one chain of rANS states runs through;
  // 0 = a whole intra period (the default; latency low: every unit explicit, always).
  uint32_t rans_chain_units = 0;
};

struct BbaEncodeStats {
  size_t intra_frames = 0;
  size_t predicted_frames = 0;
  size_t escapes = 0;
  uint64_t bits = 0;
};

class BbaModeEncoder;

// Encodes frames into access units, through the encoder of the header's coding mode
// (bba_mode_codec.hpp). Two ways:
// * whole clip: Encode(&header, frames): the ranges are chosen from every frame and written
//   into header->ranges (the best compression; what files made from a whole BVH use);
// * live: Start(header), PushFrame per frame (units come out with the latency
//   options.latency names; memory stays bounded by one intra period), Finish. header() is
//   the stream header to write before the first unit (valid after Start).
// Decoding the units with the header gives exactly the encoder's reconstruction (no drift).
// Move-only.
class BbaEncoder {
 public:
  explicit BbaEncoder(BbaEncoderOptions options = {});
  ~BbaEncoder();
  BbaEncoder(BbaEncoder&&) noexcept;
  BbaEncoder& operator=(BbaEncoder&&) noexcept;

  Result<std::vector<BbaAccessUnit>> Encode(BbaHeader* header, const std::vector<BbaSourceFrame>& frames);

  Status Start(const BbaHeader& header);
  Status PushFrame(const BbaSourceFrame& frame, std::vector<BbaAccessUnit>* out);
  // The whole-clip coding (Encode) in two passes over the frames, holding one intra period at
  // a time instead of the clip (bap_encode on a long BVH file): BeginScan(header), ScanFrame
  // per frame (pass 1: the ranges), FinishScan() -> the header Encode would write; then
  // StartWithRanges(that header), PushFrame the same frames again (pass 2), Finish: the units
  // are byte for byte those of Encode.
  Status BeginScan(const BbaHeader& header);
  Status ScanFrame(const BbaSourceFrame& frame);
  Result<BbaHeader> FinishScan();
  Status StartWithRanges(const BbaHeader& scanned);
  Status Finish(std::vector<BbaAccessUnit>* out);
  const BbaHeader& header() const;

  const BbaEncodeStats& stats() const;

 private:
  BbaEncoderOptions options_;
  std::unique_ptr<BbaModeEncoder> mode_;
  BbaEncodeStats empty_stats_;
  BbaHeader empty_header_;
};

// What the fixed-length part of an access unit says (bba_info): no arithmetic decoding.
struct BbaUnitSummary {
  bool intra = false;
  uint32_t key_frame_index = 0;
  bool mask_repeat = false;   // P frames: the mask of the previous frame
  bool has_mask = false;      // a mask was sent (intra, or P without repeat)
  BbaFrameMask mask;          // when has_mask
  uint32_t value_coding = 0;  // intra: 0 class ranges, 1 per-value ranges, 2 magnitude classes,
                              // 3 magnitude classes per value (rANS coder only)
  uint32_t frames = 1;        // output frames the unit gives: 1 + key_frame_index (predictive),
                              // the segment's frames (DCT)
  bool segment = false;       // a DCT segment of `frames` frames from the unit's frame_number
  uint64_t bits = 0;          // the unit's size in bits (byte aligned)
};
Result<BbaUnitSummary> InspectBbaUnit(const BbaHeader& header, const BbaUnitView& unit);
inline Result<BbaUnitSummary> InspectBbaUnit(const BbaHeader& header, const BbaAccessUnit& unit) {
  return InspectBbaUnit(header, ViewOf(unit));
}

// The angle the encoder sends for `v` after `previous` on the same track (SPEC.md §7's
// unwrapping): v plus the multiple of 2 pi that brings it nearest `previous`.
double UnwrapAngle(double v, double previous);

// Key-frame interpolation as the decoder performs it (SPEC.md §6.5). kSlerp: linear for
// translation, scale and center; slerp (shortest arc) of the rotation in the bone's
// rotationOrder and of the scaleOrientation rotation. kLinear: a + (b - a) t for all 16
// components (rotation_order unused). t in [0, 1] (> 1 extrapolates: concealment).
BoneValues InterpolateBoneValues(const BoneValues& a, const BoneValues& b, double t, int rotation_order,
                                 BbaInterpolation interpolation = BbaInterpolation::kSlerp);

// Header (de)serialization (SPEC.md §4): a byte-aligned bit string.
std::vector<uint8_t> SerializeBbaHeader(const BbaHeader& header);
Result<BbaHeader> ParseBbaHeader(const uint8_t* data, size_t size);

}  // namespace bonestream::codec
