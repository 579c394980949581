// HTTP(S) through libcurl: a GET whose body is handed over chunk by chunk as it arrives (a
// .bba served by nginx or any web server goes straight into the codec's BbaDemuxer), and a
// GET of a whole body or of a byte range that tells the status code apart (a DASH receiver
// waits on a 404 for a segment not written yet; the trailing index of a .bba, SPEC.md §2.5,
// is read with ranges). Errors name the URL.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "bonestream/codec/status.hpp"

namespace bonestream::transport {

inline bool IsHttpUrl(const std::string& s) { return s.rfind("http://", 0) == 0 || s.rfind("https://", 0) == 0; }

// GETs `url` (redirects followed) and calls `sink` for every chunk of the body; a sink error
// stops the transfer and is returned. An HTTP status >= 400 is an error (kIo).
Status HttpGet(const std::string& url, const std::function<Status(const uint8_t*, size_t)>& sink, long timeout_s = 60);

// A byte range: from `offset`, `length` bytes (0: to the end); suffix: the last `length`
// bytes (RFC 9110 "bytes=-N").
struct HttpRange {
  uint64_t offset = 0;
  uint64_t length = 0;
  bool suffix = false;
};

struct HttpResponse {
  long status = 0;               // 200, 206, 404, ...
  std::vector<uint8_t> body;     // empty for statuses >= 400
  uint64_t total_size = 0;       // 206: the size after '/' in Content-Range (0: unknown)
  uint64_t wire_bytes = 0;       // header + body bytes received (what the connection carried)
};

// GETs `url` (or a range of it). Transport failures (no connection, timeout) are errors;
// any HTTP status comes back in the response (the caller decides what a 404 means).
Result<HttpResponse> HttpFetch(const std::string& url, const HttpRange* range = nullptr, long timeout_s = 30);

}  // namespace bonestream::transport
