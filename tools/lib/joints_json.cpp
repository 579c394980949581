#include "joints_json.hpp"

#include <glm/gtc/quaternion.hpp>

#include "bonestream/scene/rotation.hpp"

namespace bonestream::tools {

namespace {
const char* MethodName(scene::IkMethod m) {
  switch (m) {
    case scene::IkMethod::kNone: return "none";
    case scene::IkMethod::kTwoBone: return "two_bone";
    case scene::IkMethod::kDampedLeastSquares: return "damped_least_squares";
    case scene::IkMethod::kCcd: return "ccd";
  }
  return "none";
}
}  // namespace

nlohmann::json JointsJson(const scene::SBSkinnedModel& model, const scene::PosedModel& posed) {
  nlohmann::json bones = nlohmann::json::array();
  for (size_t i = 0; i < model.bones.size() && i < posed.bone_world.size(); ++i) {
    const glm::dmat4& w = posed.bone_world[i];
    glm::dmat3 r(w);
    for (int c = 0; c < 3; ++c) {
      const double len = glm::length(r[c]);
      if (len > 0) r[c] /= len;
    }
    glm::dquat q = glm::normalize(glm::quat_cast(r));
    if (q.w < 0) q = -q;
    const glm::dvec4 aa = scene::QuatToAxisAngle(q);
    bones.push_back({{"boneID", model.bones[i].bone_id},
                     {"name", model.bones[i].name},
                     {"parent", model.bones[i].parent},
                     {"position", {w[3].x, w[3].y, w[3].z}},
                     {"rotation", {aa.x, aa.y, aa.z, aa.w}},
                     {"quaternion", {q.w, q.x, q.y, q.z}}});
  }
  nlohmann::json ik = nlohmann::json::array();
  for (const auto& [end, r] : posed.ik) {
    ik.push_back({{"end", model.bones[static_cast<size_t>(end)].bone_id},
                  {"distance", r.distance},
                  {"chain_length", r.chain_length},
                  {"reached", r.reached},
                  {"method", MethodName(r.method)}});
  }
  return {{"model", model.name}, {"bones", bones}, {"ik", ik}};
}

}  // namespace bonestream::tools
