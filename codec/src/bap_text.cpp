#include "bonestream/codec/bap_text.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "bonestream/codec/file_io.hpp"

namespace bonestream::codec {
namespace {

struct Line {
  int number = 0;                       // 1-based line number in the file
  std::vector<std::string_view> tokens;
};

// Splits into non-empty, non-comment lines of whitespace-separated tokens (space, tab, CR).
std::vector<Line> Tokenize(std::string_view text) {
  std::vector<Line> lines;
  int line_no = 0;
  size_t pos = 0;
  while (pos <= text.size()) {
    size_t end = pos;
    while (end < text.size() && text[end] != '\n' && text[end] != '\r') ++end;
    ++line_no;
    std::string_view raw = text.substr(pos, end - pos);
    // "\r\n" is one line end; a lone '\r' is one too.
    if (end < text.size() && text[end] == '\r' && end + 1 < text.size() && text[end + 1] == '\n') ++end;
    pos = end + 1;
    Line line;
    line.number = line_no;
    size_t i = 0;
    while (i < raw.size()) {
      while (i < raw.size() && (raw[i] == ' ' || raw[i] == '\t' || raw[i] == '\f' || raw[i] == '\v')) ++i;
      size_t j = i;
      while (j < raw.size() && !(raw[j] == ' ' || raw[j] == '\t' || raw[j] == '\f' || raw[j] == '\v')) ++j;
      if (j > i) line.tokens.push_back(raw.substr(i, j - i));
      i = j;
    }
    if (line.tokens.empty() || line.tokens[0][0] == '#') continue;
    lines.push_back(std::move(line));
    if (end >= text.size()) break;
  }
  return lines;
}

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

// The common reader: returns the frames as raw masks + value lists. `extra_values(mask)` is
// the number of values beyond the popcount (FAP 1 and 2).
template <typename ExtraFn>
Result<std::vector<RawFrame>> ParseFrames(const std::vector<Line>& lines, const std::string& file, AnimTextHeader* h,
                                          Kind kind, const TextReadOptions& options, std::vector<std::string>* warnings,
                                          ExtraFn extra_values) {
  const std::vector<int> allowed = AllowedMaskLengths(*h, kind);
  std::vector<RawFrame> frames;
  int dropped = 0;
  int64_t last_number = -1;
  for (size_t i = 1; i < lines.size(); i += 2) {
    const Line& ml = lines[i];
    if (i + 1 >= lines.size()) {
      return MakeError(ErrorCode::kParse, Where(file, ml.number) + "expected a value line after this mask line; the file ends");
    }
    const Line& vl = lines[i + 1];
    RawFrame f;
    f.mask_line = ml.number;
    f.value_line = vl.number;
    f.mask.reserve(ml.tokens.size());
    for (size_t t = 0; t < ml.tokens.size(); ++t) {
      if (ml.tokens[t] == "0") {
        f.mask.push_back(0);
      } else if (ml.tokens[t] == "1") {
        f.mask.push_back(1);
      } else {
        return MakeError(ErrorCode::kParse, Where(file, ml.number) + "expected a mask flag 0 or 1 at token " +
                                                std::to_string(t + 1) + ", found '" + std::string(ml.tokens[t]) + "'");
      }
    }
    int64_t number = 0;
    if (!ParseInt(vl.tokens[0], &number) || number < 0 || number > 100000000) {
      return MakeError(ErrorCode::kParse, Where(file, vl.number) + "expected a frame number, found '" +
                                              std::string(vl.tokens[0]) + "'");
    }
    const int len = static_cast<int>(f.mask.size());
    bool allowed_len = false;
    for (int a : allowed) allowed_len = allowed_len || a == len;
    if (!allowed_len) {
      std::string msg = Where(file, ml.number) + "frame " + std::to_string(number) + ": mask line has " + std::to_string(len) +
                        " flags, expected " + ListLengths(allowed) + " (version " + h->version + ")";
      if (options.strict) return MakeError(ErrorCode::kParse, msg);
      if (warnings) warnings->push_back(msg + "; frame dropped");
      ++dropped;
      continue;
    }
    if (number <= last_number) {
      return MakeError(ErrorCode::kParse, Where(file, vl.number) + "frame number " + std::to_string(number) +
                                              " does not follow frame " + std::to_string(last_number));
    }
    size_t expected = 0;
    for (uint8_t m : f.mask) expected += m;
    expected += static_cast<size_t>(extra_values(f.mask));
    if (vl.tokens.size() - 1 != expected) {
      return MakeError(ErrorCode::kParse, Where(file, vl.number) + "frame " + std::to_string(number) + ": expected " +
                                              std::to_string(expected) + " value(s) for the mask of line " +
                                              std::to_string(ml.number) + ", found " + std::to_string(vl.tokens.size() - 1));
    }
    f.number = number;
    f.values.reserve(expected);
    for (size_t t = 1; t < vl.tokens.size(); ++t) {
      int64_t v = 0;
      if (!ParseInt(vl.tokens[t], &v) || v < INT32_MIN || v > INT32_MAX) {
        return MakeError(ErrorCode::kParse, Where(file, vl.number) + "expected an integer value at token " +
                                                std::to_string(t + 1) + ", found '" + std::string(vl.tokens[t]) + "'");
      }
      f.values.push_back(static_cast<int32_t>(v));
    }
    last_number = number;
    if (h->mask_tokens == 0 || len > h->mask_tokens) h->mask_tokens = len;
    frames.push_back(std::move(f));
  }
  const int total = static_cast<int>(frames.size()) + dropped;
  if (warnings && total != h->declared_frames) {
    warnings->push_back(file + ": the header declares " + std::to_string(h->declared_frames) + " frame(s), the file has " +
                        std::to_string(total));
  }
  if (h->mask_tokens == 0) h->mask_tokens = allowed.front();
  return frames;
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

Result<BapText> ParseBapText(std::string_view text, const std::string& file_name, const TextReadOptions& options,
                             std::vector<std::string>* warnings) {
  const std::vector<Line> lines = Tokenize(text);
  if (lines.empty()) return MakeError(ErrorCode::kParse, file_name + ": expected a header line, the file is empty");
  BapText out;
  BS_ASSIGN_OR_RETURN(out.header, ParseHeader(lines[0], file_name, Kind::kBap));
  BS_ASSIGN_OR_RETURN(std::vector<RawFrame> raw, ParseFrames(lines, file_name, &out.header, Kind::kBap, options, warnings,
                                                             [](const std::vector<uint8_t>&) { return 0; }));
  out.frames.reserve(raw.size());
  for (const RawFrame& r : raw) {
    BapFrame f;
    f.number = static_cast<int>(r.number);
    size_t k = 0;
    for (size_t i = 0; i < r.mask.size(); ++i) {
      if (r.mask[i]) f.set(static_cast<int>(i) + 1, r.values[k++]);
    }
    out.frames.push_back(f);
  }
  return out;
}

Result<BapText> ReadBapFile(const std::string& path, const TextReadOptions& options, std::vector<std::string>* warnings) {
  BS_ASSIGN_OR_RETURN(std::string text, ReadFileText(path));
  return ParseBapText(text, path, options, warnings);
}

Result<FapText> ParseFapText(std::string_view text, const std::string& file_name, const TextReadOptions& options,
                             std::vector<std::string>* warnings) {
  const std::vector<Line> lines = Tokenize(text);
  if (lines.empty()) return MakeError(ErrorCode::kParse, file_name + ": expected a header line, the file is empty");
  FapText out;
  BS_ASSIGN_OR_RETURN(out.header, ParseHeader(lines[0], file_name, Kind::kFap));
  // FAP 1 has 4 values instead of 1, FAP 2 has 6 instead of 1.
  auto extra = [](const std::vector<uint8_t>& m) { return (m.size() > 0 && m[0] ? 3 : 0) + (m.size() > 1 && m[1] ? 5 : 0); };
  BS_ASSIGN_OR_RETURN(std::vector<RawFrame> raw,
                      ParseFrames(lines, file_name, &out.header, Kind::kFap, options, warnings, extra));
  for (const RawFrame& r : raw) {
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
