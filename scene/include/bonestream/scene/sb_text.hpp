// The text scene format: SBSkinnedModel and its nodes in MPEG-4 BT / VRML97 syntax, with the
// field names and types of ../shared/reference/sb-nodes.md. scene/README.md "Text scene format".
//
// Reading: VRML97 lexical rules (# comments, commas are white space, DEF/USE, "strings",
// TRUE/FALSE in any case, NULL, decimal and 0x hexadecimal integers, unquoted od:N URLs). The
// first SBSkinnedModel found in the file (at top level or inside any other node: a BT Group,
// OrderedGroup ...) is the model. InitialObjectDescriptor / ObjectDescriptor blocks and the OD
// commands of "AT t { UPDATE OD [...] }" give SBScene::streams; other BT commands and ROUTEs
// are skipped (SBScene::notes says what). SBVCAnimation nodes give SBScene::animations. Inside
// the SB nodes every field name must be one of the node's fields (an unknown field is an
// error); inside the standard geometry nodes (Shape, Appearance, Material, ImageTexture,
// IndexedFaceSet, Coordinate, Normal, TextureCoordinate) unknown fields are ignored.
// * SBBone.scale 0 0 0 (the table default, also when the field is missing) reads as 1 1 1.
// * NurbsCurve.controlPoint is x y z w; the paper's form (x y z triples plus a `weight`
//   MFFloat, one per point) is accepted and converted.
// * Faces: IndexedFaceSet.coordIndex polygons (-1 separated) are split into triangle fans.
//   normalIndex / texCoordIndex must be empty (per-vertex data indexed like the coordinates).
// * Skin shapes must use the skinCoord node (USE, or a Coordinate with the same points).
//   IndexedLineSet / PointSet skin shapes go to SBScene::other_skin; other geometry is noted.
// * Comments carry no data. The writer writes bind poses (SBBone::inverse_registration) as the
//   bones' rest fields (registration.hpp BindPoseModel).
// Errors name the file, line and column: "model.bt:12:7: SBBone.boneID: expected ...".
//
// Writing: a Group top node holding the SBSkinnedModel node with every non-default field
// (SBBone.scale always; the bind pose in the rest fields), the skeleton as a tree of DEF'd
// bones (children in `bones` order), the `bones`, `muscles`, `segments` and `sites` fields in
// array order with USE, unique DEF names, then the SBVCAnimation nodes; doubles printed as the
// shortest text that reads back to the same double, so read -> write -> read gives an equal
// model (BindPoseModel(model) when it has inverse registrations).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "bonestream/codec/status.hpp"
#include "bonestream/scene/sb_nodes.hpp"

namespace bonestream::scene {

// What a scene's object descriptors say about one elementary stream (the
// InitialObjectDescriptor block, "UPDATE OD" / "UPDATE ESD" commands).
struct SBStreamInfo {
  int object_descriptor_id = 0;  // objectDescriptorID of the OD / IOD holding it (0 = none)
  bool in_iod = false;           // listed in the InitialObjectDescriptor
  int es_id = 0;                 // ES_Descriptor.ES_ID
  int stream_type = 0;           // DecoderConfigDescriptor.streamType (1 OD, 3 scene, ...)
  int object_type = 0;           // DecoderConfigDescriptor.objectTypeIndication
  std::string file;              // MuxInfo.fileName ("" = none)
  bool operator==(const SBStreamInfo&) const = default;
};

// A skin Shape whose geometry is not an IndexedFaceSet (IndexedLineSet, PointSet): its points
// are skinCoord points, so they are skinned with the skin; the shape itself is kept here (the
// model's `skin` holds triangle shapes only).
struct SBOtherSkinShape {
  std::string geometry;          // node type: "IndexedLineSet" or "PointSet"
  std::string name;              // DEF name of the Shape ("" = none)
  SBMaterial material;
  std::vector<int32_t> coord_index;  // IndexedLineSet.coordIndex as written (-1 ends a polyline)
  bool operator==(const SBOtherSkinShape&) const = default;
};

// SBVCAnimation { url [...] virtualCharacters [ USE model ] }: the animation stream(s) of
// the characters it lists.
struct SBVCAnimation {
  std::vector<std::string> url;  // MFURL: a file path (relative to the scene) or "od:N"
  bool animates_model = false;   // virtualCharacters lists the scene's SBSkinnedModel
  int other_characters = 0;      // listed nodes that are not the scene's model
  bool operator==(const SBVCAnimation&) const = default;
};

// A scene file read whole: the model and what the scene says around it.
struct SBScene {
  SBSkinnedModel model;
  std::vector<SBOtherSkinShape> other_skin;
  std::vector<SBVCAnimation> animations;
  std::vector<SBStreamInfo> streams;   // reading only; the writer writes no descriptors
  std::vector<std::string> notes;      // "file:LINE:COL: ..." what was read but not kept
};

// `name` is used in messages ("name:LINE:COL: ...").
Result<SBSkinnedModel> ParseSBText(std::string_view text, const std::string& name);
Result<SBSkinnedModel> ReadSBText(const std::string& path);
Result<SBScene> ParseSBScene(std::string_view text, const std::string& name);
Result<SBScene> ReadSBScene(const std::string& path);

struct SBTextOptions {
  bool vrml_header = false;  // start with "#VRML V2.0 utf8" (for .wrl)
  // Leave out what MPEG-4 BIFS tools reject: weighsComputationSkinCoord (typed SF3DNode in
  // the node tables; a warning is added when it is dropped).
  bool mpeg4_strict = false;
};

std::string FormatSBText(const SBSkinnedModel& model, const SBTextOptions& options = {},
                         std::vector<std::string>* warnings = nullptr);
// The model, its other skin shapes and its SBVCAnimation nodes.
std::string FormatSBScene(const SBScene& scene, const SBTextOptions& options = {},
                          std::vector<std::string>* warnings = nullptr);
// The DEF name the writer gives a bone or muscle named `name`: the name itself when it is a
// valid BT/VRML identifier, else the name with every character an identifier cannot hold
// ('.', spaces, quotes, ...) replaced by '_' ("Bone.001" -> "Bone_001"), '_' put before a
// leading digit or sign and after a reserved word; "" for an empty name. Two names are the
// same bone name in a scene when their identifiers are equal.
std::string SceneIdentifier(const std::string& name);
// Writes atomically; ".wrl" gets the VRML header.
Status WriteSBText(const std::string& path, const SBSkinnedModel& model, const SBTextOptions& options = {},
                   std::vector<std::string>* warnings = nullptr);

}  // namespace bonestream::scene
