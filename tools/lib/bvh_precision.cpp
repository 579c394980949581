#include "bvh_precision.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace bonestream::tools {

int DecimalsForStep(double step) {
  if (!(step > 0) || !std::isfinite(step)) return 6;
  // the smallest d with 10^-d <= step (a small tolerance so 1e-3 gives 3, not 4)
  const int d = static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
  return std::clamp(d, 0, 12);
}

int BvhDecimalsForHeader(const codec::BbaHeader& header) {
  const double translation = header.LevelStep(codec::kClassTranslation);
  const double rotation_deg = header.LevelStep(codec::kClassRotation) * 180.0 / std::numbers::pi;
  return std::max(DecimalsForStep(translation), DecimalsForStep(rotation_deg));
}

int BvhDecimalsForFba() { return std::max(DecimalsForStep(1e-5 * 180.0 / std::numbers::pi), DecimalsForStep(1e-3)); }

}  // namespace bonestream::tools
