// Which model bone each bone of a stream drives, and whether the stream's skeleton fits the
// model at all: a stream made for another skeleton must be refused, not silently applied by
// bone number (issue 10).
#pragma once

#include <string>
#include <vector>

#include "bonestream/codec/status.hpp"
#include "bonestream/scene/skeleton.hpp"

namespace bonestream::tools {

enum class BoneMapping {
  kIds,    // by boneID; names (when both have one) and rest offsets must agree
  kNames,  // by bone name (for a stream made on another rig with the same joint names)
};

// For each stream bone, the index of the model bone it drives, or -1 (not in the model;
// reported in `warnings`). Errors (kInvalidArgument) name the first bone that does not fit:
// same ID with another name, an unnamed bone (in either skeleton) with another rest offset
// (beyond 1e-3 of the model's height), or no bone matched at all. Named bones that agree may
// rest elsewhere (another registration): the caller rebases their values.
Result<std::vector<int>> MatchStreamToModel(const scene::Skeleton& stream, const scene::Skeleton& model, BoneMapping mapping,
                                            std::vector<std::string>* warnings);

}  // namespace bonestream::tools
