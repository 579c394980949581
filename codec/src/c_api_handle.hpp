// Internal: what every C API handle shares (codec/src/c_api_*.cpp): a lock for its calls,
// the message of its last error, and entry-point wrappers that turn every C++ exception
// into a status so that none crosses into C.
#pragma once

#include <exception>
#include <mutex>
#include <new>
#include <string>
#include <utility>

#include "bonestream/bonestream.h"
#include "bonestream/codec/status.hpp"

namespace bonestream::capi {

using bonestream::Error;
using bonestream::ErrorCode;

inline bs_status StatusOf(ErrorCode code) {
  switch (code) {
    case ErrorCode::kInvalidArgument: return BS_ERR_INVALID_ARGUMENT;
    case ErrorCode::kParse: return BS_ERR_PARSE;
    case ErrorCode::kTruncated: return BS_ERR_TRUNCATED;
    case ErrorCode::kCorrupt: return BS_ERR_CORRUPT;
    case ErrorCode::kOutOfRange: return BS_ERR_OUT_OF_RANGE;
    case ErrorCode::kUnsupported: return BS_ERR_UNSUPPORTED;
    case ErrorCode::kLimit: return BS_ERR_LIMIT;
    case ErrorCode::kIo: return BS_ERR_IO;
  }
  return BS_ERR_INTERNAL;
}

// What every handle has: a lock for its calls and the message of its last error.
struct HandleBase {
  mutable std::mutex mu;
  std::string error;
  bs_status Fail(const Error& e) {
    error = e.message;
    return StatusOf(e.code);
  }
  bs_status Fail(bs_status s, std::string message) {
    error = std::move(message);
    return s;
  }
};

// Runs fn() under the handle's lock with every exception turned into a status.
template <typename H, typename Fn>
bs_status Call(H* h, Fn&& fn) {
  if (h == nullptr) return BS_ERR_INVALID_ARGUMENT;
  std::lock_guard<std::mutex> lock(h->mu);
  try {
    h->error.clear();
    return fn(*h);
  } catch (const std::bad_alloc&) {
    h->error = "out of memory";
    return BS_ERR_NO_MEMORY;
  } catch (const std::exception& e) {
    h->error = std::string("internal error: ") + e.what();
    return BS_ERR_INTERNAL;
  } catch (...) {
    h->error = "internal error";
    return BS_ERR_INTERNAL;
  }
}

// Call for a body that returns a Status (or a Result): its error becomes the handle's last
// error and the call's status.
template <typename H, typename Fn>
bs_status CallStatus(H* h, Fn&& fn) {
  return Call(h, [&](H& x) {
    const auto st = fn(x);
    return st.ok() ? BS_OK : x.Fail(st.error());
  });
}

// Call for a body that cannot fail (returns nothing): BS_OK unless it throws.
template <typename H, typename Fn>
bs_status CallVoid(H* h, Fn&& fn) {
  return Call(h, [&](H& x) {
    fn(x);
    return BS_OK;
  });
}

// A copy of a handle made under its lock (the *_clone entry points).
template <typename H>
bs_status Clone(const H* h, H** out) {
  if (h == nullptr) return BS_ERR_INVALID_ARGUMENT;
  std::lock_guard<std::mutex> lock(h->mu);
  return Create(out, *h);
}

// A value read from a handle under its lock (0 / default for a null handle).
template <typename H, typename Fn>
auto Get(const H* h, Fn&& fn) -> decltype(fn(*h)) {
  if (h == nullptr) return {};
  std::lock_guard<std::mutex> lock(h->mu);
  return fn(*h);
}

// The handle's last error message ("null handle" for NULL).
template <typename H>
const char* LastError(const H* h) {
  if (h == nullptr) return "null handle";
  std::lock_guard<std::mutex> lock(h->mu);
  return h->error.c_str();
}

// Creates a handle; exceptions (out of memory) become a status.
template <typename H, typename... Args>
bs_status Create(H** out, Args&&... args) {
  if (out == nullptr) return BS_ERR_INVALID_ARGUMENT;
  *out = nullptr;
  try {
    *out = new H(std::forward<Args>(args)...);
    return BS_OK;
  } catch (const std::bad_alloc&) {
    return BS_ERR_NO_MEMORY;
  } catch (...) {
    return BS_ERR_INTERNAL;
  }
}

}  // namespace bonestream::capi
