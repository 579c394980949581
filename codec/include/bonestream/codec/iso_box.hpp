// ISO base media file format (ISO/IEC 14496-12) box syntax: a writer that appends boxes to a
// byte vector (sizes patched when a box is closed) and a bounds-checked reader of one box's
// payload whose errors name the byte offset and the box path ("byte 812: moov/trak/mdia/
// minf/stbl/stsz: ..."). The incremental top-level reader is Mp4Demuxer (mp4_demuxer.hpp).
// Big-endian throughout; 32-bit box sizes (a box of 4 GiB or more is refused by the writer,
// read as a 64-bit "largesize" box by the reader).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "bonestream/codec/status.hpp"

namespace bonestream::codec {

// A four-character code as the 32-bit big-endian integer ISO files store.
constexpr uint32_t FourCC(const char (&s)[5]) {
  return (static_cast<uint32_t>(static_cast<uint8_t>(s[0])) << 24) | (static_cast<uint32_t>(static_cast<uint8_t>(s[1])) << 16) |
         (static_cast<uint32_t>(static_cast<uint8_t>(s[2])) << 8) | static_cast<uint32_t>(static_cast<uint8_t>(s[3]));
}
// "moov"; unprintable bytes as "\xNN".
std::string FourCCName(uint32_t type);

class BoxWriter {
 public:
  explicit BoxWriter(std::vector<uint8_t>* out) : out_(out) {}
  // Opens a box (size patched by End); FullBox adds version and 24-bit flags.
  void Begin(uint32_t type);
  void BeginFull(uint32_t type, uint8_t version, uint32_t flags);
  // Closes the innermost open box. Error (kLimit) when it reached 4 GiB.
  Status End();
  size_t open_boxes() const { return open_.size(); }

  void U8(uint32_t v) { out_->push_back(static_cast<uint8_t>(v)); }
  void U16(uint32_t v);
  void U24(uint32_t v);
  void U32(uint32_t v);
  void U64(uint64_t v);
  void Bytes(const uint8_t* data, size_t size) { out_->insert(out_->end(), data, data + size); }
  void Bytes(const std::vector<uint8_t>& b) { Bytes(b.data(), b.size()); }
  void Zeros(size_t n) { out_->insert(out_->end(), n, 0); }
  void CString(const std::string& s);  // with its terminating 0
  // Patches a 32-bit value written earlier at out position `at`.
  void PatchU32(size_t at, uint32_t v);
  size_t position() const { return out_->size(); }

 private:
  std::vector<uint8_t>* out_;
  std::vector<size_t> open_;
};

// A box header as read: type, where it starts, how long its header is and its total size.
struct BoxHeader {
  uint32_t type = 0;
  uint64_t offset = 0;       // file offset of the box's first byte
  uint64_t size = 0;         // whole box (header included); 0 in the file = "to the end" (resolved by the caller)
  uint32_t header_size = 0;  // 8, or 16 with a largesize
  bool to_end = false;       // the size field was 0
};
// The largest file offset the MP4 reader accepts (4 EiB): every box end and sample end is checked
// against it, so that offset + size arithmetic on 64-bit fields of a damaged file cannot wrap.
inline constexpr uint64_t kMaxMp4Offset = 1ull << 62;

// Parses a box header from `data` (available bytes); kAgain-like result: returns false in
// *complete when fewer bytes than the header needs are there. Error: a size below the header,
// or a box that would end past kMaxMp4Offset.
Status ParseBoxHeader(const uint8_t* data, size_t size, uint64_t offset, BoxHeader* header, bool* complete);

// Reads the payload of one complete box: every read is bounds-checked and a failure gives an
// Error naming the byte offset and the box path.
class BoxCursor {
 public:
  BoxCursor(const uint8_t* data, size_t size, uint64_t file_offset, std::string path)
      : data_(data), size_(size), file_offset_(file_offset), path_(std::move(path)) {}

  size_t remaining() const { return size_ - pos_; }
  size_t position() const { return pos_; }
  uint64_t file_offset() const { return file_offset_ + pos_; }
  const std::string& path() const { return path_; }

  Status U8(uint8_t* v);
  Status U16(uint16_t* v);
  Status U24(uint32_t* v);
  Status U32(uint32_t* v);
  Status U64(uint64_t* v);
  Status Skip(size_t n);
  Status Bytes(size_t n, std::vector<uint8_t>* out);
  Status CString(std::string* out);  // up to a 0 byte (or the end of the payload)
  Status FullBoxHeader(uint8_t* version, uint32_t* flags);
  // The next child box: a cursor over its payload (path extended with its type).
  Status Child(uint32_t* type, BoxCursor* child);
  // Every child box to the end of the payload, in order: fn(uint32_t type, BoxCursor& child)
  // returns a Status; the first error (a malformed child or fn's) stops the walk.
  template <typename Fn>
  Status ForEachChild(Fn&& fn) {
    while (remaining() > 0) {
      uint32_t type = 0;
      BoxCursor child(nullptr, 0, 0, "");
      BS_RETURN_IF_ERROR(Child(&type, &child));
      BS_RETURN_IF_ERROR(fn(type, child));
    }
    return Status::Ok();
  }

  // Error at the current position ("byte N: path: what").
  Error Fail(ErrorCode code, const std::string& what) const;

 private:
  Status Need(size_t n, const char* what);
  const uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;
  uint64_t file_offset_;
  std::string path_;
};

}  // namespace bonestream::codec
