// Shared by the conformance generator (generate_streams.cpp), the runner (conformance_run.cpp)
// and the tests: the text dump of decoded frames, SHA-256, the manifest format, the syntax
// features a stream exercises (read back from the stream itself), and decoding a
// conformance file (.bba or .fba) into its dump. Header-only: conformance/*.cpp are programs.
// conformance/README.md describes the formats.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <cstdint>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "bonestream/codec/bap_table.hpp"
#include "bonestream/codec/bba_container.hpp"
#include "bonestream/codec/bba_mode_codec.hpp"
#include "bonestream/codec/bba_stream.hpp"
#include "bonestream/codec/fap_table.hpp"
#include "bonestream/codec/fba_stream.hpp"
#include "bonestream/codec/iso_box.hpp"
#include "bonestream/codec/fba_mp4_track.hpp"
#include "bonestream/codec/mp4_demuxer.hpp"
#include "bonestream/codec/status.hpp"

namespace bonestream::conformance {

// ---------------------------------------------------------------------------------------
// SHA-256 (FIPS 180-4), for the manifest's hashes.
inline std::string Sha256Hex(const uint8_t* data, size_t size) {
  static constexpr std::array<uint32_t, 64> k = {
      0x428a2f98, 0x71374491, 0xb5c0fbcf, 0xe9b5dba5, 0x3956c25b, 0x59f111f1, 0x923f82a4, 0xab1c5ed5, 0xd807aa98, 0x12835b01,
      0x243185be, 0x550c7dc3, 0x72be5d74, 0x80deb1fe, 0x9bdc06a7, 0xc19bf174, 0xe49b69c1, 0xefbe4786, 0x0fc19dc6, 0x240ca1cc,
      0x2de92c6f, 0x4a7484aa, 0x5cb0a9dc, 0x76f988da, 0x983e5152, 0xa831c66d, 0xb00327c8, 0xbf597fc7, 0xc6e00bf3, 0xd5a79147,
      0x06ca6351, 0x14292967, 0x27b70a85, 0x2e1b2138, 0x4d2c6dfc, 0x53380d13, 0x650a7354, 0x766a0abb, 0x81c2c92e, 0x92722c85,
      0xa2bfe8a1, 0xa81a664b, 0xc24b8b70, 0xc76c51a3, 0xd192e819, 0xd6990624, 0xf40e3585, 0x106aa070, 0x19a4c116, 0x1e376c08,
      0x2748774c, 0x34b0bcb5, 0x391c0cb3, 0x4ed8aa4a, 0x5b9cca4f, 0x682e6ff3, 0x748f82ee, 0x78a5636f, 0x84c87814, 0x8cc70208,
      0x90befffa, 0xa4506ceb, 0xbef9a3f7, 0xc67178f2};
  std::array<uint32_t, 8> h = {0x6a09e667, 0xbb67ae85, 0x3c6ef372, 0xa54ff53a, 0x510e527f, 0x9b05688c, 0x1f83d9ab, 0x5be0cd19};
  auto rotr = [](uint32_t x, int n) { return (x >> n) | (x << (32 - n)); };
  std::vector<uint8_t> msg(data, data + size);
  const uint64_t bit_length = static_cast<uint64_t>(size) * 8;
  msg.push_back(0x80);
  while (msg.size() % 64 != 56) msg.push_back(0);
  for (int s = 56; s >= 0; s -= 8) msg.push_back(static_cast<uint8_t>(bit_length >> s));
  for (size_t block = 0; block < msg.size(); block += 64) {
    std::array<uint32_t, 64> w{};
    for (size_t i = 0; i < 16; ++i) {
      w[i] = (uint32_t{msg[block + 4 * i]} << 24) | (uint32_t{msg[block + 4 * i + 1]} << 16) |
             (uint32_t{msg[block + 4 * i + 2]} << 8) | uint32_t{msg[block + 4 * i + 3]};
    }
    for (size_t i = 16; i < 64; ++i) {
      const uint32_t s0 = rotr(w[i - 15], 7) ^ rotr(w[i - 15], 18) ^ (w[i - 15] >> 3);
      const uint32_t s1 = rotr(w[i - 2], 17) ^ rotr(w[i - 2], 19) ^ (w[i - 2] >> 10);
      w[i] = w[i - 16] + s0 + w[i - 7] + s1;
    }
    std::array<uint32_t, 8> v = h;
    for (size_t i = 0; i < 64; ++i) {
      const uint32_t s1 = rotr(v[4], 6) ^ rotr(v[4], 11) ^ rotr(v[4], 25);
      const uint32_t ch = (v[4] & v[5]) ^ (~v[4] & v[6]);
      const uint32_t t1 = v[7] + s1 + ch + k[i] + w[i];
      const uint32_t s0 = rotr(v[0], 2) ^ rotr(v[0], 13) ^ rotr(v[0], 22);
      const uint32_t maj = (v[0] & v[1]) ^ (v[0] & v[2]) ^ (v[1] & v[2]);
      const uint32_t t2 = s0 + maj;
      v = {t1 + t2, v[0], v[1], v[2], v[3] + t1, v[4], v[5], v[6]};
    }
    for (size_t i = 0; i < 8; ++i) h[i] += v[i];
  }
  std::string out;
  char buf[9];
  for (uint32_t x : h) {
    std::snprintf(buf, sizeof buf, "%08x", x);
    out += buf;
  }
  return out;
}
inline std::string Sha256Hex(const std::string& s) { return Sha256Hex(reinterpret_cast<const uint8_t*>(s.data()), s.size()); }
inline std::string Sha256Hex(const std::vector<uint8_t>& v) { return Sha256Hex(v.data(), v.size()); }

// ---------------------------------------------------------------------------------------
// Dumps: one line per decoded frame, values in %.17g (exact for doubles).
inline std::string FormatDouble(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// "<frame_number> <K|I>" (key / interpolated), then per bone "b<index>" and its 16 values,
// then per muscle "m<index>" and "cp" values, "w" values, "k" values.
inline std::string DumpBbaFrame(const codec::BbaDecodedFrame& f) {
  std::string line = std::to_string(f.frame_number) + (f.interpolated ? " I" : " K");
  for (size_t b = 0; b < f.bones.size(); ++b) {
    line += " b" + std::to_string(b);
    for (double v : f.bones[b]) line += " " + FormatDouble(v);
  }
  for (size_t m = 0; m < f.muscles.size(); ++m) {
    line += " m" + std::to_string(m) + " cp";
    for (double v : f.muscles[m].control_points) line += " " + FormatDouble(v);
    line += " w";
    for (double v : f.muscles[m].weights) line += " " + FormatDouble(v);
    line += " k";
    for (double v : f.muscles[m].knots) line += " " + FormatDouble(v);
  }
  return line + "\n";
}

// "<frame_number>" then "<bap>=<value>" for every BAP the frame sets, in BAP order.
inline std::string DumpBapFrame(const codec::BapFrame& f) {
  std::string line = std::to_string(f.number);
  for (int b = 1; b <= codec::kNumBaps; ++b) {
    if (f.has(b)) line += " " + std::to_string(b) + "=" + std::to_string(f.at(b));
  }
  return line + "\n";
}

// Streams with FAPs append, per frame, "F<fap>=<value>" for every low-level FAP the frame
// sets, "F1=<select1>,<select2>,<blend>,<def>" and "F2=<select1>,<intensity1>,<select2>,
// <intensity2>,<init_face>,<def>" (SPEC-FBA §9), after the BAPs of DumpBapFrame.
inline std::string DumpFapPart(const codec::FapFrame& f) {
  std::string line;
  auto list = [](const auto& a) {
    std::string out;
    for (auto v : a) out += (out.empty() ? "" : ",") + std::to_string(v);
    return out;
  };
  if (f.mask[0]) line += " F1=" + list(f.viseme);
  if (f.mask[1]) line += " F2=" + list(f.expression);
  for (size_t k = 2; k < f.mask.size(); ++k) {
    if (f.mask[k]) line += " F" + std::to_string(k + 1) + "=" + std::to_string(f.value[k]);
  }
  return line;
}

// ---------------------------------------------------------------------------------------
// Comparing a dump with its expectation (SPEC.md §6.6.7): every line byte for byte, except
// that a BBA interpolated frame ("<n> I ...") of a slerp stream conforms when it has the same
// tokens and each number differs from the expected one by at most kInterpolationTolerance *
// max(1, |expected|) (sin, cos, acos, atan2 and sqrt of different C libraries may differ in
// the last bits). A linear-interpolation stream (header extension 6) calls no library
// function: its interpolated frames too are compared byte for byte (`exact_interpolation`).
inline constexpr double kInterpolationTolerance = 1e-9;

inline std::vector<std::string> SplitTokens(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream in(line);
  std::string t;
  while (in >> t) out.push_back(t);
  return out;
}

// "" when the lines conform, else why not.
inline std::string CompareDumpLine(const std::string& got, const std::string& want, bool exact_interpolation = false) {
  if (got == want) return "";
  const auto g = SplitTokens(got), w = SplitTokens(want);
  if (w.size() < 2 || w[1] != "I") return "differs (a key frame or FBA frame must match byte for byte)";
  if (exact_interpolation) return "differs (an interpolated frame of a linear-interpolation stream must match byte for byte)";
  if (g.size() != w.size()) return "has " + std::to_string(g.size()) + " tokens, expected " + std::to_string(w.size());
  for (size_t i = 0; i < w.size(); ++i) {
    if (g[i] == w[i]) continue;
    char* end_g = nullptr;
    char* end_w = nullptr;
    const double a = std::strtod(g[i].c_str(), &end_g), b = std::strtod(w[i].c_str(), &end_w);
    if (i < 2 || *end_g != '\0' || *end_w != '\0') return "token " + std::to_string(i + 1) + " is '" + g[i] + "', expected '" + w[i] + "'";
    const double tolerance = kInterpolationTolerance * std::max(1.0, std::fabs(b));
    if (!(std::fabs(a - b) <= tolerance)) {
      return "value " + std::to_string(i + 1) + " of an interpolated frame is " + g[i] + ", expected " + w[i] + " (tolerance " +
             FormatDouble(tolerance) + ")";
    }
  }
  return "";
}

// "" when the dumps conform, else the first line that does not.
inline std::string CompareDumps(const std::string& got, const std::string& want, bool exact_interpolation = false) {
  std::istringstream a(got), b(want);
  std::string la, lb;
  for (size_t line = 1;; ++line) {
    const bool ha = static_cast<bool>(std::getline(a, la)), hb = static_cast<bool>(std::getline(b, lb));
    if (!ha && !hb) return "";
    if (ha != hb) return "line " + std::to_string(line) + ": " + (ha ? "an extra frame" : "a frame missing");
    const std::string why = CompareDumpLine(la, lb, exact_interpolation);
    if (!why.empty()) return "line " + std::to_string(line) + " " + why;
  }
}

// ---------------------------------------------------------------------------------------
// Features: the syntax elements a stream exercises, read back from the stream (header and
// the fixed-length part of every access unit), as sorted "key=value" / "key" tokens.
inline std::string Join(const std::set<std::string>& s) {
  std::string out;
  for (const auto& t : s) out += (out.empty() ? "" : " ") + t;
  return out;
}

inline Result<std::string> BbaFeatures(const codec::BbaFile& file, const std::vector<codec::BbaDecodedFrame>& frames) {
  using namespace codec;
  std::set<std::string> f;
  const BbaHeader& h = file.header;
  f.insert(std::string("mode=") + (h.mode == BbaCodingMode::kDct ? "dct" : "predictive"));
  f.insert("q=" + std::to_string(h.quant));
  f.insert("order=" + std::to_string(h.prediction_order));
  f.insert("intra_period=" + std::to_string(h.intra_period));
  if (h.version != kBbaStreamVersion) f.insert("header_version=" + std::to_string(h.version));
  if (!h.bone_step_shift.empty()) {
    int most = 0;
    for (uint8_t s : h.bone_step_shift) most = std::max(most, static_cast<int>(s));
    f.insert("bone_step_shift_max=" + std::to_string(most));
  }
  f.insert("bones=" + std::to_string(h.bones.size()));
  f.insert("muscles=" + std::to_string(h.muscles.size()));
  // the defaults (FBA coder, slerp) are not features
  if (h.entropy_coder != BbaEntropyCoder::kFba) f.insert(std::string("entropy_coder=") + EntropyCoderName(h.entropy_coder));
  if (h.interpolation != BbaInterpolation::kSlerp) f.insert(std::string("interpolation=") + InterpolationName(h.interpolation));
  std::set<int> orders;
  for (const auto& b : h.bones) orders.insert(b.rotation_order);
  if (!h.bones.empty()) f.insert("rotation_orders=" + std::to_string(orders.size()));
  size_t intra = 0, predicted = 0, repeats = 0, explicit_p = 0, kfi = 0, kfi_intra = 0, empty_masks = 0, partial_p = 0;
  size_t muscle_dropped = 0;     // intra masks lacking a muscle the previous intra mask had
  size_t intra_values = 0;       // values of the last intra mask
  std::set<uint16_t> intra_muscles;
  BoneMask components = 0;
  int groups = 0;
  bool cp = false, w = false, k = false, count_change = false;
  std::map<uint16_t, std::pair<int, int>> counts;
  for (const auto& u : file.units) {
    BS_ASSIGN_OR_RETURN(BbaUnitSummary s, InspectBbaUnit(h, u));
    (s.intra ? intra : predicted) += 1;
    if (s.mask_repeat) ++repeats;
    if (!s.intra && s.has_mask) ++explicit_p;
    if (s.key_frame_index > 0) ++kfi;
    if (s.key_frame_index > 0 && s.intra) ++kfi_intra;
    if (s.intra && h.mode == BbaCodingMode::kPredictive) f.insert("value_coding=" + std::to_string(s.value_coding));
    if (!s.has_mask) continue;
    if (s.mask.ValueCount() == 0) ++empty_masks;
    if (s.intra) {
      std::set<uint16_t> now;
      for (const auto& e : s.mask.muscles) now.insert(e.muscle);
      for (uint16_t m : intra_muscles) muscle_dropped += now.count(m) ? 0 : 1;
      intra_muscles = now;
      intra_values = s.mask.ValueCount();
    } else if (s.mask.ValueCount() > 0 && s.mask.ValueCount() < intra_values) {
      ++partial_p;
    }
    for (const auto& e : s.mask.bones) {
      components = static_cast<BoneMask>(components | e.mask);
      for (int g = 0; g < kBoneGroups; ++g) {
        const uint32_t bits = (e.mask >> kGroupFirst[static_cast<size_t>(g)]) & ((1u << kGroupSize[static_cast<size_t>(g)]) - 1u);
        if (bits == (1u << kGroupSize[static_cast<size_t>(g)]) - 1u) groups |= 1 << g;
      }
    }
    for (const auto& e : s.mask.muscles) {
      cp = cp || e.mask.control_points;
      w = w || e.mask.weights;
      k = k || e.mask.knots;
      auto it = counts.find(e.muscle);
      const std::pair<int, int> c{e.mask.num_control_points, e.mask.num_knots};
      if (it != counts.end() && it->second != c) count_change = true;
      counts[e.muscle] = c;
    }
  }
  f.insert("units_intra=" + std::to_string(intra));
  f.insert("units_predicted=" + std::to_string(predicted));
  if (repeats) f.insert("mask_repeat");
  if (explicit_p) f.insert("p_mask_explicit");
  if (kfi) f.insert("key_frame_index");
  if (kfi_intra) f.insert("key_frame_index_intra=" + std::to_string(kfi_intra));
  if (empty_masks) f.insert("empty_masks=" + std::to_string(empty_masks));
  if (partial_p) f.insert("p_mask_partial=" + std::to_string(partial_p));
  if (muscle_dropped) f.insert("muscle_left_intra_mask=" + std::to_string(muscle_dropped));
  char hex[16];
  std::snprintf(hex, sizeof hex, "%04x", static_cast<unsigned>(components));
  f.insert(std::string("components=") + hex);
  if (groups) f.insert("full_groups=" + std::to_string(groups));
  if (cp) f.insert("muscle_control_points");
  if (w) f.insert("muscle_weights");
  if (k) f.insert("muscle_knots");
  if (count_change) f.insert("muscle_count_change");
  size_t interpolated = 0;
  for (const auto& fr : frames) interpolated += fr.interpolated ? 1 : 0;
  if (interpolated) f.insert("interpolated=" + std::to_string(interpolated));
  // interpolated frames whose scaleOrientation / muscle values are neither key frame's
  size_t so_moving = 0, muscles_moving = 0;
  for (size_t i = 0; i < frames.size(); ++i) {
    if (!frames[i].interpolated) continue;
    size_t a = i, b = i;
    while (a > 0 && frames[a].interpolated) --a;
    while (b + 1 < frames.size() && frames[b].interpolated) ++b;
    bool so = false, mus = false;
    for (size_t bone = 0; bone < frames[i].bones.size(); ++bone) {
      for (int c = kSoX; c <= kSoAngle; ++c) {
        const double v = frames[i].bones[bone][static_cast<size_t>(c)];
        so = so || (v != frames[a].bones[bone][static_cast<size_t>(c)] && v != frames[b].bones[bone][static_cast<size_t>(c)]);
      }
    }
    for (size_t m = 0; m < frames[i].muscles.size(); ++m) {
      mus = mus || (frames[i].muscles[m].control_points != frames[a].muscles[m].control_points &&
                    frames[i].muscles[m].control_points != frames[b].muscles[m].control_points);
    }
    so_moving += so ? 1 : 0;
    muscles_moving += mus ? 1 : 0;
  }
  if (so_moving) f.insert("interpolated_scale_orientation=" + std::to_string(so_moving));
  if (muscles_moving) f.insert("interpolated_muscles=" + std::to_string(muscles_moving));
  // coder paths, from a second decode that counts them (SPEC.md §3)
  auto mode = MakeBbaModeDecoder(h.mode);
  if (mode && mode->Init(h).ok()) {
    BbaFrameQueue queue;
    for (const auto& u : file.units) {
      BS_RETURN_IF_ERROR(mode->Decode(ViewOf(u), &queue));
      queue.Clear();
    }
    const BbaDecodeEvents ev = mode->events();
    if (ev.coder.stuffing_bits) f.insert("stuffing_bits=" + std::to_string(ev.coder.stuffing_bits));
    if (ev.coder.lookahead_zero_runs) f.insert("lookahead_zero_runs=" + std::to_string(ev.coder.lookahead_zero_runs));
    if (ev.rescales) f.insert("rescales=" + std::to_string(ev.rescales));
    if (ev.rescales_max_alphabet) f.insert("rescales_16383=" + std::to_string(ev.rescales_max_alphabet));
    if (ev.escapes_positive) f.insert("escapes_positive=" + std::to_string(ev.escapes_positive));
    if (ev.escapes_negative) f.insert("escapes_negative=" + std::to_string(ev.escapes_negative));
  }
  f.insert("frames=" + std::to_string(frames.size()));
  return Join(f);
}

inline std::string FbaFeatures(const codec::FbaDecoded& d, const uint8_t* data, size_t size) {
  std::set<std::string> f;
  f.insert("fba");
  f.insert("q=" + std::to_string(d.quant));
  f.insert("planes=" + std::to_string(d.planes));
  f.insert("intra=" + std::to_string(d.intra_frames));
  size_t skip = 0, start_codes = 0, long_skips = 0;
  for (const auto& p : d.plane_info) {
    skip += p.skip > 0 ? 1 : 0;
    long_skips += p.skip >= 15 ? 1 : 0;
    start_codes += p.start_code ? 1 : 0;
  }
  if (skip) f.insert("skip_frames");
  if (long_skips) f.insert("skip_chunks");  // number_of_frames_to_skip in more than one 4-bit chunk
  if (start_codes) f.insert("plane_start_codes=" + std::to_string(start_codes));
  if (d.coding_type == 1) f.insert("coding_type=1");
  if (d.dct_segments > 0) f.insert("dct_segments=" + std::to_string(d.dct_segments));
  // mask types of the intra planes' groups: 0 none set, 1 some, 3 all
  std::set<int> types;
  for (const auto& fr : d.frames) {
    for (int g = 1; g <= codec::kNumBapGroups; ++g) {
      int set = 0, total = 0;
      for (int b : codec::BapGroup(g)) {
        ++total;
        set += fr.has(b) ? 1 : 0;
      }
      types.insert(set == 0 ? 0 : set == total ? 3 : 1);
    }
  }
  for (int t : types) f.insert("mask_type=" + std::to_string(t));
  bool extension = false;
  for (const auto& fr : d.frames) {
    for (int b = codec::kNumStandardBaps + 1; b <= codec::kNumBaps; ++b) extension = extension || fr.has(b);
  }
  if (extension) f.insert("extension_baps");  // a BAP of groups 20..24 (187..296) coded
  if (d.object_mask != 2) f.insert("object_mask=" + std::to_string(d.object_mask));
  if (!d.face_frames.empty()) {
    f.insert("fap_quant=" + std::to_string(d.fap_quant));
    std::set<int> fap_types;
    for (const auto& fr : d.face_frames) {
      if (fr.mask[0]) f.insert("viseme");
      if (fr.mask[1]) f.insert("expression");
      for (int g = 0; g < codec::kNumFapGroups; ++g) {
        int set = 0, total = 0;
        for (int k = codec::kFapGroupStart[static_cast<size_t>(g)]; k < codec::kFapGroupStart[static_cast<size_t>(g + 1)]; ++k) {
          ++total;
          set += fr.mask[static_cast<size_t>(k)] ? 1 : 0;
        }
        fap_types.insert(set == 0 ? 0 : set == total ? 3 : 1);
      }
    }
    for (int t : fap_types) f.insert("fap_mask_type=" + std::to_string(t));
  }
  (void)data;
  (void)size;
  return Join(f);
}

// ---------------------------------------------------------------------------------------
// Decoding a conformance file into its dump (and features).
struct Decoded {
  std::string dump;
  std::string features;
  bool exact_interpolation = false;  // a linear-interpolation BBA stream: `I` lines byte for byte too
};

inline bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// The BBA dump, after checking that decoding from every intra unit (a random-access point)
// gives the same frames as decoding from the start.
// An .mp4 stream is its BBA track (SPEC.md "MP4 files and DASH segments"); its features
// add "mp4" and, with moof boxes, "mp4_fragmented".
inline bool HasTopLevelBox(const std::vector<uint8_t>& bytes, uint32_t type) {
  size_t at = 0;
  while (at + 8 <= bytes.size()) {
    codec::BoxHeader h;
    bool complete = false;
    if (!codec::ParseBoxHeader(bytes.data() + at, bytes.size() - at, at, &h, &complete).ok() || !complete || h.to_end) return false;
    if (h.type == type) return true;
    at += static_cast<size_t>(h.size);
  }
  return false;
}

inline Result<Decoded> DecodeBbaConformance(const std::vector<uint8_t>& bytes, const std::string& name) {
  const bool mp4 = EndsWith(name, ".mp4");
  BS_ASSIGN_OR_RETURN(codec::BbaFile file, mp4 ? codec::ReadBbaFromMp4(bytes.data(), bytes.size(), name)
                                                : codec::ParseBbaFile(bytes.data(), bytes.size(), name));
  BS_ASSIGN_OR_RETURN(std::vector<codec::BbaDecodedFrame> frames, codec::DecodeBbaUnits(file, 0));
  Decoded out;
  out.exact_interpolation = file.header.interpolation == codec::BbaInterpolation::kLinear;
  std::vector<std::string> lines;
  for (const auto& f : frames) lines.push_back(DumpBbaFrame(f));
  for (const auto& l : lines) out.dump += l;
  for (const auto& e : file.IntraUnits()) {
    if (e.unit == 0) continue;
    BS_ASSIGN_OR_RETURN(std::vector<codec::BbaDecodedFrame> tail, codec::DecodeBbaUnits(file, e.unit));
    size_t first = 0;
    while (first < frames.size() && frames[first].frame_number < tail.front().frame_number) ++first;
    if (tail.size() != frames.size() - first) {
      return MakeError(ErrorCode::kCorrupt, name + ": decoding from the intra unit " + std::to_string(e.unit) + " gives " +
                                                std::to_string(tail.size()) + " frames, expected " + std::to_string(frames.size() - first));
    }
    for (size_t i = 0; i < tail.size(); ++i) {
      if (DumpBbaFrame(tail[i]) != lines[first + i]) {
        return MakeError(ErrorCode::kCorrupt, name + ": decoding from the intra unit " + std::to_string(e.unit) +
                                                  " differs at frame " + std::to_string(tail[i].frame_number));
      }
    }
  }
  BS_ASSIGN_OR_RETURN(out.features, BbaFeatures(file, frames));
  if (mp4) out.features = std::string(HasTopLevelBox(bytes, codec::FourCC("moof")) ? "mp4 mp4_fragmented " : "mp4 ") + out.features;
  return out;
}

inline Result<Decoded> DecodeFbaConformance(const std::vector<uint8_t>& bytes, const std::string& name) {
  codec::FbaDecoder decoder;
  auto d = decoder.Decode(bytes);
  if (!d.ok()) return MakeError(d.error().code, name + ": " + d.error().message);
  Decoded out;
  for (size_t i = 0; i < d->frames.size(); ++i) {
    std::string line = DumpBapFrame(d->frames[i]);
    if (!d->face_frames.empty()) line.insert(line.size() - 1, DumpFapPart(d->face_frames[i]));
    out.dump += line;
  }
  out.features = FbaFeatures(*d, bytes.data(), bytes.size());
  return out;
}

// An .mp4 stream with an FBA track (SPEC-FBA §10): the fba_object it carries (DSI + samples
// + end code), its features prefixed like a BBA track's.
inline Result<Decoded> DecodeFbaMp4Conformance(const codec::Mp4TrackSamples& t, const std::vector<uint8_t>& bytes, const std::string& name) {
  std::vector<std::vector<uint8_t>> samples;
  for (const auto& s : t.samples) samples.push_back(s.bytes);
  BS_ASSIGN_OR_RETURN(Decoded out, DecodeFbaConformance(codec::JoinFbaSamples(t.track.decoder_specific_info, samples), name));
  out.features = std::string(HasTopLevelBox(bytes, codec::FourCC("moof")) ? "mp4 mp4_fragmented " : "mp4 ") + out.features;
  return out;
}

inline Result<Decoded> DecodeConformance(const std::vector<uint8_t>& bytes, const std::string& name) {
  if (EndsWith(name, ".fba")) return DecodeFbaConformance(bytes, name);
  if (EndsWith(name, ".mp4")) {
    BS_ASSIGN_OR_RETURN(codec::Mp4TrackSamples t, codec::ReadMp4Track(bytes.data(), bytes.size(), name));
    if (t.track.kind == codec::Mp4StreamKind::kFba) return DecodeFbaMp4Conformance(t, bytes, name);
  }
  return DecodeBbaConformance(bytes, name);
}

// ---------------------------------------------------------------------------------------
// Manifests.
// streams/MANIFEST.txt:  <file> <sha256 of file> <sha256 of expected dump> | <features>
// negative/MANIFEST.txt: <file> | <error code name> | <substring the message must contain>
struct StreamEntry {
  std::string file;
  std::string stream_sha;
  std::string expected_sha;
  std::string features;
};
struct NegativeEntry {
  std::string file;
  std::string code;
  std::string substring;
};

inline std::string Trim(const std::string& s) {
  size_t a = s.find_first_not_of(" \t\r\n");
  size_t b = s.find_last_not_of(" \t\r\n");
  return a == std::string::npos ? "" : s.substr(a, b - a + 1);
}

inline Result<std::vector<StreamEntry>> ParseStreamManifest(const std::string& text, const std::string& name) {
  std::vector<StreamEntry> out;
  std::istringstream in(text);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (Trim(line).empty() || line[0] == '#') continue;
    const size_t bar = line.find(" | ");
    std::istringstream head(line.substr(0, bar));
    StreamEntry e;
    if (bar == std::string::npos || !(head >> e.file >> e.stream_sha >> e.expected_sha)) {
      return MakeError(ErrorCode::kParse, name + ":" + std::to_string(n) + ": expected '<file> <sha256> <sha256> | <features>'");
    }
    e.features = Trim(line.substr(bar + 3));
    out.push_back(e);
  }
  return out;
}

inline Result<std::vector<NegativeEntry>> ParseNegativeManifest(const std::string& text, const std::string& name) {
  std::vector<NegativeEntry> out;
  std::istringstream in(text);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (Trim(line).empty() || line[0] == '#') continue;
    const size_t bar1 = line.find(" | ");
    const size_t bar2 = bar1 == std::string::npos ? std::string::npos : line.find(" | ", bar1 + 3);
    NegativeEntry e;
    if (bar2 == std::string::npos) {
      return MakeError(ErrorCode::kParse, name + ":" + std::to_string(n) + ": expected '<file> | <code> | <substring>'");
    }
    e.file = Trim(line.substr(0, bar1));
    e.code = Trim(line.substr(bar1 + 3, bar2 - bar1 - 3));
    e.substring = Trim(line.substr(bar2 + 3));
    out.push_back(e);
  }
  return out;
}

// Checks one negative stream: decoding must fail with `code` and a message containing
// `substring`. Returns "" on success, else what went wrong.
inline std::string CheckNegative(const std::vector<uint8_t>& bytes, const NegativeEntry& e) {
  auto d = DecodeConformance(bytes, e.file);
  if (d.ok()) return e.file + ": decoded without an error, expected " + e.code + " '" + e.substring + "'";
  const Error& err = d.error();
  if (std::string(ErrorCodeName(err.code)) != e.code || err.message.find(e.substring) == std::string::npos) {
    return e.file + ": got " + err.ToString() + "; expected " + e.code + " containing '" + e.substring + "'";
  }
  return "";
}

}  // namespace bonestream::conformance
