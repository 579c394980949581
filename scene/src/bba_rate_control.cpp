// Error- and rate-targeted encoding: bisection on the step scale per candidate (prediction
// order, key-frame share), keeping the cheapest (or most exact) candidate that meets the
// target. SPEC.md §7.2.
#include "bonestream/scene/bba_rate_control.hpp"

#include <algorithm>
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
  if (intra_refresh.enabled && (!(intra_refresh.frame_rate > 0) || !(intra_refresh.max_seconds >= 1) ||
                                !(intra_refresh.intra_share > 0 && intra_refresh.intra_share < 1))) {
    return MakeError(ErrorCode::kInvalidArgument, "rate search: intra refresh needs a frame rate, a cap of at least 1 s and a share in (0, 1)");
  }
  if (refine_passes < 0 || refine_passes > 16) return MakeError(ErrorCode::kInvalidArgument, "rate search: 0..16 refinement passes");
  for (size_t b : refine_bones)
    if (b >= bone_count) return MakeError(ErrorCode::kInvalidArgument, "rate search: a refined bone beyond the bone count");
  if (base.quant == 0) return MakeError(ErrorCode::kInvalidArgument, "rate search: Q 0 is lossless; a target needs Q >= 1");
  return Status::Ok();
}

int AutoIntraPeriod(const BbaIntraRefresh& refresh, double intra_unit_bits, double predicted_unit_bits) {
  const double fps = refresh.frame_rate > 0 ? refresh.frame_rate : 1.0;
  const double lo = std::max(1.0, std::round(fps));
  const double hi = std::max(lo, std::round(fps * std::max(1.0, refresh.max_seconds)));
  if (!(predicted_unit_bits > 0) || !(refresh.intra_share > 0 && refresh.intra_share < 1)) return static_cast<int>(hi);
  const double need = 1.0 + std::ceil(intra_unit_bits * (1.0 - refresh.intra_share) / (refresh.intra_share * predicted_unit_bits));
  return static_cast<int>(std::clamp(need, lo, hi));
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
  auto offer = [&](const BbaEncodeSettings& s, const BbaRatePoint& p) {
    if (!feasible(p) || !better(p)) return false;
    best.settings = s;
    best.point = p;
    have_best = true;
    return true;
  };

  // Bisection over the step scale of one candidate (every other knob as in `s0`) in
  // [lo, hi] (log2 of the scale relative to the base's), `steps` halvings.
  auto bisect_in = [&](const BbaEncodeSettings& s0, double lo, double hi, int steps) -> Status {
    BbaEncodeSettings s = s0;
    auto at = [&](double log2_scale) -> Result<BbaRatePoint> {
      s.step_scale = base.step_scale * std::exp2(log2_scale);
      ++evaluations;
      return evaluate(s);
    };
    // Feasibility grows with the scale for a rate target and shrinks for an error
    // target: bisect for the largest feasible scale (error) or the smallest (rate).
    BS_ASSIGN_OR_RETURN(BbaRatePoint p_lo, at(by_error ? lo : hi));
    if (!feasible(p_lo)) return Status::Ok();  // not even the finest (coarsest) steps reach it
    double good = by_error ? lo : hi;
    BbaRatePoint good_point = p_lo;
    for (int i = 0; i < steps; ++i) {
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
    s.step_scale = base.step_scale * std::exp2(good);
    offer(s, good_point);
    return Status::Ok();
  };
  // The whole interval, `iterations` halvings: points on the grid of
  // delta = (max - min) / 2^iterations. Once a best exists, a candidate is first searched in a
  // bracket of +-2^m delta around the best's scale (m = min(5, iterations - 1)), which holds
  // the same grid points: the far end (the side the target is not met at) is measured first,
  // and only when the target is met there too does the search take the whole interval. With
  // a boundary inside the bracket, m + 1 halvings reach the same resolution: 2 + m + 1
  // evaluations instead of 1 + iterations (SPEC.md §7.2, "Search cost").
  const double grid = (max_log2_scale - min_log2_scale) / std::exp2(iterations);
  auto bisect = [&](const BbaEncodeSettings& s0) -> Status {
    if (have_best && iterations >= 2) {
      const int m = std::min(5, iterations - 1);
      const double centre = std::log2(best.settings.step_scale / base.step_scale);
      const double lo = centre - std::exp2(m) * grid, hi = centre + std::exp2(m) * grid;
      if (lo >= min_log2_scale && hi <= max_log2_scale) {
        BbaEncodeSettings s = s0;
        s.step_scale = base.step_scale * std::exp2(by_error ? hi : lo);
        ++evaluations;
        BS_ASSIGN_OR_RETURN(BbaRatePoint far, evaluate(s));
        offer(s, far);
        if (!feasible(far)) return bisect_in(s0, lo, hi, m + 1);
      }
    }
    return bisect_in(s0, min_log2_scale, max_log2_scale, iterations);
  };

  std::vector<int> orders = {base.prediction_order};
  if (target.search_prediction_order && base.mode == codec::BbaCodingMode::kPredictive)
    orders = {1, 2};
  std::vector<double> key_shares = {-1.0};  // -1: the base's own tolerance
  // > 1: the whole target as the tolerance, key frames chosen on the decoded motion
  if (by_error && target.search_key_frames && base.mode == codec::BbaCodingMode::kPredictive)
    key_shares = {0.0, 0.25, 0.5, 0.625, 0.75, 2.0};

  for (int order : orders) {
    for (double share : key_shares) {
      BbaEncodeSettings s = base;
      s.prediction_order = order;
      if (share >= 0) s.keyframe_tolerance = std::min(share, 1.0) * target.max_error;
      if (share > 1) s.keyframes_on_decoded = true;
      BS_RETURN_IF_ERROR(bisect(s));
    }
  }
  // Intra refresh by rate: the best candidate again at the period its unit sizes call for.
  if (have_best && intra_refresh.enabled) {
    const int period = AutoIntraPeriod(intra_refresh, best.point.intra_unit_bits, best.point.predicted_unit_bits);
    const int current = best.settings.intra_period >= 0 ? best.settings.intra_period
                                                        : static_cast<int>(std::max(1.0, std::round(intra_refresh.frame_rate)));
    if (period != current) {
      BbaEncodeSettings s = best.settings;
      s.intra_period = period;
      s.step_scale = base.step_scale;
      BS_RETURN_IF_ERROR(bisect(s));
    }
  }
  // Per-bone refinement by measured error: coarsen one bone more while the target holds.
  // Pass 1 tries every listed bone; a later pass only the bones the previous pass coarsened
  // (coarsening other bones only adds error, so a bone refused once stays refused).
  if (have_best && by_error && !refine_bones.empty()) {
    std::vector<size_t> trying = refine_bones;
    for (int pass = 0; pass < refine_passes && !trying.empty(); ++pass) {
      std::vector<size_t> taken;
      for (size_t b : trying) {
        BbaEncodeSettings s = best.settings;
        s.bone_step_shift_delta.resize(bone_count, 0);
        if (b >= s.bone_step_shift_delta.size() || s.bone_step_shift_delta[b] >= codec::kMaxBoneStepShift) continue;
        ++s.bone_step_shift_delta[b];
        ++evaluations;
        BS_ASSIGN_OR_RETURN(BbaRatePoint p, evaluate(s));
        if (offer(s, p)) taken.push_back(b);
      }
      trying = std::move(taken);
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
