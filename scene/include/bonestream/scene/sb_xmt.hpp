// XMT-A (ISO/IEC 14496-11, the XML form of MPEG-4 scenes) for the same nodes as the BT text
// format (sb_text.hpp), through tinyxml2. scene/README.md "XMT-A".
//
// Reading: <XMT-A><Header> (an InitialObjectDescriptor / ObjectDescriptor) <Body> with
// <Replace><Scene> top nodes </Scene></Replace> and <ObjectDescriptorUpdate> commands. A node is
// an element named after its type (DEF / USE attributes); a field of numbers, booleans or
// strings is an attribute (MFString: "a" "b", or unquoted words; SFString: the text itself); an
// SFNode / MFNode field is a child element named after the field, holding node elements.
// Descriptor IDs take their binaryID when given. Everything then reads as in ParseSBScene, and
// errors name the file and the XML line: "model.xmt:12: SBBone.boneID: expected ...".
//
// Writing: the tree FormatSBScene writes (a Group top node, DEF'd bones, unique names, bind
// poses in the rest fields), as XMT-A: read(write(scene)) gives the same model as the BT round
// trip, exactly.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "bonestream/codec/status.hpp"
#include "bonestream/scene/sb_text.hpp"

namespace bonestream::scene {

Result<SBScene> ParseSBXmt(std::string_view text, const std::string& name);
Result<SBScene> ReadSBXmt(const std::string& path);

Result<std::string> FormatSBXmt(const SBScene& scene, const SBTextOptions& options = {},
                                std::vector<std::string>* warnings = nullptr);
// Writes atomically.
Status WriteSBXmt(const std::string& path, const SBScene& scene, const SBTextOptions& options = {},
                  std::vector<std::string>* warnings = nullptr);

}  // namespace bonestream::scene
