#pragma once
// The one result vocabulary of the swarmsight libraries.
//
// Each library keeps its own outcome enum, because its reasons are what its
// drop counters count (`UpdateOutcome::kGated`, `PoseLookupOutcome::kTooOld`,
// `InsertError::kBadPose`, …). Two rules make them one vocabulary:
//   * the success value of every outcome enum is called `kOk` (an enum with
//     more than one success, such as PoseInsertOutcome's kReplaced, says so by
//     an overload `bool succeeded(E)` next to the enum);
//   * every outcome enum has `const char* to_string(E)` next to it (found by
//     argument-dependent lookup), giving a stable snake_case name.
// `common::Status` carries any of them across a library boundary: ok, or a
// reason (that snake_case name, usable as a drop-counter key as it is) plus a
// detail for the log. It is what a function returns when the caller only
// needs "did it work, and if not why" rather than the library's own enum.
//
//   common::Status s = filter.update(m).outcome;   // from any outcome enum
//   if (!s.ok()) drop(s);                           // counts s.reason(), logs s.message()
//   return common::Status::error("stale_state", "t = 3.2 s, newest 4.0 s");
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>

namespace swarmsight::common {

/// Default success test of an outcome enum: the value named kOk. Overload
/// `succeeded(E)` in E's namespace for an enum with more than one success.
template <class E, std::enable_if_t<std::is_enum_v<E>, int> = 0>
constexpr bool succeeded(E e) {
  return e == E::kOk;
}

class Status {
 public:
  /// Ok.
  Status() = default;

  /// From a library's outcome enum: ok when it succeeded, else its
  /// to_string() name as the reason.
  template <class E, std::enable_if_t<std::is_enum_v<E>, int> = 0>
  Status(E outcome, std::string detail = {})  // NOLINT(google-explicit-constructor): meant to convert
      : ok_(is_success(outcome)), reason_(ok_ ? "" : to_string(outcome)), detail_(std::move(detail)) {}

  /// `reason`: a stable snake_case name (a static string: drop counters keep it).
  static Status error(const char* reason, std::string detail = {}) {
    Status s;
    s.ok_ = false;
    s.reason_ = (reason != nullptr && *reason != '\0') ? reason : "error";
    s.detail_ = std::move(detail);
    return s;
  }

  bool ok() const { return ok_; }
  explicit operator bool() const { return ok_; }
  /// "" when ok; else the snake_case reason.
  const char* reason() const { return reason_; }
  const std::string& detail() const { return detail_; }
  /// "ok", or "reason" or "reason: detail" (for logs and exceptions).
  std::string message() const {
    if (ok_) return "ok";
    return detail_.empty() ? std::string(reason_) : std::string(reason_) + ": " + detail_;
  }
  /// The same status with `context` put in front of the detail ("frame 12: " …).
  Status with_context(std::string_view context) const {
    Status s = *this;
    if (!s.ok_) s.detail_ = s.detail_.empty() ? std::string(context) : std::string(context) + ": " + s.detail_;
    return s;
  }

  friend bool operator==(const Status& a, const Status& b) {
    return a.ok_ == b.ok_ && std::string_view(a.reason_) == std::string_view(b.reason_);
  }
  friend bool operator!=(const Status& a, const Status& b) { return !(a == b); }

 private:
  template <class E>
  static constexpr bool is_success(E e) {
    using common::succeeded;  // the default; an overload in E's namespace wins by ADL
    return succeeded(e);
  }

  bool ok_ = true;
  const char* reason_ = "";
  std::string detail_;
};

}  // namespace swarmsight::common
