// XMT-A reading and writing (sb_xmt.hpp). Reading turns the XML into the BT text of the same
// nodes, line for line (a node or field on XML line L is on BT line L), and reads that with
// ParseSBScene, so both forms share one reader and its checks; writing turns the BT writer's
// node tree into elements and attributes.
#include "bonestream/scene/sb_xmt.hpp"

#include <cctype>
#include <map>
#include <set>

#include <tinyxml2.h>

#include "bonestream/codec/file_io.hpp"
#include "sb_text_tree.hpp"

namespace bonestream::scene {
namespace {

using tinyxml2::XMLAttribute;
using tinyxml2::XMLElement;

// Fields whose XMT attribute is the string itself (SFString), not a list of quoted strings.
bool IsRawString(const std::string& field) {
  static const std::set<std::string> kRaw = {"name", "fileName", "streamFormat", "URLstring", "description", "title"};
  return kRaw.count(field) != 0;
}

class XmtToBt {
 public:
  explicit XmtToBt(const std::string& name) : name_(name) {}

  Result<std::string> Run(const tinyxml2::XMLDocument& doc) {
    const XMLElement* root = doc.RootElement();
    if (!root || std::string(root->Name()) != "XMT-A") {
      return Err(root ? root->GetLineNum() : 1, std::string("expected an XMT-A document, got <") + (root ? root->Name() : "") + ">");
    }
    for (const XMLElement* part = root->FirstChildElement(); part; part = part->NextSiblingElement()) {
      const std::string p = part->Name();
      if (p == "Header") {
        for (const XMLElement* d = part->FirstChildElement(); d; d = d->NextSiblingElement()) BS_RETURN_IF_ERROR(Node(d, 0));
      } else if (p == "Body") {
        BS_RETURN_IF_ERROR(Commands(part, 0));
      } else {
        return Err(part->GetLineNum(), "XMT-A: expected <Header> or <Body>, got <" + p + ">");
      }
    }
    return out_;
  }

  std::vector<std::string> notes;

 private:
  Error Err(int line, const std::string& msg) const {
    return MakeError(ErrorCode::kParse, name_ + ":" + std::to_string(line) + ": " + msg);
  }
  void Goto(int line) {
    while (line_ < line) {
      out_ += '\n';
      ++line_;
    }
  }
  void Emit(const std::string& s) {
    out_ += s;
    out_ += ' ';
  }

  // The Body: scene replacements, OD updates; other commands are skipped with a note.
  Status Commands(const XMLElement* e, int depth) {
    if (depth > 50) return Err(e->GetLineNum(), "commands nested deeper than 50");
    for (const XMLElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
      const std::string n = c->Name();
      if (n == "Scene") {
        for (const XMLElement* top = c->FirstChildElement(); top; top = top->NextSiblingElement()) {
          if (std::string(top->Name()) == "ROUTE") continue;
          BS_RETURN_IF_ERROR(Node(top, 0));
        }
      } else if (n == "ObjectDescriptorUpdate") {
        Goto(c->GetLineNum());
        Emit("AT 0 { UPDATE OD [");
        for (const XMLElement* od = c->FirstChildElement(); od; od = od->NextSiblingElement()) BS_RETURN_IF_ERROR(Node(od, 0));
        Emit("] }");
      } else if (n == "par" || n == "OD" || (n == "Replace" && c->FirstChildElement("Scene"))) {
        BS_RETURN_IF_ERROR(Commands(c, depth + 1));
      } else {
        notes.push_back(name_ + ":" + std::to_string(c->GetLineNum()) + ": <" + n + "> command skipped; only the scene's "
                        "first state is read");
      }
    }
    return Status::Ok();
  }

  Status Node(const XMLElement* e, int depth) {
    if (depth > 200) return Err(e->GetLineNum(), "nodes nested deeper than 200");
    Goto(e->GetLineNum());
    const std::string type = e->Name();
    if (!ValidName(type)) return Err(e->GetLineNum(), "<" + type + ">: not a node type");
    if (const char* use = e->Attribute("USE")) {
      if (!ValidName(use)) return Err(e->GetLineNum(), type + ".USE: not a name: '" + std::string(use) + "'");
      Emit("USE " + std::string(use));
      return Status::Ok();
    }
    if (const char* def = e->Attribute("DEF")) {
      if (!ValidName(def)) return Err(e->GetLineNum(), type + ".DEF: not a name: '" + std::string(def) + "'");
      Emit("DEF " + std::string(def));
    }
    Emit(type + " {");
    const char* binary_id = e->Attribute("binaryID");
    for (const XMLAttribute* a = e->FirstAttribute(); a; a = a->Next()) {
      const std::string an = a->Name();
      if (an == "DEF" || an == "binaryID" || an.rfind("xmlns", 0) == 0 || an.rfind("xsi:", 0) == 0) continue;
      const bool id_field = an == "ES_ID" || an == "objectDescriptorID";
      BS_RETURN_IF_ERROR(Attribute(type, an, id_field && binary_id ? binary_id : a->Value(), a->GetLineNum()));
    }
    for (const XMLElement* f = e->FirstChildElement(); f; f = f->NextSiblingElement()) {
      const std::string fn = f->Name();
      if (fn == "Descr") {  // descriptor wrapper: its children are fields of this descriptor
        for (const XMLElement* g = f->FirstChildElement(); g; g = g->NextSiblingElement()) BS_RETURN_IF_ERROR(FieldElement(type, g, depth));
      } else if (fn == "Profiles" || fn == "IS") {
        continue;
      } else {
        BS_RETURN_IF_ERROR(FieldElement(type, f, depth));
      }
    }
    Emit("}");
    return Status::Ok();
  }

  Status FieldElement(const std::string& type, const XMLElement* f, int depth) {
    Goto(f->GetLineNum());
    const std::string fn = f->Name();
    if (!ValidName(fn)) return Err(f->GetLineNum(), type + ": <" + fn + ">: not a field name");
    std::vector<const XMLElement*> nodes;
    for (const XMLElement* n = f->FirstChildElement(); n; n = n->NextSiblingElement()) {
      if (std::string(n->Name()) != "NULL") nodes.push_back(n);
    }
    if (nodes.empty()) {
      Emit(fn + (f->FirstChildElement("NULL") ? " NULL" : " [ ]"));
      return Status::Ok();
    }
    Emit(fn + (nodes.size() > 1 ? " [" : ""));
    for (const XMLElement* n : nodes) BS_RETURN_IF_ERROR(Node(n, depth + 1));
    if (nodes.size() > 1) Emit("]");
    return Status::Ok();
  }

  Status Attribute(const std::string& type, const std::string& field, const std::string& value, int line) {
    Goto(line);
    const std::string where = type + "." + field + ": ";
    if (!ValidName(field)) return Err(line, where + "not a field name");
    if (IsRawString(field)) {
      Emit(field + " " + text_tree::Quote(value));
      return Status::Ok();
    }
    if (value.find('"') != std::string::npos) {  // MFString: "a" "b" (BT escapes inside)
      std::string list;
      size_t i = 0;
      while (i < value.size()) {
        if (std::isspace(static_cast<unsigned char>(value[i])) || value[i] == ',') {
          ++i;
          continue;
        }
        if (value[i] != '"') return Err(line, where + "expected \"strings\", got '" + value.substr(i, 20) + "'");
        std::string s;
        for (++i; i < value.size() && value[i] != '"'; ++i) {
          if (value[i] == '\\' && i + 1 < value.size()) ++i;
          s.push_back(value[i]);
        }
        if (i >= value.size()) return Err(line, where + "unterminated string");
        ++i;
        list += text_tree::Quote(s) + " ";
      }
      Emit(field + " [ " + list + "]");
      return Status::Ok();
    }
    if (value.find_first_of("{}[]#\\") != std::string::npos) return Err(line, where + "unexpected character in '" + value.substr(0, 40) + "'");
    if (value.find_first_not_of(" \t\r\n,") == std::string::npos) {
      Emit(field + " [ ]");
      return Status::Ok();
    }
    if (field == "url") {  // unquoted URLs (MP4Box writes url="od:5")
      std::string list;
      size_t i = 0;
      while (i < value.size()) {
        const size_t b = value.find_first_not_of(" \t\r\n", i);
        if (b == std::string::npos) break;
        const size_t e = std::min(value.find_first_of(" \t\r\n", b), value.size());
        list += text_tree::Quote(value.substr(b, e - b)) + " ";
        i = e;
      }
      Emit(field + " [ " + list + "]");
      return Status::Ok();
    }
    // Numbers, booleans: the same tokens in BT. Descriptors (and their configs) also have
    // words (an XML ID such as ES_ID="es1" without a binaryID, enumerations): kept as a string.
    const bool descriptor = type.find("Descriptor") != std::string::npos || type.find("Config") != std::string::npos;
    for (size_t b = value.find_first_not_of(" \t\r\n,"); b != std::string::npos; b = value.find_first_not_of(" \t\r\n,", b)) {
      const size_t e = std::min(value.find_first_of(" \t\r\n,", b), value.size());
      const std::string w = value.substr(b, e - b);
      const char c = w[0];
      const bool number = (c >= '0' && c <= '9') || c == '+' || c == '-' || c == '.';
      const bool word = w.size() > 3 && (w.rfind("od:", 0) == 0 || w.rfind("OD:", 0) == 0);
      std::string lower = w;
      for (char& ch : lower) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
      if (!number && !word && lower != "true" && lower != "false") {
        if (descriptor) {
          Emit(field + " " + text_tree::Quote(value));
          return Status::Ok();
        }
        return Err(line, where + "expected numbers or true / false, got '" + w.substr(0, 40) + "'");
      }
      b = e;
    }
    std::string v = value;
    for (char& c : v) {
      if (c == '\n' || c == '\r') c = ' ';  // keep the line alignment
    }
    Emit(field + " " + v);
    return Status::Ok();
  }

  static bool ValidName(const std::string& s) {
    if (s.empty()) return false;
    for (char c : s) {
      const unsigned char u = static_cast<unsigned char>(c);
      if (u <= 0x20 || c == '{' || c == '}' || c == '[' || c == ']' || c == '"' || c == '#' || c == '\\' || c == ',') return false;
    }
    return !(s[0] >= '0' && s[0] <= '9');
  }

  const std::string& name_;
  std::string out_;
  int line_ = 1;
};

// "name:LINE:COL: " -> "name:LINE: " (columns of the intermediate BT mean nothing in the XML).
std::string DropColumn(const std::string& msg, const std::string& name) {
  const std::string head = name + ":";
  size_t p = msg.find(head);
  if (p == std::string::npos) return msg;
  size_t i = p + head.size();
  size_t j = i;
  while (j < msg.size() && std::isdigit(static_cast<unsigned char>(msg[j]))) ++j;
  if (j == i || j >= msg.size() || msg[j] != ':') return msg;
  size_t k = j + 1;
  while (k < msg.size() && std::isdigit(static_cast<unsigned char>(msg[k]))) ++k;
  if (k == j + 1 || k >= msg.size() || msg[k] != ':') return msg;
  return msg.substr(0, j) + msg.substr(k);
}

// --- writing ------------------------------------------------------------------------------

class TreeToXmt {
 public:
  explicit TreeToXmt(tinyxml2::XMLPrinter& p) : p_(p) {}

  void Node(const text_tree::NodePtr& n) {
    p_.OpenElement(n->type.c_str());
    if (!n->def.empty()) {
      if (written_.count(n.get())) {
        p_.PushAttribute("USE", n->def.c_str());
        p_.CloseElement();
        return;
      }
      written_.insert(n.get());
      p_.PushAttribute("DEF", n->def.c_str());
    }
    for (const auto& f : n->fields) {
      if (f.nodes.empty() && !f.null) p_.PushAttribute(f.name.c_str(), Value(f).c_str());
    }
    for (const auto& f : n->fields) {
      if (f.nodes.empty()) continue;
      p_.OpenElement(f.name.c_str());
      for (const auto& c : f.nodes) Node(c);
      p_.CloseElement();
    }
    p_.CloseElement();
  }

 private:
  static std::string Value(const text_tree::Field& f) {
    std::string v;
    const bool sf_string = IsRawString(f.name) && f.atoms.size() == 1 && f.atoms[0].kind == text_tree::Atom::kString;
    for (const auto& a : f.atoms) {
      if (!v.empty()) v += ' ';
      if (a.kind == text_tree::Atom::kString) {
        v += sf_string ? a.text : text_tree::Quote(a.text);
      } else if (a.kind == text_tree::Atom::kBool) {
        v += (a.text[0] == 'T' || a.text[0] == 't') ? "true" : "false";
      } else {
        v += a.text;
      }
    }
    return v;
  }

  tinyxml2::XMLPrinter& p_;
  std::set<const text_tree::Node*> written_;
};

}  // namespace

Result<SBScene> ParseSBXmt(std::string_view text, const std::string& name) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(text.data(), text.size()) != tinyxml2::XML_SUCCESS) {
    return MakeError(ErrorCode::kParse, name + ":" + std::to_string(doc.ErrorLineNum()) + ": XML: " + doc.ErrorStr());
  }
  XmtToBt conv(name);
  BS_ASSIGN_OR_RETURN(std::string bt, conv.Run(doc));
  auto scene = ParseSBScene(bt, name);
  if (!scene.ok()) return MakeError(scene.error().code, DropColumn(scene.error().message, name));
  for (auto& n : scene->notes) n = DropColumn(n, name);
  for (auto& n : conv.notes) scene->notes.push_back(std::move(n));
  return scene;
}

Result<SBScene> ReadSBXmt(const std::string& path) {
  BS_ASSIGN_OR_RETURN(std::string text, ReadFileText(path));
  return ParseSBXmt(text, path);
}

Result<std::string> FormatSBXmt(const SBScene& scene, const SBTextOptions& options, std::vector<std::string>* warnings) {
  SBTextOptions o = options;
  o.vrml_header = false;
  const std::string bt = FormatSBScene(scene, o, warnings);
  BS_ASSIGN_OR_RETURN(std::vector<text_tree::NodePtr> roots, text_tree::ParseTree(bt, "written scene"));
  tinyxml2::XMLPrinter p;
  p.PushHeader(false, true);
  p.PushComment(" Skin&Bones model written by bonestream ");
  p.OpenElement("XMT-A");
  p.PushAttribute("xmlns", "urn:mpeg:mpeg4:xmta:schema:2002");
  p.OpenElement("Header");
  p.CloseElement();
  p.OpenElement("Body");
  p.OpenElement("Replace");
  p.OpenElement("Scene");
  TreeToXmt w(p);
  for (const auto& r : roots) w.Node(r);
  p.CloseElement();
  p.CloseElement();
  p.CloseElement();
  p.CloseElement();
  return std::string(p.CStr());
}

Status WriteSBXmt(const std::string& path, const SBScene& scene, const SBTextOptions& options,
                  std::vector<std::string>* warnings) {
  BS_ASSIGN_OR_RETURN(std::string text, FormatSBXmt(scene, options, warnings));
  return WriteFileAtomic(path, text);
}

}  // namespace bonestream::scene
