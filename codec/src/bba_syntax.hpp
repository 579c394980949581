// Internal: BBA syntax pieces shared by the encoder and the decoder (SPEC.md §5).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "bonestream/codec/arith_coder.hpp"
#include "bonestream/codec/bba_stream.hpp"
#include "bonestream/codec/bit_reader.hpp"
#include "bonestream/codec/bit_writer.hpp"

namespace bonestream::codec::bba {

inline constexpr int64_t kMaxLevel = int64_t{1} << 30;      // |level| limit
inline constexpr uint64_t kMaxPredictedSpan = 16382;         // P alphabet = span + ESC
inline constexpr uint32_t kChunkBits = 12;                   // wide uniform chunks

// A value's identity across frames: bone index * 16 + component, or muscle values above
// kMuscleKeyBase (muscle index * 512 + value index: control point 3p+axis, weight 189+p,
// knot 252+k).
inline constexpr uint32_t kMuscleKeyBase = 1u << 24;
std::vector<uint32_t> ValueKeys(const BbaFrameMask& mask);
int ClassOfKey(uint32_t key);
// The step of one level of the value a key names (BbaHeader::BoneLevelStep for bone keys,
// LevelStep of the class for muscle keys).
double KeyStep(const BbaHeader& h, uint32_t key);

// Dense-frame access by key, shared by both coding modes.
bool IsAngleKey(uint32_t key);  // an Euler angle or the scaleOrientation angle (unwrapped)
// The value a key names in a dense source frame; false when the frame lacks it.
bool ValueOf(const BbaSourceFrame& f, uint32_t key, double* out);
void SetValue(BbaDecodedFrame& f, uint32_t key, double v);
// Muscle value arrays take the sizes the mask entry gives (new entries 0).
void SizeMuscles(BbaDecodedFrame& f, const BbaFrameMask& mask);
// Unwraps an angle track: adds multiples of 2 pi so that consecutive values differ by less
// than pi (DESIGN.md §4); `previous` holds the last unwrapped value per key.
double Unwrap(std::map<uint32_t, double>& previous, uint32_t key, double v);

// Interpolates every bone and muscle of two complete frames (SPEC.md §6.5) into *out
// (t > 1 extrapolates: concealment).
void InterpolateFrame(const BbaHeader& h, const BbaDecodedFrame& a, const BbaDecodedFrame& b, double t, BbaDecodedFrame* out);
// The bones of InterpolateFrame under linear interpolation (SPEC.md §6.5, header extension
// 6): out[i][c] = a[i][c] + (b[i][c] - a[i][c]) * t for n bones (out may not alias a or b).
void LerpBones(const BoneValues* __restrict a, const BoneValues* __restrict b, double t, size_t n, BoneValues* __restrict out);
// The muscle part of InterpolateFrame (control points, weights, knots: linear in t).
void InterpolateMuscles(const BbaDecodedFrame& a, const BbaDecodedFrame& b, double t, BbaDecodedFrame* out);

// Checks what both encoders need of a source frame: one value set per bone and muscle of
// the ID sets, mask entries inside the ID sets, muscle counts 0..63. Sets *counts_changed
// when a muscle's counts differ from those in `counts` (muscle -> control points, knots).
Status CheckSourceFrame(const BbaHeader& h, const BbaSourceFrame& src, const std::string& where,
                        const std::map<uint16_t, std::pair<int, int>>& counts, bool* counts_changed);

// Frame mask syntax (SPEC.md §5.2).
void WriteMask(BitWriter& w, const BbaHeader& h, const BbaFrameMask& mask);
Result<BbaFrameMask> ReadMask(BitReader& r, const BbaHeader& h);

// Values through the arithmetic coder (SPEC.md §5.4).
void EncodeWide(ArithEncoder& e, int64_t level, const LevelRange& range);
Result<int64_t> DecodeWide(ArithDecoder& d, const LevelRange& range);
// The escape payload after an ESC symbol: sign and Elias-gamma magnitude as binary symbols.
void EncodeEscape(ArithEncoder& e, int64_t residual);
Result<int64_t> DecodeEscape(ArithDecoder& d);

// How an intra period codes its predicted residuals (the 2-bit value_coding field of the
// intra frame, SPEC.md §5.3).
enum ValueCoding : uint32_t {
  kCodingClassRanges = 0,  // FBA-style models over the header's class ranges + ESC
  kCodingValueRanges = 1,  // FBA-style models over per-value ranges sent in the intra frame
  kCodingMagnitude = 2,    // magnitude classes: adaptive context models + uniform mantissa
  kCodingMagnitudePerValue = 3,  // rANS coder only: one adaptive magnitude model per value
};

// Magnitude-class coding: symbol 0 for residual 0, 2k-1 / 2k for a positive / negative
// residual whose magnitude has k bits (1 <= k <= 32), then the k-1 bits below the leading
// one as uniform symbols. Context models: per value class x the previous magnitude class of
// the value (0..15).
inline constexpr int kMagnitudeSymbols = 65;
inline constexpr int kMagnitudeContexts = 16;
struct MagnitudeModels {
  std::vector<FrequencyModel> models;  // kBbaClasses * kMagnitudeContexts
  void Reset();
  FrequencyModel& For(int value_class, int previous_class);
};
// Returns the magnitude class k of the residual coded.
int EncodeMagnitude(ArithEncoder& e, FrequencyModel& model, int64_t residual);
Result<int64_t> DecodeMagnitude(ArithDecoder& d, FrequencyModel& model, int* magnitude_class);

// The adaptive model of one value in predicted frames: symbols 0..span-1 for residuals
// range.min..range.max, symbol span = ESC.
struct PredictedSlot {
  LevelRange range;
  FrequencyModel model;
  int64_t last = 0;       // the last level of this value
  int64_t before = 0;     // the one before (prediction order 2)
  uint32_t history = 0;   // levels seen since the intra frame (saturates at 2)
  int magnitude_class = 0;  // of the last residual (magnitude coding context)
  void Start(const LevelRange& r, int64_t intra_level);
  int64_t Predict(int order) const;
  void Push(int64_t level);
};

}  // namespace bonestream::codec::bba
