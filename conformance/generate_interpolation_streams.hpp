// Conformance streams of linear interpolation (header extension 6, SPEC.md §4.1 and §6.5):
// positive streams with KeyFrameIndex gaps of several lengths, an angle crossing +-pi and
// both entropy coders; negative streams for the extension's errors.
//
// Included by generate_streams.cpp after its helpers (it uses Case, Made, NegCase,
// MakeHeader, Ids, Frame, Smooth, EncodeFile, Keep, DecodeAll, CheckAgainstSource, RawHeader,
// Container, ValidUnits), which appends InterpolationPositiveCases() and
// InterpolationNegativeCases() to its lists.
#pragma once

namespace bonestream::conformance {
namespace {

// Every interpolated frame of a linear stream is A + (B - A) t in each of the 16 components
// of every bone (and of the muscles' arrays), bit for bit, with t = k / (n + 1) from the
// frame numbers around it (SPEC.md §6.5); `gaps` collects the gap lengths n met.
Status CheckLinearInterpolation(const std::vector<BbaDecodedFrame>& out, std::set<uint32_t>* gaps) {
  size_t checked = 0;
  for (size_t i = 0; i < out.size(); ++i) {
    if (!out[i].interpolated) continue;
    size_t a = i, b = i;
    while (a > 0 && out[a].interpolated) --a;
    while (b + 1 < out.size() && out[b].interpolated) ++b;
    const uint32_t k = out[i].frame_number - out[a].frame_number, n1 = out[b].frame_number - out[a].frame_number;
    gaps->insert(n1 - 1);
    const double t = static_cast<double>(k) / static_cast<double>(n1);
    auto lerp = [t](double x, double y) { return x + (y - x) * t; };
    for (size_t bone = 0; bone < out[i].bones.size(); ++bone) {
      for (size_t c = 0; c < 16; ++c) {
        const double want = lerp(out[a].bones[bone][c], out[b].bones[bone][c]);
        if (std::memcmp(&want, &out[i].bones[bone][c], sizeof want) != 0) {
          return MakeError(ErrorCode::kCorrupt, "interpolated frame " + std::to_string(out[i].frame_number) + " bone " + std::to_string(bone) +
                                                    " component " + std::to_string(c) + " is not a + (b - a) t");
        }
      }
    }
    for (size_t m = 0; m < out[i].muscles.size(); ++m) {
      const auto& A = out[a].muscles[m];
      const auto& B = out[b].muscles[m];
      const auto& V = out[i].muscles[m];
      for (size_t p = 0; p < V.control_points.size(); ++p) {
        if (V.control_points[p] != lerp(A.control_points[p], B.control_points[p])) {
          return MakeError(ErrorCode::kCorrupt, "an interpolated control point is not a + (b - a) t");
        }
      }
    }
    ++checked;
  }
  if (checked == 0) return MakeError(ErrorCode::kCorrupt, "no interpolated frame to check");
  return Status::Ok();
}

// Encodes `frames` under `h` into m->bytes and decodes them: the decoded frames equal the
// source at the key frames, every interpolated one is the lerp, and the gaps are `gaps`.
Result<std::vector<BbaDecodedFrame>> EncodeLinear(const BbaHeader& h, const std::vector<BbaSourceFrame>& frames,
                                                  const std::set<uint32_t>& gaps, Made* m) {
  BS_ASSIGN_OR_RETURN(m->bytes, EncodeFile(h, frames, Keep()));
  BS_ASSIGN_OR_RETURN(auto out, DecodeAll(m->bytes));
  BS_RETURN_IF_ERROR(CheckAgainstSource(h, frames, out));
  std::set<uint32_t> met;
  BS_RETURN_IF_ERROR(CheckLinearInterpolation(out, &met));
  if (met != gaps) return MakeError(ErrorCode::kCorrupt, "the gaps are not the planned ones");
  return out;
}

// Three bones (rotation orders XYZs, ZXYr, ZYZs) and a muscle, key frames 0 2 5 9 14 22 23
// 24: gaps of 1, 2, 3, 4 and 7 frames. Bone 0's first angle rises past pi: the source gives
// it wrapped (3.3 - 2 pi), the encoder unwraps it (SPEC.md §7), and the interpolated angles
// between 3.05 and 3.3 cross pi unwrapped (a slerp would give angles in [-pi, pi]). Bone 1's
// scaleOrientation axis and angle move (lerped as numbers: the axis is not renormalized),
// bone 2's scale and center.
Result<Made> LinearKeyframes() {
  BbaHeader h = MakeHeader({4, 9, 30}, 1, 30, 1, {2});
  h.bones[1].rotation_order = 13;
  h.bones[2].rotation_order = 22;
  h.interpolation = BbaInterpolation::kLinear;
  const std::vector<uint32_t> numbers = {0, 2, 5, 9, 14, 22, 23, 24};
  const std::vector<double> angle = {2.2, 2.6, 2.9, 3.05, 3.3, 3.0, 2.7, 2.75};
  std::vector<BbaSourceFrame> frames;
  for (size_t i = 0; i < numbers.size(); ++i) {
    const uint32_t n = numbers[i];
    BbaSourceFrame f = Frame(h, n);
    for (int b = 0; b < 3; ++b) {
      for (int c = 0; c < kBoneComponents; ++c) f.bones[static_cast<size_t>(b)][static_cast<size_t>(c)] = Smooth(b, c, n);
    }
    // bone 0: translation and rotation, the first angle crossing pi (given wrapped)
    double a = angle[i];
    if (a > std::numbers::pi) a -= 2 * std::numbers::pi;
    f.bones[0][kRa] = a;
    f.mask.bones.push_back({0, static_cast<BoneMask>(0x3f)});
    // bone 1: rotation and scaleOrientation (axis x y z, angle)
    f.mask.bones.push_back({1, static_cast<BoneMask>(0x38 | (0xfu << kSoX))});
    // bone 2: rotation, scale and center
    f.mask.bones.push_back({2, static_cast<BoneMask>(0x38 | (0x7u << kSx) | (0x7u << kCx))});
    MuscleValues& mv = f.muscles[0];
    for (int p = 0; p < 6; ++p) mv.control_points.push_back(0.05 * std::sin(0.5 * n + p));
    for (int p = 0; p < 2; ++p) mv.weights.push_back(0.5 + 0.1 * std::cos(0.3 * n + p));
    for (int p = 0; p < 3; ++p) mv.knots.push_back(0.2 * p + 0.01 * n);
    f.mask.muscles.push_back({0, {2, 3, true, true, true}});
    frames.push_back(f);
  }
  Made m;
  BS_ASSIGN_OR_RETURN(auto out, EncodeLinear(h, frames, {1, 2, 3, 4, 7}, &m));
  bool crossed = false;  // an interpolated angle past pi, between key angles on both sides of it
  for (const auto& f : out) crossed = crossed || (f.interpolated && f.bones[0][kRa] > std::numbers::pi + 1e-3);
  if (!crossed) return MakeError(ErrorCode::kCorrupt, "no interpolated angle crosses pi");
  m.required = {"interpolation=linear", "header_version=2", "key_frame_index", "interpolated=17", "frames=25", "rotation_orders=3",
                "interpolated_scale_orientation=17", "interpolated_muscles=17"};
  return m;
}

// The rANS coder (entropy_coder 1) with linear interpolation: prediction order 2, intra
// refresh every 8 frames, gaps of 1 to 3 frames (three of them before an intra unit), four
// bones of four rotation orders. The FBA-coded stream of the same frames decodes to the same
// frames, interpolated ones included.
Result<Made> RansLinearKeyframes() {
  BbaHeader h = MakeHeader(Ids(4, 50), 2, 8, 2);
  for (int b = 0; b < 4; ++b) h.bones[static_cast<size_t>(b)].rotation_order = static_cast<uint8_t>(b * 6 + 1);
  h.interpolation = BbaInterpolation::kLinear;
  h.entropy_coder = BbaEntropyCoder::kRans;
  std::vector<BbaSourceFrame> frames;
  for (uint32_t n = 0; n < 40; ++n) {
    if (n % 9 == 2 || n % 9 == 5 || n % 9 == 6 || n == 14 || n == 15 || n == 16) continue;
    BbaSourceFrame f = Frame(h, n);
    for (int b = 0; b < 4; ++b) {
      for (int c : {kTx, kTy, kTz, kRa, kRb, kRc}) f.bones[static_cast<size_t>(b)][static_cast<size_t>(c)] = Smooth(b, c, n);
      f.mask.bones.push_back({static_cast<uint16_t>(b), BoneMask{0x3f}});
    }
    frames.push_back(f);
  }
  Made m;
  BS_ASSIGN_OR_RETURN(auto out, EncodeLinear(h, frames, {1, 2, 3}, &m));
  BbaHeader fba_header = h;
  fba_header.entropy_coder = BbaEntropyCoder::kFba;
  BS_ASSIGN_OR_RETURN(auto fba_bytes, EncodeFile(fba_header, frames, Keep()));
  BS_ASSIGN_OR_RETURN(auto fba, DecodeAll(fba_bytes));
  if (fba.size() != out.size()) return MakeError(ErrorCode::kCorrupt, "the FBA-coded stream has another frame count");
  for (size_t i = 0; i < out.size(); ++i) {
    if (fba[i].bones != out[i].bones || fba[i].interpolated != out[i].interpolated) {
      return MakeError(ErrorCode::kCorrupt, "frame " + std::to_string(out[i].frame_number) + " differs from the FBA coder's");
    }
  }
  m.required = {"interpolation=linear", "entropy_coder=rans", "order=2", "key_frame_index", "key_frame_index_intra=3", "interpolated=14", "frames=40"};
  return m;
}

std::vector<Case> InterpolationPositiveCases() {
  return {
      {"linear_keyframes.bba",
       "header extension 6: linear interpolation of all 16 bone components and the muscles; gaps of 1, 2, 3, 4, 7 frames; an angle crossing pi",
       LinearKeyframes},
      {"rans_linear_keyframes.bba", "linear interpolation with the rANS coder, prediction order 2, intra refresh, gaps of 1 to 3 frames",
       RansLinearKeyframes},
  };
}

std::vector<NegCase> InterpolationNegativeCases() {
  std::vector<NegCase> n;
  auto head_case = [&](const std::string& file, const std::string& code, const std::string& sub, const std::string& what,
                       std::vector<RawHeader::Extension> extensions) {
    n.push_back({file, code, sub, what, [extensions] {
                   RawHeader h;
                   h.version = 2;
                   h.extensions = extensions;
                   return Container(h.Bytes(), ValidUnits());
                 }});
  };
  head_case("header_interpolation_2.bba", "unsupported", "interpolation 2 (0 slerp, 1 linear)", "extension 6 with interpolation 2",
            {{6, 3, {2}}});
  head_case("header_interpolation_twice.bba", "corrupt", "header extension 6 (interpolation) twice", "extension 6 twice (1, then 1)",
            {{6, 3, {1}}, {6, 3, {1}}});
  head_case("header_interpolation_length.bba", "corrupt", "interpolation shorter than their extension length",
            "extension 6 declares 4 bits for its 3-bit field", {{6, 4, {1}, 1}});
  return n;
}

}  // namespace
}  // namespace bonestream::conformance
