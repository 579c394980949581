#include "model_loader.hpp"

#include "bonestream/codec/file_io.hpp"
#include "bonestream/scene/sb_text.hpp"
#include "bonestream/scene/sb_validate.hpp"
#include "tool_common.hpp"

namespace bonestream::tools {

std::string ModelKind(const std::string& path) {
  const std::string ext = Extension(path);
  if (ext == "gltf" || ext == "glb") return "gltf";
  if (ext == "sbm") return "sbm";
  if (ext == "bt" || ext == "wrl") return "text";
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
  } else if (kind == "text") {
    BS_ASSIGN_OR_RETURN(out.model, scene::ReadSBText(path));
  } else {
    return MakeError(ErrorCode::kInvalidArgument, path + ": unknown model file type '." + Extension(path) +
                                                      "' (expected .gltf, .glb, .sbm, .bt, .wrl)");
  }
  BS_RETURN_IF_ERROR(scene::ValidateModel(out.model).WithContext(path + ": "));
  return out;
}

Status SaveModel(const std::string& path, const LoadedModel& m, const SaveOptions& options,
                 std::vector<std::string>* warnings, OutputPlan* plan) {
  const std::string kind = ModelKind(path);
  const std::string staged = plan ? plan->StagingPath(path) : path;
  if (kind == "gltf") {
    scene::GltfExportOptions o;
    o.binary = Extension(path) == "glb";
    o.animations = &m.animations;
    BS_ASSIGN_OR_RETURN(std::vector<uint8_t> bytes, scene::EncodeGltf(m.model, nullptr, o, warnings));
    return WriteOutput(plan, path, bytes);
  }
  if (kind == "sbm") {
    scene::SbmOptions o = options.sbm;
    o.animations = &m.animations;
    return scene::WriteSbm(staged, m.model, o);
  }
  if (kind == "text") {
    if (!m.animations.empty() && warnings)
      warnings->push_back(path + ": the text format carries no animation; " + std::to_string(m.animations.size()) +
                          " animation(s) dropped");
    scene::SBTextOptions o;
    o.vrml_header = Extension(path) == "wrl";
    o.mpeg4_strict = options.mpeg4_strict;
    return scene::WriteSBText(staged, m.model, o, warnings);
  }
  return MakeError(ErrorCode::kInvalidArgument, path + ": unknown model file type '." + Extension(path) +
                                                    "' (expected .gltf, .glb, .sbm, .bt, .wrl)");
}

size_t AnimationsKept(const std::string& path, const LoadedModel& model) {
  return ModelKind(path) == "text" ? 0 : model.animations.size();
}

}  // namespace bonestream::tools
