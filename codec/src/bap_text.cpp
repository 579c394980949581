#include "bonestream/codec/bap_text.hpp"

#include <charconv>
#include <cmath>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <fstream>
#include <sstream>
#include <streambuf>

#include "bonestream/codec/file_io.hpp"

namespace bonestream::codec {
namespace {

// One non-empty, non-comment line: its 1-based number in the file and its whitespace-separated
// tokens (space, tab, form feed, vertical tab), views into `text`.
struct Line {
  int number = 0;
  std::string text;
  std::vector<std::string_view> tokens;
};

// Reads lines from a stream buffer one at a time. Line ends: '\n', "\r\n" and a lone '\r'.
class LineReader {
 public:
  explicit LineReader(std::streambuf* buf) : buf_(buf) {}

  // The next line with a token whose first token does not start with '#'; false at the end.
  bool Next(Line* line) {
    while (!eof_) {
      line->text.clear();
      try {  // a file buffer throws on a read error (a directory, an I/O error)
        for (;;) {
          const int c = buf_->sbumpc();
          if (c == std::char_traits<char>::eof()) {
            eof_ = true;
            break;
          }
          if (c == '\n') break;
          if (c == '\r') {
            if (buf_->sgetc() == '\n') buf_->sbumpc();
            break;
          }
          line->text.push_back(static_cast<char>(c));
        }
      } catch (const std::exception& e) {
        eof_ = true;
        error_ = e.what();
        return false;
      }
      ++line_no_;
      line->number = line_no_;
      line->tokens.clear();
      const std::string_view raw = line->text;
      auto blank = [](char ch) { return ch == ' ' || ch == '\t' || ch == '\f' || ch == '\v'; };
      size_t i = 0;
      while (i < raw.size()) {
        while (i < raw.size() && blank(raw[i])) ++i;
        size_t j = i;
        while (j < raw.size() && !blank(raw[j])) ++j;
        if (j > i) line->tokens.push_back(raw.substr(i, j - i));
        i = j;
      }
      if (!line->tokens.empty() && line->tokens[0][0] != '#') return true;
    }
    return false;
  }
  int line() const { return line_no_; }
  // Non-empty when reading stopped on a read error (Next returned false).
  const std::string& error() const { return error_; }

 private:
  std::streambuf* buf_;
  std::string error_;
  int line_no_ = 0;
  bool eof_ = false;
};

// A read-only stream buffer over text in memory (ParseBapText / ParseFapText).
class ViewBuf : public std::streambuf {
 public:
  explicit ViewBuf(std::string_view text) {
    char* p = const_cast<char*>(text.data());  // never written: the get area only
    setg(p, p, p + text.size());
  }
};

bool ParseInt(std::string_view s, int64_t* out) {
  if (!s.empty() && s[0] == '+') s.remove_prefix(1);
  const char* b = s.data();
  const char* e = s.data() + s.size();
  auto [p, ec] = std::from_chars(b, e, *out);
  return ec == std::errc() && p == e;
}

bool ParseDouble(std::string_view s, double* out) {
  std::string copy(s);
  char* end = nullptr;
  *out = std::strtod(copy.c_str(), &end);
  return end != nullptr && *end == '\0' && !copy.empty() && std::isfinite(*out);
}

std::string Where(const std::string& file, int line) { return file + ":" + std::to_string(line) + ": "; }

enum class Kind { kBap, kFap };

Result<AnimTextHeader> ParseHeader(const Line& line, const std::string& file, Kind kind) {
  if (line.tokens.size() < 4) {
    return MakeError(ErrorCode::kParse, Where(file, line.number) + "expected a header '<version> <name> <fps> <nframes>', found " +
                                            std::to_string(line.tokens.size()) + " field(s)");
  }
  AnimTextHeader h;
  h.version = std::string(line.tokens[0]);
  const size_t n = line.tokens.size();
  for (size_t i = 1; i + 2 < n; ++i) {
    if (i > 1) h.name += ' ';
    h.name += std::string(line.tokens[i]);
  }
  double version = 0;
  if (!ParseDouble(line.tokens[0], &version)) {
    return MakeError(ErrorCode::kParse, Where(file, line.number) + "expected a version number, found '" + h.version + "'");
  }
  if (kind == Kind::kBap && !(version >= 3.0 && version < 4.0)) {
    return MakeError(ErrorCode::kParse, Where(file, line.number) + "expected a BAP version 3.1 or 3.2, found '" + h.version + "'");
  }
  if (kind == Kind::kFap && !(version >= 2.0 && version < 3.0)) {
    return MakeError(ErrorCode::kParse, Where(file, line.number) + "expected a FAP version 2.0 or 2.1, found '" + h.version + "'");
  }
  if (!ParseDouble(line.tokens[n - 2], &h.fps) || h.fps <= 0 || h.fps > 1000) {
    return MakeError(ErrorCode::kParse, Where(file, line.number) + "expected a frame rate in (0, 1000], found '" +
                                            std::string(line.tokens[n - 2]) + "'");
  }
  int64_t frames = 0;
  if (!ParseInt(line.tokens[n - 1], &frames) || frames < 0 || frames > 100000000) {
    return MakeError(ErrorCode::kParse, Where(file, line.number) + "expected a frame count, found '" +
                                            std::string(line.tokens[n - 1]) + "'");
  }
  h.declared_frames = static_cast<int>(frames);
  return h;
}

// The mask lengths a header allows.
std::vector<int> AllowedMaskLengths(const AnimTextHeader& h, Kind kind) {
  if (kind == Kind::kFap) return {kNumFaps};
  if (h.version == "3.2") return {kNumBaps, kNumStandardBaps};
  return {kNumStandardBaps};
}

std::string ListLengths(const std::vector<int>& v) {
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) s += (i ? " or " : "") + std::to_string(v[i]);
  return s;
}

// One parsed (mask, values) pair before it is turned into a frame.
struct RawFrame {
  int mask_line = 0;
  int value_line = 0;
  std::vector<uint8_t> mask;
  int64_t number = 0;
  std::vector<int32_t> values;
};

// FAP 1 carries 4 values instead of 1, FAP 2 carries 6 instead of 1.
int FapExtraValues(const std::vector<uint8_t>& m) { return (m.size() > 0 && m[0] ? 3 : 0) + (m.size() > 1 && m[1] ? 5 : 0); }

// The one .bap / .fap reader: the header, then (mask, values) pairs one at a time.
class FrameReader {
 public:
  FrameReader(std::streambuf* buf, std::string file, Kind kind, TextReadOptions options, std::vector<std::string>* warnings)
      : lines_(buf), file_(std::move(file)), kind_(kind), options_(options), warnings_(warnings) {}

  Status ReadHeader() {
    if (!lines_.Next(&ml_)) {
      BS_RETURN_IF_ERROR(ReadError());
      return MakeError(ErrorCode::kParse, file_ + ": expected a header line, the file is empty");
    }
    BS_ASSIGN_OR_RETURN(header_, ParseHeader(ml_, file_, kind_));
    allowed_ = AllowedMaskLengths(header_, kind_);
    return Status::Ok();
  }

  // The next frame with an allowed mask length: true, or false at the end.
  Result<bool> Next(RawFrame* f) {
    for (;;) {
      if (!lines_.Next(&ml_)) {
        BS_RETURN_IF_ERROR(ReadError());
        Finish();
        return false;
      }
      const Line& ml = ml_;
      if (!lines_.Next(&vl_)) {
        BS_RETURN_IF_ERROR(ReadError());
        return MakeError(ErrorCode::kParse, Where(file_, ml.number) + "expected a value line after this mask line; the file ends");
      }
      const Line& vl = vl_;
      f->mask_line = ml.number;
      f->value_line = vl.number;
      f->mask.clear();
      f->values.clear();
      for (size_t t = 0; t < ml.tokens.size(); ++t) {
        if (ml.tokens[t] == "0") {
          f->mask.push_back(0);
        } else if (ml.tokens[t] == "1") {
          f->mask.push_back(1);
        } else {
          return MakeError(ErrorCode::kParse, Where(file_, ml.number) + "expected a mask flag 0 or 1 at token " +
                                                  std::to_string(t + 1) + ", found '" + std::string(ml.tokens[t]) + "'");
        }
      }
      int64_t number = 0;
      if (!ParseInt(vl.tokens[0], &number) || number < 0 || number > 100000000) {
        return MakeError(ErrorCode::kParse, Where(file_, vl.number) + "expected a frame number, found '" +
                                                std::string(vl.tokens[0]) + "'");
      }
      const int len = static_cast<int>(f->mask.size());
      bool allowed_len = false;
      for (int a : allowed_) allowed_len = allowed_len || a == len;
      if (!allowed_len) {
        std::string msg = Where(file_, ml.number) + "frame " + std::to_string(number) + ": mask line has " + std::to_string(len) +
                          " flags, expected " + ListLengths(allowed_) + " (version " + header_.version + ")";
        if (options_.strict) return MakeError(ErrorCode::kParse, msg);
        if (warnings_) warnings_->push_back(msg + "; frame dropped");
        ++dropped_;
        continue;
      }
      if (number <= last_number_) {
        return MakeError(ErrorCode::kParse, Where(file_, vl.number) + "frame number " + std::to_string(number) +
                                                " does not follow frame " + std::to_string(last_number_));
      }
      size_t expected = 0;
      for (uint8_t m : f->mask) expected += m;
      if (kind_ == Kind::kFap) expected += static_cast<size_t>(FapExtraValues(f->mask));
      if (vl.tokens.size() - 1 != expected) {
        return MakeError(ErrorCode::kParse, Where(file_, vl.number) + "frame " + std::to_string(number) + ": expected " +
                                                std::to_string(expected) + " value(s) for the mask of line " +
                                                std::to_string(ml.number) + ", found " + std::to_string(vl.tokens.size() - 1));
      }
      f->number = number;
      for (size_t t = 1; t < vl.tokens.size(); ++t) {
        int64_t v = 0;
        if (!ParseInt(vl.tokens[t], &v) || v < INT32_MIN || v > INT32_MAX) {
          return MakeError(ErrorCode::kParse, Where(file_, vl.number) + "expected an integer value at token " +
                                                  std::to_string(t + 1) + ", found '" + std::string(vl.tokens[t]) + "'");
        }
        f->values.push_back(static_cast<int32_t>(v));
      }
      last_number_ = number;
      ++kept_;
      if (header_.mask_tokens == 0 || len > header_.mask_tokens) header_.mask_tokens = len;
      return true;
    }
  }

  const AnimTextHeader& header() const { return header_; }
  int line() const { return lines_.line(); }

 private:
  Status ReadError() const {
    if (lines_.error().empty()) return Status::Ok();
    const std::string where = lines_.line() > 0 ? " after line " + std::to_string(lines_.line()) : "";
    return MakeError(ErrorCode::kIo, file_ + ": read failed" + where + ": " + lines_.error());
  }
  void Finish() {
    if (finished_) return;
    finished_ = true;
    const int total = kept_ + dropped_;
    if (warnings_ && total != header_.declared_frames) {
      warnings_->push_back(file_ + ": the header declares " + std::to_string(header_.declared_frames) + " frame(s), the file has " +
                           std::to_string(total));
    }
    if (header_.mask_tokens == 0) header_.mask_tokens = allowed_.front();
  }

  LineReader lines_;
  std::string file_;
  Kind kind_;
  TextReadOptions options_;
  std::vector<std::string>* warnings_;
  AnimTextHeader header_;
  std::vector<int> allowed_;
  Line ml_, vl_;
  int kept_ = 0;
  int dropped_ = 0;
  bool finished_ = false;
  int64_t last_number_ = -1;
};

void ToBapFrame(const RawFrame& r, BapFrame* f) {
  *f = BapFrame{};
  f->number = static_cast<int>(r.number);
  size_t k = 0;
  for (size_t i = 0; i < r.mask.size(); ++i) {
    if (r.mask[i]) f->set(static_cast<int>(i) + 1, r.values[k++]);
  }
}

std::string FormatFps(double fps) {
  char buf[64];
  if (fps == std::floor(fps)) {
    std::snprintf(buf, sizeof buf, "%.0f", fps);
  } else {
    std::snprintf(buf, sizeof buf, "%.6g", fps);
  }
  return buf;
}

}  // namespace

struct BapTextReader::Impl {
  Impl(std::streambuf* buf, std::string file, TextReadOptions options, std::vector<std::string>* warnings)
      : reader(buf, std::move(file), Kind::kBap, options, warnings) {}
  FrameReader reader;
  RawFrame raw;
};

BapTextReader::BapTextReader(std::istream* in, std::string file_name, TextReadOptions options, std::vector<std::string>* warnings)
    : impl_(std::make_unique<Impl>(in->rdbuf(), std::move(file_name), options, warnings)) {}
BapTextReader::~BapTextReader() = default;
Status BapTextReader::ReadHeader() { return impl_->reader.ReadHeader(); }
const AnimTextHeader& BapTextReader::header() const { return impl_->reader.header(); }
int BapTextReader::line() const { return impl_->reader.line(); }

Result<bool> BapTextReader::Next(BapFrame* frame) {
  BS_ASSIGN_OR_RETURN(bool got, impl_->reader.Next(&impl_->raw));
  if (got) ToBapFrame(impl_->raw, frame);
  return got;
}

namespace {

Result<BapText> ReadAll(std::istream* in, const std::string& file_name, const TextReadOptions& options,
                        std::vector<std::string>* warnings) {
  BapTextReader reader(in, file_name, options, warnings);
  BS_RETURN_IF_ERROR(reader.ReadHeader());
  BapText out;
  BapFrame f;
  for (;;) {
    BS_ASSIGN_OR_RETURN(bool got, reader.Next(&f));
    if (!got) break;
    out.frames.push_back(f);
  }
  out.header = reader.header();
  return out;
}

}  // namespace

Result<BapText> ParseBapText(std::string_view text, const std::string& file_name, const TextReadOptions& options,
                             std::vector<std::string>* warnings) {
  ViewBuf buf(text);
  std::istream in(&buf);
  return ReadAll(&in, file_name, options, warnings);
}

// Read from the file frame by frame (the text is never held whole); open and read errors as
// ReadFileText words them.
Result<BapText> ReadBapFile(const std::string& path, const TextReadOptions& options, std::vector<std::string>* warnings) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return MakeError(ErrorCode::kIo, path + ": cannot open: " + std::strerror(errno));
  BS_ASSIGN_OR_RETURN(BapText text, ReadAll(&in, path, options, warnings));
  if (in.bad()) return MakeError(ErrorCode::kIo, path + ": read failed");
  return text;
}

Result<FapText> ParseFapText(std::string_view text, const std::string& file_name, const TextReadOptions& options,
                             std::vector<std::string>* warnings) {
  ViewBuf buf(text);
  FrameReader reader(&buf, file_name, Kind::kFap, options, warnings);
  BS_RETURN_IF_ERROR(reader.ReadHeader());
  FapText out;
  RawFrame r;
  for (;;) {
    BS_ASSIGN_OR_RETURN(bool got, reader.Next(&r));
    if (!got) break;
    FapFrame f;
    f.number = static_cast<int>(r.number);
    size_t k = 0;
    for (size_t i = 0; i < r.mask.size(); ++i) {
      if (!r.mask[i]) continue;
      f.mask[i] = 1;
      if (i == 0) {
        for (auto& v : f.viseme) v = r.values[k++];
      } else if (i == 1) {
        for (auto& v : f.expression) v = r.values[k++];
      } else {
        f.value[i] = r.values[k++];
      }
    }
    out.frames.push_back(f);
  }
  out.header = reader.header();
  return out;
}

Result<FapText> ReadFapFile(const std::string& path, const TextReadOptions& options, std::vector<std::string>* warnings) {
  BS_ASSIGN_OR_RETURN(std::string text, ReadFileText(path));
  return ParseFapText(text, path, options, warnings);
}

std::string FormatBapText(const BapText& text) {
  bool extension = text.header.mask_tokens == kNumBaps;
  for (const BapFrame& f : text.frames) {
    for (int b = kNumStandardBaps + 1; b <= kNumBaps; ++b) extension = extension || f.has(b);
  }
  std::string version = text.header.version.empty() ? "3.1" : text.header.version;
  if (extension) version = "3.2";
  const int tokens = extension ? kNumBaps : kNumStandardBaps;
  std::ostringstream os;
  os << version << ' ' << (text.header.name.empty() ? "bonestream" : text.header.name) << ' ' << FormatFps(text.header.fps)
     << ' ' << text.frames.size() << '\n';
  for (const BapFrame& f : text.frames) {
    for (int b = 1; b <= tokens; ++b) os << (b > 1 ? " " : "") << (f.has(b) ? '1' : '0');
    os << '\n' << f.number;
    for (int b = 1; b <= tokens; ++b) {
      if (f.has(b)) os << ' ' << f.at(b);
    }
    os << '\n';
  }
  return os.str();
}

std::string FormatFapText(const FapText& text) {
  std::ostringstream os;
  os << (text.header.version.empty() ? "2.1" : text.header.version) << ' '
     << (text.header.name.empty() ? "bonestream" : text.header.name) << ' ' << FormatFps(text.header.fps) << ' '
     << text.frames.size() << '\n';
  for (const FapFrame& f : text.frames) {
    for (int i = 0; i < kNumFaps; ++i) os << (i ? " " : "") << (f.mask[static_cast<size_t>(i)] ? '1' : '0');
    os << '\n' << f.number;
    for (int i = 0; i < kNumFaps; ++i) {
      if (!f.mask[static_cast<size_t>(i)]) continue;
      if (i == 0) {
        for (int32_t v : f.viseme) os << ' ' << v;
      } else if (i == 1) {
        for (int32_t v : f.expression) os << ' ' << v;
      } else {
        os << ' ' << f.value[static_cast<size_t>(i)];
      }
    }
    os << '\n';
  }
  return os.str();
}

}  // namespace bonestream::codec
