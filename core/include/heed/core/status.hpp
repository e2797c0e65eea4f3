#pragma once
// heed's one error convention (STYLE.md, after MCAP's C++ library): a function that can
// fail returns a [[nodiscard]] Status, or a Result<T> carrying a value or the reason
// there is none. The reason names what was wrong and where, so the caller can pass it
// on unchanged. Exceptions only where start-up cannot go on.
//
//   heed::Status save(const Path& p) {
//     if (!writable(p)) return heed::Error{"cannot write " + p.string()};
//     return {};
//   }
//   heed::Result<Config> load(const Path& p);   // return config; or return Error{...};
//   if (auto r = load(p); !r) std::cerr << r.message();
#include <cassert>
#include <string>
#include <utility>
#include <optional>

namespace heed {

// The failure itself: what went wrong and where. Converts to a failed Status or Result.
struct Error {
  std::string message;
};

class [[nodiscard]] Status {
 public:
  Status() = default;  // success
  Status(Error e) : failed_(true), message_(std::move(e.message)) {}  // NOLINT: implicit by design

  [[nodiscard]] bool ok() const { return !failed_; }
  explicit operator bool() const { return ok(); }
  // The reason; empty on success.
  [[nodiscard]] const std::string& message() const { return message_; }

 private:
  bool failed_ = false;
  std::string message_;
};

template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : value_(std::move(value)) {}            // NOLINT: implicit by design
  Result(Error e) : message_(std::move(e.message)) {}      // NOLINT: implicit by design
  // A failed Status carried on; a successful one cannot make a Result.
  Result(const Status& s) : message_(s.message()) { assert(!s.ok()); }

  [[nodiscard]] bool ok() const { return value_.has_value(); }
  explicit operator bool() const { return ok(); }

  [[nodiscard]] T& value() & { assert(ok()); return *value_; }
  [[nodiscard]] const T& value() const& { assert(ok()); return *value_; }
  [[nodiscard]] T&& value() && { assert(ok()); return std::move(*value_); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }

  // The reason; empty on success.
  [[nodiscard]] const std::string& message() const { return message_; }
  // The outcome without the value.
  [[nodiscard]] Status status() const { return ok() ? Status{} : Status{Error{message_}}; }

 private:
  std::optional<T> value_;
  std::string message_;
};

}  // namespace heed
