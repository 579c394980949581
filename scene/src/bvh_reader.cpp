// BvhReader (bvh_reader.hpp): a lazy tokenizer over a FILE* or text, the hierarchy parser, and
// the motion rows one at a time. Decisions are written down in scene/README.md, section
// "Rotation orders, skeletons and BVH".
#include "bonestream/scene/bvh_reader.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "bvh_channels.hpp"

namespace bonestream::scene {
using namespace bvh;
namespace {

struct Token {
  std::string text;
  int line = 0;
};

bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v'; }

// Tokens split on whitespace; '{' and '}' are tokens of their own even when glued to a word.
// Text comes from a FILE* in 64 KiB chunks (or from memory); one token of lookahead.
class TokenStream {
 public:
  TokenStream(std::FILE* in, std::string_view text) : in_(in), text_(text) {}

  bool AtEnd() {
    Fill();
    return !have_;
  }
  const Token& Peek() {
    Fill();
    return next_;
  }
  Token Next() {
    Fill();
    have_ = false;
    return std::move(next_);
  }
  // The line of the end of file (the last line; a final newline opens none). Valid at the end.
  int EofLine() const { return std::max(1, newlines_ + 1 - (last_ == '\n' ? 1 : 0)); }
  Status io_status() const { return io_; }

 private:
  // The next character, or -1 at the end of the text.
  int Get() {
    if (pos_ == chunk_.size()) {
      if (!Refill()) return -1;
    }
    const char c = chunk_[pos_++];
    if (c == '\n') ++newlines_;
    last_ = c;
    return static_cast<unsigned char>(c);
  }
  int PeekChar() {
    if (pos_ == chunk_.size() && !Refill()) return -1;
    return static_cast<unsigned char>(chunk_[pos_]);
  }
  bool Refill() {
    if (!in_) {
      if (text_done_) return false;
      chunk_ = text_;
      text_done_ = true;
    } else {
      const size_t n = std::fread(buffer_, 1, sizeof buffer_, in_);
      if (n == 0) {
        if (std::ferror(in_) && io_.ok()) io_ = MakeError(ErrorCode::kIo, std::string("read error: ") + std::strerror(errno));
        return false;
      }
      chunk_ = std::string_view(buffer_, n);
    }
    pos_ = 0;
    return !chunk_.empty();
  }
  void Fill() {
    if (have_ || done_) return;
    for (;;) {
      const int c = PeekChar();
      if (c < 0) {
        done_ = true;
        return;
      }
      if (!IsSpace(static_cast<char>(c))) break;
      Get();
    }
    next_.text.clear();
    next_.line = newlines_ + 1;
    const int first = Get();
    next_.text.push_back(static_cast<char>(first));
    if (first != '{' && first != '}') {
      for (;;) {
        const int c = PeekChar();
        if (c < 0 || IsSpace(static_cast<char>(c)) || c == '{' || c == '}') break;
        next_.text.push_back(static_cast<char>(Get()));
      }
    }
    have_ = true;
  }

  std::FILE* in_;
  std::string_view text_;
  bool text_done_ = false;
  char buffer_[65536];
  std::string_view chunk_;
  size_t pos_ = 0;
  int newlines_ = 0;
  char last_ = 0;
  bool have_ = false;
  bool done_ = false;
  Token next_;
  Status io_ = Status::Ok();
};

struct Slot {
  int bone;
  int component;
  bool rotation;
};

}  // namespace

class BvhReader::Parser {
 public:
  Parser(TokenStream tokens, const std::string& name) : name_(name), tokens_(std::move(tokens)) {}

  // HIERARCHY ... MOTION, Frames:, Frame Time:
  Status ReadHeader() {
    if (AtEnd() || Peek().text != "HIERARCHY") {
      return Err(AtEnd() ? EofLine() : Peek().line,
                 "expected HIERARCHY, found " + (AtEnd() ? std::string("end of file") : Quote(Peek().text)));
    }
    Next();
    bool any_root = false;
    for (;;) {
      if (AtEnd()) return Err(EofLine(), "expected MOTION after the hierarchy, found end of file");
      const Token t = Peek();
      if (t.text == "ROOT") {
        Next();
        BS_RETURN_IF_ERROR(ParseJoint(-1, t.line, false));
        any_root = true;
      } else if (t.text == "MOTION") {
        if (!any_root) return Err(t.line, "expected ROOT before MOTION");
        motion_line_ = t.line;
        Next();
        break;
      } else if (t.text == "}") {
        return Err(t.line, "unbalanced '}': no joint is open");
      } else {
        return Err(t.line, "unexpected " + Quote(t.text) + ": expected ROOT or MOTION");
      }
    }
    return ParseMotionHeader();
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
  bool AtEnd() { return tokens_.AtEnd(); }
  const Token& Peek() { return tokens_.Peek(); }
  Token Next() { return tokens_.Next(); }
  int EofLine() { return tokens_.EofLine(); }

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
    if (AtEnd()) return Err(EofLine(), "expected '{' after " + what + " (line " + std::to_string(line) + "), found end of file");
    if (Peek().text != "{") return Err(Peek().line, "expected '{' after " + what + ", found " + Quote(Peek().text));
    Next();
    return Status::Ok();
  }

  Result<glm::dvec3> ParseOffset(int line) {
    glm::dvec3 v(0.0);
    for (int k = 0; k < 3; ++k) {
      if (AtEnd()) return Err(EofLine(), "OFFSET (line " + std::to_string(line) + "): expected 3 numbers, found end of file");
      const Token t = Next();
      const std::optional<double> x = ParseNumber(t.text);
      if (!x) return Err(t.line, "OFFSET value " + std::to_string(k + 1) + " " + Quote(t.text) + ": expected a number");
      v[k] = *x;
    }
    return v;
  }

  Result<int> AddBone(const std::string& name, int parent, bool end_site, int line) {
    if (skeleton_.bones.size() >= static_cast<size_t>(codec::kMaxIdCount)) {
      return MakeError(ErrorCode::kLimit, name_ + ":" + std::to_string(line) + ": more than " +
                                              std::to_string(codec::kMaxIdCount) + " joints (boneIDs are 0..1023)");
    }
    Bone b;
    b.id = static_cast<int>(skeleton_.bones.size());
    b.name = name;
    b.parent = parent;
    b.end_site = end_site;
    b.rotation_order = kDefaultOrder;
    skeleton_.bones.push_back(std::move(b));
    return skeleton_.bones.back().id;
  }

  Status ParseChannels(int bone_index, int line) {
    Bone& bone = skeleton_.bones[static_cast<size_t>(bone_index)];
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
        parent >= 0 ? skeleton_.bones[static_cast<size_t>(parent)].name : std::string();
    if (end_site) {
      if (name.empty()) name = parent_name + "_End";
      if (skeleton_.IndexOfName(name) >= 0) name += std::to_string(skeleton_.bones.size());
    } else if (name.empty()) {
      return Err(keyword_line, "expected a joint name");
    }
    const std::string what = end_site ? std::string("End Site") : "joint " + Quote(name);
    BS_RETURN_IF_ERROR(ExpectOpenBrace(what, keyword_line));
    BS_ASSIGN_OR_RETURN(const int index, AddBone(name, parent, end_site, keyword_line));
    bool have_offset = false;
    for (;;) {
      if (AtEnd()) {
        return Err(EofLine(), "expected '}' closing " + what + " (opened at line " + std::to_string(keyword_line) +
                                  "), found end of file");
      }
      const Token t = Next();
      if (t.text == "}") break;
      if (t.text == "OFFSET") {
        if (have_offset) return Err(t.line, "second OFFSET in " + what);
        BS_ASSIGN_OR_RETURN(const glm::dvec3 off, ParseOffset(t.line));
        skeleton_.bones[static_cast<size_t>(index)].rest.translation = off;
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

 public:
  Status io_status() const { return tokens_.io_status(); }

  Status ParseMotionHeader() {
    // Frames: N
    if (AtEnd() || Peek().text != "Frames:") {
      return Err(AtEnd() ? EofLine() : Peek().line, "expected \"Frames: N\" after MOTION (line " +
                                                        std::to_string(motion_line_) + ")");
    }
    frames_line_ = Next().line;
    if (AtEnd() || Peek().line != frames_line_) return Err(frames_line_, "Frames: expected the frame count");
    const Token fc = Next();
    {
      const auto [ptr, ec] = std::from_chars(fc.text.data(), fc.text.data() + fc.text.size(), declared_);
      if (ec != std::errc() || ptr != fc.text.data() + fc.text.size() || declared_ < 0) {
        return Err(frames_line_, "Frames: " + Quote(fc.text) + ": expected a non-negative integer");
      }
    }
    // Frame Time: T
    if (AtEnd() || Peek().text != "Frame") {
      return Err(AtEnd() ? EofLine() : Peek().line, "expected \"Frame Time: T\" after Frames:");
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
    frame_time_ = *frame_time;
    if (slots_.empty()) {
      // no data rows bound the size: cap frames x bones (4 M bone poses, 512 MiB)
      const size_t bones = skeleton_.bones.size();
      const long long limit = (1LL << 22) / static_cast<long long>(bones > 0 ? bones : 1);
      SkipExtraRows();
      if (declared_ > limit) {
        return Err(frames_line_, "Frames: " + std::to_string(declared_) + " frames without channels, expected at most " +
                                     std::to_string(limit) + " for " + std::to_string(bones) + " joints");
      }
    }
    return Status::Ok();
  }

  // One data row (all declared frames read: false, after the checks of the end).
  Result<bool> NextRow(Pose* pose) {
    const size_t channels = slots_.size();
    const size_t bones = skeleton_.bones.size();
    if (rows_ >= declared_) {
      if (!finished_) {
        finished_ = true;
        if (channels > 0) SkipExtraRows();
        BS_RETURN_IF_ERROR(tokens_.io_status().WithContext(name_ + ": "));
        if (max_decimals_ >= 0) decimals_ = max_decimals_;
      }
      return false;
    }
    pose->assign(bones, codec::BoneValues{});
    if (channels == 0) {
      ++rows_;
      return true;
    }
    if (AtEnd()) {
      BS_RETURN_IF_ERROR(tokens_.io_status().WithContext(name_ + ": "));
      return Err(EofLine(), "expected " + std::to_string(declared_) + " frames (\"Frames:\" at line " +
                                std::to_string(frames_line_) + "), found " + std::to_string(rows_) + " data rows");
    }
    const int line = Peek().line;
    size_t n = 0;
    while (!AtEnd() && Peek().line == line) {
      const Token t = Next();
      if (n < channels) {
        int d = 0;
        const std::optional<double> v = ParseNumber(t.text, &d);
        if (!v) {
          return Err(line, "frame " + std::to_string(rows_) + " value " + std::to_string(n + 1) + " " + Quote(t.text) +
                               ": expected a number");
        }
        if (std::fabs(*v) > kMaxBvhValue) {
          char buf[32];
          std::snprintf(buf, sizeof buf, "%.6g", *v);
          return Err(line, "frame " + std::to_string(rows_) + " value " + std::to_string(n + 1) + ": " + buf +
                               " is out of range (|value| <= 1e9 degrees or model units)");
        }
        max_decimals_ = std::max(max_decimals_, d);
        const Slot& s = slots_[n];
        (*pose)[static_cast<size_t>(s.bone)][static_cast<size_t>(s.component)] = s.rotation ? *v * kDegToRad : *v;
      }
      ++n;
    }
    if (n != channels) {
      return Err(line, "frame " + std::to_string(rows_) + " has " + std::to_string(n) + " values, expected " +
                           std::to_string(channels) + " (one per channel)");
    }
    ++rows_;
    return true;
  }

  const Skeleton& skeleton() const { return skeleton_; }
  double frame_time() const { return frame_time_; }
  size_t declared() const { return static_cast<size_t>(declared_); }
  size_t rows() const { return static_cast<size_t>(rows_); }
  int decimals() const { return decimals_; }
  const std::vector<std::string>& warnings() const { return warnings_; }

 private:
  // Rows after the declared ones (or any row of a file without channels): counted, warned.
  void SkipExtraRows() {
    if (AtEnd()) return;
    const int line = Peek().line;
    size_t extra = 0;
    int last = -1;
    while (!AtEnd()) {
      if (Peek().line != last) ++extra;
      last = Next().line;
    }
    warnings_.push_back(name_ + ":" + std::to_string(line) + ": " + std::to_string(extra) +
                        " data row(s) after the " + std::to_string(declared_) +
                        " declared by \"Frames:\" (line " + std::to_string(frames_line_) + ") ignored");
  }

  std::string name_;
  TokenStream tokens_;
  int motion_line_ = 0;
  int frames_line_ = 0;
  long long declared_ = -1;
  long long rows_ = 0;
  double frame_time_ = 0.0;
  int max_decimals_ = -1;
  int decimals_ = 4;
  bool finished_ = false;
  std::vector<bool> has_channels_;
  std::vector<Slot> slots_;
  Skeleton skeleton_;
  std::vector<std::string> warnings_;
};

BvhReader::BvhReader(std::unique_ptr<Parser> parser) : parser_(std::move(parser)) {}
BvhReader::BvhReader(BvhReader&&) noexcept = default;
BvhReader& BvhReader::operator=(BvhReader&&) noexcept = default;
BvhReader::~BvhReader() = default;

Result<BvhReader> BvhReader::Open(std::FILE* in, const std::string& name) {
  auto parser = std::make_unique<Parser>(TokenStream(in, {}), name);
  if (Status st = parser->ReadHeader(); !st.ok()) {
    if (Status io = parser->io_status(); !io.ok()) return io.error();
    return st.error();
  }
  return BvhReader(std::move(parser));
}

Result<BvhReader> BvhReader::Open(std::string_view text, const std::string& name) {
  auto parser = std::make_unique<Parser>(TokenStream(nullptr, text), name);
  BS_RETURN_IF_ERROR(parser->ReadHeader());
  return BvhReader(std::move(parser));
}

const Skeleton& BvhReader::skeleton() const { return parser_->skeleton(); }
double BvhReader::frame_time() const { return parser_->frame_time(); }
size_t BvhReader::declared_frames() const { return parser_->declared(); }
Result<bool> BvhReader::Next(Pose* pose) { return parser_->NextRow(pose); }
size_t BvhReader::frames_read() const { return parser_->rows(); }
int BvhReader::decimals() const { return parser_->decimals(); }
const std::vector<std::string>& BvhReader::warnings() const { return parser_->warnings(); }

}  // namespace bonestream::scene
