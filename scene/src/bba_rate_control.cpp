// Error- and rate-targeted encoding: bisection on the step scale per candidate (prediction
// order, key-frame share), keeping the cheapest (or most exact) candidate that meets the
// target. SPEC.md §7.2.
#include "bonestream/scene/bba_rate_control.hpp"

#include <cmath>
#include <vector>

namespace bonestream::scene {

Status BbaRateSearchJob::Validate() const {
  if (!evaluate) return MakeError(ErrorCode::kInvalidArgument, "rate search: no evaluator");
  const bool by_error = target.max_error > 0, by_rate = target.kbps > 0;
  if (by_error == by_rate) {
    return MakeError(ErrorCode::kInvalidArgument, "rate search: give exactly one of a max error and a bit rate");
  }
  if (!std::isfinite(target.max_error) || !std::isfinite(target.kbps)) {
    return MakeError(ErrorCode::kInvalidArgument, "rate search: the target must be finite");
  }
  if (iterations < 1 || iterations > 40 || !(min_log2_scale < max_log2_scale)) {
    return MakeError(ErrorCode::kInvalidArgument, "rate search: 1..40 iterations over a non-empty scale interval");
  }
  if (base.quant == 0) return MakeError(ErrorCode::kInvalidArgument, "rate search: Q 0 is lossless; a target needs Q >= 1");
  return Status::Ok();
}

Result<BbaRateSearchResult> BbaRateSearchJob::Run() const {
  BS_RETURN_IF_ERROR(Validate());
  const bool by_error = target.max_error > 0;
  BbaRateSearchResult best;
  bool have_best = false;
  size_t evaluations = 0;
  // Is `p` within the target, and is it better than the best so far?
  auto feasible = [&](const BbaRatePoint& p) { return by_error ? p.max_error <= target.max_error : p.kbps <= target.kbps; };
  auto better = [&](const BbaRatePoint& p) {
    if (!have_best) return true;
    return by_error ? p.kbps < best.point.kbps : p.max_error < best.point.max_error;
  };

  std::vector<int> orders = {base.prediction_order};
  if (target.search_prediction_order && base.mode == codec::BbaCodingMode::kPredictive)
    orders = {1, 2};
  std::vector<double> key_shares = {-1.0};  // -1: the base's own tolerance
  if (by_error && target.search_key_frames && base.mode == codec::BbaCodingMode::kPredictive)
    key_shares = {0.0, 0.25, 0.5};

  for (int order : orders) {
    for (double share : key_shares) {
      BbaEncodeSettings s = base;
      s.prediction_order = order;
      if (share >= 0) s.keyframe_tolerance = share * target.max_error;
      auto at = [&](double log2_scale) -> Result<BbaRatePoint> {
        s.step_scale = base.step_scale * std::exp2(log2_scale);
        ++evaluations;
        return evaluate(s);
      };
      // Feasibility grows with the scale for a rate target and shrinks for an error
      // target: bisect for the largest feasible scale (error) or the smallest (rate).
      double lo = min_log2_scale, hi = max_log2_scale;
      BS_ASSIGN_OR_RETURN(BbaRatePoint p_lo, at(by_error ? lo : hi));
      if (!feasible(p_lo)) continue;  // not even the finest (coarsest) steps reach it
      double good = by_error ? lo : hi;
      BbaRatePoint good_point = p_lo;
      for (int i = 0; i < iterations; ++i) {
        const double mid = 0.5 * (lo + hi);
        BS_ASSIGN_OR_RETURN(BbaRatePoint p, at(mid));
        if (feasible(p) == by_error) {
          lo = mid;
        } else {
          hi = mid;
        }
        if (feasible(p)) {
          // error target: a larger scale that still meets it is cheaper (normally); rate
          // target: a smaller scale that still fits is more exact; keep the better point
          const bool improves = by_error ? p.kbps < good_point.kbps : p.max_error < good_point.max_error;
          if (improves) {
            good = mid;
            good_point = p;
          }
        }
      }
      if (better(good_point)) {
        best.settings = s;
        best.settings.step_scale = base.step_scale * std::exp2(good);
        best.point = good_point;
        have_best = true;
      }
    }
  }
  best.evaluations = evaluations;
  best.met = have_best;
  if (!have_best) {
    best.settings = base;
    best.settings.step_scale = base.step_scale * std::exp2(by_error ? min_log2_scale : max_log2_scale);
    BS_ASSIGN_OR_RETURN(best.point, evaluate(best.settings));
    best.evaluations = ++evaluations;
  }
  return best;
}

}  // namespace bonestream::scene
