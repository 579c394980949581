#include "bonestream/transport/http_source.hpp"

#include <curl/curl.h>

#include <cstdlib>
#include <cstring>
#include <memory>
#include <mutex>

namespace bonestream::transport {
namespace {

struct Transfer {
  const std::function<Status(const uint8_t*, size_t)>* sink;
  Status status = Status::Ok();
};

size_t OnBody(char* data, size_t size, size_t n, void* user) {
  auto* t = static_cast<Transfer*>(user);
  t->status = (*t->sink)(reinterpret_cast<const uint8_t*>(data), size * n);
  return t->status.ok() ? size * n : 0;  // 0 aborts the transfer
}

void GlobalInit() {
  static std::once_flag once;
  std::call_once(once, [] { curl_global_init(CURL_GLOBAL_DEFAULT); });
}

size_t OnFetchBody(char* data, size_t size, size_t n, void* user) {
  auto* r = static_cast<HttpResponse*>(user);
  r->body.insert(r->body.end(), reinterpret_cast<const uint8_t*>(data), reinterpret_cast<const uint8_t*>(data) + size * n);
  return size * n;
}

// "Content-Range: bytes 0-13/5678": the total size.
size_t OnFetchHeader(char* data, size_t size, size_t n, void* user) {
  auto* r = static_cast<HttpResponse*>(user);
  const std::string line(data, size * n);
  if (line.size() > 14 && strncasecmp(line.c_str(), "content-range:", 14) == 0) {
    const size_t slash = line.find('/');
    if (slash != std::string::npos) r->total_size = std::strtoull(line.c_str() + slash + 1, nullptr, 10);
  }
  return size * n;
}

}  // namespace

Status HttpGet(const std::string& url, const std::function<Status(const uint8_t*, size_t)>& sink, long timeout_s) {
  GlobalInit();
  std::unique_ptr<CURL, void (*)(CURL*)> curl(curl_easy_init(), curl_easy_cleanup);
  if (!curl) return MakeError(ErrorCode::kIo, url + ": cannot start libcurl");
  Transfer t{&sink};
  char error[CURL_ERROR_SIZE] = {0};
  curl_easy_setopt(curl.get(), CURLOPT_URL, url.c_str());
  curl_easy_setopt(curl.get(), CURLOPT_FOLLOWLOCATION, 1L);
  curl_easy_setopt(curl.get(), CURLOPT_TIMEOUT, timeout_s);
  curl_easy_setopt(curl.get(), CURLOPT_WRITEFUNCTION, &OnBody);
  curl_easy_setopt(curl.get(), CURLOPT_WRITEDATA, &t);
  curl_easy_setopt(curl.get(), CURLOPT_ERRORBUFFER, error);
  curl_easy_setopt(curl.get(), CURLOPT_FAILONERROR, 1L);
  const CURLcode rc = curl_easy_perform(curl.get());
  if (!t.status.ok()) return t.status;
  if (rc != CURLE_OK) return MakeError(ErrorCode::kIo, url + ": " + (error[0] ? std::string(error) : std::string(curl_easy_strerror(rc))));
  return Status::Ok();
}

Result<HttpResponse> HttpFetch(const std::string& url, const HttpRange* range, long timeout_s) {
  GlobalInit();
  // one handle per thread, reset between requests: libcurl keeps its connection open, so a
  // receiver polling segments reuses one TCP connection (HTTP keep-alive)
  thread_local std::unique_ptr<CURL, void (*)(CURL*)> curl(curl_easy_init(), curl_easy_cleanup);
  if (!curl) return MakeError(ErrorCode::kIo, url + ": cannot start libcurl");
  curl_easy_reset(curl.get());
  HttpResponse r;
  char error[CURL_ERROR_SIZE] = {0};
  std::string range_text;
  if (range) {
    if (range->suffix) range_text = "-" + std::to_string(range->length);
    else range_text = std::to_string(range->offset) + "-" + (range->length ? std::to_string(range->offset + range->length - 1) : "");
  }
  curl_easy_setopt(curl.get(), CURLOPT_URL, url.c_str());
  curl_easy_setopt(curl.get(), CURLOPT_FOLLOWLOCATION, 1L);
  curl_easy_setopt(curl.get(), CURLOPT_TIMEOUT, timeout_s);
  curl_easy_setopt(curl.get(), CURLOPT_WRITEFUNCTION, &OnFetchBody);
  curl_easy_setopt(curl.get(), CURLOPT_WRITEDATA, &r);
  curl_easy_setopt(curl.get(), CURLOPT_HEADERFUNCTION, &OnFetchHeader);
  curl_easy_setopt(curl.get(), CURLOPT_HEADERDATA, &r);
  curl_easy_setopt(curl.get(), CURLOPT_ERRORBUFFER, error);
  if (range) curl_easy_setopt(curl.get(), CURLOPT_RANGE, range_text.c_str());
  const CURLcode rc = curl_easy_perform(curl.get());
  if (rc != CURLE_OK) return MakeError(ErrorCode::kIo, url + ": " + (error[0] ? std::string(error) : std::string(curl_easy_strerror(rc))));
  curl_easy_getinfo(curl.get(), CURLINFO_RESPONSE_CODE, &r.status);
  curl_off_t header_bytes = 0, body_bytes = 0;
  long hb = 0;
  curl_easy_getinfo(curl.get(), CURLINFO_HEADER_SIZE, &hb);
  header_bytes = hb;
  curl_easy_getinfo(curl.get(), CURLINFO_SIZE_DOWNLOAD_T, &body_bytes);
  r.wire_bytes = static_cast<uint64_t>(header_bytes + body_bytes);
  if (r.status >= 400) r.body.clear();
  return r;
}

}  // namespace bonestream::transport
