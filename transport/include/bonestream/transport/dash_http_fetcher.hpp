// A DashFetcher over HTTP (libcurl, http_source.hpp): names are resolved against the MPD's
// URL (its folder); 404 and 410 are "not found", any other status >= 400 an error naming the
// URL. The connection is kept open between requests (one libcurl handle per thread).
#pragma once

#include <string>

#include "bonestream/transport/dash_live_receiver.hpp"

namespace bonestream::transport {

class HttpDashFetcher : public DashFetcher {
 public:
  // `mpd_url`: http://HOST:PORT/PATH/live.mpd
  explicit HttpDashFetcher(const std::string& mpd_url);
  Result<std::vector<uint8_t>> Fetch(const std::string& name, bool* found) override;
  uint64_t wire_bytes() const override { return wire_bytes_; }
  const std::string& base() const { return base_; }
  std::string mpd_name() const { return mpd_name_; }

 private:
  std::string base_, mpd_name_;
  uint64_t wire_bytes_ = 0;
};

}  // namespace bonestream::transport
