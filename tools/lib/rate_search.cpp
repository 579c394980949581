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
  job.evaluate = [&clip](const BbaEncodeSettings& s) -> Result<scene::BbaRatePoint> {
    BS_ASSIGN_OR_RETURN(BbaEncodeReport r, EncodeClipToBba(clip, s));
    return scene::BbaRatePoint{r.kbps, r.error.max_err};
  };
  BS_ASSIGN_OR_RETURN(out.result, job.Run());
  return out;
}

}  // namespace bonestream::tools
