#include "bonestream/transport/dash_http_fetcher.hpp"

#include "bonestream/transport/http_source.hpp"

namespace bonestream::transport {

HttpDashFetcher::HttpDashFetcher(const std::string& mpd_url) {
  const size_t slash = mpd_url.rfind('/');
  base_ = mpd_url.substr(0, slash + 1);
  mpd_name_ = mpd_url.substr(slash + 1);
}

Result<std::vector<uint8_t>> HttpDashFetcher::Fetch(const std::string& name, bool* found) {
  const std::string url = name.find("://") != std::string::npos ? name : base_ + name;
  BS_ASSIGN_OR_RETURN(HttpResponse r, HttpFetch(url));
  wire_bytes_ += r.wire_bytes;
  *found = r.status < 400;
  if (r.status == 404 || r.status == 410) return std::vector<uint8_t>{};
  if (r.status >= 400) return MakeError(ErrorCode::kIo, url + ": HTTP " + std::to_string(r.status));
  return std::move(r.body);
}

}  // namespace bonestream::transport
