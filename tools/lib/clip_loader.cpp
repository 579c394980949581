// LoadSkeletalClip: every motion source the BBA encoder takes, by file extension.
#include "bonestream/scene/armature_bake.hpp"
#include "bba_jobs.hpp"
#include "bonestream/scene/bvh.hpp"
#include "bonestream/scene/gltf_io.hpp"
#include "tool_common.hpp"

namespace bonestream::tools {

Result<SkeletalClip> LoadSkeletalClip(const std::string& path, double gltf_fps) {
  const std::string ext = Extension(path);
  SkeletalClip clip;
  clip.source = path;
  if (ext == "bvh") {
    BS_ASSIGN_OR_RETURN(scene::BvhData bvh, scene::ReadBvh(path));
    clip.skeleton = std::move(bvh.skeleton);
    clip.motion = std::move(bvh.motion);
    clip.decimals = bvh.decimals;
    clip.warnings = std::move(bvh.warnings);
    return clip;
  }
  if (ext == "gltf" || ext == "glb") {
    BS_ASSIGN_OR_RETURN(scene::GltfClip gltf, scene::LoadGltfClip(path, 0, gltf_fps));
    clip.skeleton = std::move(gltf.skeleton);
    clip.motion = std::move(gltf.motion);
    clip.warnings = std::move(gltf.warnings);
    BS_ASSIGN_OR_RETURN(scene::GltfScene model, scene::ReadGltf(path));
    // the transform above the skeleton root is part of the motion (armature_bake.hpp)
    scene::BakeArmature(scene::ArmatureOf(model.model, &clip.warnings), &clip.skeleton, &clip.motion);
    clip.model = std::make_shared<const scene::SBSkinnedModel>(std::move(model.model));
    return clip;
  }
  return MakeError(ErrorCode::kInvalidArgument, path + ": unknown motion file type '." + ext +
                                                    "' (expected .bvh, .gltf, .glb)");
}

}  // namespace bonestream::tools
