#include "bonestream/codec/iso_box.hpp"

#include <cstdio>

namespace bonestream::codec {

std::string FourCCName(uint32_t type) {
  std::string s;
  for (int shift = 24; shift >= 0; shift -= 8) {
    const uint8_t c = static_cast<uint8_t>(type >> shift);
    if (c >= 0x20 && c < 0x7F) {
      s.push_back(static_cast<char>(c));
    } else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02X", c);
      s += buf;
    }
  }
  return s;
}

void BoxWriter::Begin(uint32_t type) {
  open_.push_back(out_->size());
  U32(0);
  U32(type);
}

void BoxWriter::BeginFull(uint32_t type, uint8_t version, uint32_t flags) {
  Begin(type);
  U8(version);
  U24(flags);
}

Status BoxWriter::End() {
  const size_t start = open_.back();
  open_.pop_back();
  const uint64_t size = out_->size() - start;
  if (size > 0xFFFFFFFFull) return MakeError(ErrorCode::kLimit, "box of " + std::to_string(size) + " bytes: over the 4 GiB this writer supports");
  PatchU32(start, static_cast<uint32_t>(size));
  return Status::Ok();
}

void BoxWriter::U16(uint32_t v) {
  U8(v >> 8);
  U8(v);
}
void BoxWriter::U24(uint32_t v) {
  U8(v >> 16);
  U16(v);
}
void BoxWriter::U32(uint32_t v) {
  U16(v >> 16);
  U16(v);
}
void BoxWriter::U64(uint64_t v) {
  U32(static_cast<uint32_t>(v >> 32));
  U32(static_cast<uint32_t>(v));
}
void BoxWriter::CString(const std::string& s) {
  out_->insert(out_->end(), s.begin(), s.end());
  out_->push_back(0);
}
void BoxWriter::PatchU32(size_t at, uint32_t v) {
  (*out_)[at] = static_cast<uint8_t>(v >> 24);
  (*out_)[at + 1] = static_cast<uint8_t>(v >> 16);
  (*out_)[at + 2] = static_cast<uint8_t>(v >> 8);
  (*out_)[at + 3] = static_cast<uint8_t>(v);
}

namespace {
uint64_t Be(const uint8_t* p, int n) {
  uint64_t v = 0;
  for (int i = 0; i < n; ++i) v = (v << 8) | p[i];
  return v;
}
}  // namespace

Status ParseBoxHeader(const uint8_t* data, size_t size, uint64_t offset, BoxHeader* header, bool* complete) {
  *complete = false;
  if (size < 8) return Status::Ok();
  BoxHeader h;
  h.offset = offset;
  h.type = static_cast<uint32_t>(Be(data + 4, 4));
  const uint32_t size32 = static_cast<uint32_t>(Be(data, 4));
  h.header_size = 8;
  if (size32 == 1) {
    if (size < 16) return Status::Ok();
    h.size = Be(data + 8, 8);
    h.header_size = 16;
  } else if (size32 == 0) {
    h.to_end = true;
  } else {
    h.size = size32;
  }
  if (!h.to_end && h.size < h.header_size) {
    return MakeError(ErrorCode::kCorrupt, "byte " + std::to_string(offset) + ": box '" + FourCCName(h.type) + "': size " +
                                              std::to_string(h.size) + " is smaller than its header (" + std::to_string(h.header_size) + ")");
  }
  if (offset > kMaxMp4Offset || (!h.to_end && h.size > kMaxMp4Offset - offset)) {
    return MakeError(ErrorCode::kCorrupt, "byte " + std::to_string(offset) + ": box '" + FourCCName(h.type) + "': size " + std::to_string(h.size) +
                                              " runs past byte 2^62 (the largest offset this reader accepts)");
  }
  *header = h;
  *complete = true;
  return Status::Ok();
}

Error BoxCursor::Fail(ErrorCode code, const std::string& what) const {
  return MakeError(code, "byte " + std::to_string(file_offset_ + pos_) + ": box " + path_ + ": " + what);
}

Status BoxCursor::Need(size_t n, const char* what) {
  if (remaining() < n) return Fail(ErrorCode::kTruncated, std::string("the box ends inside ") + what);
  return Status::Ok();
}

Status BoxCursor::U8(uint8_t* v) {
  BS_RETURN_IF_ERROR(Need(1, "an 8-bit field"));
  *v = data_[pos_++];
  return Status::Ok();
}
Status BoxCursor::U16(uint16_t* v) {
  BS_RETURN_IF_ERROR(Need(2, "a 16-bit field"));
  *v = static_cast<uint16_t>(Be(data_ + pos_, 2));
  pos_ += 2;
  return Status::Ok();
}
Status BoxCursor::U24(uint32_t* v) {
  BS_RETURN_IF_ERROR(Need(3, "a 24-bit field"));
  *v = static_cast<uint32_t>(Be(data_ + pos_, 3));
  pos_ += 3;
  return Status::Ok();
}
Status BoxCursor::U32(uint32_t* v) {
  BS_RETURN_IF_ERROR(Need(4, "a 32-bit field"));
  *v = static_cast<uint32_t>(Be(data_ + pos_, 4));
  pos_ += 4;
  return Status::Ok();
}
Status BoxCursor::U64(uint64_t* v) {
  BS_RETURN_IF_ERROR(Need(8, "a 64-bit field"));
  *v = Be(data_ + pos_, 8);
  pos_ += 8;
  return Status::Ok();
}
Status BoxCursor::Skip(size_t n) {
  BS_RETURN_IF_ERROR(Need(n, "skipped bytes"));
  pos_ += n;
  return Status::Ok();
}
Status BoxCursor::Bytes(size_t n, std::vector<uint8_t>* out) {
  BS_RETURN_IF_ERROR(Need(n, "a byte string"));
  out->assign(data_ + pos_, data_ + pos_ + n);
  pos_ += n;
  return Status::Ok();
}
Status BoxCursor::CString(std::string* out) {
  out->clear();
  while (pos_ < size_ && data_[pos_] != 0) out->push_back(static_cast<char>(data_[pos_++]));
  if (pos_ < size_) ++pos_;
  return Status::Ok();
}
Status BoxCursor::FullBoxHeader(uint8_t* version, uint32_t* flags) {
  BS_RETURN_IF_ERROR(U8(version));
  return U24(flags);
}

Status BoxCursor::Child(uint32_t* type, BoxCursor* child) {
  BoxHeader h;
  bool complete = false;
  const Status st = ParseBoxHeader(data_ + pos_, remaining(), file_offset(), &h, &complete);
  if (!st.ok()) return Fail(st.error().code, st.error().message.substr(st.error().message.find("box '")));
  if (!complete) return Fail(ErrorCode::kTruncated, "the box ends inside a child box header");
  if (h.to_end) h.size = remaining();
  if (h.size > remaining()) {
    return Fail(ErrorCode::kTruncated, "child box '" + FourCCName(h.type) + "' of " + std::to_string(h.size) + " bytes overruns its parent (" +
                                           std::to_string(remaining()) + " bytes left)");
  }
  *type = h.type;
  *child = BoxCursor(data_ + pos_ + h.header_size, static_cast<size_t>(h.size - h.header_size), file_offset() + h.header_size,
                     path_ + "/" + FourCCName(h.type));
  pos_ += static_cast<size_t>(h.size);
  return Status::Ok();
}

}  // namespace bonestream::codec
