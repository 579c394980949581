// The JSON form of a decoded motion (bba_decode, bba_recv -o OUT.json): fps, bones (id, name,
// parent), the 16 component names and one array of 16 values per bone per frame.
#pragma once

#include <nlohmann/json.hpp>

#include "bonestream/scene/skeleton.hpp"

namespace bonestream::tools {

nlohmann::json MotionJson(const scene::Skeleton& skeleton, const scene::Motion& motion);

}  // namespace bonestream::tools
