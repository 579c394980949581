// The number of decimals a decoded BVH needs: enough that printing rounds each value by at
// most half a quantization step (10^-d <= step), so re-encoding the BVH at the same Q finds
// the same levels, and no more (a BVH printed with 6 decimals from a coarse stream is larger
// than its source for nothing).
#pragma once

#include "bonestream/codec/bba_stream.hpp"

namespace bonestream::tools {

// Decimals for a value quantized with `step` (in the unit it is printed in), 0..12.
int DecimalsForStep(double step);

// For a .bba header: the finer of the translation step (model units) and the rotation step
// (radians, printed in degrees).
int BvhDecimalsForHeader(const codec::BbaHeader& header);

// For an FBA stream: BAP units are 1e-5 rad (printed in degrees) and 1e-3 model units.
int BvhDecimalsForFba();

}  // namespace bonestream::tools
