#include "rate_search.hpp"

#include <cmath>
#include <cstdlib>

namespace bonestream::tools {

Result<double> ParseMaxError(const std::string& text, double height) {
  const bool percent = !text.empty() && text.back() == '%';
  const std::string number = percent ? text.substr(0, text.size() - 1) : text;
  char* end = nullptr;
  const double v = std::strtod(number.c_str(), &end);
  if (number.empty() || end != number.c_str() + number.size() || !std::isfinite(v) || !(v > 0)) {
    return MakeError(ErrorCode::kInvalidArgument,
                     "--max-error must be a positive number of model units or a percentage of the skeleton height (e.g. 0.01 or 0.05%), got '" +
                         text + "'");
  }
  return percent ? v / 100.0 * height : v;
}

void UnitBits(const codec::BbaFile& file, double* intra_bits, double* predicted_bits) {
  double bits[2] = {0, 0};
  size_t count[2] = {0, 0};
  for (const auto& u : file.units) {
    bits[u.intra] += 8.0 * static_cast<double>(u.bytes.size());
    ++count[u.intra];
  }
  *intra_bits = count[1] ? bits[1] / static_cast<double>(count[1]) : 0.0;
  *predicted_bits = count[0] ? bits[0] / static_cast<double>(count[0]) : 0.0;
}

Result<RateSearchOutcome> SearchEncodeSettings(const SkeletalClip& clip, const BbaEncodeSettings& base, const RateSearchRequest& request) {
  RateSearchOutcome out;
  scene::BbaRateSearchJob job;
  job.base = base;
  if (!request.max_error.empty()) {
    BS_ASSIGN_OR_RETURN(out.target_error, ParseMaxError(request.max_error, clip.skeleton.Height()));
    job.target.max_error = out.target_error;
  }
  job.target.kbps = request.kbps;
  job.target.search_key_frames = request.search_key_frames;
  job.target.search_prediction_order = request.search_prediction_order;
  if (request.auto_intra_period) {
    job.intra_refresh.enabled = true;
    job.intra_refresh.frame_rate = 1.0 / clip.motion.frame_time;
    job.intra_refresh.max_seconds = request.max_intra_seconds;
  }
  if (request.refine_bones && job.target.max_error > 0) {
    // the bones whose lever classes are animated (the shift acts on those only)
    constexpr codec::BoneMask kLever = codec::BoneMask{(1u << codec::kRa) | (1u << codec::kRb) | (1u << codec::kRc) | (1u << codec::kSx) |
                                                       (1u << codec::kSy) | (1u << codec::kSz) | (1u << codec::kSoAngle)};
    job.bone_count = clip.skeleton.bones.size();
    for (size_t b = 0; b < clip.skeleton.bones.size(); ++b)
      if (clip.skeleton.bones[b].animated & kLever) job.refine_bones.push_back(b);
  }
  // The evaluator keeps the encode the job will choose: the best feasible point by the
  // job's own rule (error target: the fewest kbit/s; rate target: the smallest max error;
  // the first of equals), so the tool writes it without encoding again.
  const bool by_error = job.target.max_error > 0;
  std::optional<BbaEncodeReport>& kept = out.report;
  job.evaluate = [&](const BbaEncodeSettings& s) -> Result<scene::BbaRatePoint> {
    BS_ASSIGN_OR_RETURN(BbaEncodeReport r, EncodeClipToBba(clip, s));
    scene::BbaRatePoint p{r.kbps, r.error.max_err};
    UnitBits(r.file, &p.intra_unit_bits, &p.predicted_unit_bits);
    const bool feasible = by_error ? p.max_error <= job.target.max_error : p.kbps <= job.target.kbps;
    if (feasible && (!kept || (by_error ? p.kbps < kept->kbps : p.max_error < kept->error.max_err))) kept = std::move(r);
    return p;
  };
  BS_ASSIGN_OR_RETURN(out.result, job.Run());
  // the job's choice is the kept encode (same rule); anything else is not kept
  if (!out.result.met || !kept || kept->kbps != out.result.point.kbps || kept->error.max_err != out.result.point.max_error) kept.reset();
  return out;
}

}  // namespace bonestream::tools
