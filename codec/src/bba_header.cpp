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

Status BbaHeader::Validate() const {
  if (version != kBbaStreamVersion) {
    return MakeError(ErrorCode::kUnsupported, "BBA stream version " + std::to_string(version) + " (this decoder reads version " +
                                                  std::to_string(kBbaStreamVersion) + ")");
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
  if (entropy_coder != BbaEntropyCoder::kFba && entropy_coder != BbaEntropyCoder::kRans) {
    return MakeError(ErrorCode::kUnsupported, "unknown entropy coder " + std::to_string(static_cast<int>(entropy_coder)));
  }
  if (entropy_coder == BbaEntropyCoder::kRans && mode != BbaCodingMode::kPredictive) {
    return MakeError(ErrorCode::kUnsupported, "the rANS entropy coder is defined for the predictive mode only");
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

// ---- header extensions (SPEC.md §10.1) ----
// After the padded base header: zero or more fields ext_type u8, ext_length u8, ext_length
// bytes. A header that ends after the padding has every field at its default.
constexpr uint32_t kExtEntropyCoder = 1;  // 1 byte: BbaEntropyCoder

void WriteHeaderExtensions(BitWriter& w, const BbaHeader& h) {
  if (h.entropy_coder != BbaEntropyCoder::kFba) {
    w.WriteBits(kExtEntropyCoder, 8);
    w.WriteBits(1, 8);
    w.WriteBits(static_cast<uint32_t>(h.entropy_coder), 8);
  }
}

Status ReadHeaderExtensions(BitReader& r, BbaHeader* h) {
  const uint64_t pad = r.bits_left() % 8;
  BS_ASSIGN_OR_RETURN(uint32_t zeros, r.ReadBits(static_cast<int>(pad)));
  if (zeros != 0) return MakeError(ErrorCode::kCorrupt, r.Where() + "non-zero padding after the muscle ID set");
  bool seen_coder = false;
  while (r.bits_left() > 0) {
    BS_ASSIGN_OR_RETURN(uint32_t type, r.ReadBits(8));
    BS_ASSIGN_OR_RETURN(uint32_t length, r.ReadBits(8));
    if (static_cast<uint64_t>(length) * 8 > r.bits_left()) {
      return MakeError(ErrorCode::kTruncated, r.Where() + "header extension " + std::to_string(type) + " longer than the header");
    }
    if (type != kExtEntropyCoder) {
      return MakeError(ErrorCode::kUnsupported, r.Where() + "unknown header extension " + std::to_string(type));
    }
    if (length != 1 || seen_coder) return MakeError(ErrorCode::kCorrupt, r.Where() + "entropy_coder extension: one byte, once");
    seen_coder = true;
    BS_ASSIGN_OR_RETURN(uint32_t coder, r.ReadBits(8));
    h->entropy_coder = static_cast<BbaEntropyCoder>(coder);
  }
  return Status::Ok();
}

}  // namespace

std::vector<uint8_t> SerializeBbaHeader(const BbaHeader& h) {
  BitWriter w;
  w.WriteBits(h.version, 8);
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
  w.AlignZero();
  WriteHeaderExtensions(w, h);
  return w.TakeBytes();
}

Result<BbaHeader> ParseBbaHeader(const uint8_t* data, size_t size) {
  BitReader r(data, size);
  BbaHeader h;
  auto fail = [&](const Error& e) { return MakeError(e.code, "BBA header: " + e.message); };
  auto parse = [&]() -> Status {
    BS_ASSIGN_OR_RETURN(h.version, r.ReadBits(8));
    if (h.version != kBbaStreamVersion) return h.Validate();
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
