#include "bba_syntax.hpp"

#include <cmath>
#include <numbers>

#include <bit>
#include <set>

namespace bonestream::codec {

bool BbaFrameMask::operator==(const BbaFrameMask& o) const {
  if (bones.size() != o.bones.size() || muscles.size() != o.muscles.size()) return false;
  for (size_t i = 0; i < bones.size(); ++i) {
    if (bones[i].bone != o.bones[i].bone || bones[i].mask != o.bones[i].mask) return false;
  }
  for (size_t i = 0; i < muscles.size(); ++i) {
    const auto& a = muscles[i];
    const auto& b = o.muscles[i];
    if (a.muscle != b.muscle || a.mask.num_control_points != b.mask.num_control_points ||
        a.mask.num_knots != b.mask.num_knots || a.mask.control_points != b.mask.control_points ||
        a.mask.weights != b.mask.weights || a.mask.knots != b.mask.knots) {
      return false;
    }
  }
  return true;
}

size_t BbaFrameMask::ValueCount() const {
  size_t n = 0;
  for (const auto& b : bones) n += static_cast<size_t>(std::popcount(b.mask));
  for (const auto& m : muscles) {
    if (m.mask.control_points) n += 3 * static_cast<size_t>(m.mask.num_control_points);
    if (m.mask.weights) n += static_cast<size_t>(m.mask.num_control_points);
    if (m.mask.knots) n += static_cast<size_t>(m.mask.num_knots);
  }
  return n;
}

std::vector<int> ValueClasses(const BbaFrameMask& mask) {
  std::vector<int> classes;
  for (uint32_t key : bba::ValueKeys(mask)) classes.push_back(bba::ClassOfKey(key));
  return classes;
}

double UnwrapAngle(double v, double previous) {
  return v + 2 * std::numbers::pi * std::round((previous - v) / (2 * std::numbers::pi));
}

namespace bba {

std::vector<uint32_t> ValueKeys(const BbaFrameMask& mask) {
  std::vector<uint32_t> keys;
  keys.reserve(mask.ValueCount());
  for (const auto& b : mask.bones) {
    for (int c = 0; c < kBoneComponents; ++c) {
      if (b.mask & (1u << c)) keys.push_back(static_cast<uint32_t>(b.bone) * 16u + static_cast<uint32_t>(c));
    }
  }
  for (const auto& m : mask.muscles) {
    const uint32_t base = kMuscleKeyBase + static_cast<uint32_t>(m.muscle) * 512u;
    if (m.mask.control_points) {
      for (int p = 0; p < 3 * m.mask.num_control_points; ++p) keys.push_back(base + static_cast<uint32_t>(p));
    }
    if (m.mask.weights) {
      for (int p = 0; p < m.mask.num_control_points; ++p) keys.push_back(base + 189u + static_cast<uint32_t>(p));
    }
    if (m.mask.knots) {
      for (int k = 0; k < m.mask.num_knots; ++k) keys.push_back(base + 252u + static_cast<uint32_t>(k));
    }
  }
  return keys;
}

int ClassOfKey(uint32_t key) {
  if (key < kMuscleKeyBase) return ClassOfBoneComponent(static_cast<int>(key % 16u));
  const uint32_t v = (key - kMuscleKeyBase) % 512u;
  return v < 189u ? kClassMuscleControlPoint : v < 252u ? kClassMuscleWeight : kClassMuscleKnot;
}

double KeyStep(const BbaHeader& h, uint32_t key) {
  if (key < kMuscleKeyBase) return h.BoneLevelStep(key / 16u, static_cast<int>(key % 16u));
  return h.LevelStep(ClassOfKey(key));
}

bool IsAngleKey(uint32_t key) {
  if (key >= kMuscleKeyBase) return false;
  const int c = static_cast<int>(key % 16u);
  return (c >= kRa && c <= kRc) || c == kSoAngle;
}

namespace {
struct MuscleSlot {
  uint32_t muscle = 0;
  int array = 0;  // 0 control points, 1 weights, 2 knots
  size_t index = 0;
};
MuscleSlot MuscleSlotOf(uint32_t key) {
  const uint32_t m = (key - kMuscleKeyBase) / 512u;
  const uint32_t v = (key - kMuscleKeyBase) % 512u;
  if (v < 189u) return {m, 0, v};
  if (v < 252u) return {m, 1, v - 189u};
  return {m, 2, v - 252u};
}
}  // namespace

bool ValueOf(const BbaSourceFrame& f, uint32_t key, double* out) {
  if (key < kMuscleKeyBase) {
    const size_t b = key / 16u;
    if (b >= f.bones.size()) return false;
    *out = f.bones[b][key % 16u];
    return true;
  }
  const MuscleSlot s = MuscleSlotOf(key);
  if (s.muscle >= f.muscles.size()) return false;
  const MuscleValues& mv = f.muscles[s.muscle];
  const std::vector<double>& arr = s.array == 0 ? mv.control_points : s.array == 1 ? mv.weights : mv.knots;
  if (s.index >= arr.size()) return false;
  *out = arr[s.index];
  return true;
}

void SetValue(BbaDecodedFrame& f, uint32_t key, double v) {
  if (key < kMuscleKeyBase) {
    f.bones[key / 16u][key % 16u] = v;
    return;
  }
  const MuscleSlot s = MuscleSlotOf(key);
  MuscleValues& mv = f.muscles[s.muscle];
  (s.array == 0 ? mv.control_points : s.array == 1 ? mv.weights : mv.knots)[s.index] = v;
}

void SizeMuscles(BbaDecodedFrame& f, const BbaFrameMask& mask) {
  for (const auto& e : mask.muscles) {
    MuscleValues& mv = f.muscles[e.muscle];
    mv.control_points.resize(3 * static_cast<size_t>(e.mask.num_control_points), 0.0);
    mv.weights.resize(static_cast<size_t>(e.mask.num_control_points), 0.0);
    mv.knots.resize(static_cast<size_t>(e.mask.num_knots), 0.0);
  }
}

double Unwrap(std::map<uint32_t, double>& previous, uint32_t key, double v) {
  auto it = previous.find(key);
  if (it != previous.end()) v = UnwrapAngle(v, it->second);
  previous[key] = v;
  return v;
}

Status CheckSourceFrame(const BbaHeader& h, const BbaSourceFrame& src, const std::string& where,
                        const std::map<uint16_t, std::pair<int, int>>& counts, bool* counts_changed) {
  if (src.bones.size() != h.bones.size() || src.muscles.size() != h.muscles.size()) {
    return MakeError(ErrorCode::kInvalidArgument, where + "the frame must hold one value set per bone and muscle of the ID sets");
  }
  for (const auto& e : src.mask.bones) {
    if (e.bone >= h.bones.size()) return MakeError(ErrorCode::kInvalidArgument, where + "mask names a bone outside the ID set");
  }
  *counts_changed = false;
  for (const auto& e : src.mask.muscles) {
    if (e.muscle >= h.muscles.size()) return MakeError(ErrorCode::kInvalidArgument, where + "mask names a muscle outside the ID set");
    if (e.mask.num_control_points < 0 || e.mask.num_control_points > kMaxCurveCount || e.mask.num_knots < 0 ||
        e.mask.num_knots > kMaxCurveCount) {
      return MakeError(ErrorCode::kOutOfRange, where + "muscle control-point and knot counts must be 0..63");
    }
    auto it = counts.find(e.muscle);
    if (it != counts.end() && it->second != std::make_pair(e.mask.num_control_points, e.mask.num_knots)) *counts_changed = true;
  }
  return Status::Ok();
}

void WriteMask(BitWriter& w, const BbaHeader& h, const BbaFrameMask& mask) {
  w.WriteBits(static_cast<uint32_t>(mask.bones.size()), 11);
  for (const auto& b : mask.bones) {
    w.WriteBits(h.bones[b.bone].id, 10);
    for (int g = 0; g < kBoneGroups; ++g) {
      const int first = kGroupFirst[static_cast<size_t>(g)];
      const int size = kGroupSize[static_cast<size_t>(g)];
      const uint32_t bits = (b.mask >> first) & ((1u << size) - 1u);
      w.WriteBit(bits != 0);
      if (bits) {
        for (int c = 0; c < size; ++c) w.WriteBit((bits >> c) & 1u);
      }
    }
  }
  w.WriteBits(static_cast<uint32_t>(mask.muscles.size()), 11);
  for (const auto& m : mask.muscles) {
    w.WriteBits(h.muscles[m.muscle].id, 10);
    w.WriteBits(static_cast<uint32_t>(m.mask.num_control_points), 6);
    w.WriteBits(static_cast<uint32_t>(m.mask.num_knots), 6);
    w.WriteBit(m.mask.control_points);
    w.WriteBit(m.mask.weights);
    w.WriteBit(m.mask.knots);
  }
}

Result<BbaFrameMask> ReadMask(BitReader& r, const BbaHeader& h) {
  BbaFrameMask mask;
  BS_ASSIGN_OR_RETURN(uint32_t nb, r.ReadBits(11));
  if (nb > h.bones.size()) {
    return MakeError(ErrorCode::kCorrupt, r.Where() + "frame mask has " + std::to_string(nb) + " bone entries, the ID set " +
                                              std::to_string(h.bones.size()));
  }
  std::set<uint16_t> seen;
  for (uint32_t i = 0; i < nb; ++i) {
    const std::string where = r.Where();
    BS_ASSIGN_OR_RETURN(uint32_t id, r.ReadBits(10));
    int index = -1;
    for (size_t k = 0; k < h.bones.size(); ++k) {
      if (h.bones[k].id == id) index = static_cast<int>(k);
    }
    if (index < 0) return MakeError(ErrorCode::kCorrupt, where + "boneID " + std::to_string(id) + " is not in the stream's bone ID set");
    if (!seen.insert(static_cast<uint16_t>(index)).second) {
      return MakeError(ErrorCode::kCorrupt, where + "boneID " + std::to_string(id) + " appears twice in one frame mask");
    }
    BoneMaskEntry e;
    e.bone = static_cast<uint16_t>(index);
    for (int g = 0; g < kBoneGroups; ++g) {
      BS_ASSIGN_OR_RETURN(bool group, r.ReadBit());
      if (!group) continue;
      const int first = kGroupFirst[static_cast<size_t>(g)];
      uint32_t bits = 0;
      for (int c = 0; c < kGroupSize[static_cast<size_t>(g)]; ++c) {
        BS_ASSIGN_OR_RETURN(bool f, r.ReadBit());
        if (f) bits |= 1u << c;
      }
      if (bits == 0) {
        return MakeError(ErrorCode::kCorrupt, r.Where() + "inconsistent bone mask: group " + std::to_string(g) + " of boneID " +
                                                  std::to_string(id) + " is flagged but none of its components");
      }
      e.mask = static_cast<BoneMask>(e.mask | (bits << first));
    }
    mask.bones.push_back(e);
  }
  BS_ASSIGN_OR_RETURN(uint32_t nm, r.ReadBits(11));
  if (nm > h.muscles.size()) {
    return MakeError(ErrorCode::kCorrupt, r.Where() + "frame mask has " + std::to_string(nm) + " muscle entries, the ID set " +
                                              std::to_string(h.muscles.size()));
  }
  seen.clear();
  for (uint32_t i = 0; i < nm; ++i) {
    const std::string where = r.Where();
    BS_ASSIGN_OR_RETURN(uint32_t id, r.ReadBits(10));
    int index = -1;
    for (size_t k = 0; k < h.muscles.size(); ++k) {
      if (h.muscles[k].id == id) index = static_cast<int>(k);
    }
    if (index < 0) return MakeError(ErrorCode::kCorrupt, where + "muscleID " + std::to_string(id) + " is not in the stream's muscle ID set");
    if (!seen.insert(static_cast<uint16_t>(index)).second) {
      return MakeError(ErrorCode::kCorrupt, where + "muscleID " + std::to_string(id) + " appears twice in one frame mask");
    }
    MuscleMaskEntry e;
    e.muscle = static_cast<uint16_t>(index);
    BS_ASSIGN_OR_RETURN(uint32_t ncp, r.ReadBits(6));
    BS_ASSIGN_OR_RETURN(uint32_t nk, r.ReadBits(6));
    BS_ASSIGN_OR_RETURN(e.mask.control_points, r.ReadBit());
    BS_ASSIGN_OR_RETURN(e.mask.weights, r.ReadBit());
    BS_ASSIGN_OR_RETURN(e.mask.knots, r.ReadBit());
    e.mask.num_control_points = static_cast<int>(ncp);
    e.mask.num_knots = static_cast<int>(nk);
    if (((e.mask.control_points || e.mask.weights) && ncp == 0) || (e.mask.knots && nk == 0)) {
      return MakeError(ErrorCode::kCorrupt, r.Where() + "inconsistent muscle mask for muscleID " + std::to_string(id) +
                                                ": values flagged with a count of 0");
    }
    mask.muscles.push_back(e);
  }
  return mask;
}

void EncodeWide(ArithEncoder& e, int64_t level, const LevelRange& range) {
  const uint64_t span = range.span();
  const uint64_t v = static_cast<uint64_t>(level - range.min);
  if (span <= static_cast<uint64_t>(kArithMaxSymbols)) {
    e.EncodeUniform(static_cast<uint32_t>(v), static_cast<uint32_t>(span));
    return;
  }
  const uint64_t top = span - 1;
  int chunks = 1;
  while ((top >> (kChunkBits * static_cast<uint32_t>(chunks))) != 0) ++chunks;
  const uint32_t shift = kChunkBits * static_cast<uint32_t>(chunks - 1);
  e.EncodeUniform(static_cast<uint32_t>(v >> shift), static_cast<uint32_t>((top >> shift) + 1));
  for (int c = chunks - 2; c >= 0; --c) {
    e.EncodeUniform(static_cast<uint32_t>((v >> (kChunkBits * static_cast<uint32_t>(c))) & ((1u << kChunkBits) - 1)), 1u << kChunkBits);
  }
}

Result<int64_t> DecodeWide(ArithDecoder& d, const LevelRange& range) {
  const uint64_t span = range.span();
  uint64_t v = 0;
  if (span <= static_cast<uint64_t>(kArithMaxSymbols)) {
    BS_ASSIGN_OR_RETURN(uint32_t s, d.DecodeUniform(static_cast<uint32_t>(span)));
    v = s;
  } else {
    const uint64_t top = span - 1;
    int chunks = 1;
    while ((top >> (kChunkBits * static_cast<uint32_t>(chunks))) != 0) ++chunks;
    const uint32_t shift = kChunkBits * static_cast<uint32_t>(chunks - 1);
    BS_ASSIGN_OR_RETURN(uint32_t hi, d.DecodeUniform(static_cast<uint32_t>((top >> shift) + 1)));
    v = hi;
    for (int c = chunks - 2; c >= 0; --c) {
      BS_ASSIGN_OR_RETURN(uint32_t s, d.DecodeUniform(1u << kChunkBits));
      v = (v << kChunkBits) | s;
    }
    if (v > top) return MakeError(ErrorCode::kCorrupt, "intra value beyond its range");
  }
  return range.min + static_cast<int64_t>(v);
}

void EncodeEscape(ArithEncoder& e, int64_t residual) {
  const uint64_t mag = static_cast<uint64_t>(residual < 0 ? -residual : residual) + 1;  // >= 1
  int len = 0;
  while ((mag >> (len + 1)) != 0) ++len;
  for (int i = 0; i < len; ++i) e.EncodeUniform(0, 2);
  e.EncodeUniform(1, 2);
  for (int i = len - 1; i >= 0; --i) e.EncodeUniform(static_cast<uint32_t>((mag >> i) & 1u), 2);
  if (residual != 0) e.EncodeUniform(residual < 0 ? 1u : 0u, 2);
}

Result<int64_t> DecodeEscape(ArithDecoder& d) {
  int len = 0;
  for (;;) {
    BS_ASSIGN_OR_RETURN(uint32_t b, d.DecodeUniform(2));
    if (b) break;
    if (++len > 32) return MakeError(ErrorCode::kCorrupt, "escape magnitude longer than 32 bits");
  }
  uint64_t mag = 1;
  for (int i = 0; i < len; ++i) {
    BS_ASSIGN_OR_RETURN(uint32_t b, d.DecodeUniform(2));
    mag = (mag << 1) | b;
  }
  const int64_t m = static_cast<int64_t>(mag - 1);
  if (m > 2 * kMaxLevel) return MakeError(ErrorCode::kCorrupt, "escaped residual beyond 2^31 levels");
  if (m == 0) return int64_t{0};
  BS_ASSIGN_OR_RETURN(uint32_t sign, d.DecodeUniform(2));
  return sign ? -m : m;
}

void MagnitudeModels::Reset() {
  models.assign(static_cast<size_t>(kBbaClasses) * kMagnitudeContexts, FrequencyModel(kMagnitudeSymbols));
}

FrequencyModel& MagnitudeModels::For(int value_class, int previous_class) {
  const int ctx = previous_class < kMagnitudeContexts ? previous_class : kMagnitudeContexts - 1;
  return models[static_cast<size_t>(value_class * kMagnitudeContexts + ctx)];
}

int EncodeMagnitude(ArithEncoder& e, FrequencyModel& model, int64_t residual) {
  const uint64_t mag = static_cast<uint64_t>(residual < 0 ? -residual : residual);
  const int k = static_cast<int>(std::bit_width(mag));
  const int symbol = k == 0 ? 0 : (residual > 0 ? 2 * k - 1 : 2 * k);
  e.EncodeSymbol(symbol, model);
  model.Update(symbol);
  if (k > 1) EncodeWide(e, static_cast<int64_t>(mag - (uint64_t{1} << (k - 1))), {0, (int64_t{1} << (k - 1)) - 1});
  return k;
}

Result<int64_t> DecodeMagnitude(ArithDecoder& d, FrequencyModel& model, int* magnitude_class) {
  BS_ASSIGN_OR_RETURN(int symbol, d.DecodeSymbol(model));
  model.Update(symbol);
  const int k = (symbol + 1) / 2;
  *magnitude_class = k;
  if (k == 0) return int64_t{0};
  int64_t mag = int64_t{1} << (k - 1);
  if (k > 1) {
    BS_ASSIGN_OR_RETURN(int64_t low, DecodeWide(d, {0, (int64_t{1} << (k - 1)) - 1}));
    mag += low;
  }
  return (symbol & 1) ? mag : -mag;
}

void PredictedSlot::Start(const LevelRange& r, int64_t intra_level) {
  range = r;
  magnitude_class = 0;
  model.Reset(static_cast<int>(r.span() + 1));
  last = intra_level;
  before = intra_level;
  history = 1;
}

int64_t PredictedSlot::Predict(int order) const {
  if (order == 2 && history >= 2) return 2 * last - before;
  return last;
}

void PredictedSlot::Push(int64_t level) {
  before = last;
  last = level;
  if (history < 2) ++history;
}

}  // namespace bba
}  // namespace bonestream::codec
