#include "bba_records.hpp"

namespace bonestream::codec {

uint16_t Crc16(const uint8_t* data, size_t size, uint16_t crc) {
  for (size_t i = 0; i < size; ++i) {
    crc = static_cast<uint16_t>(crc ^ (static_cast<uint16_t>(data[i]) << 8));
    for (int b = 0; b < 8; ++b) crc = static_cast<uint16_t>((crc & 0x8000) ? (crc << 1) ^ 0x1021 : crc << 1);
  }
  return crc;
}

uint8_t Crc8(const uint8_t* data, size_t size, uint8_t crc) {
  for (size_t i = 0; i < size; ++i) {
    crc = static_cast<uint8_t>(crc ^ data[i]);
    for (int b = 0; b < 8; ++b) crc = static_cast<uint8_t>((crc & 0x80) ? (crc << 1) ^ 0x1D : crc << 1);
  }
  return crc;
}

namespace records {

void PutU32(std::vector<uint8_t>& out, uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out.push_back(static_cast<uint8_t>(v >> s));
}
void PutU64(std::vector<uint8_t>& out, uint64_t v) {
  for (int s = 56; s >= 0; s -= 8) out.push_back(static_cast<uint8_t>(v >> s));
}
uint32_t GetU32(const uint8_t* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | uint32_t{p[3]};
}
uint64_t GetU64(const uint8_t* p) { return (uint64_t{GetU32(p)} << 32) | GetU32(p + 4); }

void PutVarint(std::vector<uint8_t>& out, uint64_t v) {
  while (v >= 0x80) {
    out.push_back(static_cast<uint8_t>(v | 0x80));
    v >>= 7;
  }
  out.push_back(static_cast<uint8_t>(v));
}

int GetVarint(const uint8_t* p, size_t n, int max_bytes, uint64_t* value) {
  uint64_t v = 0;
  for (int i = 0; i < max_bytes; ++i) {
    if (static_cast<size_t>(i) >= n) return 0;
    v |= static_cast<uint64_t>(p[i] & 0x7f) << (7 * i);
    if (!(p[i] & 0x80)) {
      *value = v;
      return i + 1;
    }
  }
  return -1;
}

std::vector<uint8_t> MakeRecord(uint8_t tag, uint8_t form, const std::vector<uint8_t>& fields, const uint8_t* payload, size_t size) {
  std::vector<uint8_t> r;
  r.reserve(size + 8 + fields.size());
  r.push_back(LeadByte(tag));
  r.push_back(form);
  r.insert(r.end(), fields.begin(), fields.end());
  if (form >= kBbaFormPredicted) PutVarint(r, size);  // short predicted units carry it in the form
  r.insert(r.end(), payload, payload + size);
  if (r.size() <= kBbaCrc8MaxCovered) {
    r.push_back(Crc8(r.data(), r.size()));
  } else {
    const uint16_t crc = Crc16(r.data(), r.size());
    r.push_back(static_cast<uint8_t>(crc >> 8));
    r.push_back(static_cast<uint8_t>(crc));
  }
  return r;
}

std::vector<uint8_t> MakeUnitRecord(uint8_t tag, bool intra, uint32_t frame, const uint8_t* payload, size_t size) {
  std::vector<uint8_t> fields;
  if (intra) {
    PutVarint(fields, frame);
    return MakeRecord(tag, kBbaFormIntra, fields, payload, size);
  }
  if (frame == 1 && size <= kBbaShortUnitMax) return MakeRecord(tag, static_cast<uint8_t>(size), {}, payload, size);
  if (frame - 1 < 63) return MakeRecord(tag, static_cast<uint8_t>(kBbaFormPredicted | (frame - 1)), {}, payload, size);
  PutVarint(fields, frame - 64);
  return MakeRecord(tag, static_cast<uint8_t>(kBbaFormPredicted | 63), fields, payload, size);
}

std::vector<uint8_t> Preamble(uint8_t version) {
  std::vector<uint8_t> p(kBbaMagic, kBbaMagic + 8);
  p.push_back(version);
  p.insert(p.end(), 3, 0);
  return p;
}

}  // namespace records
}  // namespace bonestream::codec
