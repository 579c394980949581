// bap_encode --max-error / --bitrate: the rate search of scene/bba_rate_control.hpp with the
// tools' encode job (encode, decode with the real decoder, measure) as its evaluator.
#pragma once

#include <optional>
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
  bool auto_intra_period = false;  // size the intra period by rate (scene::BbaIntraRefresh)
  double max_intra_seconds = 10.0;  // its cap (seek / join latency)
  bool refine_bones = false;       // per-bone refinement by measured error (error target only)
};

struct RateSearchOutcome {
  scene::BbaRateSearchResult result;
  double target_error = 0.0;  // model units (0 for a rate target)
  // The encode of the chosen settings, kept from the search (no encode again); empty when
  // the target was not met.
  std::optional<BbaEncodeReport> report;
};

// Mean bits of the intra and of the predicted units of an encode (0 when there is none).
void UnitBits(const codec::BbaFile& file, double* intra_bits, double* predicted_bits);

Result<RateSearchOutcome> SearchEncodeSettings(const SkeletalClip& clip, const BbaEncodeSettings& base, const RateSearchRequest& request);

}  // namespace bonestream::tools
