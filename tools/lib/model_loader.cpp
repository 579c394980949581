#include "model_loader.hpp"

#include "bonestream/codec/file_io.hpp"
#include "bonestream/scene/sb_text.hpp"
#include "bonestream/scene/sb_validate.hpp"
#include "bonestream/scene/sb_xmt.hpp"
#include "tool_common.hpp"

namespace bonestream::tools {

std::string ModelKind(const std::string& path) {
  const std::string ext = Extension(path);
  if (ext == "gltf" || ext == "glb") return "gltf";
  if (ext == "sbm") return "sbm";
  if (ext == "bt" || ext == "wrl") return "text";
  if (ext == "xmt") return "xmt";
  return "";
}

Result<LoadedModel> LoadModel(const std::string& path) {
  const std::string kind = ModelKind(path);
  LoadedModel out;
  out.path = path;
  if (kind == "gltf") {
    BS_ASSIGN_OR_RETURN(scene::GltfScene s, scene::ReadGltf(path));
    out.model = std::move(s.model);
    out.animations = std::move(s.animations);
    out.warnings = std::move(s.warnings);
  } else if (kind == "sbm") {
    BS_ASSIGN_OR_RETURN(out.model, scene::ReadSbm(path, &out.animations));
  } else if (kind == "text" || kind == "xmt") {
    BS_ASSIGN_OR_RETURN(scene::SBScene s, kind == "xmt" ? scene::ReadSBXmt(path) : scene::ReadSBScene(path));
    out.model = std::move(s.model);
    out.warnings = std::move(s.notes);
    out.scene_animations = std::move(s.animations);
    out.scene_other_skin = std::move(s.other_skin);
  } else {
    return MakeError(ErrorCode::kInvalidArgument, path + ": unknown model file type '." + Extension(path) +
                                                      "' (expected .gltf, .glb, .sbm, .bt, .wrl, .xmt)");
  }
  BS_RETURN_IF_ERROR(scene::ValidateModel(out.model).WithContext(path + ": "));
  return out;
}

Status SaveModel(const std::string& path, const LoadedModel& m, const SaveOptions& options,
                 std::vector<std::string>* warnings) {
  const std::string kind = ModelKind(path);
  if (kind == "gltf") {
    scene::GltfExportOptions o;
    o.binary = Extension(path) == "glb";
    o.animations = &m.animations;
    BS_ASSIGN_OR_RETURN(std::vector<uint8_t> bytes, scene::EncodeGltf(m.model, nullptr, o, warnings));
    return WriteFileAtomic(path, bytes);
  }
  if (kind == "sbm") {
    scene::SbmOptions o = options.sbm;
    o.animations = &m.animations;
    return scene::WriteSbm(path, m.model, o);
  }
  if (kind == "text" || kind == "xmt") {
    if (!m.animations.empty() && warnings)
      warnings->push_back(path + ": the text format carries no animation; " + std::to_string(m.animations.size()) +
                          " animation(s) dropped");
    scene::SBTextOptions o;
    o.vrml_header = Extension(path) == "wrl";
    o.mpeg4_strict = options.mpeg4_strict;
    scene::SBScene s;
    s.model = m.model;
    s.animations = m.scene_animations;
    s.other_skin = m.scene_other_skin;
    if (kind == "xmt") return scene::WriteSBXmt(path, s, o, warnings);
    return WriteFileAtomic(path, scene::FormatSBScene(s, o, warnings));
  }
  return MakeError(ErrorCode::kInvalidArgument, path + ": unknown model file type '." + Extension(path) +
                                                    "' (expected .gltf, .glb, .sbm, .bt, .wrl, .xmt)");
}

}  // namespace bonestream::tools
