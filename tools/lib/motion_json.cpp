#include "motion_json.hpp"

namespace bonestream::tools {

nlohmann::json MotionJson(const scene::Skeleton& skeleton, const scene::Motion& motion) {
  nlohmann::json bones = nlohmann::json::array();
  for (const auto& b : skeleton.bones) bones.push_back({{"id", b.id}, {"name", b.name}, {"parent", b.parent}});
  nlohmann::json frames = nlohmann::json::array();
  for (const auto& pose : motion.frames) {
    nlohmann::json f = nlohmann::json::array();
    for (const auto& v : pose) f.push_back(v);
    frames.push_back(std::move(f));
  }
  return {{"fps", motion.fps()}, {"bones", bones}, {"components", "tx ty tz ra rb rc sx sy sz sox soy soz soa cx cy cz"}, {"frames", frames}};
}

}  // namespace bonestream::tools
