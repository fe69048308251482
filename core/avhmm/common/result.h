// Status and Result<T>: how fallible core calls report failure without C++ exceptions.
//
// The core is built with -fno-exceptions (it keeps the wasm module small and makes every
// failure explicit). A failing call returns a Status whose message names the input and
// what was expected, e.g. "mfcc: sample_rate_hz 4000 is below twice high_freq_hz 5512.5";
// the CLI turns it into a message and an exit code, the wasm wrapper into a JS Error.
#pragma once

#include <cassert>
#include <optional>
#include <string>
#include <utility>

namespace avhmm {

class [[nodiscard]] Status {
 public:
  static Status Ok() { return Status(); }
  static Status Error(std::string message) { return Status(std::move(message)); }

  bool ok() const { return !message_.has_value(); }
  // Empty for an OK status.
  const std::string& message() const {
    static const std::string kEmpty;
    return message_ ? *message_ : kEmpty;
  }

 private:
  Status() = default;
  explicit Status(std::string message) : message_(std::move(message)) {}
  std::optional<std::string> message_;
};

// A value or the Status that explains why there is none.
template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : value_(std::move(value)), status_(Status::Ok()) {}  // NOLINT: implicit by design
  Result(Status error) : status_(std::move(error)) { assert(!status_.ok()); }  // NOLINT

  bool ok() const { return value_.has_value(); }
  const Status& status() const { return status_; }
  const std::string& message() const { return status_.message(); }

  const T& value() const& { assert(ok()); return *value_; }
  T& value() & { assert(ok()); return *value_; }
  T&& value() && { assert(ok()); return std::move(*value_); }
  const T& operator*() const& { return value(); }
  T& operator*() & { return value(); }
  const T* operator->() const { return &value(); }
  T* operator->() { return &value(); }

 private:
  std::optional<T> value_;
  Status status_;
};

}  // namespace avhmm

// Propagates a failed Status from an expression returning Status.
#define AVHMM_RETURN_IF_ERROR(expr)            \
  do {                                         \
    ::avhmm::Status avhmm_status_ = (expr);    \
    if (!avhmm_status_.ok()) return avhmm_status_; \
  } while (0)

// AVHMM_ASSIGN(lhs, expr): evaluates the Result `expr`; on failure returns its Status from the
// enclosing function (which must return Status or a Result), else moves its value into lhs.
#define AVHMM_ASSIGN(lhs, expr)                   \
  do {                                            \
    auto avhmm_r_ = (expr);                       \
    if (!avhmm_r_.ok()) return avhmm_r_.status(); \
    lhs = std::move(*avhmm_r_);                   \
  } while (0)
