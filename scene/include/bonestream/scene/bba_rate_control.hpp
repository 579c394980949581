// Error- and rate-targeted BBA encoding (SPEC.md §7.2): searches the encoder settings (the
// step scale, the prediction order, the key-frame tolerance) for the fewest bytes whose max
// joint error meets a target, or the smallest max error within a bit rate. The search is
// independent of how a setting is evaluated: the caller passes an evaluator that encodes,
// decodes with the real decoder and measures (the tools pass their encode job), so a live
// embedder can search on a sample of its capture.
#pragma once

#include <cstddef>
#include <functional>

#include "bonestream/codec/status.hpp"
#include "bonestream/scene/bba_clip_codec.hpp"

namespace bonestream::scene {

struct BbaRateTarget {
  double max_error = 0.0;  // > 0: meet this max world joint error (model units) with the fewest bytes
  double kbps = 0.0;       // > 0: the smallest max error whose stream fits this rate (kbit/s)
  // Search the key-frame tolerance too (a share of max_error); predictive mode only.
  bool search_key_frames = true;
  // Search prediction order 2 beside 1.
  bool search_prediction_order = true;
};

// What one evaluation measured.
struct BbaRatePoint {
  double kbps = 0.0;       // of the whole stream
  double max_error = 0.0;  // max world joint error (DESIGN.md §4)
};

using BbaRateEvaluator = std::function<Result<BbaRatePoint>(const BbaEncodeSettings&)>;

struct BbaRateSearchResult {
  BbaEncodeSettings settings;  // the chosen settings (base settings with the searched knobs)
  BbaRatePoint point;          // what they reached
  bool met = false;            // the target was reached
  size_t evaluations = 0;
};

// Validate() then Run(), like the other scene jobs.
struct BbaRateSearchJob {
  BbaEncodeSettings base;  // every knob not searched is kept as given
  BbaRateTarget target;
  BbaRateEvaluator evaluate;
  // Bisection steps over log2(step scale) in [min_log2_scale, max_log2_scale].
  int iterations = 10;
  double min_log2_scale = -8.0;
  double max_log2_scale = 12.0;

  Status Validate() const;
  Result<BbaRateSearchResult> Run() const;
};

}  // namespace bonestream::scene
