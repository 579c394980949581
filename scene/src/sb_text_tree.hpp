// Private to scene/: the generic node tree of a BT / VRML text (what sb_text.cpp's parser
// builds before it reads the SB nodes), for the XMT-A writer, which writes the same tree as XML.
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "bonestream/codec/status.hpp"

namespace bonestream::scene::text_tree {

struct Atom {
  enum Kind { kNumber, kString, kBool } kind = kNumber;
  std::string text;  // a number as written, a string unescaped, TRUE / FALSE as written
};

struct Node;
using NodePtr = std::shared_ptr<const Node>;

struct Field {
  std::string name;
  bool bracketed = false;  // written as [ ... ]
  bool null = false;       // NULL
  std::vector<Atom> atoms;
  std::vector<NodePtr> nodes;  // a USE'd node is the DEF'd node itself (shared)
};

struct Node {
  std::string type;
  std::string def;
  std::vector<Field> fields;
};

// A BT string literal: "..." with \" and \\ escaped.
std::string Quote(const std::string& s);

// The top-level nodes of a text (BT commands and ROUTEs left out).
Result<std::vector<NodePtr>> ParseTree(std::string_view text, const std::string& name);

}  // namespace bonestream::scene::text_tree
