// Reader of the version-1 .bba container (whole-buffer only; SPEC.md §2.6): HEAD, MODL,
// one UNIT chunk with every access unit, INDX, END. Kept so that files written before
// version 2 still decode; nothing writes version 1 any more.
#include <cstring>

#include "bba_records.hpp"
#include "bonestream/codec/crc32.hpp"

namespace bonestream::codec {
namespace {

using records::GetU32;

// Reads fixed-size fields from a chunk payload, never past its end.
class Cursor {
 public:
  Cursor(const uint8_t* p, size_t n, std::string where) : p_(p), n_(n), where_(std::move(where)) {}
  Result<uint32_t> U32() {
    if (n_ - pos_ < 4) return Short(4);
    const uint32_t v = GetU32(p_ + pos_);
    pos_ += 4;
    return v;
  }
  Result<uint64_t> Varint() {
    uint64_t v = 0;
    for (int shift = 0; shift < 64; shift += 7) {
      if (pos_ >= n_) return Short(1);
      const uint8_t b = p_[pos_++];
      v |= static_cast<uint64_t>(b & 0x7f) << shift;
      if (!(b & 0x80)) return v;
    }
    return MakeError(ErrorCode::kCorrupt, Where() + "a variable-length number longer than 10 bytes");
  }
  Result<uint8_t> U8() {
    if (n_ - pos_ < 1) return Short(1);
    return p_[pos_++];
  }
  Result<std::vector<uint8_t>> Bytes(uint32_t count) {
    if (n_ - pos_ < count) return Short(count);
    std::vector<uint8_t> v(p_ + pos_, p_ + pos_ + count);
    pos_ += count;
    return v;
  }
  size_t left() const { return n_ - pos_; }
  std::string Where() const { return where_ + " byte " + std::to_string(pos_) + ": "; }

 private:
  Error Short(size_t wanted) const {
    return MakeError(ErrorCode::kTruncated, Where() + std::to_string(wanted) + " more byte(s) expected, " + std::to_string(left()) + " left");
  }
  const uint8_t* p_;
  size_t n_;
  size_t pos_ = 0;
  std::string where_;
};

}  // namespace

namespace records {

Result<BbaFile> ParseBbaFileV1(const uint8_t* data, size_t size, const std::string& name) {
  if (data[9] != 0 || data[10] != 0 || data[11] != 0) {
    return MakeError(ErrorCode::kCorrupt, name + ": reserved bytes 9..11 of the file header must be 0");
  }
  BbaFile file;
  bool have_head = false, have_units = false, have_index = false, have_end = false;
  std::vector<BbaFile::IntraUnit> index;
  size_t pos = kBbaPreambleSize;
  while (pos < size && !have_end) {
    const std::string at = name + ": byte " + std::to_string(pos) + ": ";
    if (size - pos < 12) return MakeError(ErrorCode::kTruncated, at + "a chunk header needs 12 bytes, " + std::to_string(size - pos) + " left");
    const std::string tag(reinterpret_cast<const char*>(data + pos), 4);
    const uint32_t length = GetU32(data + pos + 4);
    if (length > size - pos - 12) {
      return MakeError(ErrorCode::kTruncated, at + "chunk " + tag + " claims " + std::to_string(length) + " bytes, " +
                                                  std::to_string(size - pos - 12) + " left");
    }
    const uint8_t* payload = data + pos + 8;
    const uint32_t crc = GetU32(payload + length);
    if (Crc32(payload, length, Crc32(data + pos, 4)) != crc) {
      return MakeError(ErrorCode::kCorrupt, at + "chunk " + tag + " fails its CRC-32 check");
    }
    const std::string where = name + ": chunk " + tag + " at byte " + std::to_string(pos);
    Cursor c(payload, length, where);
    if (tag == "HEAD") {
      auto h = ParseBbaHeader(payload, length);
      if (!h.ok()) return MakeError(h.error().code, where + ": " + h.error().message);
      file.header = std::move(*h);
      have_head = true;
    } else if (tag == "MODL") {
      BS_ASSIGN_OR_RETURN(uint8_t type, c.U8());
      if (type > static_cast<uint8_t>(BbaModelType::kSbm)) {
        return MakeError(ErrorCode::kUnsupported, where + ": unknown model type " + std::to_string(type));
      }
      file.model.type = static_cast<BbaModelType>(type);
      BS_ASSIGN_OR_RETURN(file.model.bytes, c.Bytes(static_cast<uint32_t>(c.left())));
    } else if (tag == "UNIT") {
      BS_ASSIGN_OR_RETURN(uint64_t count, c.Varint());
      if (count > c.left() / 2) {
        return MakeError(ErrorCode::kLimit, c.Where() + "claims " + std::to_string(count) + " access units, more than the chunk can hold");
      }
      file.units.resize(static_cast<size_t>(count));
      uint64_t frame = 0;
      for (size_t i = 0; i < file.units.size(); ++i) {
        BbaAccessUnit& u = file.units[i];
        BS_ASSIGN_OR_RETURN(uint64_t head, c.Varint());
        const uint64_t delta = head >> 1;
        if (i > 0 && delta == 0) {
          return MakeError(ErrorCode::kCorrupt, c.Where() + "access unit " + std::to_string(i) + " has the frame number of the one before");
        }
        frame += delta;
        if (frame > 0xffffffffu) return MakeError(ErrorCode::kLimit, c.Where() + "frame number beyond 2^32 - 1");
        u.frame_number = static_cast<uint32_t>(frame);
        u.intra = head & 1;
        BS_ASSIGN_OR_RETURN(uint64_t bytes, c.Varint());
        if (bytes > c.left()) {
          return MakeError(ErrorCode::kTruncated, c.Where() + "access unit " + std::to_string(i) + " claims " + std::to_string(bytes) +
                                                      " bytes, " + std::to_string(c.left()) + " left");
        }
        BS_ASSIGN_OR_RETURN(u.bytes, c.Bytes(static_cast<uint32_t>(bytes)));
      }
      if (c.left() != 0) return MakeError(ErrorCode::kCorrupt, c.Where() + std::to_string(c.left()) + " bytes after the last access unit");
      if (count > 0 && !file.units[0].intra) return MakeError(ErrorCode::kCorrupt, where + ": the first access unit is not intra");
      have_units = true;
    } else if (tag == "INDX") {
      BS_ASSIGN_OR_RETURN(uint32_t count, c.U32());
      if (count > c.left() / 8) return MakeError(ErrorCode::kLimit, c.Where() + "claims " + std::to_string(count) + " index entries, more than the chunk holds");
      index.resize(count);
      for (auto& e : index) {
        BS_ASSIGN_OR_RETURN(e.frame_number, c.U32());
        BS_ASSIGN_OR_RETURN(e.unit, c.U32());
      }
      have_index = true;
    } else if (tag == "END ") {
      have_end = true;
    }  // other chunks: skipped (room for later versions)
    pos += 12 + static_cast<size_t>(length);
  }
  if (!have_head) return MakeError(ErrorCode::kCorrupt, name + ": no HEAD chunk");
  if (!have_units) return MakeError(ErrorCode::kTruncated, name + ": no UNIT chunk");
  if (!have_end) return MakeError(ErrorCode::kTruncated, name + ": the file ends before its END chunk");
  if (have_index) {
    const auto expected = file.IntraUnits();
    bool same = expected.size() == index.size();
    for (size_t i = 0; same && i < index.size(); ++i) {
      same = expected[i].frame_number == index[i].frame_number && expected[i].unit == index[i].unit;
    }
    if (!same) return MakeError(ErrorCode::kCorrupt, name + ": the INDX chunk does not list the intra access units");
  }
  return file;
}

}  // namespace records
}  // namespace bonestream::codec
