#include "skeleton_match.hpp"

#include "bonestream/scene/sb_text.hpp"

#include <algorithm>
#include <cstdio>

#include <glm/glm.hpp>

namespace bonestream::tools {
namespace {

std::string Vec(const glm::dvec3& v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.6g %.6g %.6g)", v.x, v.y, v.z);
  return buf;
}

std::string Describe(const scene::Bone& b) { return "bone " + std::to_string(b.id) + (b.name.empty() ? "" : " \"" + b.name + "\""); }

}  // namespace

Result<std::vector<int>> MatchStreamToModel(const scene::Skeleton& stream, const scene::Skeleton& model, BoneMapping mapping,
                                            std::vector<std::string>* warnings) {
  std::vector<int> out(stream.bones.size(), -1);
  const double tolerance = 1e-3 * std::max(model.Height(), 1e-9);
  size_t matched = 0;
  std::vector<std::string> unknown;
  for (size_t i = 0; i < stream.bones.size(); ++i) {
    const scene::Bone& s = stream.bones[i];
    const int m = mapping == BoneMapping::kIds ? model.IndexOfId(s.id) : (s.name.empty() ? -1 : model.IndexOfName(s.name));
    if (m < 0) {
      if (!s.end_site) unknown.push_back(Describe(s));
      continue;
    }
    const scene::Bone& b = model.bones[static_cast<size_t>(m)];
    if (mapping == BoneMapping::kIds) {
      // a name compares as the scene identifier it becomes (a .bt cannot hold "Bone.001")
      if (!s.name.empty() && !b.name.empty() && scene::SceneIdentifier(s.name) != scene::SceneIdentifier(b.name)) {
        return MakeError(ErrorCode::kInvalidArgument, "the stream's skeleton does not fit the model: stream " + Describe(s) +
                                                          " is the model's " + Describe(b) +
                                                          " (another skeleton; --map names matches bones by name)");
      }
      // Offsets are the only evidence of another rig when a bone has no name; a named bone
      // that rests elsewhere is the same joint in another registration (a .bt scene's rest
      // fields are the bind pose), and its values are rebased by the caller.
      const double d = glm::length(s.rest.translation - b.rest.translation);
      if (d > tolerance && (s.name.empty() || b.name.empty())) {
        return MakeError(ErrorCode::kInvalidArgument, "the stream's skeleton does not fit the model: " + Describe(s) +
                                                          " rests at offset " + Vec(s.rest.translation) + " in the stream, " +
                                                          Vec(b.rest.translation) + " in the model (another rig or scale)");
      }
    }
    out[i] = m;
    ++matched;
  }
  if (matched == 0) {
    return MakeError(ErrorCode::kInvalidArgument, std::string("no bone of the stream is in the model (matched by ") +
                                                      (mapping == BoneMapping::kIds ? "boneID" : "name") + ")");
  }
  if (!unknown.empty() && warnings) {
    warnings->push_back(std::to_string(unknown.size()) + " stream bone(s) not in the model, ignored (first: " + unknown.front() + ")");
  }
  return out;
}

}  // namespace bonestream::tools
