// bap_encode --max-error / --bitrate: the rate search of scene/bba_rate_control.hpp with the
// tools' encode job (encode, decode with the real decoder, measure) as its evaluator.
#pragma once

#include <string>

#include "bba_jobs.hpp"
#include "bonestream/codec/status.hpp"
#include "bonestream/scene/bba_rate_control.hpp"

namespace bonestream::tools {

// "0.01" (model units) or "0.05%" (of the skeleton height) -> model units.
Result<double> ParseMaxError(const std::string& text, double height);

struct RateSearchRequest {
  std::string max_error;           // as given to --max-error ("" = none)
  double kbps = 0.0;               // --bitrate (0 = none)
  bool search_key_frames = true;   // false when --keyframe-tolerance was given
  bool search_prediction_order = true;  // false when --prediction-order was given
};

struct RateSearchOutcome {
  scene::BbaRateSearchResult result;
  double target_error = 0.0;  // model units (0 for a rate target)
};

Result<RateSearchOutcome> SearchEncodeSettings(const SkeletalClip& clip, const BbaEncodeSettings& base, const RateSearchRequest& request);

}  // namespace bonestream::tools
