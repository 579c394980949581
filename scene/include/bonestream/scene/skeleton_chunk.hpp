// The skeleton record that a .bba container carries as its model chunk (type kSkeleton):
// every Bone field, so that a decoder rebuilds the same hierarchy (and the same BVH).
// Layout: conformance/SPEC.md §2.3.
#pragma once

#include <cstdint>
#include <vector>

#include "bonestream/codec/status.hpp"
#include "bonestream/scene/skeleton.hpp"

namespace bonestream::scene {

std::vector<uint8_t> SerializeSkeleton(const Skeleton& skeleton);
Result<Skeleton> ParseSkeleton(const uint8_t* data, size_t size);

}  // namespace bonestream::scene
