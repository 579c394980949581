#include "model_loader.hpp"

#include "bba_jobs.hpp"
#include "bonestream/codec/bba_container.hpp"
#include "bonestream/codec/file_io.hpp"
#include "bonestream/scene/sb_text.hpp"
#include "bonestream/scene/sb_validate.hpp"
#include "bonestream/scene/sb_xmt.hpp"
#include "bonestream/scene/armature_bake.hpp"
#include "skeleton_match.hpp"
#include "mp4_io.hpp"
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
  } else if (Extension(path) == "bba" || IsMp4Name(path)) {
    BS_ASSIGN_OR_RETURN(codec::BbaFile file, ReadBbaOrMp4File(path));
    if (file.model.type != codec::BbaModelType::kSbm) {
      return MakeError(ErrorCode::kInvalidArgument, path + ": the stream carries no model (only a skeleton); give the model "
                                                           "and the stream: MODEL --stream " + path + " (or encode with --embed-model)");
    }
    auto model = scene::DecodeSbm(file.model.bytes);
    if (!model.ok()) return MakeError(model.error().code, path + ": model chunk: " + model.error().message);
    out.model = std::move(model).value();
    auto clip = DecodeBbaToClip(file);
    if (!clip.ok()) return MakeError(clip.error().code, path + ": " + clip.error().message);
    const scene::ArmatureTransform armature = scene::ArmatureOf(out.model, nullptr);
    scene::Skeleton baked = scene::SkeletonOf(out.model);
    scene::BakeArmature(armature, &baked, nullptr);
    auto match = MatchStreamToModel(clip->skeleton, baked, BoneMapping::kIds, &out.warnings);
    if (!match.ok()) return MakeError(match.error().code, path + ": " + match.error().message);
    const std::vector<int>& to_model = *match;
    const scene::Skeleton skel = scene::SkeletonOf(out.model);
    scene::Motion motion;
    motion.frame_time = clip->motion.frame_time;
    for (const auto& f : clip->motion.frames) {
      scene::Pose pose = scene::RestPose(skel);
      for (size_t i = 0; i < to_model.size() && i < f.size(); ++i)
        if (to_model[i] >= 0) pose[static_cast<size_t>(to_model[i])] = f[i];
      motion.frames.push_back(scene::UnbakePose(armature, skel, std::move(pose)));
    }
    out.stream_motion = std::move(motion);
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
    if (kind == "xmt") return scene::WriteSBXmt(staged, s, o, warnings);
    return WriteFileAtomic(staged, scene::FormatSBScene(s, o, warnings));
  }
  return MakeError(ErrorCode::kInvalidArgument, path + ": unknown model file type '." + Extension(path) +
                                                    "' (expected .gltf, .glb, .sbm, .bt, .wrl, .xmt)");
}

size_t AnimationsKept(const std::string& path, const LoadedModel& model) {
  const std::string kind = ModelKind(path);
  return kind == "text" || kind == "xmt" ? 0 : model.animations.size();
}

}  // namespace bonestream::tools
