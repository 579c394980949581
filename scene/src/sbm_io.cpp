// .sbm encoder / decoder (layout in scene/README.md "glTF and .sbm").
#include "bonestream/scene/sbm_io.hpp"

#include <zlib.h>

#include <algorithm>
#include <cstdint>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>

#include <draco/compression/decode.h>
#include <draco/compression/encode.h>
#include <draco/mesh/mesh.h>

#include "bonestream/codec/file_io.hpp"

namespace bonestream::scene {
namespace {

constexpr char kMagic[4] = {'B', 'S', 'B', 'M'};
constexpr uint16_t kFlagDraco = 1;
constexpr uint16_t kFlagAnimations = 2;
constexpr uint32_t kMaxNodeSection = 1u << 30;  // 1 GiB inflated
constexpr uint8_t kShapeDraco = 0, kShapeRawIndices = 1;

// ---- little-endian byte writer / bounds-checked reader --------------------------------------

class Writer {
 public:
  void U8(uint8_t v) { out_.push_back(v); }
  void U16(uint16_t v) {
    for (int i = 0; i < 2; ++i) out_.push_back(static_cast<uint8_t>(v >> (8 * i)));
  }
  void U32(uint32_t v) {
    for (int i = 0; i < 4; ++i) out_.push_back(static_cast<uint8_t>(v >> (8 * i)));
  }
  void I32(int32_t v) { U32(static_cast<uint32_t>(v)); }
  void F64(double v) {
    uint64_t u;
    std::memcpy(&u, &v, 8);
    for (int i = 0; i < 8; ++i) out_.push_back(static_cast<uint8_t>(u >> (8 * i)));
  }
  void Count(size_t n) { U32(static_cast<uint32_t>(n)); }
  void Str(const std::string& s) {
    Count(s.size());
    out_.insert(out_.end(), s.begin(), s.end());
  }
  void V2(const glm::dvec2& v) { F64(v.x), F64(v.y); }
  void V3(const glm::dvec3& v) { F64(v.x), F64(v.y), F64(v.z); }
  void V4(const glm::dvec4& v) { F64(v.x), F64(v.y), F64(v.z), F64(v.w); }
  void Doubles(const std::vector<double>& v) {
    Count(v.size());
    for (double x : v) F64(x);
  }
  void Ints(const std::vector<int32_t>& v) {
    Count(v.size());
    for (int32_t x : v) I32(x);
  }
  void V2s(const std::vector<glm::dvec2>& v) {
    Count(v.size());
    for (const auto& x : v) V2(x);
  }
  void V3s(const std::vector<glm::dvec3>& v) {
    Count(v.size());
    for (const auto& x : v) V3(x);
  }
  void V4s(const std::vector<glm::dvec4>& v) {
    Count(v.size());
    for (const auto& x : v) V4(x);
  }
  void Bytes(const std::vector<uint8_t>& b) { out_.insert(out_.end(), b.begin(), b.end()); }
  void Varint(uint32_t v) {
    while (v >= 0x80) {
      out_.push_back(static_cast<uint8_t>(v | 0x80));
      v >>= 7;
    }
    out_.push_back(static_cast<uint8_t>(v));
  }
  std::vector<uint8_t>& out() { return out_; }

 private:
  std::vector<uint8_t> out_;
};

class Reader {
 public:
  Reader(const uint8_t* data, size_t size, std::string section) : p_(data), n_(size), section_(std::move(section)) {}

  Status Need(size_t bytes) const {
    if (bytes > n_ - pos_) {
      return MakeError(ErrorCode::kTruncated, "sbm " + section_ + " section: byte " + std::to_string(pos_) +
                                                  ": needs " + std::to_string(bytes) + " more bytes, " +
                                                  std::to_string(n_ - pos_) + " left");
    }
    return Status::Ok();
  }
  Error Bad(const std::string& what) const {
    return MakeError(ErrorCode::kCorrupt, "sbm " + section_ + " section: byte " + std::to_string(pos_) + ": " + what);
  }
  Result<uint8_t> U8() {
    BS_RETURN_IF_ERROR(Need(1));
    return p_[pos_++];
  }
  Result<uint16_t> U16() {
    BS_RETURN_IF_ERROR(Need(2));
    const uint16_t v = static_cast<uint16_t>(p_[pos_] | (p_[pos_ + 1] << 8));
    pos_ += 2;
    return v;
  }
  Result<uint32_t> U32() {
    BS_RETURN_IF_ERROR(Need(4));
    uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= static_cast<uint32_t>(p_[pos_ + static_cast<size_t>(i)]) << (8 * i);
    pos_ += 4;
    return v;
  }
  Result<int32_t> I32() {
    BS_ASSIGN_OR_RETURN(uint32_t u, U32());
    return static_cast<int32_t>(u);
  }
  Result<double> F64() {
    BS_RETURN_IF_ERROR(Need(8));
    return RawF64();
  }
  // A count of elements of `elem_size` bytes each that must fit in what is left.
  Result<size_t> Count(size_t elem_size) {
    BS_ASSIGN_OR_RETURN(uint32_t n, U32());
    if (elem_size > 0 && n > (n_ - pos_) / elem_size) {
      return MakeError(ErrorCode::kTruncated, "sbm " + section_ + " section: byte " + std::to_string(pos_) +
                                                  ": count " + std::to_string(n) + " of " + std::to_string(elem_size) +
                                                  "-byte elements runs past the end");
    }
    return static_cast<size_t>(n);
  }
  Result<std::string> Str() {
    BS_ASSIGN_OR_RETURN(size_t n, Count(1));
    std::string s(reinterpret_cast<const char*>(p_ + pos_), n);
    pos_ += n;
    return s;
  }
  Result<glm::dvec2> V2() {
    BS_RETURN_IF_ERROR(Need(16));
    glm::dvec2 v(0.0);
    for (int i = 0; i < 2; ++i) v[i] = RawF64();
    return v;
  }
  Result<glm::dvec3> V3() {
    BS_RETURN_IF_ERROR(Need(24));
    glm::dvec3 v(0.0);
    for (int i = 0; i < 3; ++i) v[i] = RawF64();
    return v;
  }
  Result<glm::dvec4> V4() {
    BS_RETURN_IF_ERROR(Need(32));
    glm::dvec4 v(0.0);
    for (int i = 0; i < 4; ++i) v[i] = RawF64();
    return v;
  }
  Result<std::vector<double>> Doubles() {
    BS_ASSIGN_OR_RETURN(size_t n, Count(8));
    std::vector<double> v(n);
    for (auto& x : v) x = RawF64();
    return v;
  }
  Result<std::vector<int32_t>> Ints() {
    BS_ASSIGN_OR_RETURN(size_t n, Count(4));
    std::vector<int32_t> v(n);
    for (auto& x : v) {
      uint32_t u = 0;
      for (int i = 0; i < 4; ++i) u |= static_cast<uint32_t>(p_[pos_ + static_cast<size_t>(i)]) << (8 * i);
      pos_ += 4;
      x = static_cast<int32_t>(u);
    }
    return v;
  }
  Result<std::vector<glm::dvec2>> V2s() {
    BS_ASSIGN_OR_RETURN(size_t n, Count(16));
    std::vector<glm::dvec2> v(n);
    for (auto& x : v) x = {RawF64(), RawF64()};
    return v;
  }
  Result<std::vector<glm::dvec3>> V3s() {
    BS_ASSIGN_OR_RETURN(size_t n, Count(24));
    std::vector<glm::dvec3> v(n);
    for (auto& x : v) {
      const double a = RawF64(), b = RawF64();
      x = {a, b, RawF64()};
    }
    return v;
  }
  Result<std::vector<glm::dvec4>> V4s() {
    BS_ASSIGN_OR_RETURN(size_t n, Count(32));
    std::vector<glm::dvec4> v(n);
    for (auto& x : v) {
      const double a = RawF64(), b = RawF64(), c = RawF64();
      x = {a, b, c, RawF64()};
    }
    return v;
  }
  Result<const uint8_t*> Take(size_t n) {
    BS_RETURN_IF_ERROR(Need(n));
    const uint8_t* q = p_ + pos_;
    pos_ += n;
    return q;
  }
  Result<uint32_t> Varint() {
    uint32_t v = 0;
    for (int shift = 0; shift < 35; shift += 7) {
      BS_ASSIGN_OR_RETURN(uint8_t b, U8());
      if (shift == 28 && (b & 0xf0)) return Bad("varint overflows 32 bits");
      v |= static_cast<uint32_t>(b & 0x7f) << shift;
      if (!(b & 0x80)) return v;
    }
    return Bad("varint too long");
  }
  size_t pos() const { return pos_; }
  // The next 8 bytes as a double; the caller has checked Need().
  double RawF64() {
    uint64_t u = 0;
    for (int i = 0; i < 8; ++i) u |= static_cast<uint64_t>(p_[pos_ + static_cast<size_t>(i)]) << (8 * i);
    pos_ += 8;
    double v;
    std::memcpy(&v, &u, 8);
    return v;
  }
  size_t left() const { return n_ - pos_; }

 private:
  const uint8_t* p_;
  size_t n_;
  size_t pos_ = 0;
  std::string section_;
};

// ---- node section -------------------------------------------------------------------------

void PutMaterial(Writer& w, const SBMaterial& m) {
  w.Str(m.name);
  w.V3(m.diffuse_color);
  w.V3(m.specular_color);
  w.V3(m.emissive_color);
  w.F64(m.ambient_intensity);
  w.F64(m.shininess);
  w.F64(m.transparency);
  w.Str(m.texture_url);
}

Result<SBMaterial> GetMaterial(Reader& r) {
  SBMaterial m;
  BS_ASSIGN_OR_RETURN(m.name, r.Str());
  BS_ASSIGN_OR_RETURN(m.diffuse_color, r.V3());
  BS_ASSIGN_OR_RETURN(m.specular_color, r.V3());
  BS_ASSIGN_OR_RETURN(m.emissive_color, r.V3());
  BS_ASSIGN_OR_RETURN(m.ambient_intensity, r.F64());
  BS_ASSIGN_OR_RETURN(m.shininess, r.F64());
  BS_ASSIGN_OR_RETURN(m.transparency, r.F64());
  BS_ASSIGN_OR_RETURN(m.texture_url, r.Str());
  return m;
}

void PutRigid(Writer& w, const std::vector<SBRigidShape>& shapes) {
  w.Count(shapes.size());
  for (const SBRigidShape& s : shapes) {
    w.Str(s.name);
    PutMaterial(w, s.material);
    w.V3s(s.coord);
    w.V3s(s.normal);
    w.V2s(s.texcoord);
    w.Ints(s.indices);
  }
}

Result<std::vector<SBRigidShape>> GetRigid(Reader& r) {
  BS_ASSIGN_OR_RETURN(size_t n, r.Count(4 * 8));
  std::vector<SBRigidShape> out(n);
  for (SBRigidShape& s : out) {
    BS_ASSIGN_OR_RETURN(s.name, r.Str());
    BS_ASSIGN_OR_RETURN(s.material, GetMaterial(r));
    BS_ASSIGN_OR_RETURN(s.coord, r.V3s());
    BS_ASSIGN_OR_RETURN(s.normal, r.V3s());
    BS_ASSIGN_OR_RETURN(s.texcoord, r.V2s());
    BS_ASSIGN_OR_RETURN(s.indices, r.Ints());
  }
  return out;
}

void PutTransform(Writer& w, const glm::dvec3& center, const glm::dvec4& rotation, const glm::dvec3& translation,
                  const glm::dvec3& scale, const glm::dvec4& scale_orientation) {
  w.V3(center);
  w.V4(rotation);
  w.V3(translation);
  w.V3(scale);
  w.V4(scale_orientation);
}

Status GetTransform(Reader& r, glm::dvec3* center, glm::dvec4* rotation, glm::dvec3* translation, glm::dvec3* scale,
                    glm::dvec4* scale_orientation) {
  BS_ASSIGN_OR_RETURN(*center, r.V3());
  BS_ASSIGN_OR_RETURN(*rotation, r.V4());
  BS_ASSIGN_OR_RETURN(*translation, r.V3());
  BS_ASSIGN_OR_RETURN(*scale, r.V3());
  BS_ASSIGN_OR_RETURN(*scale_orientation, r.V4());
  return Status::Ok();
}

// Painted weights. Lossless: int32 indices and double weights. Compact (the Draco mode): a
// mode byte, then the indices as zigzag varint deltas and the weights as uint16 (w * 65535,
// when every weight is in [0, 1]; mode 1) or doubles (mode 0).
uint32_t ZigZag(int64_t d) { return static_cast<uint32_t>(d < 0 ? ((-d) << 1) - 1 : d << 1); }
int64_t UnZigZag(uint32_t z) { return (z & 1) ? -(static_cast<int64_t>(z >> 1)) - 1 : static_cast<int64_t>(z >> 1); }

void PutWeights(Writer& w, const std::vector<int32_t>& index, const std::vector<double>& weight, bool compact) {
  if (!compact) {
    w.Ints(index);
    w.Doubles(weight);
    return;
  }
  const bool unit = index.size() == weight.size() &&
                    std::all_of(weight.begin(), weight.end(), [](double x) { return x >= 0.0 && x <= 1.0; });
  w.U8(unit ? 1 : 0);
  w.Count(index.size());
  int64_t prev = 0;
  for (int32_t i : index) {
    w.Varint(ZigZag(static_cast<int64_t>(i) - prev));
    prev = i;
  }
  if (unit) {
    w.Count(weight.size());
    for (double x : weight) w.U16(static_cast<uint16_t>(std::lround(x * 65535.0)));
  } else {
    w.Doubles(weight);
  }
}

Status GetWeights(Reader& r, std::vector<int32_t>* index, std::vector<double>* weight, bool compact) {
  if (!compact) {
    BS_ASSIGN_OR_RETURN(*index, r.Ints());
    BS_ASSIGN_OR_RETURN(*weight, r.Doubles());
    return Status::Ok();
  }
  BS_ASSIGN_OR_RETURN(uint8_t mode, r.U8());
  if (mode > 1) return r.Bad("weight coding " + std::to_string(mode) + ", expected 0 or 1");
  BS_ASSIGN_OR_RETURN(size_t n, r.Count(1));
  index->resize(n);
  int64_t prev = 0;
  for (auto& i : *index) {
    BS_ASSIGN_OR_RETURN(uint32_t z, r.Varint());
    const int64_t v = prev + UnZigZag(z);
    if (v < INT32_MIN || v > INT32_MAX) return r.Bad("weight index overflows");
    i = static_cast<int32_t>(v);
    prev = v;
  }
  if (mode == 1) {
    BS_ASSIGN_OR_RETURN(size_t nw, r.Count(2));
    weight->resize(nw);
    for (auto& x : *weight) {
      BS_ASSIGN_OR_RETURN(uint16_t q, r.U16());
      x = q / 65535.0;
    }
  } else {
    BS_ASSIGN_OR_RETURN(*weight, r.Doubles());
  }
  return Status::Ok();
}

void PutBone(Writer& w, const SBBone& b, bool compact) {
  w.Str(b.name);
  w.I32(b.parent);
  w.I32(b.bone_id);
  PutWeights(w, b.skin_coord_index, b.skin_coord_weight, compact);
  w.V3(b.endpoint);
  w.I32(b.falloff);
  w.Doubles(b.section_position);
  w.Doubles(b.section_inner);
  w.Doubles(b.section_outer);
  w.I32(b.rotation_order);
  PutTransform(w, b.center, b.rotation, b.translation, b.scale, b.scale_orientation);
  w.I32(b.ik_chain_position);
  for (const auto* v : {&b.ik_yaw_limit, &b.ik_pitch_limit, &b.ik_roll_limit, &b.ik_tx_limit, &b.ik_ty_limit, &b.ik_tz_limit})
    w.Doubles(*v);
  w.U8(b.inverse_registration ? 1 : 0);
  if (b.inverse_registration) {
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) w.F64((*b.inverse_registration)[c][r]);
  }
  PutRigid(w, b.shapes);
}

Result<SBBone> GetBone(Reader& r, bool compact) {
  SBBone b;
  BS_ASSIGN_OR_RETURN(b.name, r.Str());
  BS_ASSIGN_OR_RETURN(b.parent, r.I32());
  BS_ASSIGN_OR_RETURN(b.bone_id, r.I32());
  BS_RETURN_IF_ERROR(GetWeights(r, &b.skin_coord_index, &b.skin_coord_weight, compact));
  BS_ASSIGN_OR_RETURN(b.endpoint, r.V3());
  BS_ASSIGN_OR_RETURN(b.falloff, r.I32());
  BS_ASSIGN_OR_RETURN(b.section_position, r.Doubles());
  BS_ASSIGN_OR_RETURN(b.section_inner, r.Doubles());
  BS_ASSIGN_OR_RETURN(b.section_outer, r.Doubles());
  BS_ASSIGN_OR_RETURN(b.rotation_order, r.I32());
  BS_RETURN_IF_ERROR(GetTransform(r, &b.center, &b.rotation, &b.translation, &b.scale, &b.scale_orientation));
  BS_ASSIGN_OR_RETURN(b.ik_chain_position, r.I32());
  for (auto* v : {&b.ik_yaw_limit, &b.ik_pitch_limit, &b.ik_roll_limit, &b.ik_tx_limit, &b.ik_ty_limit, &b.ik_tz_limit}) {
    BS_ASSIGN_OR_RETURN(*v, r.Doubles());
  }
  BS_ASSIGN_OR_RETURN(uint8_t has_inv, r.U8());
  if (has_inv > 1) return r.Bad("inverse registration flag " + std::to_string(has_inv) + ", expected 0 or 1");
  if (has_inv) {
    glm::dmat4 m;
    for (int c = 0; c < 4; ++c)
      for (int k = 0; k < 4; ++k) {
        BS_ASSIGN_OR_RETURN(m[c][k], r.F64());
      }
    b.inverse_registration = m;
  }
  BS_ASSIGN_OR_RETURN(b.shapes, GetRigid(r));
  return b;
}

void PutMuscle(Writer& w, const SBMuscle& m) {
  w.Str(m.name);
  w.I32(m.parent_bone);
  w.I32(m.muscle_id);
  w.Ints(m.skin_coord_index);
  w.Doubles(m.skin_coord_weight);
  w.U8(m.muscle_curve ? 1 : 0);
  if (m.muscle_curve) {
    w.Doubles(m.muscle_curve->knot);
    w.I32(m.muscle_curve->order);
    w.V4s(m.muscle_curve->control_point);
    w.I32(m.muscle_curve->tessellation);
  }
  w.I32(m.radius);
  w.I32(m.falloff);
}

Result<SBMuscle> GetMuscle(Reader& r) {
  SBMuscle m;
  BS_ASSIGN_OR_RETURN(m.name, r.Str());
  BS_ASSIGN_OR_RETURN(m.parent_bone, r.I32());
  BS_ASSIGN_OR_RETURN(m.muscle_id, r.I32());
  BS_ASSIGN_OR_RETURN(m.skin_coord_index, r.Ints());
  BS_ASSIGN_OR_RETURN(m.skin_coord_weight, r.Doubles());
  BS_ASSIGN_OR_RETURN(uint8_t has_curve, r.U8());
  if (has_curve > 1) return r.Bad("muscle curve flag " + std::to_string(has_curve) + ", expected 0 or 1");
  if (has_curve) {
    NurbsCurve c;
    BS_ASSIGN_OR_RETURN(c.knot, r.Doubles());
    BS_ASSIGN_OR_RETURN(c.order, r.I32());
    BS_ASSIGN_OR_RETURN(c.control_point, r.V4s());
    BS_ASSIGN_OR_RETURN(c.tessellation, r.I32());
    m.muscle_curve = std::move(c);
  }
  BS_ASSIGN_OR_RETURN(m.radius, r.I32());
  BS_ASSIGN_OR_RETURN(m.falloff, r.I32());
  return m;
}

void PutAnimations(Writer& w, const std::vector<GltfAnimation>& anims) {
  w.Count(anims.size());
  for (const GltfAnimation& a : anims) {
    w.Str(a.name);
    w.Count(a.tracks.size());
    for (const GltfTrack& t : a.tracks) {
      w.I32(t.bone);
      w.U8(static_cast<uint8_t>(t.path));
      w.U8(static_cast<uint8_t>(t.interpolation));
      w.Doubles(t.times);
      w.Doubles(t.values);
    }
  }
}

Result<std::vector<GltfAnimation>> GetAnimations(Reader& r, size_t num_bones) {
  BS_ASSIGN_OR_RETURN(size_t n, r.Count(8));
  std::vector<GltfAnimation> out(n);
  for (GltfAnimation& a : out) {
    BS_ASSIGN_OR_RETURN(a.name, r.Str());
    BS_ASSIGN_OR_RETURN(size_t nt, r.Count(14));
    a.tracks.resize(nt);
    for (GltfTrack& t : a.tracks) {
      BS_ASSIGN_OR_RETURN(t.bone, r.I32());
      if (t.bone < 0 || static_cast<size_t>(t.bone) >= num_bones)
        return r.Bad("animation \"" + a.name + "\": track bone " + std::to_string(t.bone) + " outside 0.." +
                     std::to_string(num_bones));
      BS_ASSIGN_OR_RETURN(uint8_t path, r.U8());
      BS_ASSIGN_OR_RETURN(uint8_t interp, r.U8());
      if (path > 2 || interp > 2) return r.Bad("animation \"" + a.name + "\": bad track path / interpolation code");
      t.path = static_cast<GltfPath>(path);
      t.interpolation = static_cast<GltfInterpolation>(interp);
      BS_ASSIGN_OR_RETURN(t.times, r.Doubles());
      BS_ASSIGN_OR_RETURN(t.values, r.Doubles());
      const size_t comps = t.path == GltfPath::kRotation ? 4 : 3;
      const size_t per_key = t.interpolation == GltfInterpolation::kCubicSpline ? 3 : 1;
      if (t.times.empty() || t.values.size() != t.times.size() * comps * per_key)
        return r.Bad("animation \"" + a.name + "\": track of bone " + std::to_string(t.bone) + " has " +
                     std::to_string(t.values.size()) + " values for " + std::to_string(t.times.size()) + " keys");
      for (size_t k = 1; k < t.times.size(); ++k)
        if (!(t.times[k] > t.times[k - 1])) return r.Bad("animation \"" + a.name + "\": key times do not increase");
    }
  }
  return out;
}

// ---- Draco -------------------------------------------------------------------------------

struct Box {
  std::vector<float> origin;
  float range = 1.0f;
};

template <typename V>
Box BoxOf(const std::vector<V>& pts, int dims) {
  Box b;
  b.origin.assign(static_cast<size_t>(dims), 0.0f);
  if (pts.empty()) return b;
  std::vector<double> lo(static_cast<size_t>(dims), 1e300), hi(static_cast<size_t>(dims), -1e300);
  for (const V& p : pts)
    for (int d = 0; d < dims; ++d) {
      lo[static_cast<size_t>(d)] = std::min(lo[static_cast<size_t>(d)], static_cast<double>(static_cast<float>(p[d])));
      hi[static_cast<size_t>(d)] = std::max(hi[static_cast<size_t>(d)], static_cast<double>(static_cast<float>(p[d])));
    }
  double range = 0.0;
  for (int d = 0; d < dims; ++d) {
    b.origin[static_cast<size_t>(d)] = static_cast<float>(lo[static_cast<size_t>(d)]);
    range = std::max(range, hi[static_cast<size_t>(d)] - lo[static_cast<size_t>(d)]);
  }
  // A little slack so that float rounding keeps every value inside the box.
  b.range = static_cast<float>(range > 0 ? range * (1.0 + 1e-6) : 1.0);
  return b;
}

int AddDracoAttribute(draco::Mesh* mesh, draco::GeometryAttribute::Type type, int comps, draco::DataType dt,
                      size_t elem_bytes, size_t count) {
  draco::GeometryAttribute ga;
  ga.Init(type, nullptr, static_cast<uint8_t>(comps), dt, false, static_cast<int64_t>(elem_bytes), 0);
  return mesh->AddAttribute(ga, true, static_cast<uint32_t>(count));
}

struct DracoShape {
  std::vector<int32_t> indices;         // triangles in skinCoord indices
  std::vector<uint32_t> points;         // skinCoord index of every decoded point
  std::vector<glm::dvec3> positions, normals;
  std::vector<glm::dvec2> texcoords;
};

Result<DracoShape> DecodeDracoShape(const uint8_t* data, size_t size, size_t num_vertices, bool has_normals,
                                    bool has_texcoords, const std::string& where) {
  draco::DecoderBuffer buf;
  buf.Init(reinterpret_cast<const char*>(data), size);
  draco::Decoder decoder;
  auto mesh_or = decoder.DecodeMeshFromBuffer(&buf);
  if (!mesh_or.ok()) {
    return MakeError(ErrorCode::kCorrupt, where + ": Draco: " + mesh_or.status().error_msg_string());
  }
  std::unique_ptr<draco::Mesh> mesh = std::move(mesh_or).value();
  const draco::PointAttribute* pos = mesh->GetNamedAttribute(draco::GeometryAttribute::POSITION);
  const draco::PointAttribute* idx = mesh->GetNamedAttribute(draco::GeometryAttribute::GENERIC);
  const draco::PointAttribute* nor = mesh->GetNamedAttribute(draco::GeometryAttribute::NORMAL);
  const draco::PointAttribute* tex = mesh->GetNamedAttribute(draco::GeometryAttribute::TEX_COORD);
  if (!pos || !idx || pos->num_components() != 3 || idx->num_components() != 1 || (has_normals && (!nor || nor->num_components() != 3)) ||
      (has_texcoords && (!tex || tex->num_components() != 2))) {
    return MakeError(ErrorCode::kCorrupt, where + ": Draco mesh lacks the position / index / normal / texcoord attributes");
  }
  DracoShape out;
  const uint32_t np = mesh->num_points();
  out.points.resize(np);
  out.positions.resize(np);
  if (has_normals) out.normals.resize(np);
  if (has_texcoords) out.texcoords.resize(np);
  for (uint32_t p = 0; p < np; ++p) {
    const draco::PointIndex pi(p);
    uint32_t orig = 0;
    float v[3] = {0, 0, 0};
    if (!idx->ConvertValue<uint32_t, 1>(idx->mapped_index(pi), &orig) || orig >= num_vertices)
      return MakeError(ErrorCode::kCorrupt, where + ": Draco point " + std::to_string(p) + " names vertex " +
                                                std::to_string(orig) + " of " + std::to_string(num_vertices));
    out.points[p] = orig;
    if (!pos->ConvertValue<float, 3>(pos->mapped_index(pi), v)) return MakeError(ErrorCode::kCorrupt, where + ": bad Draco position");
    out.positions[p] = {v[0], v[1], v[2]};
    if (has_normals) {
      if (!nor->ConvertValue<float, 3>(nor->mapped_index(pi), v)) return MakeError(ErrorCode::kCorrupt, where + ": bad Draco normal");
      out.normals[p] = {v[0], v[1], v[2]};
    }
    if (has_texcoords) {
      if (!tex->ConvertValue<float, 2>(tex->mapped_index(pi), v)) return MakeError(ErrorCode::kCorrupt, where + ": bad Draco texcoord");
      out.texcoords[p] = {v[0], v[1]};
    }
  }
  out.indices.reserve(static_cast<size_t>(mesh->num_faces()) * 3);
  for (uint32_t f = 0; f < mesh->num_faces(); ++f) {
    const auto& face = mesh->face(draco::FaceIndex(f));
    for (int k = 0; k < 3; ++k) {
      const uint32_t p = face[static_cast<size_t>(k)].value();
      if (p >= np) return MakeError(ErrorCode::kCorrupt, where + ": Draco face " + std::to_string(f) + " names point " + std::to_string(p));
      out.indices.push_back(static_cast<int32_t>(out.points[p]));
    }
  }
  return out;
}

// Triangles as sets: each rotated so its smallest index comes first, then sorted.
std::vector<std::array<int32_t, 3>> CanonicalTriangles(const std::vector<int32_t>& idx) {
  std::vector<std::array<int32_t, 3>> t;
  for (size_t i = 0; i + 2 < idx.size(); i += 3) {
    std::array<int32_t, 3> a = {idx[i], idx[i + 1], idx[i + 2]};
    while (a[0] > a[1] || a[0] > a[2]) a = {a[1], a[2], a[0]};
    t.push_back(a);
  }
  std::sort(t.begin(), t.end());
  return t;
}

Result<std::vector<uint8_t>> EncodeDracoShape(const SBSkinnedModel& model, const SBSkinShape& shape, const SbmOptions& o,
                                              const Box& pos_box, const Box& tex_box, int method) {
  // Points: the shape's vertices, in first-use order.
  std::vector<int32_t> local(model.skin_coord.size(), -1);
  std::vector<uint32_t> verts;
  for (int32_t i : shape.indices) {
    if (local[static_cast<size_t>(i)] < 0) {
      local[static_cast<size_t>(i)] = static_cast<int32_t>(verts.size());
      verts.push_back(static_cast<uint32_t>(i));
    }
  }
  draco::Mesh mesh;
  mesh.set_num_points(static_cast<uint32_t>(verts.size()));
  const bool has_n = !model.skin_normal.empty(), has_t = !model.skin_texcoord.empty();
  const int pa = AddDracoAttribute(&mesh, draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32, 12, verts.size());
  const int na = has_n ? AddDracoAttribute(&mesh, draco::GeometryAttribute::NORMAL, 3, draco::DT_FLOAT32, 12, verts.size()) : -1;
  const int ta = has_t ? AddDracoAttribute(&mesh, draco::GeometryAttribute::TEX_COORD, 2, draco::DT_FLOAT32, 8, verts.size()) : -1;
  const int ia = AddDracoAttribute(&mesh, draco::GeometryAttribute::GENERIC, 1, draco::DT_UINT32, 4, verts.size());
  if (pa < 0 || ia < 0 || (has_n && na < 0) || (has_t && ta < 0)) return MakeError(ErrorCode::kInvalidArgument, "Draco: cannot add attributes");
  for (size_t p = 0; p < verts.size(); ++p) {
    const draco::AttributeValueIndex av(static_cast<uint32_t>(p));
    const glm::dvec3& x = model.skin_coord[verts[p]];
    const float pv[3] = {static_cast<float>(x.x), static_cast<float>(x.y), static_cast<float>(x.z)};
    mesh.attribute(pa)->SetAttributeValue(av, pv);
    if (has_n) {
      glm::dvec3 n = model.skin_normal[verts[p]];
      const double len = glm::length(n);
      if (len > 0) n /= len;
      const float nv[3] = {static_cast<float>(n.x), static_cast<float>(n.y), static_cast<float>(n.z)};
      mesh.attribute(na)->SetAttributeValue(av, nv);
    }
    if (has_t) {
      const glm::dvec2& t = model.skin_texcoord[verts[p]];
      const float tv[2] = {static_cast<float>(t.x), static_cast<float>(t.y)};
      mesh.attribute(ta)->SetAttributeValue(av, tv);
    }
    const uint32_t orig = verts[p];
    mesh.attribute(ia)->SetAttributeValue(av, &orig);
  }
  for (size_t i = 0; i + 2 < shape.indices.size(); i += 3) {
    draco::Mesh::Face f;
    for (int k = 0; k < 3; ++k) f[static_cast<size_t>(k)] = draco::PointIndex(static_cast<uint32_t>(local[static_cast<size_t>(shape.indices[i + static_cast<size_t>(k)])]));
    mesh.AddFace(f);
  }
  draco::Encoder enc;
  const int speed = 10 - std::clamp(o.level, 0, 10);
  enc.SetSpeedOptions(speed, speed);
  enc.SetAttributeExplicitQuantization(draco::GeometryAttribute::POSITION, o.position_bits, 3, pos_box.origin.data(), pos_box.range);
  if (has_n) enc.SetAttributeQuantization(draco::GeometryAttribute::NORMAL, o.normal_bits);
  if (has_t) enc.SetAttributeExplicitQuantization(draco::GeometryAttribute::TEX_COORD, o.texcoord_bits, 2, tex_box.origin.data(), tex_box.range);
  enc.SetEncodingMethod(method);
  draco::EncoderBuffer buf;
  const draco::Status st = enc.EncodeMeshToBuffer(mesh, &buf);
  if (!st.ok()) return MakeError(ErrorCode::kInvalidArgument, "Draco: " + st.error_msg_string());
  return std::vector<uint8_t>(buf.data(), buf.data() + buf.size());
}

Status CheckModel(const SBSkinnedModel& m) {
  const size_t nv = m.skin_coord.size();
  if (nv > static_cast<size_t>(INT32_MAX)) return MakeError(ErrorCode::kLimit, "sbm: too many skin coordinates");
  if (!m.skin_normal.empty() && m.skin_normal.size() != nv)
    return MakeError(ErrorCode::kInvalidArgument, "sbm: skinNormal has " + std::to_string(m.skin_normal.size()) +
                                                      " vectors for " + std::to_string(nv) + " skin coordinates");
  if (!m.skin_texcoord.empty() && m.skin_texcoord.size() != nv)
    return MakeError(ErrorCode::kInvalidArgument, "sbm: " + std::to_string(m.skin_texcoord.size()) +
                                                      " texture coordinates for " + std::to_string(nv) + " skin coordinates");
  for (size_t s = 0; s < m.skin.size(); ++s) {
    if (m.skin[s].indices.size() % 3 != 0)
      return MakeError(ErrorCode::kInvalidArgument, "sbm: skin shape " + std::to_string(s) + " has " +
                                                        std::to_string(m.skin[s].indices.size()) + " indices (not whole triangles)");
    for (int32_t i : m.skin[s].indices)
      if (i < 0 || static_cast<size_t>(i) >= nv)
        return MakeError(ErrorCode::kInvalidArgument, "sbm: skin shape " + std::to_string(s) + ": index " + std::to_string(i) +
                                                          " outside 0.." + std::to_string(nv));
  }
  return Status::Ok();
}

bool AllFinite(const SBSkinnedModel& m) {
  for (const auto& p : m.skin_coord)
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) return false;
  for (const auto& p : m.skin_normal)
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) return false;
  for (const auto& p : m.skin_texcoord)
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) return false;
  return true;
}

}  // namespace

Result<std::vector<uint8_t>> EncodeSbm(const SBSkinnedModel& model, const SbmOptions& options) {
  BS_RETURN_IF_ERROR(CheckModel(model));
  const bool draco = !options.lossless;
  if (draco) {
    for (int bits : {options.position_bits, options.normal_bits, options.texcoord_bits})
      if (bits < 1 || bits > 30)
        return MakeError(ErrorCode::kInvalidArgument, "sbm: Draco quantization bits " + std::to_string(bits) + " outside 1..30");
    if (!AllFinite(model)) return MakeError(ErrorCode::kInvalidArgument, "sbm: skin coordinates must be finite for Draco");
  }
  const size_t nv = model.skin_coord.size();
  const bool has_n = !model.skin_normal.empty(), has_t = !model.skin_texcoord.empty();

  Writer w;  // the node section
  w.Str(model.name);
  PutTransform(w, model.center, model.rotation, model.translation, model.scale, model.scale_orientation);
  std::vector<std::vector<uint8_t>> draco_meshes;
  if (!draco) {
    w.V3s(model.skin_coord);
    w.V3s(model.skin_normal);
    w.V2s(model.skin_texcoord);
    w.Count(model.skin.size());
    for (const SBSkinShape& s : model.skin) {
      w.Str(s.name);
      PutMaterial(w, s.material);
      w.Ints(s.indices);
    }
  } else {
    w.Count(nv);
    w.U8(has_n ? 1 : 0);
    w.U8(has_t ? 1 : 0);
    const Box pos_box = BoxOf(model.skin_coord, 3);
    const Box tex_box = BoxOf(model.skin_texcoord, 2);
    std::vector<bool> covered(nv, false);
    Writer shapes;
    shapes.Count(model.skin.size());
    for (size_t s = 0; s < model.skin.size(); ++s) {
      const SBSkinShape& shape = model.skin[s];
      shapes.Str(shape.name);
      PutMaterial(shapes, shape.material);
      std::vector<uint8_t> bytes;
      bool ok = false;
      if (!shape.indices.empty()) {
        // Edgebreaker first; keep it only if the shape decodes to the same triangle set.
        const auto want = CanonicalTriangles(shape.indices);
        for (int method : {draco::MESH_EDGEBREAKER_ENCODING, draco::MESH_SEQUENTIAL_ENCODING}) {
          auto enc = EncodeDracoShape(model, shape, options, pos_box, tex_box, method);
          if (!enc.ok()) continue;
          auto dec = DecodeDracoShape(enc->data(), enc->size(), nv, has_n, has_t, "sbm encoder check");
          if (!dec.ok() || CanonicalTriangles(dec->indices) != want) continue;
          bytes = std::move(*enc);
          for (uint32_t p : dec->points) covered[p] = true;
          ok = true;
          break;
        }
      }
      if (ok) {
        shapes.U8(kShapeDraco);
        draco_meshes.push_back(std::move(bytes));
      } else {
        shapes.U8(kShapeRawIndices);
        shapes.Ints(shape.indices);
      }
    }
    // Vertices no Draco mesh carries, raw.
    std::vector<uint32_t> loose;
    for (size_t v = 0; v < nv; ++v)
      if (!covered[v]) loose.push_back(static_cast<uint32_t>(v));
    w.Count(loose.size());
    for (uint32_t v : loose) {
      w.U32(v);
      w.V3(model.skin_coord[v]);
      if (has_n) w.V3(model.skin_normal[v]);
      if (has_t) w.V2(model.skin_texcoord[v]);
    }
    w.Bytes(shapes.out());
  }
  w.Count(model.bones.size());
  for (const SBBone& b : model.bones) PutBone(w, b, draco);
  w.Count(model.muscles.size());
  for (const SBMuscle& m : model.muscles) PutMuscle(w, m);
  w.Count(model.segments.size());
  for (const SBSegment& s : model.segments) {
    w.I32(s.parent_bone);
    w.Str(s.name);
    w.F64(s.mass);
    w.V3(s.center_of_mass);
    w.V3s(s.moments_of_inertia);
    PutRigid(w, s.shapes);
  }
  w.Count(model.sites.size());
  for (const SBSite& s : model.sites) {
    w.I32(s.parent_bone);
    w.I32(s.segment);
    w.Str(s.name);
    PutTransform(w, s.center, s.rotation, s.translation, s.scale, s.scale_orientation);
  }
  w.V3s(model.weighs_computation_skin_coord);
  const bool anims = options.animations && !options.animations->empty();
  if (anims) PutAnimations(w, *options.animations);

  const std::vector<uint8_t>& raw = w.out();
  if (raw.size() > kMaxNodeSection) return MakeError(ErrorCode::kLimit, "sbm: node section over 1 GiB");
  uLongf packed_size = compressBound(static_cast<uLong>(raw.size()));
  std::vector<uint8_t> packed(packed_size);
  if (compress2(packed.data(), &packed_size, raw.data(), static_cast<uLong>(raw.size()), std::clamp(options.level, 1, 9)) != Z_OK)
    return MakeError(ErrorCode::kInvalidArgument, "sbm: zlib compression failed");
  packed.resize(packed_size);

  Writer file;
  for (char c : kMagic) file.U8(static_cast<uint8_t>(c));
  file.U16(kSbmVersion);
  file.U16(static_cast<uint16_t>((draco ? kFlagDraco : 0) | (anims ? kFlagAnimations : 0)));
  file.U32(static_cast<uint32_t>(raw.size()));
  file.U32(static_cast<uint32_t>(packed.size()));
  file.Bytes(packed);
  if (draco) {
    file.Count(draco_meshes.size());
    for (const auto& d : draco_meshes) {
      file.Count(d.size());
      file.Bytes(d);
    }
  }
  return std::move(file.out());
}

Result<SBSkinnedModel> DecodeSbm(const uint8_t* data, size_t size, std::vector<GltfAnimation>* animations) {
  Reader f(data, size, "header");
  BS_ASSIGN_OR_RETURN(const uint8_t* magic, f.Take(4));
  if (std::memcmp(magic, kMagic, 4) != 0) return MakeError(ErrorCode::kParse, "not an .sbm file (magic is not \"BSBM\")");
  BS_ASSIGN_OR_RETURN(uint16_t version, f.U16());
  if (version != kSbmVersion)
    return MakeError(ErrorCode::kUnsupported, "sbm version " + std::to_string(version) + " (this decoder reads " +
                                                  std::to_string(kSbmVersion) + ")");
  BS_ASSIGN_OR_RETURN(uint16_t flags, f.U16());
  if (flags & ~(kFlagDraco | kFlagAnimations)) return f.Bad("unknown flags " + std::to_string(flags));
  const bool draco = flags & kFlagDraco;
  BS_ASSIGN_OR_RETURN(uint32_t raw_size, f.U32());
  BS_ASSIGN_OR_RETURN(uint32_t packed_size, f.U32());
  if (raw_size > kMaxNodeSection) return MakeError(ErrorCode::kLimit, "sbm: node section of " + std::to_string(raw_size) + " bytes (limit 1 GiB)");
  // zlib cannot expand more than ~1032:1; a larger claim is corrupt (and no huge allocation).
  if (raw_size / 1100 > packed_size) return f.Bad("node section claims " + std::to_string(raw_size) + " bytes from " + std::to_string(packed_size));
  BS_ASSIGN_OR_RETURN(const uint8_t* packed, f.Take(packed_size));
  std::vector<uint8_t> raw(raw_size);
  uLongf out_size = raw_size;
  const int zr = uncompress(raw.data(), &out_size, packed, packed_size);
  if (zr != Z_OK || out_size != raw_size)
    return MakeError(ErrorCode::kCorrupt, "sbm: the node section does not inflate to its " + std::to_string(raw_size) +
                                              " bytes (zlib " + std::to_string(zr) + ")");
  std::vector<std::pair<const uint8_t*, size_t>> meshes;
  if (draco) {
    BS_ASSIGN_OR_RETURN(size_t n, f.Count(4));
    for (size_t i = 0; i < n; ++i) {
      BS_ASSIGN_OR_RETURN(size_t len, f.Count(1));
      BS_ASSIGN_OR_RETURN(const uint8_t* p, f.Take(len));
      meshes.emplace_back(p, len);
    }
  }
  if (f.left() != 0) return f.Bad(std::to_string(f.left()) + " bytes after the end of the file's sections");

  Reader r(raw.data(), raw.size(), "node");
  SBSkinnedModel m;
  BS_ASSIGN_OR_RETURN(m.name, r.Str());
  BS_RETURN_IF_ERROR(GetTransform(r, &m.center, &m.rotation, &m.translation, &m.scale, &m.scale_orientation));
  if (!draco) {
    BS_ASSIGN_OR_RETURN(m.skin_coord, r.V3s());
    BS_ASSIGN_OR_RETURN(m.skin_normal, r.V3s());
    BS_ASSIGN_OR_RETURN(m.skin_texcoord, r.V2s());
    BS_ASSIGN_OR_RETURN(size_t ns, r.Count(4));
    m.skin.resize(ns);
    for (SBSkinShape& s : m.skin) {
      BS_ASSIGN_OR_RETURN(s.name, r.Str());
      BS_ASSIGN_OR_RETURN(s.material, GetMaterial(r));
      BS_ASSIGN_OR_RETURN(s.indices, r.Ints());
    }
  } else {
    BS_ASSIGN_OR_RETURN(uint32_t nv, r.U32());
    BS_ASSIGN_OR_RETURN(uint8_t has_n, r.U8());
    BS_ASSIGN_OR_RETURN(uint8_t has_t, r.U8());
    if (has_n > 1 || has_t > 1) return r.Bad("bad normal / texcoord flags");
    // Every vertex comes from a Draco point (>= 1 byte each) or the loose list (28 bytes).
    size_t draco_bytes = 0;
    for (const auto& mesh : meshes) draco_bytes += mesh.second;
    if (nv > static_cast<size_t>(INT32_MAX) || nv > r.left() / 28 + draco_bytes * 8 + 1)
      return r.Bad("vertex count " + std::to_string(nv) + " is impossible for the file's size");
    m.skin_coord.resize(nv);
    if (has_n) m.skin_normal.resize(nv);
    if (has_t) m.skin_texcoord.resize(nv);
    std::vector<bool> set(nv, false);
    const size_t loose_size = 4 + 24 + (has_n ? 24 : 0) + (has_t ? 16 : 0);
    BS_ASSIGN_OR_RETURN(size_t nloose, r.Count(loose_size));
    for (size_t i = 0; i < nloose; ++i) {
      BS_ASSIGN_OR_RETURN(uint32_t v, r.U32());
      if (v >= nv) return r.Bad("loose vertex " + std::to_string(v) + " outside 0.." + std::to_string(nv));
      BS_ASSIGN_OR_RETURN(m.skin_coord[v], r.V3());
      if (has_n) {
        BS_ASSIGN_OR_RETURN(m.skin_normal[v], r.V3());
      }
      if (has_t) {
        BS_ASSIGN_OR_RETURN(m.skin_texcoord[v], r.V2());
      }
      set[v] = true;
    }
    BS_ASSIGN_OR_RETURN(size_t ns, r.Count(4));
    m.skin.resize(ns);
    size_t next_mesh = 0;
    for (size_t s = 0; s < ns; ++s) {
      SBSkinShape& shape = m.skin[s];
      BS_ASSIGN_OR_RETURN(shape.name, r.Str());
      BS_ASSIGN_OR_RETURN(shape.material, GetMaterial(r));
      BS_ASSIGN_OR_RETURN(uint8_t kind, r.U8());
      if (kind == kShapeRawIndices) {
        BS_ASSIGN_OR_RETURN(shape.indices, r.Ints());
      } else if (kind == kShapeDraco) {
        if (next_mesh >= meshes.size()) return r.Bad("skin shape " + std::to_string(s) + ": no Draco mesh left");
        const auto [p, len] = meshes[next_mesh++];
        BS_ASSIGN_OR_RETURN(DracoShape d, DecodeDracoShape(p, len, nv, has_n, has_t, "sbm Draco mesh " + std::to_string(next_mesh - 1)));
        for (size_t k = 0; k < d.points.size(); ++k) {
          const uint32_t v = d.points[k];
          if (set[v]) continue;  // the same value in every mesh (one quantization box)
          set[v] = true;
          m.skin_coord[v] = d.positions[k];
          if (has_n) m.skin_normal[v] = d.normals[k];
          if (has_t) m.skin_texcoord[v] = d.texcoords[k];
        }
        shape.indices = std::move(d.indices);
      } else {
        return r.Bad("skin shape " + std::to_string(s) + ": unknown coding " + std::to_string(kind));
      }
    }
    if (next_mesh != meshes.size()) return r.Bad(std::to_string(meshes.size() - next_mesh) + " unused Draco meshes");
    for (size_t v = 0; v < nv; ++v)
      if (!set[v]) return r.Bad("vertex " + std::to_string(v) + " is in no Draco mesh and not stored raw");
  }
  BS_ASSIGN_OR_RETURN(size_t nb, r.Count(8));
  m.bones.reserve(nb);
  for (size_t i = 0; i < nb; ++i) {
    BS_ASSIGN_OR_RETURN(SBBone b, GetBone(r, draco));
    m.bones.push_back(std::move(b));
  }
  BS_ASSIGN_OR_RETURN(size_t nm, r.Count(8));
  m.muscles.reserve(nm);
  for (size_t i = 0; i < nm; ++i) {
    BS_ASSIGN_OR_RETURN(SBMuscle mu, GetMuscle(r));
    m.muscles.push_back(std::move(mu));
  }
  BS_ASSIGN_OR_RETURN(size_t nseg, r.Count(8));
  m.segments.resize(nseg);
  for (SBSegment& s : m.segments) {
    BS_ASSIGN_OR_RETURN(s.parent_bone, r.I32());
    BS_ASSIGN_OR_RETURN(s.name, r.Str());
    BS_ASSIGN_OR_RETURN(s.mass, r.F64());
    BS_ASSIGN_OR_RETURN(s.center_of_mass, r.V3());
    BS_ASSIGN_OR_RETURN(s.moments_of_inertia, r.V3s());
    BS_ASSIGN_OR_RETURN(s.shapes, GetRigid(r));
  }
  BS_ASSIGN_OR_RETURN(size_t nsite, r.Count(8));
  m.sites.resize(nsite);
  for (SBSite& s : m.sites) {
    BS_ASSIGN_OR_RETURN(s.parent_bone, r.I32());
    BS_ASSIGN_OR_RETURN(s.segment, r.I32());
    BS_ASSIGN_OR_RETURN(s.name, r.Str());
    BS_RETURN_IF_ERROR(GetTransform(r, &s.center, &s.rotation, &s.translation, &s.scale, &s.scale_orientation));
  }
  BS_ASSIGN_OR_RETURN(m.weighs_computation_skin_coord, r.V3s());
  std::vector<GltfAnimation> anims;
  if (flags & kFlagAnimations) {
    BS_ASSIGN_OR_RETURN(anims, GetAnimations(r, m.bones.size()));
  }
  if (r.left() != 0) return r.Bad(std::to_string(r.left()) + " bytes left after the last node");
  if (animations) *animations = std::move(anims);
  return m;
}

Result<SBSkinnedModel> DecodeSbm(const std::vector<uint8_t>& bytes, std::vector<GltfAnimation>* animations) {
  return DecodeSbm(bytes.data(), bytes.size(), animations);
}

Result<SBSkinnedModel> ReadSbm(const std::string& path, std::vector<GltfAnimation>* animations) {
  BS_ASSIGN_OR_RETURN(std::vector<uint8_t> bytes, ReadFileBytes(path));
  auto r = DecodeSbm(bytes, animations);
  if (!r.ok()) return MakeError(r.error().code, path + ": " + r.error().message);
  return r;
}

Status WriteSbm(const std::string& path, const SBSkinnedModel& model, const SbmOptions& options) {
  BS_ASSIGN_OR_RETURN(std::vector<uint8_t> bytes, EncodeSbm(model, options));
  return WriteFileAtomic(path, bytes);
}

}  // namespace bonestream::scene
