#include "bonestream/scene/sb_text.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <unordered_map>
#include <utility>

#include "bonestream/codec/file_io.hpp"
#include "bonestream/scene/registration.hpp"
#include "sb_text_tree.hpp"

namespace bonestream::scene {
namespace {

// ---------------------------------------------------------------------------------------
// Lexer

enum class Tok { kEnd, kIdent, kNumber, kString, kLBrace, kRBrace, kLBracket, kRBracket };

struct Token {
  Tok kind = Tok::kEnd;
  std::string text;
  int line = 1;
  int col = 1;
};

bool IsIdentStart(char c) {
  const unsigned char u = static_cast<unsigned char>(c);
  if (u <= 0x20 || u == 0x7f) return false;
  if (c >= '0' && c <= '9') return false;
  switch (c) {
    case '"': case '\'': case '#': case ',': case '.': case '[': case ']': case '\\': case '{': case '}':
    case '+': case '-':
      return false;
    default:
      return true;
  }
}

bool EqualsNoCase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i]))) return false;
  }
  return true;
}

bool IsIdentChar(char c) {
  const unsigned char u = static_cast<unsigned char>(c);
  if (u <= 0x20 || u == 0x7f) return false;
  switch (c) {
    case '"': case '\'': case '#': case ',': case '[': case ']': case '\\': case '{': case '}':
      return false;
    default:
      return true;  // '.' is allowed so that ROUTE a.b TO c.d lexes as identifiers
  }
}

class Lexer {
 public:
  Lexer(std::string_view text, const std::string& name) : s_(text), name_(name) {}

  Result<Token> Next() {
    SkipSpace();
    Token t;
    t.line = line_;
    t.col = col_;
    if (pos_ >= s_.size()) return t;
    const char c = s_[pos_];
    if (c == '{' || c == '}' || c == '[' || c == ']') {
      t.kind = c == '{' ? Tok::kLBrace : c == '}' ? Tok::kRBrace : c == '[' ? Tok::kLBracket : Tok::kRBracket;
      t.text = std::string(1, c);
      Advance(1);
      return t;
    }
    if (c == '"') {
      Advance(1);
      std::string out;
      while (true) {
        if (pos_ >= s_.size()) return Err(t, "unterminated string");
        const char d = s_[pos_];
        if (d == '"') {
          Advance(1);
          break;
        }
        if (d == '\\' && pos_ + 1 < s_.size()) {
          out.push_back(s_[pos_ + 1]);
          Advance(2);
          continue;
        }
        out.push_back(d);
        Advance(1);
      }
      t.kind = Tok::kString;
      t.text = std::move(out);
      return t;
    }
    if ((c >= '0' && c <= '9') || c == '+' || c == '-' || c == '.') {
      size_t e = pos_;
      while (e < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[e])) || s_[e] == '+' || s_[e] == '-' ||
                               s_[e] == '.')) {
        ++e;
      }
      t.kind = Tok::kNumber;
      t.text = std::string(s_.substr(pos_, e - pos_));
      Advance(e - pos_);
      return t;
    }
    if (IsIdentStart(c)) {
      size_t e = pos_;
      while (e < s_.size() && IsIdentChar(s_[e])) ++e;
      t.kind = Tok::kIdent;
      t.text = std::string(s_.substr(pos_, e - pos_));
      Advance(e - pos_);
      return t;
    }
    return Err(t, std::string("unexpected character '") + c + "'");
  }

 private:
  Error Err(const Token& t, const std::string& msg) const {
    return MakeError(ErrorCode::kParse, name_ + ":" + std::to_string(t.line) + ":" + std::to_string(t.col) + ": " + msg);
  }
  void Advance(size_t n) {
    for (size_t i = 0; i < n && pos_ < s_.size(); ++i) {
      if (s_[pos_] == '\n') {
        ++line_;
        col_ = 1;
      } else {
        ++col_;
      }
      ++pos_;
    }
  }
  void SkipSpace() {
    while (pos_ < s_.size()) {
      const char c = s_[pos_];
      if (c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == ',') {
        Advance(1);
      } else if (c == '#') {
        while (pos_ < s_.size() && s_[pos_] != '\n') Advance(1);
      } else {
        return;
      }
    }
  }

  std::string_view s_;
  const std::string& name_;
  size_t pos_ = 0;
  int line_ = 1;
  int col_ = 1;
};

// ---------------------------------------------------------------------------------------
// Generic node tree

struct GNode;
using GNodePtr = std::shared_ptr<GNode>;

struct GValue {
  int line = 0, col = 0;
  bool bracketed = false;
  bool null = false;
  std::vector<Token> atoms;      // numbers, strings, TRUE/FALSE
  std::vector<GNodePtr> nodes;
};

struct GField {
  std::string name;
  int line = 0, col = 0;
  GValue value;
};

struct GNode {
  std::string type;
  std::string def;
  int line = 0, col = 0;
  std::vector<GField> fields;
  const GField* Find(const std::string& n) const {
    for (const auto& f : fields) {
      if (f.name == n) return &f;
    }
    return nullptr;
  }
};

class Parser {
 public:
  Parser(std::string_view text, const std::string& name) : lex_(text, name), name_(name) {}

  Status Init() { return Advance(); }

  // Top level: nodes, "AT t { ... }" commands, ROUTE statements.
  Result<std::vector<GNodePtr>> ParseFile() {
    std::vector<GNodePtr> roots;
    while (tok_.kind != Tok::kEnd) {
      if (tok_.kind == Tok::kIdent && tok_.text == "ROUTE") {
        for (int i = 0; i < 4; ++i) BS_RETURN_IF_ERROR(Advance());
        continue;
      }
      if (tok_.kind == Tok::kIdent && tok_.text == "PROTO") return Err(tok_, "PROTO is not supported");
      if (tok_.kind == Tok::kIdent && (tok_.text == "AT" || tok_.text == "RAP")) {
        BS_RETURN_IF_ERROR(ParseCommandBlock());
        continue;
      }
      BS_ASSIGN_OR_RETURN(GNodePtr n, ParseNode());
      roots.push_back(std::move(n));
    }
    return roots;
  }

  Error Err(const Token& t, const std::string& msg) const {
    return MakeError(ErrorCode::kParse, name_ + ":" + std::to_string(t.line) + ":" + std::to_string(t.col) + ": " + msg);
  }

  // Object descriptors of OD commands ("UPDATE OD [ ... ]", with od_id -1) and ES descriptors
  // of "UPDATE ESD IN id [ ... ]" (with that id), in file order.
  const std::vector<std::pair<int, GNodePtr>>& od_updates() const { return od_updates_; }
  const std::vector<std::string>& notes() const { return notes_; }

 private:
  std::string Where(const Token& t) const { return name_ + ":" + std::to_string(t.line) + ":" + std::to_string(t.col) + ": "; }

  static bool IsCommand(const Token& t) {
    static const std::set<std::string> kCommands = {"REPLACE", "INSERT", "DELETE", "APPEND", "REMOVE", "UPDATE", "XREPLACE"};
    return t.kind == Tok::kIdent && kCommands.count(t.text);
  }

  // Parses the node list of an OD command ("[ node node ... ]").
  Status OdList(int od_id) {
    if (tok_.kind != Tok::kLBracket) return Err(tok_, "OD command: expected '['");
    BS_RETURN_IF_ERROR(Advance());
    while (tok_.kind != Tok::kRBracket) {
      if (tok_.kind == Tok::kEnd) return Err(tok_, "OD command: unexpected end of file, expected ']'");
      BS_ASSIGN_OR_RETURN(GNodePtr d, ParseNode());
      od_updates_.push_back({od_id, std::move(d)});
    }
    return Advance();
  }

  // "AT time [IN id] { commands }" or "RAP AT ...": OD updates are read (their descriptors
  // say which streams the scene uses); scene commands are skipped with a note.
  Status ParseCommandBlock() {
    const Token at = tok_;
    std::string header;
    while (tok_.kind != Tok::kLBrace && tok_.kind != Tok::kEnd) {
      header += (header.empty() ? "" : " ") + tok_.text;
      BS_RETURN_IF_ERROR(Advance());
    }
    if (tok_.kind != Tok::kLBrace) return Err(tok_, header + ": expected '{'");
    BS_RETURN_IF_ERROR(Advance());
    int depth = 1;
    std::map<std::string, int> skipped;
    while (depth > 0) {
      if (tok_.kind == Tok::kEnd) return Err(tok_, header + ": unexpected end of file, expected '}'");
      if (depth == 1 && tok_.kind == Tok::kIdent && tok_.text == "UPDATE") {
        BS_RETURN_IF_ERROR(Advance());
        if (tok_.kind == Tok::kIdent && tok_.text == "OD") {
          BS_RETURN_IF_ERROR(Advance());
          BS_RETURN_IF_ERROR(OdList(-1));
          continue;
        }
        if (tok_.kind == Tok::kIdent && tok_.text == "ESD") {
          BS_RETURN_IF_ERROR(Advance());
          if (tok_.kind != Tok::kIdent || tok_.text != "IN") return Err(tok_, "UPDATE ESD: expected IN");
          BS_RETURN_IF_ERROR(Advance());
          int od_id = 0;
          auto r = std::from_chars(tok_.text.data(), tok_.text.data() + tok_.text.size(), od_id);
          if (tok_.kind != Tok::kNumber || r.ec != std::errc() || r.ptr != tok_.text.data() + tok_.text.size())
            return Err(tok_, "UPDATE ESD IN: expected an object descriptor ID");
          BS_RETURN_IF_ERROR(Advance());
          BS_RETURN_IF_ERROR(OdList(od_id));
          continue;
        }
        ++skipped["UPDATE " + tok_.text];
        continue;
      }
      if (depth == 1 && IsCommand(tok_)) ++skipped[tok_.text];
      if (tok_.kind == Tok::kLBrace) ++depth;
      if (tok_.kind == Tok::kRBrace) --depth;
      BS_RETURN_IF_ERROR(Advance());
    }
    if (!skipped.empty()) {
      std::string what;
      int n = 0;
      for (const auto& [k, c] : skipped) {
        what += (what.empty() ? "" : ", ") + k;
        n += c;
      }
      notes_.push_back(Where(at) + header + ": " + std::to_string(n) + " scene command(s) skipped (" + what +
                       "); only the scene's first state is read");
    }
    return Status::Ok();
  }

  Status Advance() {
    BS_ASSIGN_OR_RETURN(tok_, lex_.Next());
    if (++count_ > 100000000) return Err(tok_, "too many tokens");
    return Status::Ok();
  }

  Result<GNodePtr> ParseNode() {
    if (++depth_ > 200) return Err(tok_, "nodes nested deeper than 200");
    struct DepthGuard {
      int& d;
      ~DepthGuard() { --d; }
    } guard{depth_};
    if (tok_.kind != Tok::kIdent) return Err(tok_, "expected a node, got '" + tok_.text + "'");
    if (tok_.text == "USE") {
      BS_RETURN_IF_ERROR(Advance());
      if (tok_.kind != Tok::kIdent) return Err(tok_, "USE: expected a name");
      auto it = defs_.find(tok_.text);
      if (it == defs_.end()) return Err(tok_, "USE " + tok_.text + ": no node was DEF'd with that name before");
      GNodePtr n = it->second;
      BS_RETURN_IF_ERROR(Advance());
      return n;
    }
    std::string def;
    if (tok_.text == "DEF") {
      BS_RETURN_IF_ERROR(Advance());
      if (tok_.kind != Tok::kIdent) return Err(tok_, "DEF: expected a name");
      def = tok_.text;
      BS_RETURN_IF_ERROR(Advance());
      if (tok_.kind != Tok::kIdent) return Err(tok_, "DEF " + def + ": expected a node type");
    }
    auto n = std::make_shared<GNode>();
    n->type = tok_.text;
    n->def = def;
    n->line = tok_.line;
    n->col = tok_.col;
    BS_RETURN_IF_ERROR(Advance());
    if (tok_.kind != Tok::kLBrace) return Err(tok_, n->type + ": expected '{'");
    BS_RETURN_IF_ERROR(Advance());
    while (tok_.kind != Tok::kRBrace) {
      if (tok_.kind == Tok::kEnd) return Err(tok_, n->type + ": unexpected end of file, expected '}'");
      GField f;
      f.line = tok_.line;
      f.col = tok_.col;
      if (tok_.kind == Tok::kIdent) {
        f.name = tok_.text;
      } else {
        return Err(tok_, n->type + ": expected a field name or '}', got '" + tok_.text + "'");
      }
      BS_RETURN_IF_ERROR(Advance());
      BS_ASSIGN_OR_RETURN(f.value, ParseValue(*n, f.name));
      n->fields.push_back(std::move(f));
    }
    BS_RETURN_IF_ERROR(Advance());
    // The name becomes visible once the node is complete, so that a USE can never make a
    // cycle (VRML forbids a node inside itself).
    if (!def.empty()) defs_[def] = n;
    return n;
  }

  // SFBool: TRUE / FALSE in any case (MP4Box writes and reads "true" / "false").
  static bool IsBool(const Token& t) {
    return t.kind == Tok::kIdent && (EqualsNoCase(t.text, "TRUE") || EqualsNoCase(t.text, "FALSE"));
  }
  // An unquoted object descriptor URL ("od:10"), as MP4Box writes MFURL values.
  static bool IsOdUrl(const Token& t) {
    return t.kind == Tok::kIdent && t.text.size() > 3 && EqualsNoCase(std::string_view(t.text).substr(0, 3), "od:");
  }
  bool AtAtom() const { return tok_.kind == Tok::kNumber || tok_.kind == Tok::kString || IsBool(tok_) || IsOdUrl(tok_); }
  Token AtomToken() const {
    Token t = tok_;
    if (IsOdUrl(t)) t.kind = Tok::kString;
    return t;
  }

  bool AtNode() const { return tok_.kind == Tok::kIdent && !IsBool(tok_) && !IsOdUrl(tok_) && tok_.text != "NULL"; }

  Result<GValue> ParseValue(const GNode& n, const std::string& field) {
    GValue v;
    v.line = tok_.line;
    v.col = tok_.col;
    if (tok_.kind == Tok::kLBracket) {
      v.bracketed = true;
      BS_RETURN_IF_ERROR(Advance());
      while (tok_.kind != Tok::kRBracket) {
        if (tok_.kind == Tok::kEnd) return Err(tok_, n.type + "." + field + ": unexpected end of file, expected ']'");
        if (AtAtom()) {
          v.atoms.push_back(AtomToken());
          BS_RETURN_IF_ERROR(Advance());
        } else if (AtNode()) {
          BS_ASSIGN_OR_RETURN(GNodePtr c, ParseNode());
          v.nodes.push_back(std::move(c));
        } else {
          return Err(tok_, n.type + "." + field + ": unexpected '" + tok_.text + "' in a list");
        }
      }
      BS_RETURN_IF_ERROR(Advance());
      return v;
    }
    if (tok_.kind == Tok::kNumber) {
      while (tok_.kind == Tok::kNumber) {
        v.atoms.push_back(tok_);
        BS_RETURN_IF_ERROR(Advance());
      }
      return v;
    }
    if (AtAtom()) {
      v.atoms.push_back(AtomToken());
      BS_RETURN_IF_ERROR(Advance());
      return v;
    }
    if (tok_.kind == Tok::kIdent && tok_.text == "NULL") {
      v.null = true;
      BS_RETURN_IF_ERROR(Advance());
      return v;
    }
    if (AtNode()) {
      BS_ASSIGN_OR_RETURN(GNodePtr c, ParseNode());
      v.nodes.push_back(std::move(c));
      return v;
    }
    return Err(tok_, n.type + "." + field + ": expected a value, got '" + tok_.text + "'");
  }

  Lexer lex_;
  const std::string& name_;
  Token tok_;
  long long count_ = 0;
  int depth_ = 0;
  std::unordered_map<std::string, GNodePtr> defs_;
  std::vector<std::pair<int, GNodePtr>> od_updates_;
  std::vector<std::string> notes_;
};

// ---------------------------------------------------------------------------------------
// Conversion to the SB structs

class Converter {
 public:
  explicit Converter(const std::string& name, std::vector<std::string>* notes = nullptr,
                     std::vector<SBOtherSkinShape>* other_skin = nullptr)
      : name_(name), notes_(notes), other_skin_(other_skin) {}

  Error Err(int line, int col, const std::string& msg) const {
    return MakeError(ErrorCode::kParse, name_ + ":" + std::to_string(line) + ":" + std::to_string(col) + ": " + msg);
  }
  Error Err(const GField& f, const GNode& n, const std::string& msg) const {
    return Err(f.line, f.col, n.type + "." + f.name + ": " + msg);
  }

  Result<std::vector<double>> Doubles(const GNode& n, const GField& f) const {
    if (!f.value.nodes.empty() || f.value.null) return Err(f, n, "expected numbers");
    std::vector<double> out;
    out.reserve(f.value.atoms.size());
    for (const Token& t : f.value.atoms) {
      if (t.kind != Tok::kNumber) return Err(t.line, t.col, n.type + "." + f.name + ": expected a number, got '" + t.text + "'");
      double d = 0;
      const char* b = t.text.data();
      const char* e = b + t.text.size();
      if (*b == '+') ++b;
      if (e - b > 2 && b[0] == '0' && (b[1] == 'x' || b[1] == 'X')) {
        long long h = 0;
        auto r = std::from_chars(b + 2, e, h, 16);
        if (r.ec != std::errc() || r.ptr != e) return Err(t.line, t.col, n.type + "." + f.name + ": bad number '" + t.text + "'");
        d = static_cast<double>(h);
      } else {
        auto r = std::from_chars(b, e, d);
        if (r.ec != std::errc() || r.ptr != e || !std::isfinite(d)) {
          return Err(t.line, t.col, n.type + "." + f.name + ": bad number '" + t.text + "'");
        }
      }
      out.push_back(d);
    }
    return out;
  }

  Result<std::vector<double>> DoublesN(const GNode& n, const GField& f, size_t group, const char* type) const {
    BS_ASSIGN_OR_RETURN(std::vector<double> v, Doubles(n, f));
    const bool single = type[0] == 'S';
    if (single ? v.size() != group : v.size() % group != 0) {
      return Err(f, n, "expected " + std::string(type) + " (" + std::to_string(group) + " numbers" +
                           (single ? "" : " per value") + "), got " + std::to_string(v.size()) + " numbers");
    }
    return v;
  }

  Result<double> Float(const GNode& n, const GField& f) const {
    BS_ASSIGN_OR_RETURN(std::vector<double> v, DoublesN(n, f, 1, "SFFloat"));
    return v[0];
  }
  Result<glm::dvec3> Vec3(const GNode& n, const GField& f) const {
    BS_ASSIGN_OR_RETURN(std::vector<double> v, DoublesN(n, f, 3, "SFVec3f"));
    return glm::dvec3(v[0], v[1], v[2]);
  }
  Result<glm::dvec4> Rotation(const GNode& n, const GField& f) const {
    BS_ASSIGN_OR_RETURN(std::vector<double> v, DoublesN(n, f, 4, "SFRotation"));
    return glm::dvec4(v[0], v[1], v[2], v[3]);
  }
  Result<std::vector<double>> MFFloat(const GNode& n, const GField& f) const { return DoublesN(n, f, 1, "MFFloat"); }
  Result<std::vector<glm::dvec3>> MFVec3(const GNode& n, const GField& f) const {
    BS_ASSIGN_OR_RETURN(std::vector<double> v, DoublesN(n, f, 3, "MFVec3f"));
    std::vector<glm::dvec3> out(v.size() / 3);
    for (size_t i = 0; i < out.size(); ++i) out[i] = {v[3 * i], v[3 * i + 1], v[3 * i + 2]};
    return out;
  }
  Result<std::vector<glm::dvec2>> MFVec2(const GNode& n, const GField& f) const {
    BS_ASSIGN_OR_RETURN(std::vector<double> v, DoublesN(n, f, 2, "MFVec2f"));
    std::vector<glm::dvec2> out(v.size() / 2);
    for (size_t i = 0; i < out.size(); ++i) out[i] = {v[2 * i], v[2 * i + 1]};
    return out;
  }
  Result<std::vector<int32_t>> MFInt(const GNode& n, const GField& f) const {
    BS_ASSIGN_OR_RETURN(std::vector<double> v, Doubles(n, f));
    std::vector<int32_t> out;
    out.reserve(v.size());
    for (size_t i = 0; i < v.size(); ++i) {
      if (v[i] != std::floor(v[i]) || v[i] < std::numeric_limits<int32_t>::min() ||
          v[i] > std::numeric_limits<int32_t>::max()) {
        const Token& t = f.value.atoms[i];
        return Err(t.line, t.col, n.type + "." + f.name + ": expected an integer (Int32), got '" + t.text + "'");
      }
      out.push_back(static_cast<int32_t>(v[i]));
    }
    return out;
  }
  Result<int32_t> Int(const GNode& n, const GField& f) const {
    BS_ASSIGN_OR_RETURN(std::vector<int32_t> v, MFInt(n, f));
    if (v.size() != 1 || f.value.bracketed) return Err(f, n, "expected one integer (SFInt32), got " + std::to_string(v.size()) + " values");
    return v[0];
  }
  Result<std::string> String(const GNode& n, const GField& f) const {
    if (f.value.atoms.size() != 1 || f.value.atoms[0].kind != Tok::kString || f.value.bracketed) {
      return Err(f, n, "expected one \"string\" (SFString)");
    }
    return f.value.atoms[0].text;
  }
  Result<std::vector<std::string>> MFString(const GNode& n, const GField& f) const {
    std::vector<std::string> out;
    for (const Token& t : f.value.atoms) {
      if (t.kind != Tok::kString) return Err(t.line, t.col, n.type + "." + f.name + ": expected a \"string\"");
      out.push_back(t.text);
    }
    if (!f.value.nodes.empty()) return Err(f, n, "expected strings");
    return out;
  }
  // SFNode: NULL or one node of one of the given types.
  Result<GNodePtr> SFNode(const GNode& n, const GField& f, std::initializer_list<const char*> types) const {
    if (f.value.null) return GNodePtr();
    if (f.value.nodes.size() != 1 || f.value.bracketed || !f.value.atoms.empty()) return Err(f, n, "expected one node or NULL");
    const GNodePtr& c = f.value.nodes[0];
    for (const char* t : types) {
      if (c->type == t) return c;
    }
    std::string want;
    for (const char* t : types) want += (want.empty() ? "" : " or ") + std::string(t);
    return Err(c->line, c->col, n.type + "." + f.name + ": expected " + want + ", got " + c->type);
  }
  Result<std::vector<GNodePtr>> MFNode(const GNode& n, const GField& f) const {
    if (f.value.null) return std::vector<GNodePtr>();
    if (!f.value.atoms.empty()) return Err(f, n, "expected nodes");
    return f.value.nodes;
  }

  Status UnknownField(const GNode& n, const GField& f) const { return Err(f, n, "unknown field of " + n.type); }

  // --- standard geometry nodes --------------------------------------------------------

  Result<std::vector<glm::dvec3>> PointsOf(const GNodePtr& c, const char* field) const {
    std::vector<glm::dvec3> out;
    if (!c) return out;
    for (const auto& f : c->fields) {
      if (f.name == field) {
        BS_ASSIGN_OR_RETURN(out, MFVec3(*c, f));
      }
    }
    return out;
  }

  Status ReadMaterial(const GNodePtr& app, SBMaterial& m) const {
    if (!app) return Status::Ok();
    for (const auto& f : app->fields) {
      if (f.name == "material") {
        BS_ASSIGN_OR_RETURN(GNodePtr mat, SFNode(*app, f, {"Material"}));
        if (!mat) continue;
        m.name = mat->def;
        for (const auto& g : mat->fields) {
          if (g.name == "diffuseColor") {
            BS_ASSIGN_OR_RETURN(m.diffuse_color, Vec3(*mat, g));
          } else if (g.name == "specularColor") {
            BS_ASSIGN_OR_RETURN(m.specular_color, Vec3(*mat, g));
          } else if (g.name == "emissiveColor") {
            BS_ASSIGN_OR_RETURN(m.emissive_color, Vec3(*mat, g));
          } else if (g.name == "ambientIntensity") {
            BS_ASSIGN_OR_RETURN(m.ambient_intensity, Float(*mat, g));
          } else if (g.name == "shininess") {
            BS_ASSIGN_OR_RETURN(m.shininess, Float(*mat, g));
          } else if (g.name == "transparency") {
            BS_ASSIGN_OR_RETURN(m.transparency, Float(*mat, g));
          }
        }
      } else if (f.name == "texture") {
        if (f.value.null || f.value.nodes.size() != 1) continue;
        const GNodePtr& tex = f.value.nodes[0];
        if (tex->type != "ImageTexture") continue;  // other textures are ignored
        for (const auto& g : tex->fields) {
          if (g.name == "url") {
            BS_ASSIGN_OR_RETURN(std::vector<std::string> urls, MFString(*tex, g));
            if (!urls.empty()) m.texture_url = urls[0];
          }
        }
      }
    }
    return Status::Ok();
  }

  struct Faces {
    GNodePtr coord, normal, texcoord;
    std::vector<int32_t> triangles;
  };

  Result<Faces> ReadFaceSet(const GNode& shape, SBMaterial& material) const {
    Faces out;
    GNodePtr geometry;
    for (const auto& f : shape.fields) {
      if (f.name == "appearance") {
        BS_ASSIGN_OR_RETURN(GNodePtr app, SFNode(shape, f, {"Appearance"}));
        BS_RETURN_IF_ERROR(ReadMaterial(app, material));
      } else if (f.name == "geometry") {
        BS_ASSIGN_OR_RETURN(geometry, SFNode(shape, f, {"IndexedFaceSet"}));
      }
    }
    if (!geometry) return out;
    std::vector<int32_t> index;
    for (const auto& f : geometry->fields) {
      if (f.name == "coord") {
        BS_ASSIGN_OR_RETURN(out.coord, SFNode(*geometry, f, {"Coordinate"}));
      } else if (f.name == "normal") {
        BS_ASSIGN_OR_RETURN(out.normal, SFNode(*geometry, f, {"Normal"}));
      } else if (f.name == "texCoord") {
        BS_ASSIGN_OR_RETURN(out.texcoord, SFNode(*geometry, f, {"TextureCoordinate"}));
      } else if (f.name == "coordIndex") {
        BS_ASSIGN_OR_RETURN(index, MFInt(*geometry, f));
      } else if (f.name == "normalIndex" || f.name == "texCoordIndex") {
        BS_ASSIGN_OR_RETURN(std::vector<int32_t> other, MFInt(*geometry, f));
        if (!other.empty() && other != index) {
          return Err(f, *geometry, "separate normal / texture coordinate indices are not supported (expected none)");
        }
      }
    }
    std::vector<int32_t> poly;
    auto flush = [&]() {
      for (size_t k = 1; k + 1 < poly.size(); ++k) {
        out.triangles.push_back(poly[0]);
        out.triangles.push_back(poly[k]);
        out.triangles.push_back(poly[k + 1]);
      }
      poly.clear();
    };
    for (int32_t i : index) {
      if (i == -1) {
        flush();
      } else {
        poly.push_back(i);
      }
    }
    flush();
    return out;
  }

  Result<SBRigidShape> RigidShape(const GNode& shape) const {
    SBRigidShape s;
    s.name = shape.def;
    BS_ASSIGN_OR_RETURN(Faces f, ReadFaceSet(shape, s.material));
    BS_ASSIGN_OR_RETURN(s.coord, PointsOf(f.coord, "point"));
    BS_ASSIGN_OR_RETURN(s.normal, PointsOf(f.normal, "vector"));
    if (f.texcoord) {
      for (const auto& g : f.texcoord->fields) {
        if (g.name == "point") {
          BS_ASSIGN_OR_RETURN(s.texcoord, MFVec2(*f.texcoord, g));
        }
      }
    }
    s.indices = std::move(f.triangles);
    for (int32_t i : s.indices) {
      if (i < 0 || static_cast<size_t>(i) >= s.coord.size()) {
        return Err(shape.line, shape.col, "Shape: coordIndex " + std::to_string(i) + " is past its " +
                                              std::to_string(s.coord.size()) + " coordinates");
      }
    }
    return s;
  }

  // An (Initial)ObjectDescriptor or ES_Descriptor: the ES IDs, stream types, object types and
  // mux file names are kept; the other descriptor fields are skipped with one note.
  Status Descriptor(const GNode& d, int od_id, bool iod, std::vector<SBStreamInfo>& streams) {
    if (d.type == "ES_Descriptor" || d.type == "ESDescriptor") {
      SBStreamInfo info;
      info.object_descriptor_id = od_id < 0 ? 0 : od_id;
      info.in_iod = iod;
      for (const auto& f : d.fields) {
        if (f.name == "ES_ID" || f.name == "esID" || f.name == "ESID") {
          BS_ASSIGN_OR_RETURN(info.es_id, Int(d, f));
        } else if (f.name == "decConfigDescr" && f.value.nodes.size() == 1) {
          const GNode& dc = *f.value.nodes[0];
          for (const auto& g : dc.fields) {
            if (g.name == "streamType") {
              BS_ASSIGN_OR_RETURN(info.stream_type, Int(dc, g));
            } else if (g.name == "objectTypeIndication") {
              BS_ASSIGN_OR_RETURN(info.object_type, Int(dc, g));
            }
          }
        } else if (f.name == "muxInfo" && f.value.nodes.size() == 1) {
          const GNode& mx = *f.value.nodes[0];
          for (const auto& g : mx.fields) {
            if (g.name == "fileName") {
              BS_ASSIGN_OR_RETURN(info.file, String(mx, g));
            }
          }
        }
      }
      streams.push_back(std::move(info));
      return Status::Ok();
    }
    if (d.type != "InitialObjectDescriptor" && d.type != "ObjectDescriptor") {
      if (notes_) notes_->push_back(Where(d) + d.type + " skipped (not an object descriptor)");
      return Status::Ok();
    }
    int id = od_id;
    for (const auto& f : d.fields) {
      if (f.name == "objectDescriptorID") {
        BS_ASSIGN_OR_RETURN(id, Int(d, f));
      }
    }
    for (const auto& f : d.fields) {
      if (f.name != "esDescr") continue;
      for (const auto& e : f.value.nodes) BS_RETURN_IF_ERROR(Descriptor(*e, id, iod, streams));
    }
    if (notes_) {
      notes_->push_back(Where(d) + d.type + ": ES IDs, stream types and mux files kept; profiles, decoder-specific "
                                    "info and the other descriptor fields skipped");
    }
    return Status::Ok();
  }

  // SBVCAnimation { url [...] virtualCharacters [ ... ] }.
  Result<SBVCAnimation> VCAnimation(const GNode& n, const GNode* model) const {
    SBVCAnimation a;
    for (const auto& f : n.fields) {
      if (f.name == "url") {
        BS_ASSIGN_OR_RETURN(a.url, MFString(n, f));
      } else if (f.name == "virtualCharacters") {
        BS_ASSIGN_OR_RETURN(std::vector<GNodePtr> c, MFNode(n, f));
        for (const auto& v : c) {
          if (v.get() == model) {
            a.animates_model = true;
          } else {
            ++a.other_characters;
          }
        }
      } else {
        return UnknownField(n, f);
      }
    }
    return a;
  }

  std::string Where(const GNode& n) const {
    return name_ + ":" + std::to_string(n.line) + ":" + std::to_string(n.col) + ": ";
  }

  // A skin Shape with another geometry than IndexedFaceSet: kept (IndexedLineSet, PointSet on
  // the skinCoord: their points are skinned with the skin), or left out with a note.
  Status OtherSkinShape(const GNode& shape, const GNode& geometry, const GNodePtr& skin_coord_node,
                        const std::vector<glm::dvec3>& skin_coord) {
    const std::string where = name_ + ":" + std::to_string(shape.line) + ":" + std::to_string(shape.col) + ": skin Shape" +
                              (shape.def.empty() ? "" : " " + shape.def) + ": " + geometry.type;
    GNodePtr coord;
    std::vector<int32_t> index;
    for (const auto& f : geometry.fields) {
      if (f.name == "coord") {
        BS_ASSIGN_OR_RETURN(coord, SFNode(geometry, f, {"Coordinate"}));
      } else if (f.name == "coordIndex") {
        BS_ASSIGN_OR_RETURN(index, MFInt(geometry, f));
      }
    }
    bool on_skin = coord && coord == skin_coord_node;
    if (coord && !on_skin) {
      BS_ASSIGN_OR_RETURN(std::vector<glm::dvec3> pts, PointsOf(coord, "point"));
      on_skin = pts == skin_coord;
    }
    const bool kept_type = geometry.type == "IndexedLineSet" || geometry.type == "PointSet";
    if (!kept_type || !on_skin) {
      if (notes_) {
        notes_->push_back(where + (kept_type ? " does not use the skinCoord" : " has no skinCoord points") +
                          ": it cannot be skinned and is left out");
      }
      return Status::Ok();
    }
    for (int32_t i : index) {
      if (i < -1 || (i >= 0 && static_cast<size_t>(i) >= skin_coord.size())) {
        return Err(geometry.line, geometry.col, geometry.type + ".coordIndex: " + std::to_string(i) + " is past the " +
                                                    std::to_string(skin_coord.size()) + " skin coordinates");
      }
    }
    SBOtherSkinShape o;
    o.geometry = geometry.type;
    o.name = shape.def;
    o.coord_index = geometry.type == "IndexedLineSet" ? index : std::vector<int32_t>();
    for (const auto& f : shape.fields) {
      if (f.name == "appearance") {
        BS_ASSIGN_OR_RETURN(GNodePtr app, SFNode(shape, f, {"Appearance"}));
        BS_RETURN_IF_ERROR(ReadMaterial(app, o.material));
      }
    }
    if (notes_) {
      notes_->push_back(where + ": skinned (its points are skinCoord points); kept in the scene, not a triangle "
                                "shape of the model (glTF / .sbm / .obj outputs leave it out)");
    }
    if (other_skin_) other_skin_->push_back(std::move(o));
    return Status::Ok();
  }

  // --- SB nodes ----------------------------------------------------------------------

  Result<NurbsCurve> Curve(const GNode& n) const {
    NurbsCurve c;
    std::vector<double> cp;
    std::vector<double> weight;
    bool has_weight = false;
    const GField* cp_field = nullptr;
    for (const auto& f : n.fields) {
      if (f.name == "knot") {
        BS_ASSIGN_OR_RETURN(c.knot, MFFloat(n, f));
      } else if (f.name == "order") {
        BS_ASSIGN_OR_RETURN(c.order, Int(n, f));
      } else if (f.name == "controlPoint") {
        BS_ASSIGN_OR_RETURN(cp, Doubles(n, f));
        cp_field = &f;
      } else if (f.name == "weight") {
        BS_ASSIGN_OR_RETURN(weight, MFFloat(n, f));
        has_weight = true;
      } else if (f.name == "tessellation") {
        BS_ASSIGN_OR_RETURN(c.tessellation, Int(n, f));
      } else if (f.name == "color" || f.name == "colorIndex" || f.name == "colorPerVertex") {
        // accepted, not used
      } else {
        return UnknownField(n, f);
      }
    }
    if (has_weight) {  // the paper's form: x y z triples + weights
      if (cp.size() != 3 * weight.size()) {
        return Err(cp_field ? cp_field->line : n.line, cp_field ? cp_field->col : n.col,
                   "NurbsCurve: with a weight field, controlPoint needs x y z per weight (" +
                       std::to_string(weight.size()) + " weights, " + std::to_string(cp.size()) + " numbers)");
      }
      for (size_t i = 0; i < weight.size(); ++i) c.control_point.push_back({cp[3 * i], cp[3 * i + 1], cp[3 * i + 2], weight[i]});
    } else {
      if (cp.size() % 4 != 0) {
        return Err(cp_field->line, cp_field->col,
                   "NurbsCurve.controlPoint: expected MFVec4f (x y z w per point), got " + std::to_string(cp.size()) +
                       " numbers");
      }
      for (size_t i = 0; i < cp.size() / 4; ++i) c.control_point.push_back({cp[4 * i], cp[4 * i + 1], cp[4 * i + 2], cp[4 * i + 3]});
    }
    return c;
  }

  Result<SBMuscle> Muscle(const GNode& n) const {
    SBMuscle m;
    for (const auto& f : n.fields) {
      if (f.name == "muscleID") {
        BS_ASSIGN_OR_RETURN(m.muscle_id, Int(n, f));
      } else if (f.name == "skinCoordIndex") {
        BS_ASSIGN_OR_RETURN(m.skin_coord_index, MFInt(n, f));
      } else if (f.name == "skinCoordWeight") {
        BS_ASSIGN_OR_RETURN(m.skin_coord_weight, MFFloat(n, f));
      } else if (f.name == "muscleCurve") {
        BS_ASSIGN_OR_RETURN(GNodePtr c, SFNode(n, f, {"NurbsCurve"}));
        if (c) {
          BS_ASSIGN_OR_RETURN(NurbsCurve curve, Curve(*c));
          m.muscle_curve = std::move(curve);
        }
      } else if (f.name == "radius") {
        BS_ASSIGN_OR_RETURN(m.radius, Int(n, f));
      } else if (f.name == "falloff") {
        BS_ASSIGN_OR_RETURN(m.falloff, Int(n, f));
      } else {
        return UnknownField(n, f);
      }
    }
    m.name = n.def.empty() ? "muscle" + std::to_string(m.muscle_id) : n.def;
    return m;
  }

  Result<SBSite> Site(const GNode& n) const {
    SBSite s;
    for (const auto& f : n.fields) {
      if (f.name == "name") {
        BS_ASSIGN_OR_RETURN(s.name, String(n, f));
      } else if (f.name == "center") {
        BS_ASSIGN_OR_RETURN(s.center, Vec3(n, f));
      } else if (f.name == "rotation") {
        BS_ASSIGN_OR_RETURN(s.rotation, Rotation(n, f));
      } else if (f.name == "scale") {
        BS_ASSIGN_OR_RETURN(s.scale, Vec3(n, f));
      } else if (f.name == "scaleOrientation") {
        BS_ASSIGN_OR_RETURN(s.scale_orientation, Rotation(n, f));
      } else if (f.name == "translation") {
        BS_ASSIGN_OR_RETURN(s.translation, Vec3(n, f));
      } else if (f.name == "children") {
        BS_ASSIGN_OR_RETURN(std::vector<GNodePtr> c, MFNode(n, f));
        if (!c.empty()) return Err(f, n, "children of an SBSite are not supported (expected none)");
      } else {
        return UnknownField(n, f);
      }
    }
    return s;
  }

  // Reads the bone's own fields; children are walked by the tree walk.
  Result<SBBone> Bone(const GNode& n) const {
    SBBone b;
    bool scale_seen = false;
    for (const auto& f : n.fields) {
      const std::string& k = f.name;
      if (k == "boneID") {
        BS_ASSIGN_OR_RETURN(b.bone_id, Int(n, f));
      } else if (k == "skinCoordIndex") {
        BS_ASSIGN_OR_RETURN(b.skin_coord_index, MFInt(n, f));
      } else if (k == "skinCoordWeight") {
        BS_ASSIGN_OR_RETURN(b.skin_coord_weight, MFFloat(n, f));
      } else if (k == "endpoint") {
        BS_ASSIGN_OR_RETURN(b.endpoint, Vec3(n, f));
      } else if (k == "falloff") {
        BS_ASSIGN_OR_RETURN(b.falloff, Int(n, f));
      } else if (k == "sectionPosition") {
        BS_ASSIGN_OR_RETURN(b.section_position, MFFloat(n, f));
      } else if (k == "sectionInner") {
        BS_ASSIGN_OR_RETURN(b.section_inner, MFFloat(n, f));
      } else if (k == "sectionOuter") {
        BS_ASSIGN_OR_RETURN(b.section_outer, MFFloat(n, f));
      } else if (k == "rotationOrder") {
        BS_ASSIGN_OR_RETURN(b.rotation_order, Int(n, f));
      } else if (k == "center") {
        BS_ASSIGN_OR_RETURN(b.center, Vec3(n, f));
      } else if (k == "rotation") {
        BS_ASSIGN_OR_RETURN(b.rotation, Rotation(n, f));
      } else if (k == "translation") {
        BS_ASSIGN_OR_RETURN(b.translation, Vec3(n, f));
      } else if (k == "scale") {
        BS_ASSIGN_OR_RETURN(b.scale, Vec3(n, f));
        scale_seen = true;
      } else if (k == "scaleOrientation") {
        BS_ASSIGN_OR_RETURN(b.scale_orientation, Rotation(n, f));
      } else if (k == "ikChainPosition") {
        BS_ASSIGN_OR_RETURN(b.ik_chain_position, Int(n, f));
      } else if (k == "ikYawLimit") {
        BS_ASSIGN_OR_RETURN(b.ik_yaw_limit, MFFloat(n, f));
      } else if (k == "ikPitchLimit") {
        BS_ASSIGN_OR_RETURN(b.ik_pitch_limit, MFFloat(n, f));
      } else if (k == "ikRollLimit") {
        BS_ASSIGN_OR_RETURN(b.ik_roll_limit, MFFloat(n, f));
      } else if (k == "ikTxLimit") {
        BS_ASSIGN_OR_RETURN(b.ik_tx_limit, MFFloat(n, f));
      } else if (k == "ikTyLimit") {
        BS_ASSIGN_OR_RETURN(b.ik_ty_limit, MFFloat(n, f));
      } else if (k == "ikTzLimit") {
        BS_ASSIGN_OR_RETURN(b.ik_tz_limit, MFFloat(n, f));
      } else if (k == "children") {
        BS_RETURN_IF_ERROR(MFNode(n, f).status());
      } else {
        return UnknownField(n, f);
      }
    }
    if (!scale_seen || b.scale == glm::dvec3(0.0)) b.scale = glm::dvec3(1.0);
    b.name = n.def.empty() ? "bone" + std::to_string(b.bone_id) : n.def;
    return b;
  }

  Result<SBSegment> Segment(const GNode& n) const {
    SBSegment s;
    for (const auto& f : n.fields) {
      if (f.name == "name") {
        BS_ASSIGN_OR_RETURN(s.name, String(n, f));
      } else if (f.name == "mass") {
        BS_ASSIGN_OR_RETURN(s.mass, Float(n, f));
      } else if (f.name == "centerOfMass") {
        BS_ASSIGN_OR_RETURN(s.center_of_mass, Vec3(n, f));
      } else if (f.name == "momentsOfInertia") {
        BS_ASSIGN_OR_RETURN(s.moments_of_inertia, MFVec3(n, f));
      } else if (f.name == "children") {
        BS_RETURN_IF_ERROR(MFNode(n, f).status());
      } else {
        return UnknownField(n, f);
      }
    }
    return s;
  }

  // --- the tree walk -------------------------------------------------------------------

  struct Walk {
    std::vector<const GNode*> bones, muscles, segments, sites;  // tree (pre-)order
    std::map<const GNode*, int> bone_parent, muscle_parent, segment_parent, site_parent, site_segment;
  };

  static bool Contains(const std::map<const GNode*, int>& m, const GNode* n) { return m.count(n) != 0; }

  Status Visit(const GNodePtr& n, int parent_bone, int segment, Walk& w, std::vector<SBRigidShape>* shapes,
               const char* where) {
    if (n->type == "SBBone") {
      if (segment >= 0) return Err(n->line, n->col, "SBBone inside an SBSegment is not supported");
      if (Contains(w.bone_parent, n.get())) {
        return Err(n->line, n->col, "SBBone " + n->def + " appears twice in the skeleton");
      }
      const int index = static_cast<int>(w.bones.size());
      w.bones.push_back(n.get());
      w.bone_parent[n.get()] = parent_bone;
      for (const auto& f : n->fields) {
        if (f.name != "children") continue;
        for (const auto& c : f.value.nodes) {
          BS_RETURN_IF_ERROR(Visit(c, index, -1, w, &bone_shapes_[n.get()], "SBBone.children"));
        }
      }
      return Status::Ok();
    }
    if (n->type == "SBMuscle") {
      if (segment >= 0) return Err(n->line, n->col, "SBMuscle inside an SBSegment is not supported");
      if (Contains(w.muscle_parent, n.get())) return Err(n->line, n->col, "SBMuscle appears twice");
      w.muscles.push_back(n.get());
      w.muscle_parent[n.get()] = parent_bone;
      return Status::Ok();
    }
    if (n->type == "SBSegment") {
      if (segment >= 0) return Err(n->line, n->col, "SBSegment inside an SBSegment is not supported");
      if (Contains(w.segment_parent, n.get())) return Err(n->line, n->col, "SBSegment appears twice");
      const int index = static_cast<int>(w.segments.size());
      w.segments.push_back(n.get());
      w.segment_parent[n.get()] = parent_bone;
      for (const auto& f : n->fields) {
        if (f.name != "children") continue;
        for (const auto& c : f.value.nodes) {
          BS_RETURN_IF_ERROR(Visit(c, parent_bone, index, w, &segment_shapes_[n.get()], "SBSegment.children"));
        }
      }
      return Status::Ok();
    }
    if (n->type == "SBSite") {
      if (Contains(w.site_parent, n.get())) return Err(n->line, n->col, "SBSite appears twice");
      w.sites.push_back(n.get());
      w.site_parent[n.get()] = parent_bone;
      w.site_segment[n.get()] = segment;
      return Status::Ok();
    }
    if (n->type == "Shape" && shapes) {
      BS_ASSIGN_OR_RETURN(SBRigidShape s, RigidShape(*n));
      shapes->push_back(std::move(s));
      return Status::Ok();
    }
    return Err(n->line, n->col, std::string(where) + ": " + n->type +
                                    " is not supported (expected SBBone, SBMuscle, SBSegment, SBSite or Shape)");
  }

  // Field order first, then what only the tree has; `listed` checks the node types.
  static std::vector<const GNode*> Order(const std::vector<GNodePtr>& listed, const std::vector<const GNode*>& tree) {
    std::vector<const GNode*> out;
    std::set<const GNode*> seen;
    for (const auto& n : listed) {
      if (seen.insert(n.get()).second) out.push_back(n.get());
    }
    for (const GNode* n : tree) {
      if (seen.insert(n).second) out.push_back(n);
    }
    return out;
  }

  Result<SBSkinnedModel> Model(const GNode& n) {
    SBSkinnedModel m;
    GNodePtr skin_coord_node;
    std::vector<GNodePtr> skin, skeleton, bones, muscles, segments, sites;
    for (const auto& f : n.fields) {
      const std::string& k = f.name;
      if (k == "name") {
        BS_ASSIGN_OR_RETURN(m.name, String(n, f));
      } else if (k == "center") {
        BS_ASSIGN_OR_RETURN(m.center, Vec3(n, f));
      } else if (k == "rotation") {
        BS_ASSIGN_OR_RETURN(m.rotation, Rotation(n, f));
      } else if (k == "translation") {
        BS_ASSIGN_OR_RETURN(m.translation, Vec3(n, f));
      } else if (k == "scale") {
        BS_ASSIGN_OR_RETURN(m.scale, Vec3(n, f));
      } else if (k == "scaleOrientation") {
        BS_ASSIGN_OR_RETURN(m.scale_orientation, Rotation(n, f));
      } else if (k == "skinCoord") {
        BS_ASSIGN_OR_RETURN(skin_coord_node, SFNode(n, f, {"Coordinate"}));
        BS_ASSIGN_OR_RETURN(m.skin_coord, PointsOf(skin_coord_node, "point"));
      } else if (k == "skinNormal") {
        BS_ASSIGN_OR_RETURN(GNodePtr c, SFNode(n, f, {"Normal"}));
        BS_ASSIGN_OR_RETURN(m.skin_normal, PointsOf(c, "vector"));
      } else if (k == "weighsComputationSkinCoord") {
        BS_ASSIGN_OR_RETURN(GNodePtr c, SFNode(n, f, {"Coordinate"}));
        BS_ASSIGN_OR_RETURN(m.weighs_computation_skin_coord, PointsOf(c, "point"));
      } else if (k == "skin") {
        BS_ASSIGN_OR_RETURN(skin, MFNode(n, f));
      } else if (k == "skeleton") {
        BS_ASSIGN_OR_RETURN(skeleton, MFNode(n, f));
      } else if (k == "bones") {
        BS_ASSIGN_OR_RETURN(bones, MFNode(n, f));
      } else if (k == "muscles") {
        BS_ASSIGN_OR_RETURN(muscles, MFNode(n, f));
      } else if (k == "segments") {
        BS_ASSIGN_OR_RETURN(segments, MFNode(n, f));
      } else if (k == "sites") {
        BS_ASSIGN_OR_RETURN(sites, MFNode(n, f));
      } else {
        return UnknownField(n, f);
      }
    }
    auto check_types = [&](const std::vector<GNodePtr>& list, const char* type, const char* field) -> Status {
      for (const auto& c : list) {
        if (c->type != type) {
          return Err(c->line, c->col, std::string("SBSkinnedModel.") + field + ": expected " + type + ", got " + c->type);
        }
      }
      return Status::Ok();
    };
    BS_RETURN_IF_ERROR(check_types(bones, "SBBone", "bones"));
    BS_RETURN_IF_ERROR(check_types(muscles, "SBMuscle", "muscles"));
    BS_RETURN_IF_ERROR(check_types(segments, "SBSegment", "segments"));
    BS_RETURN_IF_ERROR(check_types(sites, "SBSite", "sites"));
    BS_RETURN_IF_ERROR(check_types(skin, "Shape", "skin"));

    // The skin shapes.
    for (const auto& s : skin) {
      if (const GField* g = s->Find("geometry"); g && g->value.nodes.size() == 1 && g->value.nodes[0]->type != "IndexedFaceSet") {
        BS_RETURN_IF_ERROR(OtherSkinShape(*s, *g->value.nodes[0], skin_coord_node, m.skin_coord));
        continue;
      }
      SBSkinShape shape;
      shape.name = s->def;
      BS_ASSIGN_OR_RETURN(Faces f, ReadFaceSet(*s, shape.material));
      if (f.coord && f.coord != skin_coord_node) {
        BS_ASSIGN_OR_RETURN(std::vector<glm::dvec3> pts, PointsOf(f.coord, "point"));
        if (pts != m.skin_coord) {
          return Err(f.coord->line, f.coord->col,
                     "SBSkinnedModel.skin: a skin shape's coord must be the skinCoord (USE it)");
        }
      }
      if (f.texcoord && m.skin_texcoord.empty()) {
        for (const auto& g : f.texcoord->fields) {
          if (g.name == "point") {
            BS_ASSIGN_OR_RETURN(m.skin_texcoord, MFVec2(*f.texcoord, g));
          }
        }
      }
      shape.indices = std::move(f.triangles);
      m.skin.push_back(std::move(shape));
    }

    // The tree: skeleton roots, then listed nodes the skeleton does not reach.
    Walk w;
    for (const auto& r : skeleton) BS_RETURN_IF_ERROR(Visit(r, -1, -1, w, nullptr, "SBSkinnedModel.skeleton"));
    for (const auto& r : bones) {
      if (!Contains(w.bone_parent, r.get())) BS_RETURN_IF_ERROR(Visit(r, -1, -1, w, nullptr, "bones"));
    }
    for (const auto& r : muscles) {
      if (!Contains(w.muscle_parent, r.get())) BS_RETURN_IF_ERROR(Visit(r, -1, -1, w, nullptr, "muscles"));
    }
    for (const auto& r : segments) {
      if (!Contains(w.segment_parent, r.get())) BS_RETURN_IF_ERROR(Visit(r, -1, -1, w, nullptr, "segments"));
    }
    for (const auto& r : sites) {
      if (!Contains(w.site_parent, r.get())) BS_RETURN_IF_ERROR(Visit(r, -1, -1, w, nullptr, "sites"));
    }

    // Bone order: the `bones` field, then the rest in tree order; pre-order if that order
    // would put a child before its parent.
    std::vector<const GNode*> border = Order(bones, w.bones);
    {
      std::map<const GNode*, int> pos;
      for (size_t i = 0; i < border.size(); ++i) pos[border[i]] = static_cast<int>(i);
      bool parents_first = true;
      for (size_t i = 0; i < border.size(); ++i) {
        const int p = w.bone_parent[border[i]];
        if (p >= 0 && pos[w.bones[static_cast<size_t>(p)]] >= static_cast<int>(i)) parents_first = false;
      }
      if (!parents_first) border = w.bones;
    }
    std::map<const GNode*, int> bone_index;
    for (size_t i = 0; i < border.size(); ++i) bone_index[border[i]] = static_cast<int>(i);
    auto parent_index = [&](int tree_parent) {
      return tree_parent < 0 ? -1 : bone_index[w.bones[static_cast<size_t>(tree_parent)]];
    };
    for (const GNode* g : border) {
      BS_ASSIGN_OR_RETURN(SBBone b, Bone(*g));
      b.parent = parent_index(w.bone_parent[g]);
      b.shapes = bone_shapes_[g];
      m.bones.push_back(std::move(b));
    }
    for (const GNode* g : Order(muscles, w.muscles)) {
      BS_ASSIGN_OR_RETURN(SBMuscle mu, Muscle(*g));
      mu.parent_bone = parent_index(w.muscle_parent[g]);
      m.muscles.push_back(std::move(mu));
    }
    const std::vector<const GNode*> sorder = Order(segments, w.segments);
    std::map<const GNode*, int> seg_index;
    for (size_t i = 0; i < sorder.size(); ++i) seg_index[sorder[i]] = static_cast<int>(i);
    for (const GNode* g : sorder) {
      BS_ASSIGN_OR_RETURN(SBSegment s, Segment(*g));
      s.parent_bone = parent_index(w.segment_parent[g]);
      s.shapes = segment_shapes_[g];
      m.segments.push_back(std::move(s));
    }
    for (const GNode* g : Order(sites, w.sites)) {
      BS_ASSIGN_OR_RETURN(SBSite s, Site(*g));
      s.parent_bone = parent_index(w.site_parent[g]);
      const int tree_seg = w.site_segment[g];
      s.segment = tree_seg < 0 ? -1 : seg_index[w.segments[static_cast<size_t>(tree_seg)]];
      m.sites.push_back(std::move(s));
    }
    return m;
  }

 private:
  const std::string& name_;
  std::vector<std::string>* notes_;
  std::vector<SBOtherSkinShape>* other_skin_;
  std::map<const GNode*, std::vector<SBRigidShape>> bone_shapes_, segment_shapes_;
};

void FindNodes(const GNodePtr& n, const char* type, int depth, std::set<const GNode*>& seen, std::vector<const GNode*>& out) {
  if (!n || depth > 200 || !seen.insert(n.get()).second) return;
  if (n->type == type) out.push_back(n.get());
  for (const auto& f : n->fields) {
    for (const auto& c : f.value.nodes) FindNodes(c, type, depth + 1, seen, out);
  }
}

const GNode* FindModel(const GNodePtr& n, int depth, std::set<const GNode*>& seen) {
  if (!n || depth > 200 || !seen.insert(n.get()).second) return nullptr;
  if (n->type == "SBSkinnedModel") return n.get();
  for (const auto& f : n->fields) {
    for (const auto& c : f.value.nodes) {
      if (const GNode* m = FindModel(c, depth + 1, seen)) return m;
    }
  }
  return nullptr;
}

// ---------------------------------------------------------------------------------------
// Writer

std::string Num(double d) {
  if (d == 0.0) return "0";  // also -0
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, d);
  return std::string(buf, r.ptr);
}

bool ValidId(const std::string& s) {
  if (s.empty() || !IsIdentStart(s[0])) return false;
  for (char c : s) {
    if (!IsIdentChar(c) || c == '.') return false;
  }
  static const std::set<std::string> kReserved = {"DEF", "USE", "TRUE", "FALSE", "NULL", "ROUTE", "TO", "PROTO",
                                                  "EXTERNPROTO", "IS", "AT", "RAP"};
  return !kReserved.count(s);
}

std::string Quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out.push_back('\\');
    out.push_back(c);
  }
  return out + "\"";
}

class Writer {
 public:
  Writer(const SBSkinnedModel& m, const SBTextOptions& o, std::vector<std::string>* warnings, const SBScene* scene = nullptr)
      : m_(m), o_(o), warnings_(warnings), scene_(scene) {}

  std::string Run() {
    if (o_.vrml_header) out_ += "#VRML V2.0 utf8\n";
    out_ += "# Skin&Bones model written by bonestream\n";
    // DEF names for bones and muscles first (their names), then their names made identifiers
    // (SceneIdentifier), then generated ones. Valid names are reserved before any other, so
    // that a name never loses to a made or generated "bone<ID>" of an earlier node.
    bone_def_.resize(m_.bones.size());
    muscle_def_.resize(m_.muscles.size());
    for (size_t i = 0; i < m_.bones.size(); ++i) {
      if (ValidId(m_.bones[i].name) && used_.insert(m_.bones[i].name).second) bone_def_[i] = m_.bones[i].name;
    }
    for (size_t i = 0; i < m_.bones.size(); ++i) {  // then names made identifiers ("Bone.001" -> "Bone_001")
      const std::string id = SceneIdentifier(m_.bones[i].name);
      if (bone_def_[i].empty() && !id.empty() && used_.insert(id).second) bone_def_[i] = id;
    }
    for (size_t i = 0; i < m_.muscles.size(); ++i) {
      if (ValidId(m_.muscles[i].name) && used_.insert(m_.muscles[i].name).second) muscle_def_[i] = m_.muscles[i].name;
    }
    for (size_t i = 0; i < m_.muscles.size(); ++i) {  // then names made identifiers ("Bone.001" -> "Bone_001")
      const std::string id = SceneIdentifier(m_.muscles[i].name);
      if (muscle_def_[i].empty() && !id.empty() && used_.insert(id).second) muscle_def_[i] = id;
    }
    for (size_t i = 0; i < m_.bones.size(); ++i) {
      if (bone_def_[i].empty()) bone_def_[i] = Unique("", "bone" + std::to_string(m_.bones[i].bone_id));
    }
    for (size_t i = 0; i < m_.muscles.size(); ++i) {
      if (muscle_def_[i].empty()) muscle_def_[i] = Unique("", "muscle" + std::to_string(m_.muscles[i].muscle_id));
    }
    for (size_t i = 0; i < m_.segments.size(); ++i) segment_def_.push_back(Unique("", "segment" + std::to_string(i)));
    for (size_t i = 0; i < m_.sites.size(); ++i) site_def_.push_back(Unique("", "site" + std::to_string(i)));
    const std::string coord_def = Unique("", "skinCoord"), normal_def = Unique("", "skinNormal"),
                      tex_def = Unique("", "skinTexCoord");

    // A BT scene's top node must be a grouping node (MP4Box refuses a bare SBSkinnedModel).
    Open("Group {");
    Open("children [");
    const bool animated = scene_ && !scene_->animations.empty();
    const std::string model_def = animated ? Unique(m_.name, "model") : std::string();
    Open((animated ? "DEF " + model_def + " " : std::string()) + "SBSkinnedModel {");
    if (!m_.name.empty()) Line("name " + Quote(m_.name));
    TransformLines(m_.center, m_.rotation, m_.translation, m_.scale, m_.scale_orientation, false);
    if (!m_.skin_coord.empty()) {
      Open("skinCoord DEF " + coord_def + " Coordinate {");
      Vec3List("point", m_.skin_coord);
      Close("}");
    }
    if (!m_.skin_normal.empty()) {
      Open("skinNormal DEF " + normal_def + " Normal {");
      Vec3List("vector", m_.skin_normal);
      Close("}");
    }
    if (!m_.skin.empty() || (scene_ && !scene_->other_skin.empty())) {
      Open("skin [");
      bool tex_written = false;
      for (const SBSkinShape& s : m_.skin) {
        ShapeOpen(s.name, s.material);
        Open("geometry IndexedFaceSet {");
        if (!m_.skin_coord.empty()) Line("coord USE " + coord_def);
        if (!m_.skin_normal.empty()) Line("normal USE " + normal_def);
        if (!m_.skin_texcoord.empty()) {
          if (!tex_written) {
            Open("texCoord DEF " + tex_def + " TextureCoordinate {");
            Vec2List("point", m_.skin_texcoord);
            Close("}");
            tex_written = true;
          } else {
            Line("texCoord USE " + tex_def);
          }
        }
        FaceIndex(s.indices);
        Close("}");
        Close("}");
      }
      if (scene_) {
        for (const SBOtherSkinShape& s : scene_->other_skin) {
          ShapeOpen(s.name, s.material);
          Open("geometry " + s.geometry + " {");
          if (!m_.skin_coord.empty()) Line("coord USE " + coord_def);
          IntList("coordIndex", s.coord_index);
          Close("}");
          Close("}");
        }
      }
      Close("]");
    }
    // skeleton: root bones, with their subtrees
    std::vector<size_t> roots;
    for (size_t i = 0; i < m_.bones.size(); ++i) {
      if (m_.bones[i].parent < 0 || m_.bones[i].parent >= static_cast<int>(i)) roots.push_back(i);
    }
    if (!roots.empty()) {
      Open("skeleton [");
      for (size_t r : roots) BoneNode(r);
      Close("]");
    }
    if (!m_.bones.empty()) {
      Open("bones [");
      UseList(bone_def_);
      Close("]");
    }
    if (!m_.muscles.empty()) {
      Open("muscles [");
      for (size_t i = 0; i < m_.muscles.size(); ++i) {
        if (m_.muscles[i].parent_bone < 0) {
          MuscleNode(i);
        } else {
          Line("USE " + muscle_def_[i]);
        }
      }
      Close("]");
    }
    if (!m_.segments.empty()) {
      Open("segments [");
      for (size_t i = 0; i < m_.segments.size(); ++i) {
        if (m_.segments[i].parent_bone < 0) {
          SegmentNode(i);
        } else {
          Line("USE " + segment_def_[i]);
        }
      }
      Close("]");
    }
    if (!m_.sites.empty()) {
      Open("sites [");
      for (size_t i = 0; i < m_.sites.size(); ++i) {
        if (m_.sites[i].parent_bone < 0 && m_.sites[i].segment < 0) {
          SiteNode(i);
        } else {
          Line("USE " + site_def_[i]);
        }
      }
      Close("]");
    }
    if (!m_.weighs_computation_skin_coord.empty()) {
      if (o_.mpeg4_strict) {
        if (warnings_) {
          warnings_->push_back(
              "weighsComputationSkinCoord left out (--mpeg4-strict): GPAC's node table types it SF3DNode and MP4Box "
              "rejects the Coordinate the paper means; readers compute plane-based weights on skinCoord instead");
        }
      } else {
        Open("weighsComputationSkinCoord Coordinate {");
        Vec3List("point", m_.weighs_computation_skin_coord);
        Close("}");
      }
    }
    Close("}");
    if (animated) {
      for (const SBVCAnimation& a : scene_->animations) {
        Open("SBVCAnimation {");
        std::string urls;
        for (const std::string& u : a.url) urls += " " + Quote(u);
        Line("url [" + urls + " ]");
        Line(std::string("virtualCharacters [") + (a.animates_model ? " USE " + model_def : std::string()) + " ]");
        Close("}");
        if (a.other_characters > 0 && warnings_) {
          warnings_->push_back("SBVCAnimation: " + std::to_string(a.other_characters) +
                               " virtual character(s) other than the model are not kept");
        }
      }
    }
    Close("]");
    Close("}");
    return out_;
  }

 private:
  std::string Unique(const std::string& wanted, const std::string& fallback) {
    std::string base = ValidId(wanted) ? wanted : fallback;
    std::string s = base;
    for (int k = 2; used_.count(s); ++k) s = base + "_" + std::to_string(k);
    used_.insert(s);
    return s;
  }

  void Line(const std::string& s) {
    out_.append(static_cast<size_t>(2 * indent_), ' ');
    out_ += s;
    out_ += '\n';
  }
  void Open(const std::string& s) {
    Line(s);
    ++indent_;
  }
  void Close(const std::string& s) {
    --indent_;
    Line(s);
  }

  static std::string V3(const glm::dvec3& v) { return Num(v.x) + " " + Num(v.y) + " " + Num(v.z); }
  static std::string V4(const glm::dvec4& v) { return Num(v.x) + " " + Num(v.y) + " " + Num(v.z) + " " + Num(v.w); }

  void TransformLines(const glm::dvec3& center, const glm::dvec4& rotation, const glm::dvec3& translation,
                      const glm::dvec3& scale, const glm::dvec4& so, bool always_scale) {
    if (center != glm::dvec3(0.0)) Line("center " + V3(center));
    if (rotation != kIdentityRotation) Line("rotation " + V4(rotation));
    if (translation != glm::dvec3(0.0)) Line("translation " + V3(translation));
    if (always_scale || scale != glm::dvec3(1.0)) Line("scale " + V3(scale));
    if (so != kIdentityRotation) Line("scaleOrientation " + V4(so));
  }

  template <typename T, typename F>
  void List(const std::string& field, const std::vector<T>& v, F fmt, size_t per_line) {
    if (v.size() <= per_line) {
      std::string s = field + " [";
      for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : " ") + fmt(v[i]);
      Line(s + " ]");
      return;
    }
    Open(field + " [");
    std::string s;
    for (size_t i = 0; i < v.size(); ++i) {
      s += (s.empty() ? "" : ", ") + fmt(v[i]);
      if ((i + 1) % per_line == 0 || i + 1 == v.size()) {
        Line(s + (i + 1 == v.size() ? "" : ","));
        s.clear();
      }
    }
    Close("]");
  }
  void Vec3List(const std::string& f, const std::vector<glm::dvec3>& v) { List(f, v, V3, 4); }
  void Vec2List(const std::string& f, const std::vector<glm::dvec2>& v) {
    List(f, v, [](const glm::dvec2& p) { return Num(p.x) + " " + Num(p.y); }, 6);
  }
  void Vec4List(const std::string& f, const std::vector<glm::dvec4>& v) { List(f, v, V4, 3); }
  void FloatList(const std::string& f, const std::vector<double>& v) {
    if (!v.empty()) List(f, v, Num, 10);
  }
  void IntList(const std::string& f, const std::vector<int32_t>& v) {
    if (!v.empty()) List(f, v, [](int32_t i) { return std::to_string(i); }, 16);
  }
  void FaceIndex(const std::vector<int32_t>& idx) {
    if (idx.empty()) return;
    Open("coordIndex [");
    std::string s;
    for (size_t t = 0; t + 2 < idx.size(); t += 3) {
      s += std::to_string(idx[t]) + " " + std::to_string(idx[t + 1]) + " " + std::to_string(idx[t + 2]) + " -1";
      if ((t / 3 + 1) % 6 == 0 || t + 3 >= idx.size()) {
        Line(s);
        s.clear();
      } else {
        s += ", ";
      }
    }
    Close("]");
  }
  void UseList(const std::vector<std::string>& defs) {
    std::string s;
    for (size_t i = 0; i < defs.size(); ++i) {
      s += (s.empty() ? "" : " ") + ("USE " + defs[i]);
      if ((i + 1) % 6 == 0 || i + 1 == defs.size()) {
        Line(s);
        s.clear();
      }
    }
  }

  // A DEF name for a node named `name` in the model: "" when the name is no valid
  // identifier, else the name, made unique with a "_2", "_3" ... suffix.
  std::string DefName(const std::string& name) { return ValidId(name) ? Unique(name, name) : std::string(); }

  void ShapeOpen(const std::string& name, const SBMaterial& mat) {
    const std::string shape_def = DefName(name);
    Open((shape_def.empty() ? std::string() : "DEF " + shape_def + " ") + "Shape {");
    Open("appearance Appearance {");
    const SBMaterial def;
    // A material that was written before under the same name (same values) is USE'd; another
    // one with that name gets its own unique DEF name.
    if (ValidId(mat.name)) {
      for (const auto& [written, def_name] : materials_) {
        if (written == mat) {
          Line("material USE " + def_name);
          if (!mat.texture_url.empty()) Line("texture ImageTexture { url " + Quote(mat.texture_url) + " }");
          Close("}");
          return;
        }
      }
    }
    const std::string mat_def = DefName(mat.name);
    if (!mat_def.empty()) materials_.push_back({mat, mat_def});
    Open("material " + (mat_def.empty() ? std::string() : "DEF " + mat_def + " ") + "Material {");
    if (mat.diffuse_color != def.diffuse_color) Line("diffuseColor " + V3(mat.diffuse_color));
    if (mat.specular_color != def.specular_color) Line("specularColor " + V3(mat.specular_color));
    if (mat.emissive_color != def.emissive_color) Line("emissiveColor " + V3(mat.emissive_color));
    if (mat.ambient_intensity != def.ambient_intensity) Line("ambientIntensity " + Num(mat.ambient_intensity));
    if (mat.shininess != def.shininess) Line("shininess " + Num(mat.shininess));
    if (mat.transparency != def.transparency) Line("transparency " + Num(mat.transparency));
    Close("}");
    if (!mat.texture_url.empty()) Line("texture ImageTexture { url " + Quote(mat.texture_url) + " }");
    Close("}");
  }

  void RigidShapeNode(const SBRigidShape& s) {
    ShapeOpen(s.name, s.material);
    Open("geometry IndexedFaceSet {");
    Open("coord Coordinate {");
    Vec3List("point", s.coord);
    Close("}");
    if (!s.normal.empty()) {
      Open("normal Normal {");
      Vec3List("vector", s.normal);
      Close("}");
    }
    if (!s.texcoord.empty()) {
      Open("texCoord TextureCoordinate {");
      Vec2List("point", s.texcoord);
      Close("}");
    }
    FaceIndex(s.indices);
    Close("}");
    Close("}");
  }

  void BoneNode(size_t i) {
    const SBBone& b = m_.bones[i];
    const SBBone def;
    Open("DEF " + bone_def_[i] + " SBBone {");
    Line("boneID " + std::to_string(b.bone_id));
    TransformLines(b.center, b.rotation, b.translation, b.scale, b.scale_orientation, true);
    if (b.rotation_order != def.rotation_order) Line("rotationOrder " + std::to_string(b.rotation_order));
    if (b.endpoint != def.endpoint) Line("endpoint " + V3(b.endpoint));
    if (b.falloff != def.falloff) Line("falloff " + std::to_string(b.falloff));
    FloatList("sectionPosition", b.section_position);
    FloatList("sectionInner", b.section_inner);
    FloatList("sectionOuter", b.section_outer);
    IntList("skinCoordIndex", b.skin_coord_index);
    FloatList("skinCoordWeight", b.skin_coord_weight);
    if (b.ik_chain_position != def.ik_chain_position) Line("ikChainPosition " + std::to_string(b.ik_chain_position));
    FloatList("ikYawLimit", b.ik_yaw_limit);
    FloatList("ikPitchLimit", b.ik_pitch_limit);
    FloatList("ikRollLimit", b.ik_roll_limit);
    FloatList("ikTxLimit", b.ik_tx_limit);
    FloatList("ikTyLimit", b.ik_ty_limit);
    FloatList("ikTzLimit", b.ik_tz_limit);
    // children: bones, muscles, segments, sites, shapes of this bone
    std::vector<size_t> kids, muscles, segments, sites;
    for (size_t k = 0; k < m_.bones.size(); ++k) {
      if (m_.bones[k].parent == static_cast<int>(i) && k > i) kids.push_back(k);
    }
    for (size_t k = 0; k < m_.muscles.size(); ++k) {
      if (m_.muscles[k].parent_bone == static_cast<int>(i)) muscles.push_back(k);
    }
    for (size_t k = 0; k < m_.segments.size(); ++k) {
      if (m_.segments[k].parent_bone == static_cast<int>(i)) segments.push_back(k);
    }
    for (size_t k = 0; k < m_.sites.size(); ++k) {
      if (m_.sites[k].parent_bone == static_cast<int>(i) && m_.sites[k].segment < 0) sites.push_back(k);
    }
    if (!kids.empty() || !muscles.empty() || !segments.empty() || !sites.empty() || !b.shapes.empty()) {
      Open("children [");
      for (size_t k : kids) BoneNode(k);
      for (size_t k : muscles) MuscleNode(k);
      for (size_t k : segments) SegmentNode(k);
      for (size_t k : sites) SiteNode(k);
      for (const auto& s : b.shapes) RigidShapeNode(s);
      Close("]");
    }
    Close("}");
  }

  void MuscleNode(size_t i) {
    const SBMuscle& mu = m_.muscles[i];
    const SBMuscle def;
    Open("DEF " + muscle_def_[i] + " SBMuscle {");
    Line("muscleID " + std::to_string(mu.muscle_id));
    IntList("skinCoordIndex", mu.skin_coord_index);
    FloatList("skinCoordWeight", mu.skin_coord_weight);
    if (mu.radius != def.radius) Line("radius " + std::to_string(mu.radius));
    if (mu.falloff != def.falloff) Line("falloff " + std::to_string(mu.falloff));
    if (mu.muscle_curve) {
      const NurbsCurve& c = *mu.muscle_curve;
      Open("muscleCurve NurbsCurve {");
      if (c.order != 4) Line("order " + std::to_string(c.order));
      FloatList("knot", c.knot);
      if (!c.control_point.empty()) Vec4List("controlPoint", c.control_point);
      if (c.tessellation != 0) Line("tessellation " + std::to_string(c.tessellation));
      Close("}");
    }
    Close("}");
  }

  void SegmentNode(size_t i) {
    const SBSegment& s = m_.segments[i];
    const SBSegment def;
    Open("DEF " + segment_def_[i] + " SBSegment {");
    if (!s.name.empty()) Line("name " + Quote(s.name));
    if (s.mass != def.mass) Line("mass " + Num(s.mass));
    if (s.center_of_mass != def.center_of_mass) Line("centerOfMass " + V3(s.center_of_mass));
    if (s.moments_of_inertia != def.moments_of_inertia) Vec3List("momentsOfInertia", s.moments_of_inertia);
    std::vector<size_t> sites;
    for (size_t k = 0; k < m_.sites.size(); ++k) {
      if (m_.sites[k].segment == static_cast<int>(i)) sites.push_back(k);
    }
    if (!s.shapes.empty() || !sites.empty()) {
      Open("children [");
      for (const auto& sh : s.shapes) RigidShapeNode(sh);
      for (size_t k : sites) SiteNode(k);
      Close("]");
    }
    Close("}");
  }

  void SiteNode(size_t i) {
    const SBSite& s = m_.sites[i];
    Open("DEF " + site_def_[i] + " SBSite {");
    if (!s.name.empty()) Line("name " + Quote(s.name));
    TransformLines(s.center, s.rotation, s.translation, s.scale, s.scale_orientation, false);
    Close("}");
  }

  const SBSkinnedModel& m_;
  const SBTextOptions& o_;
  std::vector<std::string>* warnings_;
  const SBScene* scene_;
  std::string out_;
  int indent_ = 0;
  std::set<std::string> used_;
  std::vector<std::pair<SBMaterial, std::string>> materials_;  // written with DEF, and its name
  std::vector<std::string> bone_def_, muscle_def_, segment_def_, site_def_;
};

}  // namespace

std::string SceneIdentifier(const std::string& name) {
  if (name.empty() || ValidId(name)) return name;
  std::string s;
  for (char c : name) s.push_back(IsIdentChar(c) && c != '.' ? c : '_');
  if (!IsIdentStart(s[0])) s.insert(s.begin(), '_');
  if (!ValidId(s)) s += '_';  // a reserved word
  return s;
}

namespace text_tree {
namespace {

NodePtr ToTree(const GNodePtr& g, std::map<const GNode*, NodePtr>& done) {
  if (auto it = done.find(g.get()); it != done.end()) return it->second;
  auto n = std::make_shared<Node>();
  n->type = g->type;
  n->def = g->def;
  for (const GField& f : g->fields) {
    Field out;
    out.name = f.name;
    out.bracketed = f.value.bracketed;
    out.null = f.value.null;
    for (const Token& t : f.value.atoms) {
      out.atoms.push_back({t.kind == Tok::kNumber ? Atom::kNumber : t.kind == Tok::kString ? Atom::kString : Atom::kBool, t.text});
    }
    for (const GNodePtr& c : f.value.nodes) out.nodes.push_back(ToTree(c, done));
    n->fields.push_back(std::move(out));
  }
  done[g.get()] = n;
  return n;
}

}  // namespace

std::string Quote(const std::string& s) { return scene::Quote(s); }

Result<std::vector<NodePtr>> ParseTree(std::string_view text, const std::string& name) {
  Parser p(text, name);
  BS_RETURN_IF_ERROR(p.Init());
  BS_ASSIGN_OR_RETURN(std::vector<GNodePtr> roots, p.ParseFile());
  std::map<const GNode*, NodePtr> done;
  std::vector<NodePtr> out;
  for (const auto& r : roots) out.push_back(ToTree(r, done));
  return out;
}

}  // namespace text_tree

Result<SBScene> ParseSBScene(std::string_view text, const std::string& name) {
  Parser p(text, name);
  BS_RETURN_IF_ERROR(p.Init());
  BS_ASSIGN_OR_RETURN(std::vector<GNodePtr> roots, p.ParseFile());
  const GNode* model = nullptr;
  std::set<const GNode*> seen;
  for (const auto& r : roots) {
    if ((model = FindModel(r, 0, seen))) break;
  }
  if (!model) return MakeError(ErrorCode::kParse, name + ": no SBSkinnedModel node in the file");
  SBScene scene;
  Converter c(name, &scene.notes, &scene.other_skin);
  BS_ASSIGN_OR_RETURN(scene.model, c.Model(*model));
  // Descriptors: the top-level (I)OD blocks, then the OD commands.
  for (const auto& r : roots) {
    if (r->type == "InitialObjectDescriptor" || r->type == "ObjectDescriptor") {
      BS_RETURN_IF_ERROR(c.Descriptor(*r, 0, r->type == "InitialObjectDescriptor", scene.streams));
    }
  }
  for (const auto& [od_id, d] : p.od_updates()) BS_RETURN_IF_ERROR(c.Descriptor(*d, od_id, false, scene.streams));
  for (const auto& n : p.notes()) scene.notes.push_back(n);
  // SBVCAnimation nodes anywhere in the file.
  std::vector<const GNode*> vc;
  std::set<const GNode*> seen_vc;
  for (const auto& r : roots) FindNodes(r, "SBVCAnimation", 0, seen_vc, vc);
  for (const GNode* a : vc) {
    BS_ASSIGN_OR_RETURN(SBVCAnimation anim, c.VCAnimation(*a, model));
    scene.animations.push_back(std::move(anim));
  }
  return scene;
}

Result<SBScene> ReadSBScene(const std::string& path) {
  BS_ASSIGN_OR_RETURN(std::string text, ReadFileText(path));
  return ParseSBScene(text, path);
}

Result<SBSkinnedModel> ParseSBText(std::string_view text, const std::string& name) {
  BS_ASSIGN_OR_RETURN(SBScene s, ParseSBScene(text, name));
  return std::move(s.model);
}

Result<SBSkinnedModel> ReadSBText(const std::string& path) {
  BS_ASSIGN_OR_RETURN(std::string text, ReadFileText(path));
  return ParseSBText(text, path);
}

std::string FormatSBText(const SBSkinnedModel& model, const SBTextOptions& options, std::vector<std::string>* warnings) {
  SBScene scene;
  scene.model = model;
  return FormatSBScene(scene, options, warnings);
}

std::string FormatSBScene(const SBScene& scene, const SBTextOptions& options, std::vector<std::string>* warnings) {
  // The registration travels in the SB rest fields (MPEG-4 has no other place for it).
  BindPoseResult bind = BindPoseModel(scene.model);
  if (warnings) {
    warnings->insert(warnings->end(), bind.warnings.begin(), bind.warnings.end());
    if (bind.rest_to_bind > 1e-5) {
      char by[32];
      std::snprintf(by, sizeof by, "%.3g", bind.rest_to_bind);
      warnings->push_back(std::to_string(bind.rewritten_bones) +
                          " bone(s) written with their bind pose as rest fields; the model's rest pose differs from it "
                          "(by up to " + std::string(by) +
                          "): it is the initial state of a stream made from the model (sb_pose rebases such streams)");
    }
  }
  Writer w(bind.model, options, warnings, &scene);
  return w.Run();
}

Status WriteSBText(const std::string& path, const SBSkinnedModel& model, const SBTextOptions& options,
                   std::vector<std::string>* warnings) {
  SBTextOptions o = options;
  if (path.size() >= 4 && path.compare(path.size() - 4, 4, ".wrl") == 0) o.vrml_header = true;
  return WriteFileAtomic(path, FormatSBText(model, o, warnings));
}

}  // namespace bonestream::scene
