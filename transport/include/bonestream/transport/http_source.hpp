// An HTTP(S) GET through libcurl whose body is handed over chunk by chunk as it arrives (a
// .bba served by nginx or any web server goes straight into the codec's BbaDemuxer). Later
// transports plug in here: range requests for the trailing index (SPEC.md §2.5) and, once
// segments exist, a DASH segment fetcher feeding the MP4 demuxer. Errors name the URL.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>

#include "bonestream/codec/status.hpp"

namespace bonestream::transport {

inline bool IsHttpUrl(const std::string& s) { return s.rfind("http://", 0) == 0 || s.rfind("https://", 0) == 0; }

// GETs `url` (redirects followed) and calls `sink` for every chunk of the body; a sink error
// stops the transfer and is returned. An HTTP status >= 400 is an error (kIo).
Status HttpGet(const std::string& url, const std::function<Status(const uint8_t*, size_t)>& sink, long timeout_s = 60);

}  // namespace bonestream::transport
