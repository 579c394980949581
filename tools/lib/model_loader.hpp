// Loading and saving an SB model in any of the formats the tools take, by file extension:
// .gltf / .glb (glTF 2.0, with its animations), .sbm (compact model, with the animations it
// carries), .bt / .wrl (the MPEG-4 BT / VRML97 text format) and .xmt (XMT-A); no animations
// in these three, only SBVCAnimation nodes naming streams.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "bonestream/codec/status.hpp"
#include "bonestream/scene/gltf_io.hpp"
#include "bonestream/scene/sb_nodes.hpp"
#include "bonestream/scene/sb_text.hpp"
#include "bonestream/scene/sbm_io.hpp"
#include "output_plan.hpp"

namespace bonestream::tools {

struct LoadedModel {
  std::string path;
  scene::SBSkinnedModel model;
  std::vector<scene::GltfAnimation> animations;  // tracks name bones by model.bones index
  std::vector<std::string> warnings;
  std::vector<scene::SBVCAnimation> scene_animations;  // .bt / .wrl / .xmt: the SBVCAnimation nodes
  std::vector<scene::SBOtherSkinShape> scene_other_skin;  // .bt / .wrl / .xmt: line / point skin shapes
  // A .bba stream with an embedded model (bap_encode --embed-model): its decoded motion, one
  // pose per frame in model bone order.
  std::optional<scene::Motion> stream_motion;
};

// The model file kinds, from the extension ("" for an unknown one).
// Returns "gltf", "sbm", "text" (.bt / .wrl) or "xmt".
std::string ModelKind(const std::string& path);

// Loads by extension (also .bba with an embedded .sbm model: the model and the stream's
// motion) and validates the model (scene::ValidateModel). Errors: unknown
// extension (kInvalidArgument), unreadable (kIo), malformed or invalid (kParse / kCorrupt / ...).
Result<LoadedModel> LoadModel(const std::string& path);

struct SaveOptions {
  scene::SbmOptions sbm;           // for .sbm (its `animations` is set from the model)
  bool mpeg4_strict = false;       // for .bt / .wrl
};

// Saves atomically by extension; what the format cannot carry is reported in `warnings`
// (animations in the text format; muscles, sites, segments in glTF).
// With `plan`, the file is staged there (committed by the caller's plan.Commit()).
Status SaveModel(const std::string& path, const LoadedModel& model, const SaveOptions& options,
                 std::vector<std::string>* warnings, OutputPlan* plan = nullptr);

// How many of the model's animations a file of this kind carries (the text format: none).
size_t AnimationsKept(const std::string& path, const LoadedModel& model);

}  // namespace bonestream::tools
