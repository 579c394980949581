#include <cmath>
#include <cstring>
#include <set>

#include "bba_syntax.hpp"
#include "bonestream/codec/quantizer.hpp"

namespace bonestream::codec {

int ClassOfBoneComponent(int component) {
  switch (GroupOf(component)) {
    case kGroupTranslation: return kClassTranslation;
    case kGroupRotation: return kClassRotation;
    case kGroupScale: return kClassScale;
    case kGroupScaleOrientation: return component == kSoAngle ? kClassScaleOrientationAngle : kClassScaleOrientationAxis;
    default: return kClassCenter;
  }
}

double BbaHeader::QStep(int cls) const { return step[static_cast<size_t>(cls)] * RangeScaler(quant); }

double BbaHeader::LevelStep(int cls) const {
  return mode == BbaCodingMode::kDct ? step[static_cast<size_t>(cls)] : QStep(cls);
}

namespace {
// The classes whose error grows with the lever of the bone (SPEC.md §4.1).
bool IsLeverClass(int cls) {
  return cls == kClassRotation || cls == kClassScale || cls == kClassScaleOrientationAngle;
}
}  // namespace

double BbaHeader::BoneLevelStep(size_t bone, int component) const {
  const int cls = ClassOfBoneComponent(component);
  const double s = LevelStep(cls);
  if (bone >= bone_step_shift.size() || !IsLeverClass(cls)) return s;
  return std::ldexp(s, bone_step_shift[bone]);
}

bool BbaHeader::HasBoneStepShifts() const {
  for (uint8_t shift : bone_step_shift)
    if (shift != 0) return true;
  return false;
}

uint32_t BbaHeader::WrittenVersion() const {
  if (interpolation != BbaInterpolation::kSlerp) return kBbaStreamVersionExtended;  // extension 6
  return HasBoneStepShifts() || entropy_coder != BbaEntropyCoder::kFba ? kBbaStreamVersionExtended : kBbaStreamVersion;
}

Status BbaHeader::Validate() const {
  if (version != kBbaStreamVersion && version != kBbaStreamVersionExtended) {
    return MakeError(ErrorCode::kUnsupported, "BBA stream version " + std::to_string(version) + " (this decoder reads versions " +
                                                  std::to_string(kBbaStreamVersion) + " and " + std::to_string(kBbaStreamVersionExtended) + ")");
  }
  if (!(frame_rate > 0.0) || !std::isfinite(frame_rate) || frame_rate > 100000.0) {
    return MakeError(ErrorCode::kCorrupt, "frame rate must be in (0, 100000] frames/s");
  }
  if (mode != BbaCodingMode::kPredictive && mode != BbaCodingMode::kDct) {
    return MakeError(ErrorCode::kUnsupported, "unknown coding mode " + std::to_string(static_cast<int>(mode)));
  }
  if (quant < 0 || quant > kMaxQuant) return MakeError(ErrorCode::kOutOfRange, "Q must be 0..31, got " + std::to_string(quant));
  if (prediction_order != 1 && prediction_order != 2) {
    return MakeError(ErrorCode::kCorrupt, "prediction order must be 1 or 2, got " + std::to_string(prediction_order));
  }
  for (int c = 0; c < kBbaClasses; ++c) {
    const double s = step[static_cast<size_t>(c)];
    if (!(s > 0.0) || !std::isfinite(s)) return MakeError(ErrorCode::kCorrupt, "step of class " + std::to_string(c) + " must be > 0");
    const auto& r = ranges[static_cast<size_t>(c)];
    for (const LevelRange* lr : {&r.intra, &r.predicted}) {
      if (lr->min > lr->max || lr->min < -bba::kMaxLevel || lr->max > bba::kMaxLevel) {
        return MakeError(ErrorCode::kCorrupt, "range of class " + std::to_string(c) + " is empty or beyond 2^30 levels");
      }
    }
    if (r.predicted.span() > bba::kMaxPredictedSpan) {
      return MakeError(ErrorCode::kCorrupt, "predicted range of class " + std::to_string(c) + " wider than 16382 levels");
    }
  }
  if (bones.size() > static_cast<size_t>(kMaxIdCount) || muscles.size() > static_cast<size_t>(kMaxIdCount)) {
    return MakeError(ErrorCode::kLimit, "more than 1024 bones or muscles");
  }
  if (entropy_coder != BbaEntropyCoder::kFba && !IsRans(entropy_coder)) {
    return MakeError(ErrorCode::kUnsupported, "unknown entropy coder " + std::to_string(static_cast<int>(entropy_coder)));
  }
  if (IsRans(entropy_coder) && mode != BbaCodingMode::kPredictive) {
    return MakeError(ErrorCode::kUnsupported, "the rANS entropy coder is defined for the predictive mode only");
  }
  if (interpolation != BbaInterpolation::kSlerp && interpolation != BbaInterpolation::kLinear) {
    return MakeError(ErrorCode::kUnsupported, "unknown interpolation " + std::to_string(static_cast<int>(interpolation)));
  }
  std::set<int> seen;
  for (const auto& b : bones) {
    if (b.id > kMaxBoneId) return MakeError(ErrorCode::kOutOfRange, "boneID " + std::to_string(b.id) + " out of 0..1023");
    if (b.rotation_order >= 24) return MakeError(ErrorCode::kOutOfRange, "rotationOrder of bone " + std::to_string(b.id) + " out of 0..23");
    if (!seen.insert(b.id).second) return MakeError(ErrorCode::kCorrupt, "boneID " + std::to_string(b.id) + " appears twice in the ID set");
  }
  seen.clear();
  for (const auto& m : muscles) {
    if (m.id > kMaxMuscleId) return MakeError(ErrorCode::kOutOfRange, "muscleID " + std::to_string(m.id) + " out of 0..1023");
    if (!seen.insert(m.id).second) return MakeError(ErrorCode::kCorrupt, "muscleID " + std::to_string(m.id) + " appears twice in the ID set");
  }
  if (!bone_step_shift.empty() && bone_step_shift.size() != bones.size()) {
    return MakeError(ErrorCode::kCorrupt, "bone step shifts: " + std::to_string(bone_step_shift.size()) + " for " +
                                              std::to_string(bones.size()) + " bones");
  }
  for (size_t b = 0; b < bone_step_shift.size(); ++b) {
    if (bone_step_shift[b] > kMaxBoneStepShift) {
      return MakeError(ErrorCode::kOutOfRange, "step shift " + std::to_string(bone_step_shift[b]) + " of bone " + std::to_string(bones[b].id) +
                                                   " over " + std::to_string(kMaxBoneStepShift));
    }
  }
  return Status::Ok();
}

namespace {

void WriteF64(BitWriter& w, double v) {
  uint64_t u;
  std::memcpy(&u, &v, sizeof u);
  w.WriteBits(static_cast<uint32_t>(u >> 32), 32);
  w.WriteBits(static_cast<uint32_t>(u & 0xffffffffu), 32);
}

Result<double> ReadF64(BitReader& r) {
  BS_ASSIGN_OR_RETURN(uint32_t hi, r.ReadBits(32));
  BS_ASSIGN_OR_RETURN(uint32_t lo, r.ReadBits(32));
  const uint64_t u = (static_cast<uint64_t>(hi) << 32) | lo;
  double v;
  std::memcpy(&v, &u, sizeof v);
  return v;
}

void WriteRange(BitWriter& w, const LevelRange& r) {
  w.WriteSe(static_cast<int32_t>(r.min));
  w.WriteUe(static_cast<uint32_t>(r.max - r.min));
}

Result<LevelRange> ReadRange(BitReader& r) {
  LevelRange out;
  BS_ASSIGN_OR_RETURN(int32_t min, r.ReadSe());
  BS_ASSIGN_OR_RETURN(uint32_t width, r.ReadUe());
  out.min = min;
  out.max = static_cast<int64_t>(min) + width;
  return out;
}

// Header extensions (version 2, SPEC.md §4.1): type, payload length in bits, payload.
// Even types change how the stream decodes (an unknown one is unsupported); odd types are
// informative (an unknown one is skipped).
constexpr uint32_t kExtensionBoneStepShift = 2;
constexpr uint32_t kExtensionEntropyCoder = 4;
constexpr uint32_t kExtensionInterpolation = 6;

void WriteExtension(BitWriter& w, uint32_t type, const std::vector<uint32_t>& ue_values) {
  BitWriter payload;
  for (uint32_t v : ue_values) payload.WriteUe(v);
  const uint64_t bits = payload.bit_count();
  w.WriteUe(type);
  w.WriteUe(static_cast<uint32_t>(bits));
  const std::vector<uint8_t> bytes = payload.TakeBytes();
  for (uint64_t i = 0; i < bits; ++i) w.WriteBits((bytes[i / 8] >> (7 - i % 8)) & 1u, 1);
}

void WriteExtensions(BitWriter& w, const BbaHeader& h) {
  const bool shifts = h.HasBoneStepShifts();
  const bool coder = h.entropy_coder != BbaEntropyCoder::kFba;
  const bool interpolation = h.interpolation != BbaInterpolation::kSlerp;  // 0 (slerp): omitted
  w.WriteUe((shifts ? 1u : 0u) + (coder ? 1u : 0u) + (interpolation ? 1u : 0u));  // extension_count
  if (shifts) WriteExtension(w, kExtensionBoneStepShift, std::vector<uint32_t>(h.bone_step_shift.begin(), h.bone_step_shift.end()));
  if (coder) WriteExtension(w, kExtensionEntropyCoder, {static_cast<uint32_t>(h.entropy_coder)});
  if (interpolation) WriteExtension(w, kExtensionInterpolation, {static_cast<uint32_t>(h.interpolation)});
}

Status ReadExtensions(BitReader& r, BbaHeader* h) {
  BS_ASSIGN_OR_RETURN(uint32_t count, r.ReadUe());
  if (count > 64) return MakeError(ErrorCode::kLimit, r.Where() + "header extension count " + std::to_string(count) + " over 64");
  bool seen_shift = false, seen_coder = false;
  bool seen_interpolation = false;
  for (uint32_t e = 0; e < count; ++e) {
    BS_ASSIGN_OR_RETURN(uint32_t type, r.ReadUe());
    BS_ASSIGN_OR_RETURN(uint32_t bits, r.ReadUe());
    if (bits > r.bits_left()) {
      return MakeError(ErrorCode::kTruncated, r.Where() + "header extension " + std::to_string(type) + " of " + std::to_string(bits) +
                                                  " bits is longer than the header");
    }
    const uint64_t end = r.bits_left() - bits;
    std::string what;
    if (type == kExtensionBoneStepShift) {
      if (seen_shift) return MakeError(ErrorCode::kCorrupt, r.Where() + "header extension 2 (bone step shifts) twice");
      seen_shift = true;
      what = "bone step shifts";
      h->bone_step_shift.resize(h->bones.size());
      for (auto& shift : h->bone_step_shift) {
        BS_ASSIGN_OR_RETURN(uint32_t v, r.ReadUe());
        if (v > static_cast<uint32_t>(kMaxBoneStepShift)) {
          return MakeError(ErrorCode::kOutOfRange, r.Where() + "bone step shift " + std::to_string(v) + " over " + std::to_string(kMaxBoneStepShift));
        }
        shift = static_cast<uint8_t>(v);
      }
    } else if (type == kExtensionEntropyCoder) {
      if (seen_coder) return MakeError(ErrorCode::kCorrupt, r.Where() + "header extension 4 (entropy_coder) twice");
      seen_coder = true;
      what = "entropy_coder";
      BS_ASSIGN_OR_RETURN(uint32_t coder, r.ReadUe());
      if (coder > static_cast<uint32_t>(BbaEntropyCoder::kRansChained)) {
        return MakeError(ErrorCode::kUnsupported,
                         r.Where() + "entropy_coder " + std::to_string(coder) + " (0 FBA, 1 rANS, 2 rANS with chained states)");
      }
      h->entropy_coder = static_cast<BbaEntropyCoder>(coder);
    } else if (type == kExtensionInterpolation) {
      if (seen_interpolation) return MakeError(ErrorCode::kCorrupt, r.Where() + "header extension 6 (interpolation) twice");
      seen_interpolation = true;
      what = "interpolation";
      BS_ASSIGN_OR_RETURN(uint32_t interpolation, r.ReadUe());
      if (interpolation > static_cast<uint32_t>(BbaInterpolation::kLinear)) {
        return MakeError(ErrorCode::kUnsupported, r.Where() + "interpolation " + std::to_string(interpolation) + " (0 slerp, 1 linear)");
      }
      h->interpolation = static_cast<BbaInterpolation>(interpolation);
    } else if (type % 2 == 0) {
      return MakeError(ErrorCode::kUnsupported, r.Where() + "header extension type " + std::to_string(type) + " (this decoder knows types 2, 4 and 6)");
    } else {
      for (uint32_t i = 0; i < bits; ++i) BS_RETURN_IF_ERROR(r.ReadBit().status());
      continue;
    }
    if (r.bits_left() < end) return MakeError(ErrorCode::kCorrupt, r.Where() + what + " longer than their extension length");
    if (r.bits_left() != end) return MakeError(ErrorCode::kCorrupt, r.Where() + what + " shorter than their extension length");
  }
  return Status::Ok();
}

}  // namespace

std::vector<uint8_t> SerializeBbaHeader(const BbaHeader& h) {
  BitWriter w;
  const uint32_t version = h.WrittenVersion();
  w.WriteBits(version, 8);
  WriteF64(w, h.frame_rate);
  w.WriteBits(static_cast<uint32_t>(h.mode), 2);
  w.WriteBits(static_cast<uint32_t>(h.quant), 5);
  w.WriteBits(static_cast<uint32_t>(h.prediction_order), 2);
  w.WriteUe(h.intra_period);
  for (int c = 0; c < kBbaClasses; ++c) WriteF64(w, h.step[static_cast<size_t>(c)]);
  for (int c = 0; c < kBbaClasses; ++c) {
    WriteRange(w, h.ranges[static_cast<size_t>(c)].intra);
    WriteRange(w, h.ranges[static_cast<size_t>(c)].predicted);
  }
  w.WriteBits(static_cast<uint32_t>(h.bones.size()), 11);
  for (const auto& b : h.bones) {
    w.WriteBits(b.id, 10);
    w.WriteBits(b.rotation_order, 5);
  }
  w.WriteBits(static_cast<uint32_t>(h.muscles.size()), 11);
  for (const auto& m : h.muscles) w.WriteBits(m.id, 10);
  if (version == kBbaStreamVersionExtended) WriteExtensions(w, h);
  w.AlignZero();
  return w.TakeBytes();
}

Result<BbaHeader> ParseBbaHeader(const uint8_t* data, size_t size) {
  BitReader r(data, size);
  BbaHeader h;
  auto fail = [&](const Error& e) { return MakeError(e.code, "BBA header: " + e.message); };
  auto parse = [&]() -> Status {
    BS_ASSIGN_OR_RETURN(h.version, r.ReadBits(8));
    if (h.version != kBbaStreamVersion && h.version != kBbaStreamVersionExtended) return h.Validate();
    BS_ASSIGN_OR_RETURN(h.frame_rate, ReadF64(r));
    BS_ASSIGN_OR_RETURN(uint32_t mode, r.ReadBits(2));
    h.mode = static_cast<BbaCodingMode>(mode);
    BS_ASSIGN_OR_RETURN(uint32_t q, r.ReadBits(5));
    h.quant = static_cast<int>(q);
    BS_ASSIGN_OR_RETURN(uint32_t order, r.ReadBits(2));
    h.prediction_order = static_cast<int>(order);
    BS_ASSIGN_OR_RETURN(h.intra_period, r.ReadUe());
    for (int c = 0; c < kBbaClasses; ++c) {
      BS_ASSIGN_OR_RETURN(h.step[static_cast<size_t>(c)], ReadF64(r));
    }
    for (int c = 0; c < kBbaClasses; ++c) {
      BS_ASSIGN_OR_RETURN(h.ranges[static_cast<size_t>(c)].intra, ReadRange(r));
      BS_ASSIGN_OR_RETURN(h.ranges[static_cast<size_t>(c)].predicted, ReadRange(r));
    }
    BS_ASSIGN_OR_RETURN(uint32_t nb, r.ReadBits(11));
    if (nb > static_cast<uint32_t>(kMaxIdCount)) return MakeError(ErrorCode::kLimit, r.Where() + "bone count " + std::to_string(nb) + " over 1024");
    if (static_cast<uint64_t>(nb) * 15 > r.bits_left()) return MakeError(ErrorCode::kTruncated, r.Where() + "bone ID set longer than the header");
    h.bones.resize(nb);
    for (auto& b : h.bones) {
      BS_ASSIGN_OR_RETURN(uint32_t id, r.ReadBits(10));
      BS_ASSIGN_OR_RETURN(uint32_t ro, r.ReadBits(5));
      b.id = static_cast<uint16_t>(id);
      b.rotation_order = static_cast<uint8_t>(ro);
    }
    BS_ASSIGN_OR_RETURN(uint32_t nm, r.ReadBits(11));
    if (nm > static_cast<uint32_t>(kMaxIdCount)) return MakeError(ErrorCode::kLimit, r.Where() + "muscle count " + std::to_string(nm) + " over 1024");
    if (static_cast<uint64_t>(nm) * 10 > r.bits_left()) return MakeError(ErrorCode::kTruncated, r.Where() + "muscle ID set longer than the header");
    h.muscles.resize(nm);
    for (auto& m : h.muscles) {
      BS_ASSIGN_OR_RETURN(uint32_t id, r.ReadBits(10));
      m.id = static_cast<uint16_t>(id);
    }
    if (h.version == kBbaStreamVersionExtended) BS_RETURN_IF_ERROR(ReadExtensions(r, &h));
    BS_RETURN_IF_ERROR(h.Validate());
    // the record holds the header and its padding, nothing else (SPEC.md §9)
    if (r.bits_left() >= 8) {
      return MakeError(ErrorCode::kCorrupt, r.Where() + std::to_string(r.bits_left() / 8) + " bytes after the header's padding");
    }
    BS_ASSIGN_OR_RETURN(uint32_t pad, r.ReadBits(static_cast<int>(r.bits_left())));
    if (pad != 0) return MakeError(ErrorCode::kCorrupt, r.Where() + "non-zero padding after the header");
    return Status::Ok();
  };
  Status st = parse();
  if (!st.ok()) return fail(st.error());
  return h;
}

}  // namespace bonestream::codec
