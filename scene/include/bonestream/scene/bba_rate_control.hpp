// Error- and rate-targeted BBA encoding (SPEC.md §7.2): searches the encoder settings (the
// step scale, the prediction order, the key-frame tolerance) for the fewest bytes whose max
// joint error meets a target, or the smallest max error within a bit rate. The search is
// independent of how a setting is evaluated: the caller passes an evaluator that encodes,
// decodes with the real decoder and measures (the tools pass their encode job), so a live
// embedder can search on a sample of its capture.
#pragma once

#include <cstddef>
#include <functional>
#include <vector>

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
  // Mean bits of an intra and of a predicted access unit (0 when there is none): what the
  // intra refresh by rate (BbaIntraRefresh) sizes the period from.
  double intra_unit_bits = 0.0;
  double predicted_unit_bits = 0.0;
};

// Intra refresh sized by rate and time (SPEC.md §7.2): the intra period is the shortest one
// whose intra units are at most `intra_share` of the access units' bits, between one second
// and `max_seconds` (the cap on seek and join latency: a seek decodes from the intra frame
// before it, a receiver joining a live stream waits for the next one).
struct BbaIntraRefresh {
  bool enabled = false;
  double frame_rate = 0.0;    // of the clip (frames per second)
  double max_seconds = 10.0;  // >= 1
  double intra_share = 0.02;  // in (0, 1)
};

// The period (frames) of BbaIntraRefresh from one encode's mean unit sizes:
// P = 1 + ceil(I (1 - share) / (share p)), clamped to [round(fps), round(fps * max_seconds)]
// (at least 1). Without a predicted unit (p = 0): the cap.
int AutoIntraPeriod(const BbaIntraRefresh& refresh, double intra_unit_bits, double predicted_unit_bits);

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
  // After the search: the intra period re-sized by rate (the best candidate searched again
  // with the period AutoIntraPeriod gives; kept when it is better). Off: the base's period.
  BbaIntraRefresh intra_refresh;
  // Error target only, after the search: per-bone refinement by measured error (SPEC.md
  // §7.2). For each listed bone (skeleton indices) in turn, one more step shift
  // (settings.bone_step_shift_delta + 1); kept when the max error stays within the target
  // and the stream gets smaller. `refine_passes` rounds over the list (one full encode per try).
  std::vector<size_t> refine_bones;
  size_t bone_count = 0;  // size of settings.bone_step_shift_delta when refining
  int refine_passes = 2;

  Status Validate() const;
  Result<BbaRateSearchResult> Run() const;
};

}  // namespace bonestream::scene
