#include "bonestream/scene/body_def_table.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <set>
#include <sstream>

#include "bonestream/codec/file_io.hpp"

namespace bonestream::scene {
namespace {

// The sorted key values of BAP slot `i` and the grid strides (combination index of a
// grid point = sum of key index * stride, in the file's order via `index_of`).
struct Grid {
  std::vector<std::vector<int>> keys;    // per BAP, sorted unique
  std::map<std::vector<int>, size_t> index_of;  // key indices -> combination number
};

Grid MakeGrid(const BodyDefTable& t) {
  Grid g;
  const size_t k = t.bap_ids.size();
  const size_t m = k ? t.bap_combinations.size() / k : 0;
  g.keys.resize(k);
  for (size_t i = 0; i < k; ++i) {
    std::set<int> s;
    for (size_t c = 0; c < m; ++c) s.insert(t.bap_combinations[c * k + i]);
    g.keys[i].assign(s.begin(), s.end());
  }
  for (size_t c = 0; c < m; ++c) {
    std::vector<int> idx(k);
    for (size_t i = 0; i < k; ++i) {
      const auto& keys = g.keys[i];
      idx[i] = static_cast<int>(std::lower_bound(keys.begin(), keys.end(), t.bap_combinations[c * k + i]) - keys.begin());
    }
    g.index_of.emplace(idx, c);
  }
  return g;
}

}  // namespace

Status BodyDefTable::Validate(const std::string& where) const {
  const std::string w = where + (where.empty() ? "" : ": ") + "BodyDefTable \"" + body_scene_graph_node_name + "\": ";
  const size_t k = bap_ids.size(), n = vertex_ids.size();
  if (k == 0) return MakeError(ErrorCode::kInvalidArgument, w + "bapIDs is empty");
  if (k > 8) return MakeError(ErrorCode::kLimit, w + "more than 8 bapIDs (" + std::to_string(k) + ")");
  std::set<int> seen;
  for (int b : bap_ids) {
    if (b < 1 || b > codec::kNumBaps) return MakeError(ErrorCode::kOutOfRange, w + "BAP " + std::to_string(b) + " outside 1..296");
    if (!seen.insert(b).second) return MakeError(ErrorCode::kInvalidArgument, w + "BAP " + std::to_string(b) + " listed twice");
  }
  for (int v : vertex_ids) {
    if (v < 0) return MakeError(ErrorCode::kOutOfRange, w + "negative vertex ID " + std::to_string(v));
  }
  if (bap_combinations.empty() || bap_combinations.size() % k != 0) {
    return MakeError(ErrorCode::kInvalidArgument, w + "bapCombinations has " + std::to_string(bap_combinations.size()) +
                                                      " values, expected a non-zero multiple of " + std::to_string(k));
  }
  const size_t m = bap_combinations.size() / k;
  if (displacements.size() != m * n) {
    return MakeError(ErrorCode::kInvalidArgument, w + "displacements has " + std::to_string(displacements.size()) +
                                                      " vectors, expected " + std::to_string(m) + " combinations x " +
                                                      std::to_string(n) + " vertices = " + std::to_string(m * n));
  }
  const Grid g = MakeGrid(*this);
  size_t cells = 1;
  for (const auto& keys : g.keys) cells *= keys.size();
  if (g.index_of.size() != m) return MakeError(ErrorCode::kInvalidArgument, w + "a BAP combination is listed twice");
  if (cells != m) {
    return MakeError(ErrorCode::kInvalidArgument, w + "the " + std::to_string(m) + " combinations do not form a full grid of the BAPs' key values (" +
                                                      std::to_string(cells) + " grid points)");
  }
  return Status::Ok();
}

std::vector<glm::dvec3> BodyDefTable::Evaluate(const std::array<int32_t, codec::kNumBaps>& baps) const {
  const size_t k = bap_ids.size(), n = vertex_ids.size();
  const Grid g = MakeGrid(*this);
  // per BAP: the lower key index and the fraction toward the next key
  std::vector<int> lo(k);
  std::vector<double> frac(k);
  for (size_t i = 0; i < k; ++i) {
    const auto& keys = g.keys[i];
    const double v = baps[static_cast<size_t>(bap_ids[i] - 1)];
    if (keys.size() == 1 || v <= keys.front()) {
      lo[i] = 0;
      frac[i] = 0;
    } else if (v >= keys.back()) {
      lo[i] = static_cast<int>(keys.size()) - 2;
      frac[i] = 1;
    } else {
      const size_t hi = static_cast<size_t>(std::upper_bound(keys.begin(), keys.end(), v) - keys.begin());
      lo[i] = static_cast<int>(hi) - 1;
      frac[i] = (v - keys[hi - 1]) / (keys[hi] - keys[hi - 1]);
    }
  }
  std::vector<glm::dvec3> out(n, glm::dvec3(0.0));
  for (size_t corner = 0; corner < (size_t{1} << k); ++corner) {
    double w = 1;
    std::vector<int> idx(k);
    for (size_t i = 0; i < k; ++i) {
      const bool up = (corner >> i) & 1u;
      if (g.keys[i].size() == 1 && up) { w = 0; break; }
      idx[i] = lo[i] + (up ? 1 : 0);
      w *= up ? frac[i] : 1 - frac[i];
    }
    if (w == 0) continue;
    const size_t c = g.index_of.at(idx);
    for (size_t v = 0; v < n; ++v) out[v] += w * displacements[c * n + v];
  }
  return out;
}

Status BodyDefTable::Apply(const std::array<int32_t, codec::kNumBaps>& baps, std::vector<glm::dvec3>* vertices) const {
  for (int v : vertex_ids) {
    if (static_cast<size_t>(v) >= vertices->size()) {
      return MakeError(ErrorCode::kOutOfRange, "BodyDefTable \"" + body_scene_graph_node_name + "\": vertex " + std::to_string(v) +
                                                   " outside the mesh of " + std::to_string(vertices->size()) + " vertices");
    }
  }
  const auto d = Evaluate(baps);
  for (size_t i = 0; i < vertex_ids.size(); ++i) (*vertices)[static_cast<size_t>(vertex_ids[i])] += d[i];
  return Status::Ok();
}

std::array<int32_t, codec::kNumBaps> BapValues(const codec::BapFrame& frame) {
  std::array<int32_t, codec::kNumBaps> v{};
  for (size_t i = 0; i < v.size(); ++i) v[i] = frame.mask[i] ? frame.value[i] : 0;
  return v;
}

void HoldBapValues(const codec::BapFrame& frame, std::array<int32_t, codec::kNumBaps>* values) {
  for (size_t i = 0; i < values->size(); ++i)
    if (frame.mask[i]) (*values)[i] = frame.value[i];
}

// ---- text ------------------------------------------------------------------------------

namespace {

struct Token {
  std::string text;
  int line = 0, col = 0;
  bool is_string = false;
};

Result<std::vector<Token>> Lex(std::string_view s, const std::string& name) {
  std::vector<Token> out;
  int line = 1, col = 1;
  size_t i = 0;
  auto adv = [&](size_t n) {
    for (size_t j = 0; j < n; ++j, ++i) {
      if (s[i] == '\n') { ++line; col = 1; } else { ++col; }
    }
  };
  while (i < s.size()) {
    const char c = s[i];
    if (c == '#') {
      while (i < s.size() && s[i] != '\n') adv(1);
    } else if (c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == ',') {
      adv(1);
    } else if (c == '"') {
      Token t{"", line, col, true};
      adv(1);
      while (i < s.size() && s[i] != '"') {
        if (s[i] == '\\' && i + 1 < s.size()) adv(1);
        t.text.push_back(s[i]);
        adv(1);
      }
      if (i >= s.size()) return MakeError(ErrorCode::kParse, name + ":" + std::to_string(t.line) + ":" + std::to_string(t.col) + ": unterminated string");
      adv(1);
      out.push_back(t);
    } else if (c == '{' || c == '}' || c == '[' || c == ']') {
      out.push_back({std::string(1, c), line, col, false});
      adv(1);
    } else {
      Token t{"", line, col, false};
      while (i < s.size() && !std::strchr(" \t\r\n,{}[]\"#", s[i])) {
        t.text.push_back(s[i]);
        adv(1);
      }
      out.push_back(t);
    }
  }
  return out;
}

std::string At(const std::string& name, const Token& t) {
  return name + ":" + std::to_string(t.line) + ":" + std::to_string(t.col) + ": ";
}

class Parser {
 public:
  Parser(std::vector<Token> t, std::string name) : t_(std::move(t)), name_(std::move(name)) {}

  Result<std::vector<BodyDefTable>> All() {
    std::vector<BodyDefTable> out;
    for (p_ = 0; p_ < t_.size(); ++p_) {
      if (t_[p_].is_string || t_[p_].text != "BodyDefTable") continue;
      if (p_ + 1 >= t_.size() || t_[p_ + 1].text != "{") continue;  // e.g. a field named so
      const Token start = t_[p_];
      p_ += 2;
      BodyDefTable b;
      BS_RETURN_IF_ERROR(Fields(&b));
      BS_RETURN_IF_ERROR(b.Validate(At(name_, start).substr(0, At(name_, start).size() - 2)));
      out.push_back(std::move(b));
    }
    return out;
  }

 private:
  Status Fields(BodyDefTable* b) {
    for (;;) {
      if (p_ >= t_.size()) return MakeError(ErrorCode::kParse, name_ + ": BodyDefTable: expected '}', the file ends");
      const Token& f = t_[p_++];
      if (f.text == "}" && !f.is_string) return Status::Ok();
      if (f.text == "bodySceneGraphNodeName") {
        if (p_ >= t_.size() || !t_[p_].is_string) return MakeError(ErrorCode::kParse, At(name_, f) + "bodySceneGraphNodeName: expected a \"string\"");
        b->body_scene_graph_node_name = t_[p_++].text;
      } else if (f.text == "bapIDs" || f.text == "vertexIds" || f.text == "bapCombinations") {
        std::vector<double> v;
        BS_RETURN_IF_ERROR(Numbers(f, &v));
        std::vector<int>* dst = f.text == "bapIDs" ? &b->bap_ids : f.text == "vertexIds" ? &b->vertex_ids : &b->bap_combinations;
        for (double x : v) {
          if (x != std::floor(x) || std::fabs(x) > 2147483647.0) return MakeError(ErrorCode::kParse, At(name_, f) + f.text + ": expected integers");
          dst->push_back(static_cast<int>(x));
        }
      } else if (f.text == "displacements") {
        std::vector<double> v;
        BS_RETURN_IF_ERROR(Numbers(f, &v));
        if (v.size() % 3) return MakeError(ErrorCode::kParse, At(name_, f) + "displacements: expected x y z triples, found " + std::to_string(v.size()) + " numbers");
        for (size_t i = 0; i < v.size(); i += 3) b->displacements.emplace_back(v[i], v[i + 1], v[i + 2]);
      } else {
        return MakeError(ErrorCode::kParse, At(name_, f) + "BodyDefTable: unknown field '" + f.text + "'");
      }
    }
  }

  // An MF field: "[ a b c ]" or a single value.
  Status Numbers(const Token& field, std::vector<double>* out) {
    if (p_ >= t_.size()) return MakeError(ErrorCode::kParse, At(name_, field) + field.text + ": expected a value");
    auto one = [&](const Token& t) -> Status {
      double x = 0;
      const char* b = t.text.data();
      auto [ptr, ec] = std::from_chars(b, b + t.text.size(), x);
      if (t.is_string || ec != std::errc() || ptr != b + t.text.size() || !std::isfinite(x)) {
        return MakeError(ErrorCode::kParse, At(name_, t) + field.text + ": expected a number, found '" + t.text + "'");
      }
      out->push_back(x);
      return Status::Ok();
    };
    if (t_[p_].text != "[" || t_[p_].is_string) return one(t_[p_++]);
    ++p_;
    while (p_ < t_.size() && !(t_[p_].text == "]" && !t_[p_].is_string)) BS_RETURN_IF_ERROR(one(t_[p_++]));
    if (p_ >= t_.size()) return MakeError(ErrorCode::kParse, At(name_, field) + field.text + ": expected ']'");
    ++p_;
    return Status::Ok();
  }

  std::vector<Token> t_;
  std::string name_;
  size_t p_ = 0;
};

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  // shortest text that reads back: try fewer digits first
  for (int prec = 1; prec <= 17; ++prec) {
    char b2[32];
    std::snprintf(b2, sizeof b2, "%.*g", prec, v);
    if (std::strtod(b2, nullptr) == v) return b2;
  }
  return buf;
}

}  // namespace

Result<std::vector<BodyDefTable>> ParseBodyDefTables(std::string_view text, const std::string& name) {
  BS_ASSIGN_OR_RETURN(std::vector<Token> tokens, Lex(text, name));
  Parser p(std::move(tokens), name);
  return p.All();
}

Result<std::vector<BodyDefTable>> ReadBodyDefTables(const std::string& path) {
  BS_ASSIGN_OR_RETURN(std::string text, ReadFileText(path));
  return ParseBodyDefTables(text, path);
}

std::string FormatBodyDefTable(const BodyDefTable& t) {
  std::ostringstream os;
  os << "BodyDefTable {\n  bodySceneGraphNodeName \"" << t.body_scene_graph_node_name << "\"\n  bapIDs [";
  for (int b : t.bap_ids) os << ' ' << b;
  os << " ]\n  vertexIds [";
  for (int v : t.vertex_ids) os << ' ' << v;
  os << " ]\n  bapCombinations [";
  const size_t k = std::max<size_t>(1, t.bap_ids.size());
  for (size_t i = 0; i < t.bap_combinations.size(); ++i) os << (i % k == 0 && i ? ", " : " ") << t.bap_combinations[i];
  os << " ]\n  displacements [";
  for (size_t i = 0; i < t.displacements.size(); ++i) {
    const auto& d = t.displacements[i];
    os << (i ? ", " : " ") << Num(d.x) << ' ' << Num(d.y) << ' ' << Num(d.z);
  }
  os << " ]\n}\n";
  return os.str();
}

}  // namespace bonestream::scene
