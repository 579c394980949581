// BVH reader and writer (bvh.hpp). Decisions are written down in scene/README.md,
// section "Rotation orders, skeletons and BVH".
#include "bonestream/scene/bvh.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>

#include "bonestream/codec/file_io.hpp"
#include "bonestream/scene/rotation.hpp"

namespace bonestream::scene {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kRadToDeg = 180.0 / std::numbers::pi;
constexpr int kDefaultOrder = 1;  // ZYXr: the order of a joint without rotation channels

struct Token {
  std::string_view text;
  int line = 0;
};

bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v'; }

// Splits on whitespace; '{' and '}' are tokens of their own even when glued to a word.
std::vector<Token> Tokenize(std::string_view text) {
  std::vector<Token> out;
  int line = 1;
  size_t i = 0;
  while (i < text.size()) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
      ++i;
    } else if (IsSpace(c)) {
      ++i;
    } else if (c == '{' || c == '}') {
      out.push_back({text.substr(i, 1), line});
      ++i;
    } else {
      const size_t start = i;
      while (i < text.size() && !IsSpace(text[i]) && text[i] != '{' && text[i] != '}') ++i;
      out.push_back({text.substr(start, i - start), line});
    }
  }
  return out;
}

bool EqualsNoCase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    char x = a[i], y = b[i];
    if (x >= 'A' && x <= 'Z') x = static_cast<char>(x - 'A' + 'a');
    if (y >= 'A' && y <= 'Z') y = static_cast<char>(y - 'A' + 'a');
    if (x != y) return false;
  }
  return true;
}

// A finite decimal number; also reports the number of digits after the decimal point.
// Channel values beyond this are no motion capture but a broken file (and would overflow the
// coders' level ranges); rejected with their line (issue 10).
constexpr double kMaxBvhValue = 1e9;

std::optional<double> ParseNumber(std::string_view s, int* decimals = nullptr) {
  std::string_view body = s;
  if (!body.empty() && body[0] == '+') body.remove_prefix(1);
  if (body.empty() || body[0] == '+') return std::nullopt;
  double v = 0;
  const auto [ptr, ec] = std::from_chars(body.data(), body.data() + body.size(), v, std::chars_format::general);
  if (ec != std::errc() || ptr != body.data() + body.size() || !std::isfinite(v)) return std::nullopt;
  if (decimals != nullptr) {
    int d = 0;
    const size_t dot = body.find('.');
    if (dot != std::string_view::npos) {
      size_t k = dot + 1;
      while (k < body.size() && body[k] >= '0' && body[k] <= '9') ++k;
      d = static_cast<int>(k - dot - 1);
    }
    *decimals = d;
  }
  return v;
}

std::optional<BvhChannel> ParseChannel(std::string_view s) {
  static constexpr std::array<std::string_view, 6> kNames = {"Xposition", "Yposition", "Zposition",
                                                             "Xrotation", "Yrotation", "Zrotation"};
  for (size_t i = 0; i < kNames.size(); ++i) {
    if (EqualsNoCase(s, kNames[i])) return static_cast<BvhChannel>(i);
  }
  return std::nullopt;
}

const char* ChannelName(BvhChannel c) {
  switch (c) {
    case BvhChannel::kXposition: return "Xposition";
    case BvhChannel::kYposition: return "Yposition";
    case BvhChannel::kZposition: return "Zposition";
    case BvhChannel::kXrotation: return "Xrotation";
    case BvhChannel::kYrotation: return "Yrotation";
    case BvhChannel::kZrotation: return "Zrotation";
  }
  return "?";
}

bool IsRotation(BvhChannel c) { return c >= BvhChannel::kXrotation; }
int AxisOf(BvhChannel c) { return static_cast<int>(c) % 3; }

// The rotating order of a joint's rotation channels (0..3 of them, file order), padded to
// three axes: one axis A -> A, next(A), next(next(A)); two distinct axes A B -> A B + the
// third. Error text (without location) when the axes name no order.
Result<int> OrderOfRotationAxes(const std::vector<int>& axes) {
  if (axes.empty()) return kDefaultOrder;
  if (axes.size() > 3) {
    return MakeError(ErrorCode::kParse, std::to_string(axes.size()) + " rotation channels, expected at most 3");
  }
  std::array<int, 3> a{};
  if (axes.size() == 1) {
    a = {axes[0], (axes[0] + 1) % 3, (axes[0] + 2) % 3};
  } else if (axes.size() == 2) {
    if (axes[0] == axes[1]) {
      return MakeError(ErrorCode::kParse, "two rotation channels about the same axis");
    }
    a = {axes[0], axes[1], 3 - axes[0] - axes[1]};
  } else {
    a = {axes[0], axes[1], axes[2]};
  }
  Result<int> order = RotationOrderFromAxes(static_cast<char>('X' + a[0]), static_cast<char>('X' + a[1]),
                                            static_cast<char>('X' + a[2]), true);
  if (!order.ok()) {
    std::string spelled;
    for (int x : axes) spelled.push_back(static_cast<char>('X' + x));
    return MakeError(ErrorCode::kParse, "rotation channels " + spelled + " name no Euler order (an axis repeats next to itself)");
  }
  return order;
}

struct Slot {
  int bone;
  int component;
  bool rotation;
};

class Parser {
 public:
  Parser(std::string_view text, const std::string& name) : name_(name), tokens_(Tokenize(text)) {
    eof_line_ = 1;
    for (char c : text) eof_line_ += (c == '\n') ? 1 : 0;
    if (!text.empty() && text.back() == '\n') --eof_line_;
    if (eof_line_ < 1) eof_line_ = 1;
  }

  Result<BvhData> Run() {
    if (AtEnd() || Peek().text != "HIERARCHY") {
      return Err(AtEnd() ? eof_line_ : Peek().line,
                 "expected HIERARCHY, found " + (AtEnd() ? std::string("end of file") : Quote(Peek().text)));
    }
    Next();
    bool any_root = false;
    for (;;) {
      if (AtEnd()) return Err(eof_line_, "expected MOTION after the hierarchy, found end of file");
      const Token t = Peek();
      if (t.text == "ROOT") {
        Next();
        BS_RETURN_IF_ERROR(ParseJoint(-1, t.line, false));
        any_root = true;
      } else if (t.text == "MOTION") {
        if (!any_root) return Err(t.line, "expected ROOT before MOTION");
        Next();
        break;
      } else if (t.text == "}") {
        return Err(t.line, "unbalanced '}': no joint is open");
      } else {
        return Err(t.line, "unexpected " + Quote(t.text) + ": expected ROOT or MOTION");
      }
    }
    BS_RETURN_IF_ERROR(ParseMotion());
    return std::move(data_);
  }

 private:
  // Built by append, not "\"" + std::string(...): GCC 12 -O3 (Release) reports a false
  // -Wrestrict in that operator+ (issue 10).
  static std::string Quote(std::string_view s) {
    const std::string_view head = s.substr(0, 40);
    std::string q;
    q.reserve(head.size() + 2);
    q.push_back('"');
    q.append(head);
    q.push_back('"');
    return q;
  }
  Error Err(int line, const std::string& msg) const {
    return MakeError(ErrorCode::kParse, name_ + ":" + std::to_string(line) + ": " + msg);
  }
  bool AtEnd() const { return pos_ >= tokens_.size(); }
  const Token& Peek() const { return tokens_[pos_]; }
  Token Next() { return tokens_[pos_++]; }

  // The rest of the tokens on `line`, up to a '{' (which is left for the caller).
  std::string NameOnLine(int line) {
    std::string name;
    while (!AtEnd() && Peek().line == line && Peek().text != "{" && Peek().text != "}") {
      if (!name.empty()) name.push_back(' ');
      name += std::string(Next().text);
    }
    return name;
  }

  Status ExpectOpenBrace(const std::string& what, int line) {
    if (AtEnd()) return Err(eof_line_, "expected '{' after " + what + " (line " + std::to_string(line) + "), found end of file");
    if (Peek().text != "{") return Err(Peek().line, "expected '{' after " + what + ", found " + Quote(Peek().text));
    Next();
    return Status::Ok();
  }

  Result<glm::dvec3> ParseOffset(int line) {
    glm::dvec3 v(0.0);
    for (int k = 0; k < 3; ++k) {
      if (AtEnd()) return Err(eof_line_, "OFFSET (line " + std::to_string(line) + "): expected 3 numbers, found end of file");
      const Token t = Next();
      const std::optional<double> x = ParseNumber(t.text);
      if (!x) return Err(t.line, "OFFSET value " + std::to_string(k + 1) + " " + Quote(t.text) + ": expected a number");
      v[k] = *x;
    }
    return v;
  }

  Result<int> AddBone(const std::string& name, int parent, bool end_site, int line) {
    if (data_.skeleton.bones.size() >= static_cast<size_t>(codec::kMaxIdCount)) {
      return MakeError(ErrorCode::kLimit, name_ + ":" + std::to_string(line) + ": more than " +
                                              std::to_string(codec::kMaxIdCount) + " joints (boneIDs are 0..1023)");
    }
    Bone b;
    b.id = static_cast<int>(data_.skeleton.bones.size());
    b.name = name;
    b.parent = parent;
    b.end_site = end_site;
    b.rotation_order = kDefaultOrder;
    data_.skeleton.bones.push_back(std::move(b));
    return data_.skeleton.bones.back().id;
  }

  Status ParseChannels(int bone_index, int line) {
    Bone& bone = data_.skeleton.bones[static_cast<size_t>(bone_index)];
    if (has_channels_.size() <= static_cast<size_t>(bone_index)) has_channels_.resize(static_cast<size_t>(bone_index) + 1);
    if (has_channels_[static_cast<size_t>(bone_index)]) return Err(line, "second CHANNELS in joint " + Quote(bone.name));
    has_channels_[static_cast<size_t>(bone_index)] = true;
    if (AtEnd() || Peek().line != line) return Err(line, "CHANNELS: expected the channel count");
    const Token count_tok = Next();
    int count = -1;
    const auto [ptr, ec] = std::from_chars(count_tok.text.data(), count_tok.text.data() + count_tok.text.size(), count);
    if (ec != std::errc() || ptr != count_tok.text.data() + count_tok.text.size() || count < 0) {
      return Err(line, "CHANNELS count " + Quote(count_tok.text) + ": expected a non-negative integer");
    }
    std::vector<Token> names;
    while (!AtEnd() && Peek().line == line && Peek().text != "}" && Peek().text != "{") names.push_back(Next());
    if (static_cast<int>(names.size()) != count) {
      return Err(line, "CHANNELS declares " + std::to_string(count) + " channels but names " +
                           std::to_string(names.size()));
    }
    std::vector<int> rot_axes;
    unsigned seen = 0;
    for (const Token& n : names) {
      const std::optional<BvhChannel> c = ParseChannel(n.text);
      if (!c) {
        return Err(line, "unknown channel " + Quote(n.text) +
                             ": expected Xposition, Yposition, Zposition, Xrotation, Yrotation or Zrotation");
      }
      const unsigned bit = 1u << static_cast<unsigned>(*c);
      // A rotation axis may come back (YXY is an Euler order); a position may not.
      if ((seen & bit) && !IsRotation(*c)) return Err(line, std::string("channel ") + ChannelName(*c) + " appears twice");
      seen |= bit;
      bone.channels.push_back(*c);
      if (IsRotation(*c)) {
        const int r = static_cast<int>(rot_axes.size());
        rot_axes.push_back(AxisOf(*c));
        slots_.push_back({bone_index, codec::kRa + r, true});
        bone.animated |= static_cast<codec::BoneMask>(1u << (codec::kRa + r));
      } else {
        slots_.push_back({bone_index, codec::kTx + AxisOf(*c), false});
        bone.animated |= static_cast<codec::BoneMask>(1u << (codec::kTx + AxisOf(*c)));
      }
    }
    Result<int> order = OrderOfRotationAxes(rot_axes);
    if (!order.ok()) return Err(line, "joint " + Quote(bone.name) + ": " + order.error().message);
    bone.rotation_order = *order;
    return Status::Ok();
  }

  // After the ROOT / JOINT keyword (or "End Site" when end_site is set).
  Status ParseJoint(int parent, int keyword_line, bool end_site) {
    std::string name = NameOnLine(keyword_line);
    const std::string parent_name =
        parent >= 0 ? data_.skeleton.bones[static_cast<size_t>(parent)].name : std::string();
    if (end_site) {
      if (name.empty()) name = parent_name + "_End";
      if (data_.skeleton.IndexOfName(name) >= 0) name += std::to_string(data_.skeleton.bones.size());
    } else if (name.empty()) {
      return Err(keyword_line, "expected a joint name");
    }
    const std::string what = end_site ? std::string("End Site") : "joint " + Quote(name);
    BS_RETURN_IF_ERROR(ExpectOpenBrace(what, keyword_line));
    BS_ASSIGN_OR_RETURN(const int index, AddBone(name, parent, end_site, keyword_line));
    bool have_offset = false;
    for (;;) {
      if (AtEnd()) {
        return Err(eof_line_, "expected '}' closing " + what + " (opened at line " + std::to_string(keyword_line) +
                                  "), found end of file");
      }
      const Token t = Next();
      if (t.text == "}") break;
      if (t.text == "OFFSET") {
        if (have_offset) return Err(t.line, "second OFFSET in " + what);
        BS_ASSIGN_OR_RETURN(const glm::dvec3 off, ParseOffset(t.line));
        data_.skeleton.bones[static_cast<size_t>(index)].rest.translation = off;
        have_offset = true;
      } else if (t.text == "CHANNELS" && !end_site) {
        BS_RETURN_IF_ERROR(ParseChannels(index, t.line));
      } else if (t.text == "JOINT" && !end_site) {
        BS_RETURN_IF_ERROR(ParseJoint(index, t.line, false));
      } else if (t.text == "End" && !end_site) {
        if (AtEnd() || Peek().line != t.line || Peek().text != "Site") return Err(t.line, "expected \"End Site\"");
        Next();
        BS_RETURN_IF_ERROR(ParseJoint(index, t.line, true));
      } else if (t.text == "MOTION" || t.text == "ROOT") {
        return Err(t.line, "expected '}' closing " + what + " (opened at line " + std::to_string(keyword_line) +
                               ") before " + std::string(t.text));
      } else {
        return Err(t.line, "unexpected " + Quote(t.text) + " in " + what +
                               (end_site ? ": expected OFFSET or '}'" : ": expected OFFSET, CHANNELS, JOINT, End Site or '}'"));
      }
    }
    if (!have_offset) return Err(keyword_line, what + " has no OFFSET");
    return Status::Ok();
  }

  Status ParseMotion() {
    const int motion_line = tokens_[pos_ - 1].line;
    // Frames: N
    if (AtEnd() || Peek().text != "Frames:") {
      return Err(AtEnd() ? eof_line_ : Peek().line, "expected \"Frames: N\" after MOTION (line " +
                                                        std::to_string(motion_line) + ")");
    }
    const int frames_line = Next().line;
    if (AtEnd() || Peek().line != frames_line) return Err(frames_line, "Frames: expected the frame count");
    const Token fc = Next();
    long long declared = -1;
    {
      const auto [ptr, ec] = std::from_chars(fc.text.data(), fc.text.data() + fc.text.size(), declared);
      if (ec != std::errc() || ptr != fc.text.data() + fc.text.size() || declared < 0) {
        return Err(frames_line, "Frames: " + Quote(fc.text) + ": expected a non-negative integer");
      }
    }
    // Frame Time: T
    if (AtEnd() || Peek().text != "Frame") {
      return Err(AtEnd() ? eof_line_ : Peek().line, "expected \"Frame Time: T\" after Frames:");
    }
    const int ft_line = Next().line;
    if (AtEnd() || Peek().line != ft_line || Peek().text != "Time:") return Err(ft_line, "expected \"Frame Time: T\"");
    Next();
    if (AtEnd() || Peek().line != ft_line) return Err(ft_line, "Frame Time: expected the seconds per frame");
    const Token ft = Next();
    const std::optional<double> frame_time = ParseNumber(ft.text);
    if (!frame_time || !(*frame_time > 0.0)) {
      return Err(ft_line, "Frame Time " + Quote(ft.text) + ": expected a positive number of seconds");
    }
    data_.motion.frame_time = *frame_time;

    const size_t channels = slots_.size();
    const size_t bones = data_.skeleton.bones.size();
    int max_decimals = -1;
    long long rows = 0;
    while (!AtEnd()) {
      const int line = Peek().line;
      if (rows >= declared || channels == 0) {
        size_t extra = 0;
        int last = -1;
        while (!AtEnd()) {
          if (Peek().line != last) ++extra;
          last = Next().line;
        }
        data_.warnings.push_back(name_ + ":" + std::to_string(line) + ": " + std::to_string(extra) +
                                 " data row(s) after the " + std::to_string(declared) +
                                 " declared by \"Frames:\" (line " + std::to_string(frames_line) + ") ignored");
        break;
      }
      Pose pose(bones, codec::BoneValues{});
      size_t n = 0;
      while (!AtEnd() && Peek().line == line) {
        const Token t = Next();
        if (n < channels) {
          int d = 0;
          const std::optional<double> v = ParseNumber(t.text, &d);
          if (!v) {
            return Err(line, "frame " + std::to_string(rows) + " value " + std::to_string(n + 1) + " " + Quote(t.text) +
                                 ": expected a number");
          }
          if (std::fabs(*v) > kMaxBvhValue) {
            char buf[32];
            std::snprintf(buf, sizeof buf, "%.6g", *v);
            return Err(line, "frame " + std::to_string(rows) + " value " + std::to_string(n + 1) + ": " + buf +
                                 " is out of range (|value| <= 1e9 degrees or model units)");
          }
          max_decimals = std::max(max_decimals, d);
          const Slot& s = slots_[n];
          pose[static_cast<size_t>(s.bone)][static_cast<size_t>(s.component)] = s.rotation ? *v * kDegToRad : *v;
        }
        ++n;
      }
      if (n != channels) {
        return Err(line, "frame " + std::to_string(rows) + " has " + std::to_string(n) + " values, expected " +
                             std::to_string(channels) + " (one per channel)");
      }
      data_.motion.frames.push_back(std::move(pose));
      ++rows;
    }
    if (channels == 0) {
      // no data rows bound the size: cap frames x bones (4 M bone poses, 512 MiB)
      const long long limit = (1LL << 22) / static_cast<long long>(bones > 0 ? bones : 1);
      if (declared > limit) {
        return Err(frames_line, "Frames: " + std::to_string(declared) + " frames without channels, expected at most " +
                                    std::to_string(limit) + " for " + std::to_string(bones) + " joints");
      }
      data_.motion.frames.assign(static_cast<size_t>(declared), Pose(bones, codec::BoneValues{}));
      rows = declared;
    }
    if (rows < declared) {
      return Err(eof_line_, "expected " + std::to_string(declared) + " frames (\"Frames:\" at line " +
                                std::to_string(frames_line) + "), found " + std::to_string(rows) + " data rows");
    }
    if (max_decimals >= 0) data_.decimals = max_decimals;
    return Status::Ok();
  }

  std::string name_;
  std::vector<Token> tokens_;
  size_t pos_ = 0;
  int eof_line_ = 1;
  std::vector<bool> has_channels_;
  std::vector<Slot> slots_;
  BvhData data_;
};

// ---- writer ----

void AppendNumber(std::string* out, double v) {
  char buf[64];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof(buf), v);
  if (ec == std::errc()) {
    out->append(buf, ptr);
  } else {
    out->append("0");
  }
}

void AppendFixed(std::string* out, double v, int decimals) {
  char buf[512];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof(buf), v, std::chars_format::fixed, decimals);
  if (ec == std::errc()) {
    out->append(buf, ptr);
  } else {
    AppendNumber(out, v);
  }
}

// The channels FormatBvh writes for `b`: its own when the skeleton has a BVH layout (some
// bone has channels; an empty list is then "CHANNELS 0"), else translation channels for a
// root or a bone that animates translation, plus the three rotation channels of its order
// (a static order "ABCs" is written as the rotating "CBAr").
std::vector<BvhChannel> ChannelsToWrite(const Bone& b, bool root, bool has_layout) {
  if (has_layout) return b.channels;
  std::vector<BvhChannel> ch;
  const bool translates = (b.animated & 0x7) != 0 || root;
  if (translates) ch = {BvhChannel::kXposition, BvhChannel::kYposition, BvhChannel::kZposition};
  std::string name = RotationOrderName(b.rotation_order);
  if (name.size() == 4) {
    std::array<char, 3> axes = {name[0], name[1], name[2]};
    if (name[3] == 's') std::swap(axes[0], axes[2]);
    for (char a : axes) ch.push_back(static_cast<BvhChannel>(static_cast<int>(BvhChannel::kXrotation) + (a - 'X')));
  }
  return ch;
}

struct WriteJoint {
  int bone;
  std::vector<BvhChannel> channels;
  int channel_order;      // the rotating order of the rotation channels (padded)
  bool direct;            // rotation values are the bone's own angles (no conversion)
};

class Writer {
 public:
  Writer(const Skeleton& s, const Motion& m, int decimals) : s_(s), m_(m), decimals_(std::clamp(decimals, 0, 17)) {
    children_.resize(s.bones.size());
    for (const Bone& b : s.bones) has_layout_ = has_layout_ || !b.channels.empty();
    for (size_t i = 0; i < s.bones.size(); ++i) {
      const int p = s.bones[i].parent;
      if (p >= 0 && p < static_cast<int>(i)) children_[static_cast<size_t>(p)].push_back(static_cast<int>(i));
    }
  }

  std::string Run() {
    out_ = "HIERARCHY\n";
    for (size_t i = 0; i < s_.bones.size(); ++i) {
      const int p = s_.bones[i].parent;
      if (!(p >= 0 && p < static_cast<int>(i))) Joint(static_cast<int>(i), 0, true);
    }
    out_ += "MOTION\nFrames: " + std::to_string(m_.frames.size()) + "\nFrame Time: ";
    char ft[64];
    std::snprintf(ft, sizeof(ft), "%.7g", m_.frame_time);
    out_ += ft;
    out_ += "\n";
    static const codec::BoneValues kZero{};
    for (const Pose& pose : m_.frames) {
      bool first = true;
      for (const WriteJoint& j : joints_) {
        const Bone& b = s_.bones[static_cast<size_t>(j.bone)];
        const codec::BoneValues& v = static_cast<size_t>(j.bone) < pose.size() ? pose[static_cast<size_t>(j.bone)] : kZero;
        glm::dvec3 angles(v[codec::kRa], v[codec::kRb], v[codec::kRc]);
        if (!j.direct) {
          const glm::dquat q = b.rest.rotation * EulerToQuat(angles, b.rotation_order);
          angles = QuatToEuler(q, j.channel_order);
        }
        int r = 0;
        for (BvhChannel c : j.channels) {
          if (!first) out_.push_back(' ');
          first = false;
          if (IsRotation(c)) {
            AppendFixed(&out_, angles[r++] * kRadToDeg, decimals_);
          } else {
            AppendFixed(&out_, v[static_cast<size_t>(codec::kTx + AxisOf(c))], decimals_);
          }
        }
      }
      out_.push_back('\n');
    }
    return std::move(out_);
  }

 private:
  void Indent(int depth) { out_.append(static_cast<size_t>(depth), '\t'); }

  void Offset(const Bone& b, int depth) {
    Indent(depth);
    out_ += "OFFSET ";
    AppendNumber(&out_, b.rest.translation.x);
    out_.push_back(' ');
    AppendNumber(&out_, b.rest.translation.y);
    out_.push_back(' ');
    AppendNumber(&out_, b.rest.translation.z);
    out_.push_back('\n');
  }

  void Joint(int index, int depth, bool root) {
    const Bone& b = s_.bones[static_cast<size_t>(index)];
    const std::vector<int>& kids = children_[static_cast<size_t>(index)];
    if (b.end_site && kids.empty() && !root) {
      Indent(depth);
      out_ += "End Site\n";
      Indent(depth);
      out_ += "{\n";
      Offset(b, depth + 1);
      Indent(depth);
      out_ += "}\n";
      return;
    }
    Indent(depth);
    out_ += root ? "ROOT " : "JOINT ";
    out_ += b.name.empty() ? "joint" + std::to_string(index) : b.name;
    out_ += "\n";
    Indent(depth);
    out_ += "{\n";
    Offset(b, depth + 1);
    WriteJoint j;
    j.bone = index;
    j.channels = ChannelsToWrite(b, root, has_layout_);
    std::vector<int> rot_axes;
    for (BvhChannel c : j.channels) {
      if (IsRotation(c)) rot_axes.push_back(AxisOf(c));
    }
    Result<int> order = OrderOfRotationAxes(rot_axes);
    j.channel_order = order.ok() ? *order : b.rotation_order;
    const glm::dquat& rr = b.rest.rotation;
    const bool rest_identity = rr.w == 1.0 && rr.x == 0.0 && rr.y == 0.0 && rr.z == 0.0;
    j.direct = rest_identity && order.ok() && j.channel_order == b.rotation_order;
    Indent(depth + 1);
    out_ += "CHANNELS " + std::to_string(j.channels.size());
    for (BvhChannel c : j.channels) {
      out_.push_back(' ');
      out_ += ChannelName(c);
    }
    out_ += "\n";
    joints_.push_back(std::move(j));
    for (int k : kids) Joint(k, depth + 1, false);
    Indent(depth);
    out_ += "}\n";
  }

  const Skeleton& s_;
  const Motion& m_;
  int decimals_;
  bool has_layout_ = false;
  std::vector<std::vector<int>> children_;
  std::vector<WriteJoint> joints_;
  std::string out_;
};

}  // namespace

Result<BvhData> ParseBvh(std::string_view text, const std::string& name) { return Parser(text, name).Run(); }

Result<BvhData> ReadBvh(const std::string& path) {
  BS_ASSIGN_OR_RETURN(const std::string text, ReadFileText(path));
  return ParseBvh(text, path);
}

std::string FormatBvh(const Skeleton& skeleton, const Motion& motion, int decimals) {
  return Writer(skeleton, motion, decimals).Run();
}

}  // namespace bonestream::scene
