// Generates the conformance streams (conformance/streams/) with their expected decoder output
// and the malformed streams of negative conformance (conformance/negative/).
//
//   generate_streams [CONFORMANCE_DIR]     (default: ./conformance)
//
// Every positive stream is made through the project's encoders (BbaEncoder with
// keep_masks = true and hand-made frames, FbaEncoder) and then checked: the syntax features it
// was made for must appear in the stream itself (header and unit headers read back), decoded
// values must match the source within half a quantization step, interpolated frames must
// match an independent slerp (GLM). Negative streams are written bit by bit where the encoders
// would never produce them; each must fail with its listed error. See conformance/README.md.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <glm/gtc/quaternion.hpp>
#include <iostream>
#include <numbers>
#include <random>

#include "bonestream/codec/bap_table.hpp"
#include "bonestream/codec/bba_container.hpp"
#include "bonestream/codec/bba_demuxer.hpp"
#include "bonestream/codec/bba_stream.hpp"
#include "bonestream/codec/bit_reader.hpp"
#include "bonestream/codec/bit_writer.hpp"
#include "bonestream/codec/crc32.hpp"
#include "bonestream/codec/euler.hpp"
#include "bonestream/codec/fba_stream.hpp"
#include "bonestream/codec/file_io.hpp"
#include "bonestream/codec/quantizer.hpp"
#include "conformance_common.hpp"
#include "generate_cases.hpp"
#include "generate_fba_streams.hpp"
#include "generate_mp4_streams.hpp"

namespace bonestream::conformance {
namespace {

using namespace codec;
namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------
// Helpers for positive streams.

constexpr std::array<double, kBbaClasses> kSteps = {1e-3, 1e-4, 1e-3, 1e-3, 1e-4, 1e-3, 1e-3, 1e-3, 1e-3};

BbaHeader MakeHeader(const std::vector<uint16_t>& bone_ids, int q = 1, uint32_t intra_period = 30, int order = 1,
                     const std::vector<uint16_t>& muscle_ids = {}) {
  BbaHeader h;
  h.frame_rate = 30.0;
  h.quant = q;
  h.intra_period = intra_period;
  h.prediction_order = order;
  h.step = kSteps;
  for (uint16_t id : bone_ids) h.bones.push_back({id, 0});
  for (uint16_t id : muscle_ids) h.muscles.push_back({id});
  return h;
}

std::vector<uint16_t> Ids(int n, int first = 0) {
  std::vector<uint16_t> v;
  for (int i = 0; i < n; ++i) v.push_back(static_cast<uint16_t>(first + i));
  return v;
}

BbaSourceFrame Frame(const BbaHeader& h, uint32_t number) {
  BbaSourceFrame f;
  f.frame_number = number;
  f.bones.assign(h.bones.size(), BoneValues{});
  f.muscles.assign(h.muscles.size(), MuscleValues{});
  return f;
}

// A smooth, deterministic value for component c of bone b at frame n.
double Smooth(int b, int c, uint32_t n) {
  const double amp = (c >= kRa && c <= kRc) || c == kSoAngle ? 0.8 : 0.25;
  return amp * std::sin(0.21 * static_cast<double>(n) + 0.7 * b + 1.3 * c) + 0.01 * c;
}

Result<std::vector<uint8_t>> EncodeFile(BbaHeader h, const std::vector<BbaSourceFrame>& frames, BbaEncoderOptions options,
                                        BbaEncodeStats* stats = nullptr) {
  BbaEncoder enc(options);
  BS_ASSIGN_OR_RETURN(auto units, enc.Encode(&h, frames));
  if (stats) *stats = enc.stats();
  BbaFile file;
  file.header = h;
  file.units = std::move(units);
  return SerializeBbaFile(file);
}

BbaEncoderOptions Keep(bool header_ranges_only = false) {
  BbaEncoderOptions o;
  o.keep_masks = true;
  o.header_ranges_only = header_ranges_only;
  return o;
}

// Decoded key frames must be within half a level step of the source (angles modulo 2 pi).
Status CheckAgainstSource(const BbaHeader& h, const std::vector<BbaSourceFrame>& src, const std::vector<BbaDecodedFrame>& out,
                          bool exact = false) {
  size_t j = 0;
  for (const auto& s : src) {
    while (j < out.size() && out[j].frame_number != s.frame_number) ++j;
    if (j == out.size() || out[j].interpolated) return MakeError(ErrorCode::kCorrupt, "source frame " + std::to_string(s.frame_number) + " not decoded");
    for (const auto& e : s.mask.bones) {
      for (int c = 0; c < kBoneComponents; ++c) {
        if (!(e.mask & (1u << c))) continue;
        double d = out[j].bones[e.bone][static_cast<size_t>(c)] - s.bones[e.bone][static_cast<size_t>(c)];
        if ((c >= kRa && c <= kRc) || c == kSoAngle) d = std::remainder(d, 2 * std::numbers::pi);
        const double tol = exact ? 0.0 : h.BoneLevelStep(e.bone, c) * 0.5 + 1e-12;
        if (std::fabs(d) > tol) {
          return MakeError(ErrorCode::kCorrupt, "frame " + std::to_string(s.frame_number) + " bone " + std::to_string(e.bone) +
                                                    " component " + std::to_string(c) + " off by " + FormatDouble(d));
        }
      }
    }
  }
  return Status::Ok();
}

Result<std::vector<BbaDecodedFrame>> DecodeAll(const std::vector<uint8_t>& bytes) {
  BS_ASSIGN_OR_RETURN(BbaFile file, ParseBbaFile(bytes.data(), bytes.size(), "generated"));
  return DecodeBbaUnits(file, 0);
}

// An independent rotation (GLM) of three Euler angles in a Shoemake order, from the order's
// name: static "ABCs": R = R_C R_B R_A; rotating "ABCr": R = R_A R_B R_C.
glm::dquat GlmEuler(const std::array<double, 3>& a, int order) {
  const std::string name = EulerOrderName(order);
  auto axis = [](char c) { return c == 'X' ? glm::dvec3(1, 0, 0) : c == 'Y' ? glm::dvec3(0, 1, 0) : glm::dvec3(0, 0, 1); };
  const glm::dquat ra = glm::angleAxis(a[0], axis(name[0]));
  const glm::dquat rb = glm::angleAxis(a[1], axis(name[1]));
  const glm::dquat rc = glm::angleAxis(a[2], axis(name[2]));
  return name[3] == 's' ? rc * rb * ra : ra * rb * rc;
}

// Interpolated frames must equal the shortest-arc slerp of the bracketing key frames'
// rotations (compared as rotation matrices) and the lerp of the translation.
Status CheckInterpolation(const BbaHeader& h, const std::vector<BbaDecodedFrame>& out) {
  int checked = 0;
  for (size_t i = 0; i < out.size(); ++i) {
    if (!out[i].interpolated) continue;
    size_t a = i, b = i;
    while (out[a].interpolated) --a;
    while (out[b].interpolated) ++b;
    const double t = static_cast<double>(out[i].frame_number - out[a].frame_number) /
                     static_cast<double>(out[b].frame_number - out[a].frame_number);
    for (size_t bone = 0; bone < h.bones.size(); ++bone) {
      const auto& A = out[a].bones[bone];
      const auto& B = out[b].bones[bone];
      const auto& V = out[i].bones[bone];
      const int order = h.bones[bone].rotation_order;
      glm::dquat qa = GlmEuler({A[kRa], A[kRb], A[kRc]}, order);
      glm::dquat qb = GlmEuler({B[kRa], B[kRb], B[kRc]}, order);
      if (glm::dot(qa, qb) < 0) qb = -qb;
      const glm::dmat3 want = glm::mat3_cast(glm::slerp(qa, qb, t));
      const glm::dmat3 got = glm::mat3_cast(GlmEuler({V[kRa], V[kRb], V[kRc]}, order));
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) {
          if (std::fabs(want[c][r] - got[c][r]) > 1e-9) {
            return MakeError(ErrorCode::kCorrupt, "interpolated frame " + std::to_string(out[i].frame_number) + " bone " +
                                                      std::to_string(bone) + " (order " + EulerOrderName(order) + ") is not the slerp");
          }
        }
      }
      for (int c = kTx; c <= kTz; ++c) {
        if (std::fabs(V[c] - (A[c] + (B[c] - A[c]) * t)) > 1e-12) return MakeError(ErrorCode::kCorrupt, "translation is not the lerp");
      }
      ++checked;
    }
  }
  if (checked == 0) return MakeError(ErrorCode::kCorrupt, "no interpolated frame to check");
  return Status::Ok();
}

// ---------------------------------------------------------------------------------------
// Positive cases.

const char* kComponentNames[kBoneComponents] = {"tx", "ty", "tz", "ra", "rb", "rc", "sx", "sy",
                                                "sz", "sox", "soy", "soz", "soangle", "cx", "cy", "cz"};

std::string Hex4(unsigned v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%04x", v & 0xffffu);
  return buf;
}

Result<Made> BoneComponent(int c) {
  BbaHeader h = MakeHeader({7});
  std::vector<BbaSourceFrame> frames;
  for (uint32_t n = 0; n < 6; ++n) {
    BbaSourceFrame f = Frame(h, n);
    f.bones[0][static_cast<size_t>(c)] = Smooth(0, c, n);
    f.mask.bones.push_back({0, static_cast<BoneMask>(1u << c)});
    frames.push_back(f);
  }
  Made m;
  BS_ASSIGN_OR_RETURN(m.bytes, EncodeFile(h, frames, Keep()));
  BS_ASSIGN_OR_RETURN(auto out, DecodeAll(m.bytes));
  BS_RETURN_IF_ERROR(CheckAgainstSource(h, frames, out));
  m.required = {"components=" + Hex4(1u << c), "bones=1", "mask_repeat"};
  return m;
}

Result<Made> BoneGroups() {
  // sparse IDs; bone g carries group g complete, the last bone all 16 components (21 bits)
  BbaHeader h = MakeHeader({3, 64, 511, 900, 1023, 0});
  std::vector<BbaSourceFrame> frames;
  for (uint32_t n = 0; n < 8; ++n) {
    BbaSourceFrame f = Frame(h, n);
    for (int g = 0; g < kBoneGroups; ++g) {
      BoneMask mask = 0;
      for (int c = kGroupFirst[static_cast<size_t>(g)]; c < kGroupFirst[static_cast<size_t>(g)] + kGroupSize[static_cast<size_t>(g)]; ++c) {
        f.bones[static_cast<size_t>(g)][static_cast<size_t>(c)] = Smooth(g, c, n);
        mask = static_cast<BoneMask>(mask | (1u << c));
      }
      f.mask.bones.push_back({static_cast<uint16_t>(g), mask});
    }
    for (int c = 0; c < kBoneComponents; ++c) f.bones[5][static_cast<size_t>(c)] = Smooth(5, c, n);
    f.mask.bones.push_back({5, kAllBoneComponents});
    frames.push_back(f);
  }
  Made m;
  BS_ASSIGN_OR_RETURN(m.bytes, EncodeFile(h, frames, Keep()));
  BS_ASSIGN_OR_RETURN(auto out, DecodeAll(m.bytes));
  BS_RETURN_IF_ERROR(CheckAgainstSource(h, frames, out));
  m.required = {"components=ffff", "full_groups=31", "bones=6"};
  return m;
}

Result<Made> MaskRepeatChange() {
  BbaHeader h = MakeHeader({10, 20});
  const std::vector<std::vector<BoneMaskEntry>> masks = {
      {{0, 0x3}, {1, 0x8}}, {{0, 0x3}, {1, 0x8}}, {{0, 0x3}, {1, 0x8}}, {{0, 0x1}}, {{0, 0x1}}, {{1, 0x8}}, {{0, 0x3}, {1, 0x8}}};
  std::vector<BbaSourceFrame> frames;
  for (uint32_t n = 0; n < masks.size(); ++n) {
    BbaSourceFrame f = Frame(h, n);
    for (int b = 0; b < 2; ++b) {
      for (int c = 0; c < kBoneComponents; ++c) f.bones[static_cast<size_t>(b)][static_cast<size_t>(c)] = Smooth(b, c, n);
    }
    f.mask.bones = masks[n];
    frames.push_back(f);
  }
  Made m;
  BS_ASSIGN_OR_RETURN(m.bytes, EncodeFile(h, frames, Keep()));
  BS_ASSIGN_OR_RETURN(auto out, DecodeAll(m.bytes));
  BS_RETURN_IF_ERROR(CheckAgainstSource(h, frames, out));
  // a value outside a P frame's mask holds its last decoded value
  if (out[4].bones[1][kRa] != out[2].bones[1][kRa]) return MakeError(ErrorCode::kCorrupt, "an unmasked value did not hold");
  m.required = {"mask_repeat", "p_mask_explicit"};
  return m;
}

Result<Made> KeyframeSlerp() {
  BbaHeader h = MakeHeader({0});
  const std::vector<uint32_t> numbers = {0, 3, 4, 8};
  const std::vector<double> angle = {0.0, 0.9, 1.0, 0.2};
  std::vector<BbaSourceFrame> frames;
  for (size_t i = 0; i < numbers.size(); ++i) {
    BbaSourceFrame f = Frame(h, numbers[i]);
    f.bones[0][kRa] = angle[i];
    f.bones[0][kTx] = 0.1 * static_cast<double>(i);
    f.mask.bones.push_back({0, static_cast<BoneMask>((1u << kRa) | (1u << kTx))});
    frames.push_back(f);
  }
  Made m;
  BS_ASSIGN_OR_RETURN(m.bytes, EncodeFile(h, frames, Keep()));
  BS_ASSIGN_OR_RETURN(auto out, DecodeAll(m.bytes));
  BS_RETURN_IF_ERROR(CheckAgainstSource(h, frames, out));
  BS_RETURN_IF_ERROR(CheckInterpolation(h, out));
  // one axis (XYZs, only the first angle): the slerp is the linear interpolation of the angle
  for (size_t i = 0; i < out.size(); ++i) {
    if (!out[i].interpolated) continue;
    size_t a = i, b = i;
    while (out[a].interpolated) --a;
    while (out[b].interpolated) ++b;
    const double t = static_cast<double>(out[i].frame_number - out[a].frame_number) / (out[b].frame_number - out[a].frame_number);
    const double want = out[a].bones[0][kRa] + t * (out[b].bones[0][kRa] - out[a].bones[0][kRa]);
    if (std::fabs(out[i].bones[0][kRa] - want) > 1e-9) return MakeError(ErrorCode::kCorrupt, "single-axis slerp is not the angle lerp");
  }
  m.required = {"key_frame_index", "interpolated=5", "frames=9"};
  return m;
}

Result<Made> RotationOrders() {
  BbaHeader h = MakeHeader(Ids(24, 100), 1, 0);
  for (int o = 0; o < 24; ++o) h.bones[static_cast<size_t>(o)].rotation_order = static_cast<uint8_t>(o);
  const std::vector<uint32_t> numbers = {0, 3, 7, 8};
  std::vector<BbaSourceFrame> frames;
  for (uint32_t n : numbers) {
    BbaSourceFrame f = Frame(h, n);
    for (int b = 0; b < 24; ++b) {
      for (int c = kRa; c <= kRc; ++c) f.bones[static_cast<size_t>(b)][static_cast<size_t>(c)] = 0.5 * Smooth(b, c, 3 * n);
      f.mask.bones.push_back({static_cast<uint16_t>(b), static_cast<BoneMask>(0x38)});
    }
    frames.push_back(f);
  }
  Made m;
  BS_ASSIGN_OR_RETURN(m.bytes, EncodeFile(h, frames, Keep()));
  BS_ASSIGN_OR_RETURN(auto out, DecodeAll(m.bytes));
  BS_RETURN_IF_ERROR(CheckAgainstSource(h, frames, out));
  BS_RETURN_IF_ERROR(CheckInterpolation(h, out));
  m.required = {"rotation_orders=24", "key_frame_index", "interpolated=5"};
  return m;
}

Result<Made> Muscles() {
  BbaHeader h = MakeHeader({5}, 1, 30, 1, {0, 1023});
  std::vector<BbaSourceFrame> frames;
  for (uint32_t n = 0; n < 9; ++n) {
    BbaSourceFrame f = Frame(h, n);
    const int ncp = n < 5 ? 4 : 5, nk = n < 5 ? 7 : 8;
    MuscleValues& m0 = f.muscles[0];
    for (int i = 0; i < 3 * ncp; ++i) m0.control_points.push_back(0.05 * std::sin(0.4 * n + i));
    for (int i = 0; i < ncp; ++i) m0.weights.push_back(0.1 * std::cos(0.3 * n + i));
    for (int i = 0; i < nk; ++i) m0.knots.push_back(0.01 * std::sin(0.2 * n + i));
    MuscleValues& m1 = f.muscles[1];
    m1.control_points.assign(6, 0.0);
    for (int i = 0; i < 2; ++i) m1.weights.push_back(0.2 * std::sin(0.5 * n + i));
    MuscleMask mm{ncp, nk, true, true, true};
    if (n == 1) mm = {ncp, nk, true, false, false};
    if (n == 2) mm = {ncp, nk, false, true, false};
    if (n == 3) mm = {ncp, nk, false, false, true};
    f.mask.muscles.push_back({0, mm});
    f.mask.muscles.push_back({1, {2, 0, false, true, false}});
    f.bones[0][kRb] = Smooth(0, kRb, n);
    f.mask.bones.push_back({0, static_cast<BoneMask>(1u << kRb)});
    frames.push_back(f);
  }
  Made m;
  BS_ASSIGN_OR_RETURN(m.bytes, EncodeFile(h, frames, Keep()));
  BS_ASSIGN_OR_RETURN(auto out, DecodeAll(m.bytes));
  BS_RETURN_IF_ERROR(CheckAgainstSource(h, frames, out));
  for (size_t i = 0; i < frames.size(); ++i) {
    const auto& src = frames[i].muscles[0];
    const auto& got = out[i].muscles[0];
    if (got.control_points.size() != src.control_points.size() || got.knots.size() != src.knots.size()) {
      return MakeError(ErrorCode::kCorrupt, "muscle counts not decoded");
    }
    for (size_t k = 0; k < src.knots.size(); ++k) {
      if (std::fabs(got.knots[k] - src.knots[k]) > h.LevelStep(kClassMuscleKnot)) {
        // knots not carried by this frame hold their previous values: check only carried ones
        if (frames[i].mask.muscles[0].mask.knots) return MakeError(ErrorCode::kCorrupt, "muscle knot off");
      }
    }
  }
  m.required = {"muscles=2", "muscle_control_points", "muscle_weights", "muscle_knots", "muscle_count_change", "p_mask_explicit",
                "units_intra=2"};
  return m;
}

Result<Made> IntraRefresh() {
  BbaHeader h = MakeHeader({1, 2}, 1, 4);
  std::vector<BbaSourceFrame> frames;
  for (uint32_t n = 0; n < 14; ++n) {
    BbaSourceFrame f = Frame(h, n);
    for (int b = 0; b < 2; ++b) {
      for (int c : {kTx, kRa, kRc}) f.bones[static_cast<size_t>(b)][static_cast<size_t>(c)] = Smooth(b, c, n);
      f.mask.bones.push_back({static_cast<uint16_t>(b), static_cast<BoneMask>((1u << kTx) | (1u << kRa) | (1u << kRc))});
    }
    frames.push_back(f);
  }
  Made m;
  BS_ASSIGN_OR_RETURN(m.bytes, EncodeFile(h, frames, Keep()));
  BS_ASSIGN_OR_RETURN(auto out, DecodeAll(m.bytes));
  BS_RETURN_IF_ERROR(CheckAgainstSource(h, frames, out));
  m.required = {"intra_period=4", "units_intra=4", "units_predicted=10"};
  return m;
}

// value_coding 0 (forced: header ranges only), 1 (per-value ranges win: every value moves at
// its own, very different constant speed) and 2 (magnitude classes win: large random jumps).
Result<Made> ValueCoding(int coding) {
  BbaHeader h = MakeHeader(Ids(4), 1, 0);
  std::mt19937 rng(1234 + coding);
  std::vector<BbaSourceFrame> frames;
  const double step = h.QStep(kClassTranslation);
  for (uint32_t n = 0; n < 40; ++n) {
    BbaSourceFrame f = Frame(h, n);
    for (int b = 0; b < 4; ++b) {
      for (int c = kTx; c <= kTz; ++c) {
        double v;
        if (coding == 1) {
          const double speed = (b * 3 + c - 6) * 80.0;  // levels per frame
          v = step * (speed * n + static_cast<double>(rng() % 3));
        } else if (coding == 2) {
          v = step * (static_cast<double>(rng() % 2000001) - 1000000.0);
        } else {
          v = Smooth(b, c, n);
        }
        f.bones[static_cast<size_t>(b)][static_cast<size_t>(c)] = v;
      }
      f.mask.bones.push_back({static_cast<uint16_t>(b), 0x7});
    }
    frames.push_back(f);
  }
  Made m;
  BS_ASSIGN_OR_RETURN(m.bytes, EncodeFile(h, frames, Keep(coding == 0)));
  BS_ASSIGN_OR_RETURN(auto out, DecodeAll(m.bytes));
  BS_RETURN_IF_ERROR(CheckAgainstSource(h, frames, out));
  m.required = {"value_coding=" + std::to_string(coding)};
  return m;
}

Result<Made> Escape() {
  BbaHeader h = MakeHeader({0}, 1, 0);
  std::vector<BbaSourceFrame> frames;
  const double step = h.QStep(kClassTranslation);
  for (uint32_t n = 0; n < 400; ++n) {
    BbaSourceFrame f = Frame(h, n);
    // residuals of +-1 level, and one jump of 50000 levels at frame 200 (beyond every range)
    f.bones[0][kTx] = step * ((n % 2 ? 1.0 : 0.0) + (n >= 200 ? 50000.0 : 0.0));
    f.mask.bones.push_back({0, 0x1});
    frames.push_back(f);
  }
  Made m;
  BbaEncodeStats stats;
  BS_ASSIGN_OR_RETURN(m.bytes, EncodeFile(h, frames, Keep(true), &stats));
  if (stats.escapes == 0) return MakeError(ErrorCode::kCorrupt, "the escape stream has no escape");
  BS_ASSIGN_OR_RETURN(auto out, DecodeAll(m.bytes));
  BS_RETURN_IF_ERROR(CheckAgainstSource(h, frames, out));
  m.required = {"value_coding=0", "frames=400"};
  return m;
}

Result<Made> Quant(int q) {
  BbaHeader h = MakeHeader({0, 1}, q, 10);
  std::vector<BbaSourceFrame> frames;
  for (uint32_t n = 0; n < 12; ++n) {
    BbaSourceFrame f = Frame(h, n);
    for (int b = 0; b < 2; ++b) {
      for (int c : {kTy, kRb, kSz, kCx}) {
        double v = Smooth(b, c, n);
        if (q == 0) v = std::round(v / h.QStep(ClassOfBoneComponent(c))) * h.QStep(ClassOfBoneComponent(c));  // source precision
        f.bones[static_cast<size_t>(b)][static_cast<size_t>(c)] = v;
      }
      f.mask.bones.push_back({static_cast<uint16_t>(b), static_cast<BoneMask>((1u << kTy) | (1u << kRb) | (1u << kSz) | (1u << kCx))});
    }
    frames.push_back(f);
  }
  Made m;
  BS_ASSIGN_OR_RETURN(m.bytes, EncodeFile(h, frames, Keep()));
  BS_ASSIGN_OR_RETURN(auto out, DecodeAll(m.bytes));
  BS_RETURN_IF_ERROR(CheckAgainstSource(h, frames, out, q == 0));
  m.required = {"q=" + std::to_string(q)};
  return m;
}

// Header version 2 with per-bone step shifts (SPEC.md §4.1): bone 1's rotations and scales
// are on a grid 2^5 times coarser than bone 0's; translations are not shifted.
Result<Made> BoneStepShift() {
  BbaHeader h = MakeHeader({0, 1}, 1, 10);
  h.bone_step_shift = {0, 5};
  std::vector<BbaSourceFrame> frames;
  for (uint32_t n = 0; n < 12; ++n) {
    BbaSourceFrame f = Frame(h, n);
    for (int b = 0; b < 2; ++b) {
      for (int c : {kTx, kRa, kRc, kSy}) f.bones[static_cast<size_t>(b)][static_cast<size_t>(c)] = Smooth(b, c, n);
      f.mask.bones.push_back({static_cast<uint16_t>(b), static_cast<BoneMask>((1u << kTx) | (1u << kRa) | (1u << kRc) | (1u << kSy))});
    }
    frames.push_back(f);
  }
  Made m;
  BS_ASSIGN_OR_RETURN(m.bytes, EncodeFile(h, frames, Keep()));
  BS_ASSIGN_OR_RETURN(auto out, DecodeAll(m.bytes));
  BS_RETURN_IF_ERROR(CheckAgainstSource(h, frames, out));
  // read back: bone 1's rotation values are whole multiples of 32 rotation steps, and some
  // are not multiples of 64 (the shift is 5, not more)
  const double coarse = 32 * h.QStep(kClassRotation);
  bool odd = false;
  for (const auto& fr : out) {
    const double k = fr.bones[1][kRa] / coarse;
    if (std::fabs(k - std::round(k)) > 1e-9) return MakeError(ErrorCode::kCorrupt, "bone 1's rotation is not on its shifted grid");
    odd = odd || std::fmod(std::fabs(std::round(k)), 2.0) == 1.0;
  }
  if (!odd) return MakeError(ErrorCode::kCorrupt, "bone 1's rotation levels are all even: the grid may be coarser than 2^5");
  m.required = {"header_version=2", "bone_step_shift_max=5"};
  return m;
}

Result<Made> PredictionOrder2() {
  BbaHeader h = MakeHeader({0, 1}, 1, 0, 2);
  std::vector<BbaSourceFrame> frames;
  for (uint32_t n = 0; n < 20; ++n) {
    BbaSourceFrame f = Frame(h, n);
    f.bones[0][kTx] = 0.01 * n;                  // a ramp: order-2 residuals are 0
    f.bones[0][kRa] = 0.002 * n * n;             // a parabola: constant order-2 residuals
    f.bones[1][kSoAngle] = Smooth(1, kSoAngle, n);
    f.bones[1][kSoY] = 1.0;
    f.mask.bones.push_back({0, static_cast<BoneMask>((1u << kTx) | (1u << kRa))});
    f.mask.bones.push_back({1, static_cast<BoneMask>((1u << kSoY) | (1u << kSoAngle))});
    frames.push_back(f);
  }
  Made m;
  BS_ASSIGN_OR_RETURN(m.bytes, EncodeFile(h, frames, Keep()));
  BS_ASSIGN_OR_RETURN(auto out, DecodeAll(m.bytes));
  BS_RETURN_IF_ERROR(CheckAgainstSource(h, frames, out));
  m.required = {"order=2"};
  return m;
}

Result<Made> Bones1024() {
  BbaHeader h = MakeHeader(Ids(1024), 1, 0);
  for (size_t b = 0; b < 1024; ++b) h.bones[b].rotation_order = static_cast<uint8_t>((b * 7) % 24);
  std::vector<BbaSourceFrame> frames;
  for (uint32_t n = 0; n < 3; ++n) {
    BbaSourceFrame f = Frame(h, n);
    for (int b = 0; b < 1024; ++b) {
      f.bones[static_cast<size_t>(b)][kRa] = std::round(Smooth(b, kRa, n) * 100.0) / 100.0;
      f.mask.bones.push_back({static_cast<uint16_t>(b), static_cast<BoneMask>(1u << kRa)});
    }
    frames.push_back(f);
  }
  Made m;
  BS_ASSIGN_OR_RETURN(m.bytes, EncodeFile(h, frames, Keep()));
  BS_ASSIGN_OR_RETURN(auto out, DecodeAll(m.bytes));
  BS_RETURN_IF_ERROR(CheckAgainstSource(h, frames, out));
  m.required = {"bones=1024", "rotation_orders=24"};
  return m;
}

Result<Made> DctPartial(bool with_mask_change) {
  BbaHeader h = MakeHeader({0, 1, 2}, 4, 32);
  h.mode = BbaCodingMode::kDct;
  std::vector<BbaSourceFrame> frames;
  for (uint32_t n = 0; n < 37; ++n) {
    BbaSourceFrame f = Frame(h, n);
    for (int b = 0; b < 3; ++b) {
      for (int c : {kTx, kRa, kRb, kRc}) f.bones[static_cast<size_t>(b)][static_cast<size_t>(c)] = Smooth(b, c, n);
      const bool carry = !with_mask_change || b != 2 || (n >= 16 && n < 32);
      if (carry) f.mask.bones.push_back({static_cast<uint16_t>(b), static_cast<BoneMask>((1u << kTx) | 0x38)});
    }
    frames.push_back(f);
  }
  Made m;
  BS_ASSIGN_OR_RETURN(m.bytes, EncodeFile(h, frames, Keep()));
  BS_ASSIGN_OR_RETURN(auto out, DecodeAll(m.bytes));
  if (out.size() != frames.size()) return MakeError(ErrorCode::kCorrupt, "DCT stream lost frames");
  m.required = {"mode=dct", "frames=37", "units_intra=2", "units_predicted=1"};
  return m;
}

// FBA: group 1 complete (mask type 3), group 2 partly (type 1), the rest absent (type 0); a
// mask change mid-sequence (a new intra frame); missing frames (skip_frames).
Result<Made> Fba(int q, int intra_period, bool gaps) {
  BapSequence seq;
  seq.fps = 25;
  const double amp = q == 0 ? 0.08 : 1.0;  // bap_quant 0 carries at most +-1860 raw units
  for (int n = 0; n < 16; ++n) {
    if (gaps && (n == 10 || n == 11)) continue;
    BapFrame f;
    f.number = n;
    int j = 0;
    for (int b : BapGroup(1)) f.set(b, static_cast<int32_t>(amp * 20000 * std::sin(0.3 * n + j++)));
    int k = 0;
    for (int b : BapGroup(2)) {
      if (k++ % 2 == 0 || n >= 8) f.set(b, static_cast<int32_t>(amp * 15000 * std::cos(0.2 * n + k)));
    }
    if (n >= 5) {
      for (int b : BapGroup(5)) f.set(b, static_cast<int32_t>(amp * 9000 * std::sin(0.25 * n + b)));
    }
    seq.frames.push_back(f);
  }
  FbaEncodeOptions o;
  o.quant = q;
  o.intra_period = intra_period;
  FbaEncoder enc(o);
  BS_ASSIGN_OR_RETURN(FbaEncoded e, enc.Encode(seq));
  FbaDecoder dec;
  BS_ASSIGN_OR_RETURN(FbaDecoded d, dec.Decode(e.bytes));
  if (d.frames != e.recon) return MakeError(ErrorCode::kCorrupt, "FBA decode differs from the encoder's reconstruction");
  Made m;
  m.bytes = e.bytes;
  m.required = {"fba", "q=" + std::to_string(q), "mask_type=0", "mask_type=1", "mask_type=3"};
  if (gaps) m.required.push_back("skip_frames");
  return m;
}

// FBA with FAPs (SPEC-FBA §9): a viseme and an expression (FAP 1, 2), low-level FAPs of
// groups 2 (some: mask type 1) and 9 (all: type 3), a FAP mask change (intra plane) and
// skipped frames; with BAPs (fba_object_mask 3) or without (mask 1).
Result<Made> FbaFaces(int fap_quant, bool with_body) {
  FapSequence face;
  face.fps = 25;
  BapSequence body;
  body.fps = 25;
  for (int n = 0; n < 14; ++n) {
    if (n == 6 || n == 7) continue;
    FapFrame f;
    f.number = n;
    f.mask[0] = f.mask[1] = 1;
    f.viseme = {n % 15, (n + 4) % 15, (n * 9) % 64, n % 2};
    f.expression = {n % 7, (n * 5) % 64, (n + 3) % 7, 63 - (n * 4) % 64, n == 0 ? 1 : 0, (n / 3) % 2};
    for (int k : {3, 4, 5, 8, 12}) {
      f.mask[static_cast<size_t>(k - 1)] = 1;
      f.value[static_cast<size_t>(k - 1)] = static_cast<int32_t>(300 * std::sin(0.4 * n + k));
    }
    if (n >= 9) {
      for (int k = 61; k <= 64; ++k) {
        f.mask[static_cast<size_t>(k - 1)] = 1;
        f.value[static_cast<size_t>(k - 1)] = static_cast<int32_t>(200 * std::cos(0.3 * n + k));
      }
    }
    face.frames.push_back(f);
    if (with_body && n % 2 == 0) {
      BapFrame b;
      b.number = n;
      for (int bap : BapGroup(1)) b.set(bap, static_cast<int32_t>(20000 * std::sin(0.3 * n + bap)));
      body.frames.push_back(b);
    }
  }
  FbaEncodeOptions o;
  o.fap_quant = fap_quant;
  BS_ASSIGN_OR_RETURN(FbaEncoded e, with_body ? FbaEncoder(o).Encode(face, body) : FbaEncoder(o).Encode(face));
  BS_ASSIGN_OR_RETURN(FbaDecoded d, FbaDecoder().Decode(e.bytes));
  if (d.face_frames != e.face_recon || d.frames != e.recon) {
    return MakeError(ErrorCode::kCorrupt, "FBA FAP decode differs from the encoder's reconstruction");
  }
  Made m;
  m.bytes = e.bytes;
  m.required = {"fba", "fap_quant=" + std::to_string(fap_quant), "viseme", "expression", "fap_mask_type=1", "fap_mask_type=3",
                "skip_frames", "object_mask=" + std::string(with_body ? "3" : "1")};
  return m;
}

#include "generate_fast_coder_streams.hpp"  // rANS profile streams (SPEC.md §10)

std::vector<Case> PositiveCases() {
  std::vector<Case> cases;
  for (int c = 0; c < kBoneComponents; ++c) {
    char name[64];
    std::snprintf(name, sizeof name, "bone_component_%02d_%s.bba", c, kComponentNames[c]);
    cases.push_back({name, std::string("bone mask: component flag ") + kComponentNames[c] + " alone (and its group flag); 1 bone",
                     [c] { return BoneComponent(c); }});
  }
  cases.push_back({"bone_groups.bba", "every group flag with all its components; the 21-bit mask; sparse boneIDs 0..1023", BoneGroups});
  cases.push_back({"mask_repeat_change.bba", "mask-repeat flag; explicit P-frame mask change; unmasked values hold", MaskRepeatChange});
  cases.push_back({"keyframe_slerp.bba", "KeyFrameIndex > 0; interpolation (lerp translation, slerp rotation)", KeyframeSlerp});
  cases.push_back({"rotation_orders_24.bba", "all 24 rotationOrders in the ID set; interpolation per order", RotationOrders});
  cases.push_back({"muscles.bba", "muscle entries: counts, control-point / weight / knot flags and values; count change (new intra)", Muscles});
  cases.push_back({"intra_refresh.bba", "intra_period: intra refresh every 4 frames; random access at each intra unit", IntraRefresh});
  cases.push_back({"value_coding_0.bba", "value_coding 0 (class ranges of the header)", [] { return ValueCoding(0); }});
  cases.push_back({"value_coding_1.bba", "value_coding 1 (per-value ranges in the intra frame)", [] { return ValueCoding(1); }});
  cases.push_back({"value_coding_2.bba", "value_coding 2 (magnitude classes)", [] { return ValueCoding(2); }});
  cases.push_back({"escape.bba", "ESC symbol + escape payload (residual beyond the range)", Escape});
  cases.push_back({"q0_lossless.bba", "Q = 0 (lossless: exact round trip)", [] { return Quant(0); }});
  cases.push_back({"q1.bba", "Q = 1", [] { return Quant(1); }});
  cases.push_back({"q31.bba", "Q = 31", [] { return Quant(31); }});
  cases.push_back({"prediction_order_2.bba", "prediction order 2 (linear extrapolation); scaleOrientation values", PredictionOrder2});
  cases.push_back({"bone_step_shift.bba", "header version 2: extension 2, per-bone step shifts (rotation and scale steps x 2^5 for one bone)", BoneStepShift});
  cases.push_back({"bones_1024.bba", "1024 bones (IDs 0..1023), 11-bit entry count", Bones1024});
  cases.push_back({"dct_partial_segment.bba", "DCT mode: 2 full segments + a partial one; intra segment refresh", [] { return DctPartial(false); }});
  cases.push_back({"dct_mask_change.bba", "DCT mode: the segment mask changes (a track enters and leaves)", [] { return DctPartial(true); }});
  cases.push_back({"fba_groups_mask_types.fba", "FBA: mask types 0/1/3, mask change -> intra plane, skip_frames", [] { return Fba(1, 0, true); }});
  cases.push_back({"fba_q31_intra_period.fba", "FBA: bap_quant 31, intra_period 4", [] { return Fba(31, 4, false); }});
  cases.push_back({"fba_q0.fba", "FBA: bap_quant 0 (lossless)", [] { return Fba(0, 0, false); }});
  cases.push_back({"fba_faces.fba", "FBA FAPs only: viseme, expression, low-level FAPs, mask types 1/3, FAP mask change, skip_frames; fap_quant 3",
                   [] { return FbaFaces(3, false); }});
  cases.push_back({"fba_face_body.fba", "FBA FAP+BAP (fba_object_mask 3): temporal fields on the FAP side, BAPs every other frame; fap_quant 1",
                   [] { return FbaFaces(1, true); }});
  AddFastCoderCases(cases);
  AddFbaReferenceCases(cases);
  AddMp4Cases<Case, Made>(&cases);
  return cases;
}

// ---------------------------------------------------------------------------------------
// Negative cases: bit-level writers mirroring SPEC.md, independent of the encoder.

void PutU32(std::vector<uint8_t>& out, uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out.push_back(static_cast<uint8_t>(v >> s));
}

void PutChunk(std::vector<uint8_t>& out, const std::string& tag, const std::vector<uint8_t>& payload) {
  out.insert(out.end(), tag.begin(), tag.end());
  PutU32(out, static_cast<uint32_t>(payload.size()));
  out.insert(out.end(), payload.begin(), payload.end());
  uint32_t crc = Crc32(reinterpret_cast<const uint8_t*>(tag.data()), 4);
  crc = Crc32(payload.data(), payload.size(), crc);
  PutU32(out, crc);
}

std::vector<uint8_t> Preamble() { return {0x89, 'B', 'B', 'A', '\r', '\n', 0x1A, '\n', 1, 0, 0, 0}; }

struct RawUnit {
  uint32_t frame_number;
  bool intra;
  std::vector<uint8_t> bytes;
};

// LEB128 (SPEC.md §2): 7 bits a byte, low first, high bit = more.
void PutVarint(std::vector<uint8_t>& out, uint64_t v) {
  while (v >= 0x80) {
    out.push_back(static_cast<uint8_t>(v | 0x80));
    v >>= 7;
  }
  out.push_back(static_cast<uint8_t>(v));
}

// UNIT payload: unit count, then per unit (frame delta << 1 | intra) and its size, all
// varints, then its bytes.
std::vector<uint8_t> UnitPayload(const std::vector<RawUnit>& units) {
  std::vector<uint8_t> p;
  PutVarint(p, units.size());
  uint32_t previous = 0;
  for (size_t i = 0; i < units.size(); ++i) {
    const auto& u = units[i];
    const uint64_t delta = i == 0 ? u.frame_number : u.frame_number - previous;
    PutVarint(p, (delta << 1) | (u.intra ? 1u : 0u));
    PutVarint(p, u.bytes.size());
    p.insert(p.end(), u.bytes.begin(), u.bytes.end());
    previous = u.frame_number;
  }
  return p;
}

std::vector<uint8_t> IndexPayload(const std::vector<RawUnit>& units) {
  std::vector<uint8_t> p;
  std::vector<std::pair<uint32_t, uint32_t>> e;
  for (size_t i = 0; i < units.size(); ++i) {
    if (units[i].intra) e.push_back({units[i].frame_number, static_cast<uint32_t>(i)});
  }
  PutU32(p, static_cast<uint32_t>(e.size()));
  for (auto [f, u] : e) {
    PutU32(p, f);
    PutU32(p, u);
  }
  return p;
}

std::vector<uint8_t> Container(const std::vector<uint8_t>& head, const std::vector<RawUnit>& units) {
  std::vector<uint8_t> out = Preamble();
  PutChunk(out, "HEAD", head);
  PutChunk(out, "UNIT", UnitPayload(units));
  PutChunk(out, "INDX", IndexPayload(units));
  PutChunk(out, "END ", {});
  return out;
}

void WriteF64(BitWriter& w, double v) {
  uint64_t u;
  std::memcpy(&u, &v, sizeof u);
  w.WriteBits(static_cast<uint32_t>(u >> 32), 32);
  w.WriteBits(static_cast<uint32_t>(u), 32);
}

// A header written field by field (SPEC.md §4), with hooks to break single fields.
struct RawHeader {
  uint32_t version = 1;
  uint32_t mode = 0, quant = 1, order = 1, intra_period = 30;
  std::array<double, kBbaClasses> step = kSteps;
  int range_min = -8, range_width = 16;
  uint32_t bone_count_field = 0xffffffff;  // default: the list size
  std::vector<std::pair<uint32_t, uint32_t>> bones = {{10, 0}, {20, 0}};  // id, rotation order
  std::vector<uint32_t> muscles = {};
  // version 2: header extensions (type, declared payload bits, ue(v) payload values)
  struct Extension {
    uint32_t type, bits;
    std::vector<uint32_t> values;
    int zero_bits = 0;  // written after the values
  };
  std::vector<Extension> extensions;
  std::vector<uint8_t> Bytes() const {
    BitWriter w;
    w.WriteBits(version, 8);
    WriteF64(w, 30.0);
    w.WriteBits(mode, 2);
    w.WriteBits(quant, 5);
    w.WriteBits(order, 2);
    w.WriteUe(intra_period);
    for (double s : step) WriteF64(w, s);
    for (int c = 0; c < 2 * kBbaClasses; ++c) {
      w.WriteSe(range_min);
      w.WriteUe(static_cast<uint32_t>(range_width));
    }
    w.WriteBits(bone_count_field == 0xffffffff ? static_cast<uint32_t>(bones.size()) : bone_count_field, 11);
    for (auto [id, ro] : bones) {
      w.WriteBits(id, 10);
      w.WriteBits(ro, 5);
    }
    w.WriteBits(static_cast<uint32_t>(muscles.size()), 11);
    for (uint32_t id : muscles) w.WriteBits(id, 10);
    if (version == 2) {
      w.WriteUe(static_cast<uint32_t>(extensions.size()));
      for (const auto& e : extensions) {
        w.WriteUe(e.type);
        w.WriteUe(e.bits);
        for (uint32_t v : e.values) w.WriteUe(v);
        for (int i = 0; i < e.zero_bits; ++i) w.WriteBits(0, 1);
      }
    }
    w.AlignZero();
    return w.TakeBytes();
  }
};

// Mask entries as raw bits: boneID, then for each group its flag and, when set, its flags.
struct RawBoneEntry {
  uint32_t id;
  std::array<int, kBoneGroups> group_flag;  // -1: group flag 0; else the component bits
};

void WriteRawMask(BitWriter& w, const std::vector<RawBoneEntry>& bones, uint32_t bone_count,
                  const std::vector<std::array<uint32_t, 6>>& muscles = {}) {
  w.WriteBits(bone_count, 11);
  for (const auto& e : bones) {
    w.WriteBits(e.id, 10);
    for (int g = 0; g < kBoneGroups; ++g) {
      const int bits = e.group_flag[static_cast<size_t>(g)];
      w.WriteBit(bits >= 0);
      if (bits >= 0) {
        for (int c = 0; c < kGroupSize[static_cast<size_t>(g)]; ++c) w.WriteBit((bits >> c) & 1);
      }
    }
  }
  w.WriteBits(static_cast<uint32_t>(muscles.size()), 11);
  for (const auto& m : muscles) {  // id, ncp, nk, cp, w, k
    w.WriteBits(m[0], 10);
    w.WriteBits(m[1], 6);
    w.WriteBits(m[2], 6);
    w.WriteBit(m[3]);
    w.WriteBit(m[4]);
    w.WriteBit(m[5]);
  }
}

RawBoneEntry TxOnly(uint32_t id) { return {id, {1, -1, -1, -1, -1}}; }

// The start of an intra frame: intra flag, KeyFrameIndex, mask, value_coding; then padding
// bytes (the decoder must stop before reading values).
std::vector<uint8_t> IntraPrefix(const std::vector<RawBoneEntry>& bones, uint32_t count, uint32_t value_coding,
                                 const std::vector<std::array<uint32_t, 6>>& muscles = {}) {
  BitWriter w;
  w.WriteBit(true);
  w.WriteUe(0);
  WriteRawMask(w, bones, count, muscles);
  w.WriteBits(value_coding, 2);
  w.WriteBits(0, 32);
  w.AlignZero();
  return w.TakeBytes();
}

// The frames of the valid two-bone stream (IDs 10 and 20, translation x).
std::vector<BbaSourceFrame> ValidSource(const BbaHeader& h, int frames = 4) {
  std::vector<BbaSourceFrame> src;
  for (uint32_t n = 0; n < static_cast<uint32_t>(frames); ++n) {
    BbaSourceFrame f = Frame(h, n);
    f.bones[0][kTx] = 0.001 * n;
    f.bones[1][kTx] = -0.002 * n;
    f.mask.bones = {{0, 0x1}, {1, 0x1}};
    src.push_back(f);
  }
  return src;
}

// A valid two-bone stream (IDs 10 and 20, translation x), from the encoder: its units.
std::vector<RawUnit> ValidUnits(int frames = 4) {
  BbaHeader h = MakeHeader({10, 20});
  h.intra_period = 0;
  const std::vector<BbaSourceFrame> src = ValidSource(h, frames);
  BbaEncoder enc(Keep());
  auto units = enc.Encode(&h, src);
  std::vector<RawUnit> out;
  for (auto& u : *units) out.push_back({u.frame_number, u.intra, u.bytes});
  return out;
}

std::vector<uint8_t> ValidHead() {
  BbaHeader h = MakeHeader({10, 20});
  h.intra_period = 0;
  const std::vector<BbaSourceFrame> src = ValidSource(h);
  BbaEncoder enc(Keep());
  (void)enc.Encode(&h, src);
  return SerializeBbaHeader(h);
}

// Version 1 (chunks): the negative streams built on it exercise the version-1 reader and the
// header / unit syntax checks.
std::vector<uint8_t> ValidFile() { return Container(ValidHead(), ValidUnits()); }

// Version 2 (records, SPEC.md §2.2) of the same stream, and the byte offsets of its unit records.
std::vector<uint8_t> ValidFileV2(std::vector<uint64_t>* unit_offsets = nullptr) {
  const auto head = ValidHead();
  BbaFile file;
  file.header = *ParseBbaHeader(head.data(), head.size());
  for (auto& u : ValidUnits()) file.units.push_back({u.frame_number, u.intra, u.bytes});
  auto bytes = SerializeBbaFile(file);
  if (unit_offsets) {
    BbaDemuxer demux;
    demux.Push(bytes.data(), bytes.size());
    demux.PushEnd();
    BbaDemuxEvent ev;
    while (demux.Next(&ev) == BbaDemuxStatus::kEvent) {
      if (ev.type == BbaDemuxEventType::kUnit) unit_offsets->push_back(ev.offset);
    }
  }
  return bytes;
}


#include "generate_fast_coder_negative.hpp"  // rANS profile negative streams (SPEC.md §10)

std::vector<NegCase> NegativeCases() {
  std::vector<NegCase> n;
  // container
  n.push_back({"bad_magic.bba", "corrupt", "bad magic", "magic bytes wrong", [] {
                 auto b = ValidFile();
                 b[1] = 'X';
                 return b;
               }});
  n.push_back({"bad_file_version.bba", "unsupported", ".bba version 9", "container version 9", [] {
                 auto b = ValidFileV2();
                 b[8] = 9;
                 return b;
               }});
  // container version 2 (records), strict reading: the first damage is the error
  // the first unit record with a CRC-8 (at most 31 bytes), and its size
  auto record_with_crc8 = [](std::vector<uint8_t>* b) -> std::pair<size_t, size_t> {
    std::vector<uint64_t> at;
    *b = ValidFileV2(&at);
    for (size_t i = 0; i + 1 < at.size(); ++i) {
      const size_t size = static_cast<size_t>(at[i + 1] - at[i]);
      if (size <= kBbaCrc8MaxCovered + 1) return {static_cast<size_t>(at[i]), size};
    }
    std::fprintf(stderr, "generate_streams: no unit record with a CRC-8 in the valid stream\n");
    std::exit(1);
  };
  n.push_back({"v2_crc_mismatch.bba", "corrupt", "fails its CRC-16 check", "one payload byte of the HEADER record (more than 30 bytes: CRC-16) flipped", [] {
                 auto b = ValidFileV2();
                 b[kBbaPreambleSize + 6] ^= 0x40;  // inside the header's payload
                 return b;
               }});
  n.push_back({"crc8_mismatch.bba", "corrupt", "fails its CRC-8 check", "one payload bit of a unit record of at most 30 bytes (CRC-8) flipped", [record_with_crc8] {
                 std::vector<uint8_t> b;
                 const auto r = record_with_crc8(&b);
                 b[r.first + r.second - 2] ^= 0x01;  // the payload's last byte
                 return b;
               }});
  n.push_back({"file_version_2.bba", "unsupported", ".bba version 2", "container version 2 (a development format, no longer read)", [] {
                 auto b = ValidFileV2();
                 b[8] = 2;
                 return b;
               }});
  n.push_back({"v2_truncated_record.bba", "truncated", "the stream ends inside a predicted UNIT record", "cut inside the last unit record", [] {
                 std::vector<uint64_t> at;
                 auto b = ValidFileV2(&at);
                 b.resize(static_cast<size_t>(at.back()) + 3);
                 return b;
               }});
  n.push_back({"v2_no_end_record.bba", "truncated", "ends before its END record", "END record missing", [] {
                 auto b = ValidFileV2();
                 b.resize(b.size() - kBbaEndRecordSize);
                 return b;
               }});
  n.push_back({"v2_unit_missing.bba", "corrupt", "access units are missing", "the second unit record removed (its tag, the continuity counter, shows it)", [] {
                 std::vector<uint64_t> at;
                 auto b = ValidFileV2(&at);
                 b.erase(b.begin() + static_cast<std::ptrdiff_t>(at[1]), b.begin() + static_cast<std::ptrdiff_t>(at[2]));
                 return b;
               }});
  n.push_back({"v2_garbage_between_records.bba", "corrupt", "sync byte expected", "a byte inserted between two unit records", [] {
                 std::vector<uint64_t> at;
                 auto b = ValidFileV2(&at);
                 b.insert(b.begin() + static_cast<std::ptrdiff_t>(at[2]), uint8_t{0x00});
                 return b;
               }});
  n.push_back({"empty.bba", "corrupt", "bad magic", "zero bytes", [] { return std::vector<uint8_t>{}; }});
  n.push_back({"truncated_half.bba", "truncated", "claims", "file cut in the middle of a chunk", [] {
                 auto b = ValidFile();
                 b.resize(b.size() / 2);
                 return b;
               }});
  n.push_back({"truncated_chunk_header.bba", "truncated", "a chunk header needs 12 bytes", "file ends inside a chunk header", [] {
                 auto b = Preamble();
                 b.insert(b.end(), {'H', 'E', 'A', 'D', 0, 0});
                 return b;
               }});
  n.push_back({"no_end_chunk.bba", "truncated", "ends before its END chunk", "END chunk missing", [] {
                 auto b = ValidFile();
                 b.resize(b.size() - 12);
                 return b;
               }});
  n.push_back({"crc_mismatch.bba", "corrupt", "fails its CRC-32 check", "one payload byte of UNIT flipped", [] {
                 auto b = ValidFile();
                 const auto head = ValidHead();
                 b[12 + 12 + head.size() + 8 + 6] ^= 0x40;  // inside the UNIT payload
                 return b;
               }});
  n.push_back({"no_head_chunk.bba", "corrupt", "no HEAD chunk", "HEAD chunk missing", [] {
                 auto out = Preamble();
                 const auto units = ValidUnits();
                 PutChunk(out, "UNIT", UnitPayload(units));
                 PutChunk(out, "END ", {});
                 return out;
               }});
  n.push_back({"unit_count_1e9.bba", "limit exceeded", "claims 1000000000 access units", "UNIT claims 10^9 units", [] {
                 auto out = Preamble();
                 PutChunk(out, "HEAD", ValidHead());
                 std::vector<uint8_t> p;
                 PutVarint(p, 1000000000u);
                 PutChunk(out, "UNIT", p);
                 PutChunk(out, "END ", {});
                 return out;
               }});
  n.push_back({"unit_length_impossible.bba", "truncated", "access unit 0 claims 4294967295 bytes", "a unit claims 2^32-1 bytes", [] {
                 auto out = Preamble();
                 PutChunk(out, "HEAD", ValidHead());
                 std::vector<uint8_t> p;
                 PutVarint(p, 1);
                 PutVarint(p, 1);
                 PutVarint(p, 0xffffffffu);
                 p.insert(p.end(), 8, 0);
                 PutChunk(out, "UNIT", p);
                 PutChunk(out, "END ", {});
                 return out;
               }});
  n.push_back({"chunk_length_impossible.bba", "truncated", "claims 4294967295 bytes", "a chunk claims 2^32-1 bytes", [] {
                 auto out = Preamble();
                 out.insert(out.end(), {'H', 'E', 'A', 'D', 0xff, 0xff, 0xff, 0xff, 0, 0, 0, 0});
                 return out;
               }});
  n.push_back({"index_count_1e9.bba", "limit exceeded", "index entries", "INDX claims 10^9 entries", [] {
                 auto out = Preamble();
                 PutChunk(out, "HEAD", ValidHead());
                 PutChunk(out, "UNIT", UnitPayload(ValidUnits()));
                 std::vector<uint8_t> p;
                 PutU32(p, 1000000000u);
                 PutChunk(out, "INDX", p);
                 PutChunk(out, "END ", {});
                 return out;
               }});
  n.push_back({"index_mismatch.bba", "corrupt", "INDX chunk does not list the intra access units", "INDX names a P unit", [] {
                 auto out = Preamble();
                 PutChunk(out, "HEAD", ValidHead());
                 PutChunk(out, "UNIT", UnitPayload(ValidUnits()));
                 std::vector<uint8_t> p;
                 PutU32(p, 2);
                 for (uint32_t v : {0u, 0u, 2u, 2u}) PutU32(p, v);
                 PutChunk(out, "INDX", p);
                 PutChunk(out, "END ", {});
                 return out;
               }});
  n.push_back({"frame_numbers_not_increasing.bba", "corrupt", "access unit 2 has the frame number of the one before",
               "unit frame numbers 0 1 1 3", [] {
                 auto u = ValidUnits();
                 u[2].frame_number = u[1].frame_number;
                 return Container(ValidHead(), u);
               }});
  n.push_back({"first_unit_predicted.bba", "corrupt", "the first access unit is not intra", "a P frame before any intra frame", [] {
                 auto u = ValidUnits();
                 u.erase(u.begin());
                 return Container(ValidHead(), u);
               }});
  n.push_back({"model_type_unknown.bba", "unsupported", "unknown model type 9", "MODL type 9", [] {
                 auto out = Preamble();
                 PutChunk(out, "HEAD", ValidHead());
                 PutChunk(out, "MODL", {9});
                 PutChunk(out, "UNIT", UnitPayload(ValidUnits()));
                 PutChunk(out, "END ", {});
                 return out;
               }});
  // stream header
  auto head_case = [&](const std::string& file, const std::string& code, const std::string& sub, const std::string& what,
                       std::function<void(RawHeader&)> edit) {
    n.push_back({file, code, sub, what, [edit] {
                   RawHeader h;
                   edit(h);
                   return Container(h.Bytes(), ValidUnits());
                 }});
  };
  head_case("header_version_3.bba", "unsupported", "BBA stream version 3", "stream version 3 (1 and 2 exist)", [](RawHeader& h) { h.version = 3; });
  head_case("header_extension_type_8.bba", "unsupported", "header extension type 8", "version 2, a required extension of unknown type 8",
            [](RawHeader& h) { h.version = 2, h.extensions = {{8, 1, {0}}}; });
  head_case("header_shift_length_mismatch.bba", "corrupt", "bone step shifts shorter than their extension length",
            "extension 2 declares 5 bits for two 1-bit shifts", [](RawHeader& h) { h.version = 2, h.extensions = {{2, 5, {0, 0}, 3}}; });
  head_case("header_shift_21.bba", "out of range", "bone step shift 21 over 20", "a bone step shift of 21",
            [](RawHeader& h) { h.version = 2, h.extensions = {{2, 10, {21, 0}}}; });
  head_case("header_mode_2.bba", "unsupported", "unknown coding mode 2", "coding mode 2", [](RawHeader& h) { h.mode = 2; });
  head_case("header_order_3.bba", "corrupt", "prediction order must be 1 or 2, got 3", "prediction order 3", [](RawHeader& h) { h.order = 3; });
  head_case("header_order_0.bba", "corrupt", "prediction order must be 1 or 2, got 0", "prediction order 0", [](RawHeader& h) { h.order = 0; });
  head_case("header_step_zero.bba", "corrupt", "step of class 1 must be > 0", "step 0", [](RawHeader& h) { h.step[1] = 0.0; });
  head_case("header_step_nan.bba", "corrupt", "step of class 4 must be > 0", "step NaN", [](RawHeader& h) { h.step[4] = std::nan(""); });
  head_case("header_range_too_wide.bba", "corrupt", "wider than 16382 levels", "predicted range of 20001 levels",
            [](RawHeader& h) { h.range_min = -10000, h.range_width = 20000; });
  head_case("header_bone_count_2000.bba", "limit exceeded", "bone count 2000 over 1024", "11-bit bone count 2000",
            [](RawHeader& h) { h.bone_count_field = 2000; });
  head_case("header_bone_list_truncated.bba", "truncated", "bone ID set longer than the header", "bone count 1000, 2 listed",
            [](RawHeader& h) { h.bone_count_field = 1000; });
  head_case("header_duplicate_bone.bba", "corrupt", "boneID 10 appears twice in the ID set", "boneID 10 twice",
            [](RawHeader& h) { h.bones = {{10, 0}, {10, 0}}; });
  head_case("header_rotation_order_24.bba", "out of range", "rotationOrder of bone 20 out of 0..23", "rotationOrder 24",
            [](RawHeader& h) { h.bones[1].second = 24; });
  head_case("header_duplicate_muscle.bba", "corrupt", "muscleID 3 appears twice", "muscleID 3 twice",
            [](RawHeader& h) { h.muscles = {3, 3}; });
  n.push_back({"header_truncated.bba", "truncated", "BBA header", "HEAD payload of 10 bytes", [] {
                 auto head = RawHeader().Bytes();
                 head.resize(10);
                 return Container(head, ValidUnits());
               }});
  // frame syntax (hand-written intra frame starts)
  auto frame_case = [&](const std::string& file, const std::string& code, const std::string& sub, const std::string& what,
                        std::function<std::vector<uint8_t>()> unit, std::vector<uint32_t> muscles = {}) {
    n.push_back({file, code, sub, what, [unit, muscles] {
                   RawHeader h;
                   h.muscles = muscles;
                   return Container(h.Bytes(), {{0, true, unit()}});
                 }});
  };
  frame_case("bone_id_not_in_set.bba", "corrupt", "boneID 77 is not in the stream's bone ID set", "mask names boneID 77",
             [] { return IntraPrefix({TxOnly(77)}, 1, 0); });
  frame_case("bone_id_twice.bba", "corrupt", "boneID 10 appears twice in one frame mask", "boneID 10 twice in a mask",
             [] { return IntraPrefix({TxOnly(10), TxOnly(10)}, 2, 0); });
  frame_case("mask_entries_over_id_set.bba", "corrupt", "frame mask has 5 bone entries, the ID set 2", "5 entries for 2 bones",
             [] { return IntraPrefix({TxOnly(10), TxOnly(20)}, 5, 0); });
  frame_case("mask_entries_2047.bba", "corrupt", "frame mask has 2047 bone entries", "11-bit entry count 2047",
             [] { return IntraPrefix({}, 2047, 0); });
  frame_case("group_flag_no_component.bba", "corrupt", "inconsistent bone mask: group 1 of boneID 20",
             "rotation group flagged, no component", [] { return IntraPrefix({TxOnly(10), {20, {-1, 0, -1, -1, -1}}}, 2, 0); });
  frame_case("reserved_value_coding_3.bba", "corrupt", "reserved value_coding 3", "value_coding 3",
             [] { return IntraPrefix({TxOnly(10)}, 1, 3); });
  frame_case("muscle_id_not_in_set.bba", "corrupt", "muscleID 9 is not in the stream's muscle ID set", "mask names muscleID 9",
             [] { return IntraPrefix({}, 0, 0, {{9, 2, 0, 0, 1, 0}}); }, {3});
  frame_case("muscle_flag_count_zero.bba", "corrupt", "inconsistent muscle mask for muscleID 3", "knots flagged with 0 knots",
             [] { return IntraPrefix({}, 0, 0, {{3, 2, 0, 0, 0, 1}}); }, {3});
  frame_case("muscle_entries_over_id_set.bba", "corrupt", "frame mask has 3 muscle entries, the ID set 1", "3 muscle entries, 1 muscle",
             [] {
               BitWriter w;
               w.WriteBit(true);
               w.WriteUe(0);
               w.WriteBits(0, 11);  // no bone entries
               w.WriteBits(3, 11);  // 3 muscle entries
               w.WriteBits(0, 32);
               w.AlignZero();
               return w.TakeBytes();
             },
             {3});
  n.push_back({"per_value_range_too_wide.bba", "corrupt", "a predicted range wider than 16382 levels", "value_coding 1 range 30001", [] {
                 BitWriter w;
                 w.WriteBit(true);
                 w.WriteUe(0);
                 WriteRawMask(w, {TxOnly(10)}, 1);
                 w.WriteBits(1, 2);
                 w.WriteSe(-15000);
                 w.WriteUe(30000);
                 w.WriteBits(0, 32);
                 w.AlignZero();
                 return Container(RawHeader().Bytes(), {{0, true, w.TakeBytes()}});
               }});
  n.push_back({"per_value_ranges_truncated.bba", "truncated", "per-value ranges do not fit", "value_coding 1, ranges missing", [] {
                 BitWriter w;
                 w.WriteBit(true);
                 w.WriteUe(0);
                 WriteRawMask(w, {{10, {7, 7, 7, 15, 7}}, {20, {7, 7, 7, 15, 7}}}, 2);
                 w.WriteBits(1, 2);
                 w.AlignZero();
                 return Container(RawHeader().Bytes(), {{0, true, w.TakeBytes()}});
               }});
  n.push_back({"truncated_unit.bba", "truncated", "frame 0: ", "an intra unit of 2 bytes", [] {
                 auto u = ValidUnits();
                 u[0].bytes.resize(2);
                 return Container(ValidHead(), u);
               }});
  n.push_back({"p_value_not_in_intra.bba", "corrupt", "carries a value that the last intra frame did not",
               "P mask adds translation y", [] {
                 auto u = ValidUnits();
                 u.resize(1);
                 BitWriter w;
                 w.WriteBit(false);
                 w.WriteUe(0);
                 w.WriteBit(false);
                 WriteRawMask(w, {{10, {2, -1, -1, -1, -1}}}, 1);
                 w.WriteBits(0, 32);
                 w.AlignZero();
                 u.push_back({1, false, w.TakeBytes()});
                 return Container(ValidHead(), u);
               }});
  n.push_back({"key_frame_index_mismatch.bba", "corrupt", "KeyFrameIndex 0 does not lead from frame 0 to this frame",
               "unit says frame 5, KeyFrameIndex 0", [] {
                 auto u = ValidUnits();
                 for (size_t i = 1; i < u.size(); ++i) u[i].frame_number += 4;
                 return Container(ValidHead(), u);
               }});
  n.push_back({"trailing_data.bba", "corrupt", "bits of unexpected data after the frame", "two extra bytes after a frame", [] {
                 auto u = ValidUnits();
                 u[1].bytes.push_back(0xA5);
                 u[1].bytes.push_back(0x5A);
                 return Container(ValidHead(), u);
               }});
  // FBA
  n.push_back({"fba_bad_start_code.fba", "corrupt", "expected the fba_object start code", "start code 0x000001B0", [] {
                 BitWriter w;
                 w.WriteBits(0x000001B0, 32);
                 w.WriteBits(0, 32);
                 return w.TakeBytes();
               }});
  n.push_back({"fba_empty.fba", "truncated", "", "zero bytes", [] { return std::vector<uint8_t>{}; }});
  n.push_back({"fba_p_before_intra.fba", "corrupt", "a predictive frame before the first intra frame", "first plane predictive", [] {
                 BitWriter w;
                 w.WriteBits(kFbaObjectStartCode, 32);
                 w.WriteBit(false);
                 w.WriteBits(2, 2);
                 w.WriteBits(0, 16);
                 return w.TakeBytes();
               }});
  // FAP intra plane up to the FAP mask types: group 1 marker `marker`, then all groups type 0,
  // gender, coding_type `coding_type`.
  auto fap_intra = [](bool marker, bool coding_type) {
    BitWriter w;
    w.WriteBits(kFbaObjectStartCode, 32);
    w.WriteBit(true);     // is_intra
    w.WriteBits(1, 2);    // FAPs only
    w.WriteBit(false);    // is_frame_rate
    w.WriteBit(false);    // is_time_code
    w.WriteBit(false);    // skip
    w.WriteBits(1, 5);    // fap_quant
    w.WriteBit(marker);
    w.WriteBits(0, 2);
    for (int g = 2; g <= 10; ++g) w.WriteBits(0b100, 3);
    w.WriteBit(false);    // suggested_gender
    w.WriteBit(coding_type);
    w.WriteBits(0, 32);
    return w.TakeBytes();
  };
  n.push_back({"fba_fap_marker_zero.fba", "corrupt", "bit 43: frame 0: marker bit before the mask type of FAP group 1 is 0",
               "FAP group marker bit 0", [fap_intra] { return fap_intra(false, false); }});
  n.push_back({"fba_fap_dct.fba", "unsupported", "FAP coding_type 1 (DCT) is not supported", "FAP coding_type 1",
               [fap_intra] { return fap_intra(true, true); }});
  n.push_back({"fba_fap_p_before_intra.fba", "corrupt", "a predictive FAP part before the first FAP intra frame",
               "BAP intra plane, then a FAP+BAP P plane", [] {
                 BapSequence seq{25.0, {BapFrame{}, BapFrame{}}};
                 seq.frames[1].number = 1;
                 auto e = FbaEncoder().Encode(seq);
                 if (!e.ok()) return std::vector<uint8_t>{};
                 std::vector<uint8_t> bytes = e->bytes;
                 // the second plane's header starts after the first plane: find it by decoding
                 auto d = FbaDecoder().Decode(bytes);
                 if (!d.ok() || d->plane_info.size() < 2) return std::vector<uint8_t>{};
                 const uint64_t p = 32 + d->plane_info[0].bits + 1;  // the second plane's fba_object_mask
                 bytes[p / 8] = static_cast<uint8_t>(bytes[p / 8] | (0x80u >> (p % 8)));          // 2 -> 3
                 bytes[(p + 1) / 8] = static_cast<uint8_t>(bytes[(p + 1) / 8] | (0x80u >> ((p + 1) % 8)));
                 return bytes;
               }});
  auto fba_intra = [](uint32_t first_marker, uint32_t first_type) {
    BitWriter w;
    w.WriteBits(kFbaObjectStartCode, 32);
    w.WriteBit(true);     // is_intra
    w.WriteBits(2, 2);    // BAPs only
    w.WriteBit(false);    // is_frame_rate
    w.WriteBit(false);    // is_time_code
    w.WriteBit(false);    // skip
    w.WriteBits(1, 5);    // bap_quant
    w.WriteBit(first_marker != 0);
    w.WriteBits(first_type, 2);
    w.WriteBits(0, 32);
    return w.TakeBytes();
  };
  n.push_back({"fba_mask_type_2.fba", "corrupt", "BAP group 1 has mask type 2", "reserved mask type 2",
               [fba_intra] { return fba_intra(1, 2); }});
  n.push_back({"fba_marker_zero.fba", "corrupt", "marker bit before the mask type of BAP group 1 is 0", "marker bit 0",
               [fba_intra] { return fba_intra(0, 0); }});
  n.push_back({"fba_truncated_plane.fba", "truncated", "", "a valid stream cut after 20 bytes", [] {
                 auto m = Fba(1, 0, true);
                 auto b = m.ok() ? m->bytes : std::vector<uint8_t>{};
                 b.resize(20);
                 return b;
               }});
  AddFastCoderNegativeCases(n);
  AddFbaNegativeCases(n);
  return n;
}

// ---------------------------------------------------------------------------------------

}  // namespace
}  // namespace bonestream::conformance

#include "generate_edge_streams.hpp"  // EdgePositiveCases(), EdgeNegativeCases()
#include "generate_interpolation_streams.hpp"  // InterpolationPositiveCases(), InterpolationNegativeCases()

namespace bonestream::conformance {
namespace {

Status Run(const fs::path& dir) {
  const fs::path streams = dir / "streams", negative = dir / "negative";
  fs::create_directories(streams);
  fs::create_directories(negative);
  std::string manifest =
      "# bonestream conformance streams: <file> <sha256 of file> <sha256 of <stem>.expected.txt> | <features>\n"
      "# Generated by conformance/generate_streams; checked by conformance/run. See conformance/README.md.\n";
  std::string table = "| stream | syntax elements | features read back from the stream |\n|---|---|---|\n";
  std::vector<Case> cases = PositiveCases();
  for (Case& c : EdgePositiveCases()) cases.push_back(std::move(c));
  for (Case& c : InterpolationPositiveCases()) cases.push_back(std::move(c));
  for (const Case& c : cases) {
    auto made = c.make();
    if (!made.ok()) return MakeError(made.error().code, c.file + ": " + made.error().message);
    BS_RETURN_IF_ERROR(CheckInterpolationMargins(made->bytes, c.file));
    auto dec = DecodeConformance(made->bytes, c.file);
    if (!dec.ok()) return MakeError(dec.error().code, c.file + ": " + dec.error().message);
    for (const auto& token : made->required) {
      const std::string padded = " " + dec->features + " ";
      if (padded.find(" " + token + " ") == std::string::npos) {
        return MakeError(ErrorCode::kCorrupt, c.file + ": the stream lacks feature '" + token + "' (has: " + dec->features + ")");
      }
    }
    const std::string stem = c.file.substr(0, c.file.rfind('.'));
    BS_RETURN_IF_ERROR(WriteFileAtomic((streams / c.file).string(), made->bytes));
    BS_RETURN_IF_ERROR(WriteFileAtomic((streams / (stem + ".expected.txt")).string(),
                                       std::vector<uint8_t>(dec->dump.begin(), dec->dump.end())));
    manifest += c.file + " " + Sha256Hex(made->bytes) + " " + Sha256Hex(dec->dump) + " | " + dec->features + "\n";
    table += "| `" + c.file + "` | " + c.elements + " | " + dec->features + " |\n";
    std::cout << "stream   " << c.file << " (" << made->bytes.size() << " bytes)\n";
  }
  BS_RETURN_IF_ERROR(WriteFileAtomic((streams / "MANIFEST.txt").string(), std::vector<uint8_t>(manifest.begin(), manifest.end())));
  BS_RETURN_IF_ERROR(WriteFileAtomic((streams / "COVERAGE.md").string(), std::vector<uint8_t>(table.begin(), table.end())));

  std::string neg = "# bonestream negative conformance: <file> | <error code> | <substring the error message must contain>\n"
                    "# Generated by conformance/generate_streams; checked by conformance/run. See conformance/README.md.\n";
  std::string neg_table = "| stream | malformation | error code | message contains |\n|---|---|---|---|\n";
  std::vector<NegCase> negs = NegativeCases();
  for (NegCase& c : EdgeNegativeCases()) negs.push_back(std::move(c));
  for (NegCase& c : InterpolationNegativeCases()) negs.push_back(std::move(c));
  for (const NegCase& c : negs) {
    const auto bytes = c.make();
    const NegativeEntry e{c.file, c.code, c.substring};
    const std::string problem = CheckNegative(bytes, e);
    if (!problem.empty()) return MakeError(ErrorCode::kCorrupt, problem);
    BS_RETURN_IF_ERROR(WriteFileAtomic((negative / c.file).string(), bytes));
    neg += c.file + " | " + c.code + " | " + c.substring + "\n";
    neg_table += "| `" + c.file + "` | " + c.what + " | " + c.code + " | " + c.substring + " |\n";
    std::cout << "negative " << c.file << "\n";
  }
  BS_RETURN_IF_ERROR(WriteFileAtomic((negative / "MANIFEST.txt").string(), std::vector<uint8_t>(neg.begin(), neg.end())));
  BS_RETURN_IF_ERROR(WriteFileAtomic((negative / "COVERAGE.md").string(), std::vector<uint8_t>(neg_table.begin(), neg_table.end())));
  return Status::Ok();
}

}  // namespace
}  // namespace bonestream::conformance

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : "conformance";
  if (argc > 2 || dir == "--help" || dir == "-h") {
    std::cerr << "usage: generate_streams [CONFORMANCE_DIR]   (default ./conformance; writes streams/ and negative/)\n";
    return argc > 2 ? 2 : 0;
  }
  const bonestream::Status st = bonestream::conformance::Run(dir);
  if (!st.ok()) {
    std::cerr << "generate_streams: " << st.error().ToString() << "\n";
    return 1;
  }
  return 0;
}
