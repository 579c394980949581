// Conformance streams for the decoder paths the main set does not reach (issue 14): zero-run
// stuffing inside a segment and in the look-ahead beyond it, the model rescale of a
// 16383-symbol model, escapes of both signs and the largest magnitude, interpolated
// scaleOrientation and muscles, interpolation into an intra unit, prediction order 2 with
// values missing from some masks, empty masks, a muscle leaving the intra mask, bytes after
// END; and negative streams for the error rules of SPEC.md §9 that had none.
//
// Included by generate_streams.cpp after its helpers (it uses Case, Made, NegCase, MakeHeader,
// Frame, Smooth, EncodeFile, Keep, DecodeAll, CheckAgainstSource, CheckInterpolation,
// RawHeader, WriteRawMask, TxOnly, ValidUnits, ValidHead, Container, ValidFileV2), which
// appends EdgePositiveCases() and EdgeNegativeCases() to its lists. Every feature a stream is
// made for is checked in the features read back from the stream (the decoder counts stuffing
// bits, rescales and escapes while decoding it; conformance_common.hpp), not assumed.
#pragma once

#include <bit>

#include "../codec/src/bba_records.hpp"

namespace bonestream::conformance {
namespace {

// The stream's features (read back) must hold a token starting with each prefix.
Status RequireFeaturePrefixes(const std::vector<uint8_t>& bytes, const std::vector<std::string>& prefixes) {
  BS_ASSIGN_OR_RETURN(Decoded d, DecodeConformance(bytes, "edge.bba"));
  for (const auto& p : prefixes) {
    if ((" " + d.features).find(" " + p) == std::string::npos) {
      return MakeError(ErrorCode::kCorrupt, "the stream lacks a feature '" + p + "...' (has: " + d.features + ")");
    }
  }
  return Status::Ok();
}

// The key frames around interpolated frame i of a decoded sequence, and its t.
struct Bracket {
  size_t a, b;
  double t;
};
Bracket BracketOf(const std::vector<BbaDecodedFrame>& out, size_t i) {
  size_t a = i, b = i;
  while (a > 0 && out[a].interpolated) --a;
  while (b + 1 < out.size() && out[b].interpolated) ++b;
  return {a, b, static_cast<double>(out[i].frame_number - out[a].frame_number) / static_cast<double>(out[b].frame_number - out[a].frame_number)};
}

// Encodes `frames` (keep_masks) into m->bytes and checks the decoded key frames against the
// source and the interpolated ones against the GLM slerp; returns the decoded frames.
Result<std::vector<BbaDecodedFrame>> EncodeChecked(const BbaHeader& h, const std::vector<BbaSourceFrame>& frames, Made* m,
                                                   bool check_source = true) {
  BS_ASSIGN_OR_RETURN(m->bytes, EncodeFile(h, frames, Keep()));
  BS_ASSIGN_OR_RETURN(auto out, DecodeAll(m->bytes));
  if (check_source) BS_RETURN_IF_ERROR(CheckAgainstSource(h, frames, out));
  bool interpolated = false;
  for (const auto& f : out) interpolated = interpolated || f.interpolated;
  if (interpolated) BS_RETURN_IF_ERROR(CheckInterpolation(h, out));
  return out;
}

// EncodeChecked, then the features the stream is made for.
Result<Made> EncodedCase(const BbaHeader& h, const std::vector<BbaSourceFrame>& frames, const std::vector<std::string>& prefixes) {
  Made m;
  BS_RETURN_IF_ERROR(EncodeChecked(h, frames, &m).status());
  BS_RETURN_IF_ERROR(RequireFeaturePrefixes(m.bytes, prefixes));
  return m;
}

// ---------------------------------------------------------------------------------------
// A hand-written predictive stream of bones that carry translation x only (class 0), value
// coding 0, every P frame a mask repeat, written from SPEC.md §5 with the codec's
// arithmetic coder (not the BBA encoder): so that the levels, ranges and residuals are
// exactly the ones an edge case needs.
struct HandStream {
  BbaHeader header;
  std::vector<FrequencyModel> models;
  std::vector<int64_t> last;
  std::vector<BbaAccessUnit> units;
  std::vector<std::vector<int64_t>> levels;  // per unit, per bone: the expected levels

  HandStream(size_t bones, LevelRange intra, LevelRange predicted) : header(MakeHeader(Ids(static_cast<int>(bones), 10), 1, 0)) {
    header.ranges[0].intra = intra;
    header.ranges[0].predicted = predicted;
  }

  void Intra(uint32_t frame, uint32_t kfi, const std::vector<int64_t>& lv) {
    BitWriter w;
    w.WriteBit(true);
    w.WriteUe(kfi);
    std::vector<RawBoneEntry> entries;
    for (size_t b = 0; b < lv.size(); ++b) entries.push_back(TxOnly(10 + static_cast<uint32_t>(b)));
    WriteRawMask(w, entries, static_cast<uint32_t>(entries.size()));
    w.WriteBits(0, 2);  // value_coding 0
    ArithEncoder e(&w);
    const LevelRange& r = header.ranges[0].intra;
    for (int64_t v : lv) e.EncodeUniform(static_cast<uint32_t>(v - r.min), static_cast<uint32_t>(r.span()));
    e.Flush();
    w.AlignZero();
    models.assign(lv.size(), FrequencyModel(static_cast<int>(header.ranges[0].predicted.span() + 1)));
    last = lv;
    units.push_back({frame, true, w.TakeBytes()});
    levels.push_back(lv);
  }

  void Predicted(uint32_t frame, uint32_t kfi, const std::vector<int64_t>& lv) {
    BitWriter w;
    w.WriteBit(false);
    w.WriteUe(kfi);
    w.WriteBit(true);  // mask_repeat
    ArithEncoder e(&w);
    const LevelRange& p = header.ranges[0].predicted;
    const int esc = static_cast<int>(p.span());
    for (size_t i = 0; i < lv.size(); ++i) {
      const int64_t r = lv[i] - last[i];
      const int symbol = p.Contains(r) ? static_cast<int>(r - p.min) : esc;
      e.EncodeSymbol(symbol, models[i]);
      models[i].Update(symbol);
      if (symbol == esc) {  // escape(r): Elias gamma of |r| + 1, then the sign
        const uint64_t m = static_cast<uint64_t>(r < 0 ? -r : r) + 1;
        const int len = std::bit_width(m) - 1;
        for (int k = 0; k < len; ++k) e.EncodeUniform(0, 2);
        e.EncodeUniform(1, 2);
        for (int k = len - 1; k >= 0; --k) e.EncodeUniform(static_cast<uint32_t>((m >> k) & 1), 2);
        if (r != 0) e.EncodeUniform(r < 0 ? 1 : 0, 2);
      }
      last[i] = lv[i];
    }
    e.Flush();
    w.AlignZero();
    units.push_back({frame, false, w.TakeBytes()});
    levels.push_back(lv);
  }

  std::vector<uint8_t> Bytes() const {
    BbaFile file;
    file.header = header;
    file.units = units;
    return SerializeBbaFile(file);
  }

  // The decoded key frames must be exactly level * qstep (an expectation independent of the
  // decoder: the levels this writer coded).
  Status Check(const std::vector<uint8_t>& bytes) const {
    BS_ASSIGN_OR_RETURN(auto out, DecodeAll(bytes));
    size_t k = 0;
    for (const auto& f : out) {
      if (f.interpolated) continue;
      if (k >= levels.size()) return MakeError(ErrorCode::kCorrupt, "more key frames than units");
      for (size_t b = 0; b < levels[k].size(); ++b) {
        const double want = static_cast<double>(levels[k][b]) * header.LevelStep(kClassTranslation);
        if (f.bones[b][kTx] != want) {
          return MakeError(ErrorCode::kCorrupt, "hand stream: frame " + std::to_string(f.frame_number) + " bone " + std::to_string(b) +
                                                    " decoded " + FormatDouble(f.bones[b][kTx]) + ", coded " + FormatDouble(want));
        }
      }
      ++k;
    }
    if (k != levels.size()) return MakeError(ErrorCode::kCorrupt, "hand stream: key frames missing");
    return Status::Ok();
  }
};

// The coder events of decoding `bytes` (the same counters the features report).
Result<BbaDecodeEvents> EventsOf(const std::vector<uint8_t>& bytes) {
  BS_ASSIGN_OR_RETURN(BbaFile file, ParseBbaFile(bytes.data(), bytes.size(), "edge"));
  auto mode = MakeBbaModeDecoder(file.header.mode);
  BS_RETURN_IF_ERROR(mode->Init(file.header));
  BbaFrameQueue q;
  for (const auto& u : file.units) BS_RETURN_IF_ERROR(mode->Decode(ViewOf(u), &q));
  return mode->events();
}

// Intra levels at the top of a 16383-level range code the symbol of [0, 1): 14 coded zeros
// each, so three in a row make 22-zero runs that the encoder breaks with stuffing bits.
HandStream StuffedStream() {
  HandStream s(3, {0, 16382}, {-8, 8});
  s.Intra(0, 0, {16382, 16382, 16382});
  s.Predicted(1, 0, {16381, 16383, 16382});
  s.Predicted(2, 0, {16380, 16384, 16383});
  return s;
}

Result<Made> StuffingZeroRun() {
  const HandStream s = StuffedStream();
  Made m;
  m.bytes = s.Bytes();
  BS_RETURN_IF_ERROR(s.Check(m.bytes));
  BS_RETURN_IF_ERROR(RequireFeaturePrefixes(m.bytes, {"stuffing_bits="}));
  return m;
}

// A segment that ends in many coded zeros (the top symbol, then one whose interval ends just
// below the middle: its renormalization and the flush end in 9 or more zeros): the decoder
// completes a 22-zero run while reading its 14 look-ahead bits, where the next raw bit is the
// frame's zero padding or lies past the end, which is not a stuffing error (SPEC.md §3). The
// second level is searched for.
Result<Made> StuffingLookahead() {
  for (int64_t v = 1000; v < 3000; ++v) {
    HandStream s(2, {0, 16382}, {-8, 8});
    s.Intra(0, 0, {0, v});
    s.Predicted(1, 0, {1, v + 1});
    auto bytes = s.Bytes();
    auto ev = EventsOf(bytes);
    if (!ev.ok() || ev->coder.lookahead_zero_runs == 0) continue;
    Made m;
    m.bytes = bytes;
    BS_RETURN_IF_ERROR(s.Check(m.bytes));
    BS_RETURN_IF_ERROR(RequireFeaturePrefixes(m.bytes, {"lookahead_zero_runs="}));
    return m;
  }
  return MakeError(ErrorCode::kCorrupt, "no level in 1000..2999 gives a zero run in the look-ahead");
}

// The widest predicted range (16382 levels + ESC = 16383 symbols): the initial total is
// already 16383, so every update halves first (SPEC.md §3: C[0] >= 16383). Residuals in
// range and escapes of both signs, up to the largest |r| = 2^31.
Result<Made> Rescale16383() {
  HandStream s(2, {-8191, 8191}, {-8191, 8190});
  s.Intra(0, 0, {0, 100});
  const std::vector<std::vector<int64_t>> deltas = {{5, -7}, {5, 8190}, {-8191, 3}, {0, 0}, {20000, -20000}, {1, 1}, {-3, 2}, {4, -1}};
  std::vector<int64_t> lv = {0, 100};
  uint32_t frame = 1;
  for (const auto& d : deltas) {
    for (size_t i = 0; i < lv.size(); ++i) lv[i] += d[i];
    s.Predicted(frame++, 0, lv);
  }
  Made m;
  m.bytes = s.Bytes();
  BS_RETURN_IF_ERROR(s.Check(m.bytes));
  BS_RETURN_IF_ERROR(RequireFeaturePrefixes(m.bytes, {"rescales_16383=", "escapes_positive=", "escapes_negative="}));
  return m;
}

// Escapes of both signs and of the largest magnitudes: level 2^30 - 1 -> -2^30 (r = -2^31 + 1),
// then back up by 2^30 + 5.
Result<Made> EscapeSigns() {
  HandStream s(1, {-100, 100}, {-8, 8});
  s.Intra(0, 0, {0});
  int64_t v = 0;
  uint32_t frame = 1;
  for (int64_t r : {int64_t{3}, int64_t{9}, int64_t{-9}, int64_t{-8}, int64_t{8}, int64_t{1073741820}, int64_t{-2147483647},
                    int64_t{1073741829}, int64_t{-40000}, int64_t{0}}) {
    v += r;
    s.Predicted(frame++, 0, {v});
  }
  Made m;
  m.bytes = s.Bytes();
  BS_RETURN_IF_ERROR(s.Check(m.bytes));
  BS_RETURN_IF_ERROR(RequireFeaturePrefixes(m.bytes, {"escapes_positive=", "escapes_negative="}));
  return m;
}

// ---------------------------------------------------------------------------------------
// Streams through the BBA encoder (keep_masks): the interpolation and mask paths.

// Key frames 0, 4, 9 of a bone whose scaleOrientation (axis and angle) and rotation change.
Result<Made> InterpolatedScaleOrientation() {
  BbaHeader h = MakeHeader({2}, 1, 30);
  std::vector<BbaSourceFrame> frames;
  const std::vector<std::array<double, 4>> so = {{0.6, 0.8, 0.0, 0.3}, {0.0, 0.6, 0.8, 1.1}, {0.8, 0.0, 0.6, 0.5}};
  const std::vector<uint32_t> numbers = {0, 4, 9};
  for (size_t i = 0; i < numbers.size(); ++i) {
    BbaSourceFrame f = Frame(h, numbers[i]);
    for (int c = 0; c < 4; ++c) f.bones[0][static_cast<size_t>(kSoX + c)] = so[i][static_cast<size_t>(c)];
    f.bones[0][kRb] = 0.4 * static_cast<double>(i);
    f.mask.bones.push_back({0, static_cast<BoneMask>((1u << kRb) | (0xfu << kSoX))});
    frames.push_back(f);
  }
  Made m;
  BS_ASSIGN_OR_RETURN(auto out, EncodeChecked(h, frames, &m));
  // the interpolated scaleOrientation is the slerp of the key frames' (GLM, independently)
  for (size_t i = 0; i < out.size(); ++i) {
    if (!out[i].interpolated) continue;
    const auto [a, b, t] = BracketOf(out, i);
    auto q = [](const BoneValues& v) {
      const glm::dvec3 axis(v[kSoX], v[kSoY], v[kSoZ]);
      return glm::angleAxis(v[kSoAngle], glm::normalize(axis));
    };
    glm::dquat qa = q(out[a].bones[0]), qb = q(out[b].bones[0]);
    if (glm::dot(qa, qb) < 0) qb = -qb;
    const glm::dquat want = glm::slerp(qa, qb, t), got = q(out[i].bones[0]);
    const double sign = glm::dot(want, got) < 0 ? -1.0 : 1.0;
    for (int c = 0; c < 4; ++c) {
      if (std::fabs(want[c] - sign * got[c]) > 1e-9) return MakeError(ErrorCode::kCorrupt, "scaleOrientation is not the slerp");
    }
  }
  BS_RETURN_IF_ERROR(RequireFeaturePrefixes(m.bytes, {"interpolated_scale_orientation="}));
  return m;
}

// A muscle with fixed counts, key frames 0, 3, 7: its control points, weights and knots lerp.
Result<Made> InterpolatedMuscles() {
  BbaHeader h = MakeHeader({1}, 1, 30, 1, {4});
  std::vector<BbaSourceFrame> frames;
  for (uint32_t n : {0u, 3u, 7u}) {
    BbaSourceFrame f = Frame(h, n);
    MuscleValues& mv = f.muscles[0];
    for (int i = 0; i < 6; ++i) mv.control_points.push_back(0.05 * std::sin(0.5 * n + i));
    for (int i = 0; i < 2; ++i) mv.weights.push_back(0.5 + 0.1 * std::cos(0.3 * n + i));
    for (int i = 0; i < 3; ++i) mv.knots.push_back(0.2 * i + 0.01 * n);
    f.mask.muscles.push_back({0, {2, 3, true, true, true}});
    frames.push_back(f);
  }
  Made m;
  BS_ASSIGN_OR_RETURN(auto out, EncodeChecked(h, frames, &m, false));
  for (size_t i = 0; i < out.size(); ++i) {
    if (!out[i].interpolated) continue;
    const auto [a, b, t] = BracketOf(out, i);
    const auto& A = out[a].muscles[0];
    const auto& B = out[b].muscles[0];
    for (size_t k = 0; k < A.control_points.size(); ++k) {
      if (out[i].muscles[0].control_points[k] != A.control_points[k] + (B.control_points[k] - A.control_points[k]) * t) {
        return MakeError(ErrorCode::kCorrupt, "an interpolated control point is not a + (b - a) t");
      }
    }
  }
  BS_RETURN_IF_ERROR(RequireFeaturePrefixes(m.bytes, {"interpolated_muscles=", "muscle_knots", "muscle_weights"}));
  return m;
}

// intra_period 3 and key frames 0 1 2 5 6 7: the intra unit of frame 5 interpolates 3 and 4
// from frame 2 (the previous period's last key frame).
Result<Made> InterpolationAcrossIntra() {
  BbaHeader h = MakeHeader({1, 2}, 1, 3);
  std::vector<BbaSourceFrame> frames;
  for (uint32_t n : {0u, 1u, 2u, 5u, 6u, 7u}) {
    BbaSourceFrame f = Frame(h, n);
    for (int b = 0; b < 2; ++b) {
      for (int c : {kTx, kRa, kRb}) f.bones[static_cast<size_t>(b)][static_cast<size_t>(c)] = Smooth(b, c, n);
      f.mask.bones.push_back({static_cast<uint16_t>(b), static_cast<BoneMask>((1u << kTx) | (1u << kRa) | (1u << kRb))});
    }
    frames.push_back(f);
  }
  return EncodedCase(h, frames, {"key_frame_index_intra=", "interpolated="});
}

// Prediction order 2 where values drop out of some P masks: a value's prediction uses the
// last two levels of that value (its slot), however many frames ago they were sent.
Result<Made> Order2PartialMasks() {
  BbaHeader h = MakeHeader({0, 1}, 1, 0, 2);
  std::vector<BbaSourceFrame> frames;
  for (uint32_t n = 0; n < 12; ++n) {
    BbaSourceFrame f = Frame(h, n);
    f.bones[0][kTx] = 0.01 * n * n;
    f.bones[1][kRa] = 0.03 * n;
    f.bones[1][kTy] = -0.02 * n;
    BoneMask b0 = static_cast<BoneMask>(1u << kTx), b1 = static_cast<BoneMask>((1u << kRa) | (1u << kTy));
    if (n % 3 == 2) b1 = static_cast<BoneMask>(1u << kTy);  // rotation a0 missing from every third mask
    f.mask.bones.push_back({0, b0});
    if (n % 4 != 3) f.mask.bones.push_back({1, b1});  // bone 1 missing from every fourth mask
    frames.push_back(f);
  }
  return EncodedCase(h, frames, {"order=2", "p_mask_partial="});
}

// A P frame whose mask is empty (0 bone and 0 muscle entries): an empty segment (only the
// flush); every value holds.
Result<Made> EmptyMask() {
  BbaHeader h = MakeHeader({3}, 1, 0);
  std::vector<BbaSourceFrame> frames;
  for (uint32_t n = 0; n < 5; ++n) {
    BbaSourceFrame f = Frame(h, n);
    f.bones[0][kTz] = 0.1 * n;
    if (n != 2) f.mask.bones.push_back({0, static_cast<BoneMask>(1u << kTz)});
    frames.push_back(f);
  }
  Made m;
  BS_ASSIGN_OR_RETURN(auto out, EncodeChecked(h, frames, &m, false));
  if (out.size() != 5 || out[2].bones[0][kTz] != out[1].bones[0][kTz]) return MakeError(ErrorCode::kCorrupt, "the empty mask did not hold");
  BS_RETURN_IF_ERROR(RequireFeaturePrefixes(m.bytes, {"empty_masks="}));
  return m;
}

// A muscle in the first intra period's mask and not in the second intra frame's: at that
// intra frame its arrays become empty (SPEC.md §6.2), as a bone not in the mask becomes 0.
Result<Made> MuscleLeavesIntraMask() {
  BbaHeader h = MakeHeader({0}, 1, 3, 1, {7});
  std::vector<BbaSourceFrame> frames;
  for (uint32_t n = 0; n < 6; ++n) {
    BbaSourceFrame f = Frame(h, n);
    f.bones[0][kTx] = 0.02 * n;
    f.mask.bones.push_back({0, 0x1});
    if (n < 3) {
      for (int i = 0; i < 3; ++i) f.muscles[0].control_points.push_back(0.1 * (i + 1) + 0.01 * n);
      f.muscles[0].weights.push_back(1.0);
      f.mask.muscles.push_back({0, {1, 0, true, true, false}});
    }
    frames.push_back(f);
  }
  Made m;
  BS_ASSIGN_OR_RETURN(auto out, EncodeChecked(h, frames, &m, false));
  if (out.size() != 6 || out[2].muscles[0].control_points.size() != 3 || !out[3].muscles[0].control_points.empty() ||
      !out[3].muscles[0].weights.empty()) {
    return MakeError(ErrorCode::kCorrupt, "the muscle's arrays did not empty at the intra frame without it");
  }
  BS_RETURN_IF_ERROR(RequireFeaturePrefixes(m.bytes, {"muscle_left_intra_mask="}));
  return m;
}

// Bytes after the END record are not part of the stream (SPEC.md §2.1): ignored.
Result<Made> BytesAfterEnd() {
  Made m;
  m.bytes = ValidFileV2();
  BS_ASSIGN_OR_RETURN(auto plain, DecodeAll(m.bytes));
  for (uint8_t b : std::vector<uint8_t>{0xB5, 0x00, 0x42, 0xFF, 0x89, 'B', 'B', 'A'}) m.bytes.push_back(b);
  BS_ASSIGN_OR_RETURN(auto out, DecodeAll(m.bytes));
  if (out.size() != plain.size()) return MakeError(ErrorCode::kCorrupt, "bytes after END changed the decoded frames");
  return m;
}

// SPEC.md §6.6.7: the suite's interpolated frames keep away from the two discontinuities a
// last-bit difference of sin / cos / acos / atan2 could flip: the gimbal-lock test of
// MatToEuler (sy or cy must exceed 1e-6, far above G = 16 * 2^-52, unless the rotation is
// exactly the identity, which no library changes) and the +-pi cut of atan2
// (every interpolated Euler angle and scaleOrientation angle more than 1e-6 from +-pi).
Status CheckInterpolationMargins(const std::vector<uint8_t>& bytes, const std::string& name) {
  if (name.size() < 4 || name.substr(name.size() - 4) != ".bba") return Status::Ok();
  BS_ASSIGN_OR_RETURN(BbaFile file, ParseBbaFile(bytes.data(), bytes.size(), name));
  if (file.header.interpolation == BbaInterpolation::kLinear) return Status::Ok();  // no library function: exact (§6.6.7)
  BS_ASSIGN_OR_RETURN(auto out, DecodeBbaUnits(file, 0));
  constexpr double kMargin = 1e-6;
  for (size_t f = 0; f < out.size(); ++f) {
    if (!out[f].interpolated) continue;
    const auto [a, b, t] = BracketOf(out, f);
    for (size_t bone = 0; bone < out[f].bones.size(); ++bone) {
      const int order = file.header.bones[bone].rotation_order;
      const auto& A = out[a].bones[bone];
      const auto& B = out[b].bones[bone];
      const Quat q = Slerp(EulerToQuat({A[kRa], A[kRb], A[kRc]}, order), EulerToQuat({B[kRa], B[kRb], B[kRc]}, order), t);
      // the identity (both key frames unrotated) is exact in every C library (cos 0 = 1, sin 0 = 0)
      const bool identity = q == Quat{1.0, 0.0, 0.0, 0.0};
      const Mat3 m = QuatToMat3(q);
      // Shoemake's axes of the order (SPEC.md §6.6.2)
      const int repetition = (order >> 1) & 1, parity = (order >> 2) & 1;
      const int i = std::array<int, 4>{0, 1, 2, 0}[static_cast<size_t>((order >> 3) & 3)];
      const int j = std::array<int, 4>{1, 2, 0, 1}[static_cast<size_t>(i + parity)];
      const int k = std::array<int, 4>{1, 2, 0, 1}[static_cast<size_t>(i + 1 - parity)];
      const auto M = [&](int r, int c) { return m[static_cast<size_t>(r)][static_cast<size_t>(c)]; };
      const double g = repetition ? std::hypot(M(i, j), M(i, k)) : std::hypot(M(i, i), M(j, i));
      const std::string where = name + ": interpolated frame " + std::to_string(out[f].frame_number) + " bone " + std::to_string(bone);
      if (!identity && g <= kMargin) return MakeError(ErrorCode::kCorrupt, where + " is within 1e-6 of gimbal lock");
      for (int c : {kRa, kRb, kRc, kSoAngle}) {
        if (std::numbers::pi - std::fabs(out[f].bones[bone][static_cast<size_t>(c)]) <= kMargin) {
          return MakeError(ErrorCode::kCorrupt, where + " has an angle within 1e-6 of +-pi");
        }
      }
    }
  }
  return Status::Ok();
}

std::vector<Case> EdgePositiveCases() {
  return {
      {"stuffing_zero_run.bba", "zero-run stuffing: 22 coded zeros and the stuffed 1 (hand-written units)", StuffingZeroRun},
      {"stuffing_lookahead.bba", "a 22-zero run completed inside the 14 look-ahead bits (padding / past the end: no error)",
       StuffingLookahead},
      {"rescale_16383.bba", "16383-symbol models (predicted span 16382): the rescale at C[0] >= 16383 on every update; escapes",
       Rescale16383},
      {"escape_signs.bba", "escapes of both signs, magnitudes up to 2^31 - 1, levels at +-2^30", EscapeSigns},
      {"interp_scale_orientation.bba", "interpolated scaleOrientation (axis-angle slerp) and rotation", InterpolatedScaleOrientation},
      {"interp_muscles.bba", "interpolated muscle control points, weights, knots (a + (b - a) t)", InterpolatedMuscles},
      {"interp_across_intra.bba", "KeyFrameIndex > 0 on an intra unit: interpolation from the previous period", InterpolationAcrossIntra},
      {"order2_partial_masks.bba", "prediction order 2 with values missing from some P masks", Order2PartialMasks},
      {"empty_mask.bba", "a P frame with an empty mask (0 entries): an empty segment", EmptyMask},
      {"muscle_leaves_intra.bba", "a muscle absent from an intra mask: its arrays become empty", MuscleLeavesIntraMask},
      {"bytes_after_end.bba", "bytes after the END record (ignored)", BytesAfterEnd},
  };
}

// ---------------------------------------------------------------------------------------
// Negative streams of SPEC.md §9's rules.

// The byte offsets of a valid version-2 stream's records of one event type.
std::vector<uint64_t> RecordOffsets(const std::vector<uint8_t>& bytes, BbaDemuxEventType type) {
  BbaDemuxer demux;
  demux.Push(bytes.data(), bytes.size());
  demux.PushEnd();
  BbaDemuxEvent ev;
  std::vector<uint64_t> out;
  while (demux.Next(&ev) == BbaDemuxStatus::kEvent) {
    if (ev.type == type) out.push_back(ev.offset);
  }
  return out;
}

// The valid stream with its INDEX record's payload replaced (the record keeps its place, so
// the END record's INDEX offset stays right).
std::vector<uint8_t> WithIndexPayload(const std::vector<uint8_t>& payload) {
  auto bytes = ValidFileV2();
  const auto at = RecordOffsets(bytes, BbaDemuxEventType::kIndex);
  const auto end = RecordOffsets(bytes, BbaDemuxEventType::kEnd);
  if (at.empty() || end.empty()) return {};
  const auto record = records::MakeControlRecord(BbaControlType::kIndex, payload.data(), payload.size());
  std::vector<uint8_t> out(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(at[0]));
  out.insert(out.end(), record.begin(), record.end());
  out.insert(out.end(), bytes.begin() + static_cast<std::ptrdiff_t>(end[0]), bytes.end());
  return out;
}

// The valid stream's units in a version-2 file after `edit`.
std::vector<uint8_t> V2WithUnits(const std::function<void(std::vector<BbaAccessUnit>&)>& edit, const std::vector<uint8_t>& head) {
  BbaFile file;
  auto h = ParseBbaHeader(head.data(), head.size());
  if (!h.ok()) return {};
  file.header = *h;
  for (auto& u : ValidUnits()) file.units.push_back({u.frame_number, u.intra, u.bytes});
  edit(file.units);
  return SerializeBbaFile(file);
}

std::vector<NegCase> EdgeNegativeCases() {
  std::vector<NegCase> n;
  n.push_back({"header_bytes_after_padding.bba", "corrupt", "bytes after the header's padding", "HEAD: one byte after the padding", [] {
                 auto head = ValidHead();
                 head.push_back(0);
                 return Container(head, ValidUnits());
               }});
  n.push_back({"header_padding_nonzero.bba", "corrupt", "non-zero padding after the header", "HEAD: a padding bit 1", [] {
                 RawHeader h;
                 auto head = h.Bytes();  // 2 bones, no muscles: the last byte holds padding
                 head.back() = static_cast<uint8_t>(head.back() | 1u);
                 return Container(head, ValidUnits());
               }});
  n.push_back({"header_ue_over_2_32.bba", "corrupt", "Exp-Golomb value over 2^32-2", "intra_period ue(v) = 2^32 - 1 (32 leading zeros)", [] {
                 // the header of RawHeader with intra_period written as 32 zeros, 1, 32 zeros
                 RawHeader h;
                 BitWriter w;
                 w.WriteBits(h.version, 8);
                 WriteF64(w, 30.0);
                 w.WriteBits(h.mode, 2);
                 w.WriteBits(h.quant, 5);
                 w.WriteBits(h.order, 2);
                 w.WriteBits(0, 32);
                 w.WriteBit(true);
                 w.WriteBits(0, 32);
                 w.AlignZero();
                 w.WriteBits(0, 32);
                 return Container(w.TakeBytes(), ValidUnits());
               }});
  n.push_back({"kfi_ue_33_zeros.bba", "corrupt", "more than 32 leading zeros", "KeyFrameIndex with 33 leading zeros", [] {
                 auto u = ValidUnits();
                 BitWriter w;
                 w.WriteBit(false);
                 w.WriteBits(0, 32);
                 w.WriteBits(0, 8);
                 w.WriteBit(true);
                 w.AlignZero();
                 u[1].bytes = w.TakeBytes();
                 return Container(ValidHead(), u);
               }});
  n.push_back({"stuffing_bit_missing.bba", "corrupt", "zero-run stuffing error", "stuffing_zero_run.bba with its stuffing bit set to 0", [] {
                 HandStream s = StuffedStream();
                 // the intra unit: 80 fixed-length bits (flag, KeyFrameIndex, 3-bone mask,
                 // value_coding), then the segment; the stuffing bit is the first 1 after 22 zeros
                 auto& bytes = s.units[0].bytes;
                 auto bit = [&](size_t i) { return (bytes[i / 8] >> (7 - i % 8)) & 1; };
                 int zeros = 0;
                 for (size_t i = 80; i < bytes.size() * 8; ++i) {
                   if (zeros == 22) {
                     if (bit(i)) bytes[i / 8] = static_cast<uint8_t>(bytes[i / 8] & ~(0x80u >> (i % 8)));
                     break;
                   }
                   zeros = bit(i) ? 0 : zeros + 1;
                 }
                 return s.Bytes();
               }});
  n.push_back({"v2_intra_flag_mismatch.bba", "corrupt", "the unit's intra flag differs from its container record's",
               "an intra record whose unit's is_intra bit is 0", [] {
                 return V2WithUnits([](std::vector<BbaAccessUnit>& u) { u[0].bytes[0] = static_cast<uint8_t>(u[0].bytes[0] & 0x7f); },
                                    ValidHead());
               }});
  n.push_back({"v2_predicted_flag_mismatch.bba", "corrupt", "the unit's intra flag differs from its container record's",
               "a predicted record whose unit's is_intra bit is 1", [] {
                 return V2WithUnits([](std::vector<BbaAccessUnit>& u) { u[2].bytes[0] = static_cast<uint8_t>(u[2].bytes[0] | 0x80); },
                                    ValidHead());
               }});
  // the valid stream has one intra unit, at byte offset o: INDEX = count 1, frame 0, offset o
  auto index_payload = [](int extra_count, int extra_bytes, bool cut_entry) {
    const auto bytes = ValidFileV2();
    const auto intra = RecordOffsets(bytes, BbaDemuxEventType::kUnit);
    std::vector<uint8_t> p;
    records::PutVarint(p, static_cast<uint64_t>(1 + extra_count));
    records::PutVarint(p, 0);
    records::PutVarint(p, intra.empty() ? 0 : intra[0]);
    if (cut_entry) p.push_back(1);  // the frame delta of a second entry, its offset missing
    for (int i = 0; i < extra_bytes; ++i) p.push_back(0);
    return WithIndexPayload(p);
  };
  n.push_back({"v2_index_bytes_after_entries.bba", "corrupt", "bytes after the last entry", "INDEX: a byte after its one entry",
               [index_payload] { return index_payload(0, 1, false); }});
  n.push_back({"v2_index_count_too_large.bba", "corrupt", "entries cannot fit in it", "INDEX: count 40, one entry",
               [index_payload] { return index_payload(39, 0, false); }});
  n.push_back({"v2_index_entry_cut.bba", "corrupt", "a malformed number", "INDEX: count 2, the second entry cut after its frame delta",
               [index_payload] { return index_payload(1, 0, true); }});
  n.push_back({"v2_index_wrong_offset.bba", "corrupt", "the INDEX record does not list the intra access units",
               "INDEX: the intra unit's offset off by one", [] {
                 const auto bytes = ValidFileV2();
                 const auto intra = RecordOffsets(bytes, BbaDemuxEventType::kUnit);
                 std::vector<uint8_t> p;
                 records::PutVarint(p, 1);
                 records::PutVarint(p, 0);
                 records::PutVarint(p, intra.empty() ? 1 : intra[0] + 1);
                 return WithIndexPayload(p);
               }});
  n.push_back({"v2_header_repeated_differs.bba", "unsupported", "a repeated HEADER record differs from the first",
               "a second, different HEADER record (intra_period 7, other ranges) after the first unit", [] {
                 auto bytes = ValidFileV2();
                 const auto units = RecordOffsets(bytes, BbaDemuxEventType::kUnit);
                 RawHeader h;
                 h.intra_period = 7;
                 const auto payload = h.Bytes();
                 const auto record = records::MakeControlRecord(BbaControlType::kHeader, payload.data(), payload.size());
                 if (units.size() < 2) return bytes;
                 bytes.insert(bytes.begin() + static_cast<std::ptrdiff_t>(units[1]), record.begin(), record.end());
                 return bytes;
               }});
  return n;
}

}  // namespace
}  // namespace bonestream::conformance
