// Error reporting for every bonestream module: errors are returned, never printed or thrown.
//
// `Status` is success or an `Error`; `Result<T>` is a value or an `Error` (an expected-like
// type; C++20 has no std::expected). An Error's message names where the problem is (file and
// line, frame, or bit offset) and what was expected, so a tool can print it as it is.
#pragma once

#include <cassert>
#include <optional>
#include <string>
#include <utility>
#include <variant>

namespace bonestream {

enum class ErrorCode {
  kInvalidArgument,  // the caller passed something unusable (options, sizes)
  kParse,            // malformed text input (BVH, .bap, scene text, JSON)
  kTruncated,        // a stream or file ended before a complete syntax element
  kCorrupt,          // a stream's content is inconsistent (bad code, impossible value)
  kOutOfRange,       // a value does not fit the format (ID > 1023, count > 63, range overflow)
  kUnsupported,      // valid but not implemented by this decoder (e.g. a future version)
  kLimit,            // a resource cap was hit (a declared size beyond the format's limits)
  kIo,               // the operating system refused a read or write
};

const char* ErrorCodeName(ErrorCode code);

struct Error {
  ErrorCode code = ErrorCode::kInvalidArgument;
  std::string message;

  // "truncated: frame 12: ..." — the code's name, then the message.
  std::string ToString() const;
};

inline Error MakeError(ErrorCode code, std::string message) { return Error{code, std::move(message)}; }

class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(Error error) : error_(std::move(error)) {}  // NOLINT: implicit by design
  static Status Ok() { return Status(); }

  bool ok() const { return !error_.has_value(); }
  explicit operator bool() const { return ok(); }
  const Error& error() const {
    assert(error_);
    return *error_;
  }
  // Prefixes the message with context ("file.bvh: "), keeping the code.
  Status WithContext(const std::string& context) const {
    if (ok()) return *this;
    return Error{error_->code, context + error_->message};
  }

 private:
  std::optional<Error> error_;
};

template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::move(value)) {}          // NOLINT: implicit by design
  Result(Error error) : v_(std::move(error)) {}      // NOLINT: implicit by design
  Result(Status status) : v_(status.error()) { assert(!status.ok()); }  // NOLINT

  bool ok() const { return std::holds_alternative<T>(v_); }
  explicit operator bool() const { return ok(); }
  const Error& error() const {
    assert(!ok());
    return std::get<Error>(v_);
  }
  Status status() const { return ok() ? Status() : Status(error()); }

  T& value() & {
    assert(ok());
    return std::get<T>(v_);
  }
  const T& value() const& {
    assert(ok());
    return std::get<T>(v_);
  }
  T&& value() && {
    assert(ok());
    return std::get<T>(std::move(v_));
  }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }

 private:
  std::variant<T, Error> v_;
};

}  // namespace bonestream

// Propagates a failed Status (or Result) from the enclosing function.
#define BS_RETURN_IF_ERROR(expr)                    \
  do {                                              \
    auto bs_status_ = (expr);                       \
    if (!bs_status_.ok()) return bs_status_.error(); \
  } while (0)

#define BS_CONCAT_INNER_(a, b) a##b
#define BS_CONCAT_(a, b) BS_CONCAT_INNER_(a, b)
// BS_ASSIGN_OR_RETURN(auto x, MakeX()); — binds the value or propagates the error.
#define BS_ASSIGN_OR_RETURN(lhs, expr) BS_ASSIGN_OR_RETURN_IMPL_(BS_CONCAT_(bs_result_, __LINE__), lhs, expr)
#define BS_ASSIGN_OR_RETURN_IMPL_(tmp, lhs, expr) \
  auto tmp = (expr);                              \
  if (!tmp.ok()) return tmp.error();              \
  lhs = std::move(tmp).value()
