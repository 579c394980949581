#include "bonestream/scene/skeleton_chunk.hpp"

#include <cstring>

#include <zlib.h>

namespace bonestream::scene {
namespace {

class Writer {
 public:
  void U8(uint32_t v) { out.push_back(static_cast<uint8_t>(v)); }
  void U16(uint32_t v) {
    U8(v >> 8);
    U8(v);
  }
  void F64(double d) {
    uint64_t u;
    std::memcpy(&u, &d, 8);
    for (int s = 56; s >= 0; s -= 8) U8(static_cast<uint32_t>(u >> s));
  }
  std::vector<uint8_t> out;
};

class Reader {
 public:
  Reader(const uint8_t* p, size_t n) : p_(p), n_(n) {}
  Result<uint32_t> U8() {
    if (pos_ >= n_) return Short();
    return p_[pos_++];
  }
  Result<uint32_t> U16() {
    BS_ASSIGN_OR_RETURN(uint32_t a, U8());
    BS_ASSIGN_OR_RETURN(uint32_t b, U8());
    return (a << 8) | b;
  }
  Result<double> F64() {
    if (n_ - pos_ < 8) return Short();
    uint64_t u = 0;
    for (int i = 0; i < 8; ++i) u = (u << 8) | p_[pos_++];
    double d;
    std::memcpy(&d, &u, 8);
    return d;
  }
  Result<std::string> Str(uint32_t len) {
    if (n_ - pos_ < len) return Short();
    std::string s(reinterpret_cast<const char*>(p_ + pos_), len);
    pos_ += len;
    return s;
  }
  size_t left() const { return n_ - pos_; }
  std::string Where() const { return "skeleton record byte " + std::to_string(pos_) + ": "; }

 private:
  Error Short() const { return MakeError(ErrorCode::kTruncated, Where() + "the record ends early"); }
  const uint8_t* p_;
  size_t n_;
  size_t pos_ = 0;
};

void PutVec3(Writer& w, const glm::dvec3& v) {
  for (int i = 0; i < 3; ++i) w.F64(v[i]);
}
void PutQuat(Writer& w, const glm::dquat& q) {
  w.F64(q.w);
  w.F64(q.x);
  w.F64(q.y);
  w.F64(q.z);
}
Result<glm::dvec3> GetVec3(Reader& r) {
  glm::dvec3 v(0.0);
  for (int i = 0; i < 3; ++i) {
    BS_ASSIGN_OR_RETURN(v[i], r.F64());
  }
  return v;
}
Result<glm::dquat> GetQuat(Reader& r) {
  glm::dquat q(1.0, 0.0, 0.0, 0.0);
  BS_ASSIGN_OR_RETURN(q.w, r.F64());
  BS_ASSIGN_OR_RETURN(q.x, r.F64());
  BS_ASSIGN_OR_RETURN(q.y, r.F64());
  BS_ASSIGN_OR_RETURN(q.z, r.F64());
  return q;
}

constexpr uint32_t kNoParent = 0xffff;
constexpr size_t kMinBoneBytes = 2 + 2 + 1 + 16 * 8 + 1 + 1 + 1 + 2;

}  // namespace

namespace {
std::vector<uint8_t> SerializeRecord(const Skeleton& s);
Result<Skeleton> ParseRecord(const uint8_t* data, size_t size);
constexpr uint32_t kMaxRecordBytes = 1u << 20;  // 1024 bones of at most ~700 bytes
}  // namespace

// The chunk is the record deflated with zlib, after its 4-byte big-endian length.
std::vector<uint8_t> SerializeSkeleton(const Skeleton& s) {
  const std::vector<uint8_t> record = SerializeRecord(s);
  uLongf size = compressBound(static_cast<uLong>(record.size()));
  std::vector<uint8_t> out(4 + size);
  const uint32_t n = static_cast<uint32_t>(record.size());
  out[0] = static_cast<uint8_t>(n >> 24);
  out[1] = static_cast<uint8_t>(n >> 16);
  out[2] = static_cast<uint8_t>(n >> 8);
  out[3] = static_cast<uint8_t>(n);
  compress2(out.data() + 4, &size, record.data(), static_cast<uLong>(record.size()), 9);
  out.resize(4 + size);
  return out;
}

Result<Skeleton> ParseSkeleton(const uint8_t* data, size_t size) {
  if (size < 4) return MakeError(ErrorCode::kTruncated, "skeleton chunk shorter than its length field");
  const uint32_t n = (uint32_t{data[0]} << 24) | (uint32_t{data[1]} << 16) | (uint32_t{data[2]} << 8) | uint32_t{data[3]};
  if (n > kMaxRecordBytes) return MakeError(ErrorCode::kLimit, "skeleton record of " + std::to_string(n) + " bytes (over 1 MiB)");
  std::vector<uint8_t> record(n);
  uLongf got = n;
  if (uncompress(record.data(), &got, data + 4, static_cast<uLong>(size - 4)) != Z_OK || got != n) {
    return MakeError(ErrorCode::kCorrupt, "skeleton chunk: the deflated record does not inflate to its " + std::to_string(n) + " bytes");
  }
  return ParseRecord(record.data(), record.size());
}

namespace {

std::vector<uint8_t> SerializeRecord(const Skeleton& s) {
  Writer w;
  w.U16(static_cast<uint32_t>(s.bones.size()));
  for (const Bone& b : s.bones) {
    w.U16(static_cast<uint32_t>(b.id));
    w.U16(b.parent < 0 ? kNoParent : static_cast<uint32_t>(b.parent));
    const size_t len = b.name.size() > 255 ? 255 : b.name.size();
    w.U8(static_cast<uint32_t>(len));
    w.out.insert(w.out.end(), b.name.begin(), b.name.begin() + static_cast<std::ptrdiff_t>(len));
    PutVec3(w, b.rest.translation);
    PutVec3(w, b.rest.center);
    PutQuat(w, b.rest.rotation);
    PutVec3(w, b.rest.scale);
    PutQuat(w, b.rest.scale_orientation);
    w.U8(static_cast<uint32_t>(b.rotation_order));
    w.U8(b.end_site ? 1u : 0u);
    w.U8(static_cast<uint32_t>(b.channels.size()));
    for (BvhChannel c : b.channels) w.U8(static_cast<uint32_t>(c));
    w.U16(b.animated);
  }
  return std::move(w.out);
}

Result<Skeleton> ParseRecord(const uint8_t* data, size_t size) {
  Reader r(data, size);
  Skeleton s;
  BS_ASSIGN_OR_RETURN(uint32_t count, r.U16());
  if (count > 1024 || count * kMinBoneBytes > r.left()) {
    return MakeError(ErrorCode::kLimit, r.Where() + "claims " + std::to_string(count) + " bones, more than 1024 or than the record holds");
  }
  s.bones.resize(count);
  for (uint32_t i = 0; i < count; ++i) {
    Bone& b = s.bones[i];
    BS_ASSIGN_OR_RETURN(uint32_t id, r.U16());
    b.id = static_cast<int>(id);
    BS_ASSIGN_OR_RETURN(uint32_t parent, r.U16());
    b.parent = parent == kNoParent ? -1 : static_cast<int>(parent);
    BS_ASSIGN_OR_RETURN(uint32_t len, r.U8());
    BS_ASSIGN_OR_RETURN(b.name, r.Str(len));
    BS_ASSIGN_OR_RETURN(b.rest.translation, GetVec3(r));
    BS_ASSIGN_OR_RETURN(b.rest.center, GetVec3(r));
    BS_ASSIGN_OR_RETURN(b.rest.rotation, GetQuat(r));
    BS_ASSIGN_OR_RETURN(b.rest.scale, GetVec3(r));
    BS_ASSIGN_OR_RETURN(b.rest.scale_orientation, GetQuat(r));
    BS_ASSIGN_OR_RETURN(uint32_t order, r.U8());
    b.rotation_order = static_cast<int>(order);
    BS_ASSIGN_OR_RETURN(uint32_t flags, r.U8());
    if (flags > 1) return MakeError(ErrorCode::kCorrupt, r.Where() + "unknown bone flags");
    b.end_site = flags & 1;
    BS_ASSIGN_OR_RETURN(uint32_t channels, r.U8());
    if (channels > 16) return MakeError(ErrorCode::kCorrupt, r.Where() + "more than 16 BVH channels on one bone");
    for (uint32_t c = 0; c < channels; ++c) {
      BS_ASSIGN_OR_RETURN(uint32_t code, r.U8());
      if (code > static_cast<uint32_t>(BvhChannel::kZrotation)) return MakeError(ErrorCode::kCorrupt, r.Where() + "unknown BVH channel code");
      b.channels.push_back(static_cast<BvhChannel>(code));
    }
    BS_ASSIGN_OR_RETURN(uint32_t animated, r.U16());
    b.animated = static_cast<codec::BoneMask>(animated);
    if (b.parent >= static_cast<int>(i)) return MakeError(ErrorCode::kCorrupt, r.Where() + "bone " + std::to_string(i) + " names a parent that does not come before it");
  }
  if (r.left() != 0) return MakeError(ErrorCode::kCorrupt, r.Where() + "bytes after the last bone");
  BS_RETURN_IF_ERROR(s.Validate());
  return s;
}

}  // namespace

}  // namespace bonestream::scene
