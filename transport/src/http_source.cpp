#include "bonestream/transport/http_source.hpp"

#include <curl/curl.h>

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

}  // namespace

Status HttpGet(const std::string& url, const std::function<Status(const uint8_t*, size_t)>& sink, long timeout_s) {
  static std::once_flag once;
  std::call_once(once, [] { curl_global_init(CURL_GLOBAL_DEFAULT); });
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

}  // namespace bonestream::transport
