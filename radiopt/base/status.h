// Status and StatusOr<T>: how errors cross radiopt's API.
//
// Every stage reports bad input, missing files and calls made in the wrong
// order through a Status (abseil-compatible names and codes); library code
// never exits the process, and CHECK is kept for broken invariants. Numerical
// outcomes such as "not converged" are not errors: they go in a stage's
// Summary.
//
//   StatusOr<Scene> scene = ReadGltfScene("room.glb");
//   if (!scene.ok()) { std::cerr << scene.status() << "\n"; return 1; }
//   Use(*scene);
//
// Thread safety: Status and StatusOr are values; const methods are safe to
// call concurrently.
#ifndef RADIOPT_BASE_STATUS_H_
#define RADIOPT_BASE_STATUS_H_

#include <cassert>
#include <optional>
#include <ostream>
#include <string>
#include <utility>

namespace radiopt {

// The subset of abseil's canonical codes that radiopt uses, with their
// documented meanings.
enum class StatusCode {
  kOk = 0,
  kCancelled = 1,           // The caller asked to stop (e.g. Ctrl-C).
  kInvalidArgument = 3,     // Bad input: a malformed file, a value out of range.
  kNotFound = 5,            // A file or a named entity does not exist.
  kFailedPrecondition = 9,  // Calls made in the wrong order.
  kOutOfRange = 11,         // An index or parameter past its valid range.
  kUnimplemented = 12,      // Valid input that radiopt does not support yet.
  kInternal = 13,           // A broken invariant inside radiopt.
  kUnavailable = 14,        // A resource (device, file system) failed.
};

// Returns "OK", "INVALID_ARGUMENT", ... as abseil spells them.
const char* StatusCodeToString(StatusCode code);

class [[nodiscard]] Status {
 public:
  Status() = default;  // OK.
  Status(StatusCode code, std::string message)
      : code_(code), message_(code == StatusCode::kOk ? "" : std::move(message)) {}

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }
  // "INVALID_ARGUMENT: room.gltf: mesh 2 'Desk': ..." or "OK".
  std::string ToString() const;

  // Ignores the status on purpose (for [[nodiscard]]).
  void IgnoreError() const {}

  friend bool operator==(const Status& a, const Status& b) {
    return a.code_ == b.code_ && a.message_ == b.message_;
  }

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

inline Status OkStatus() { return Status(); }
inline Status CancelledError(std::string m) { return {StatusCode::kCancelled, std::move(m)}; }
inline Status InvalidArgumentError(std::string m) {
  return {StatusCode::kInvalidArgument, std::move(m)};
}
inline Status NotFoundError(std::string m) { return {StatusCode::kNotFound, std::move(m)}; }
inline Status FailedPreconditionError(std::string m) {
  return {StatusCode::kFailedPrecondition, std::move(m)};
}
inline Status OutOfRangeError(std::string m) { return {StatusCode::kOutOfRange, std::move(m)}; }
inline Status UnimplementedError(std::string m) {
  return {StatusCode::kUnimplemented, std::move(m)};
}
inline Status InternalError(std::string m) { return {StatusCode::kInternal, std::move(m)}; }
inline Status UnavailableError(std::string m) { return {StatusCode::kUnavailable, std::move(m)}; }

std::ostream& operator<<(std::ostream& os, const Status& status);

// A value of type T or the error that prevented it. Accessing the value of a
// non-OK StatusOr is a programmer error (asserted in debug builds).
template <typename T>
class [[nodiscard]] StatusOr {
 public:
  // Implicit, so that functions can `return value;` or `return status;`.
  StatusOr(const T& value) : value_(value) {}
  StatusOr(T&& value) : value_(std::move(value)) {}
  StatusOr(Status status) : status_(std::move(status)) {
    assert(!status_.ok() && "StatusOr constructed from an OK status");
    if (status_.ok()) status_ = InternalError("StatusOr built from an OK status without a value");
  }

  bool ok() const { return status_.ok(); }
  const Status& status() const { return status_; }

  const T& value() const& {
    assert(ok());
    return *value_;
  }
  T& value() & {
    assert(ok());
    return *value_;
  }
  T&& value() && {
    assert(ok());
    return std::move(*value_);
  }
  const T& operator*() const& { return value(); }
  T& operator*() & { return value(); }
  T&& operator*() && { return std::move(*this).value(); }
  const T* operator->() const { return &value(); }
  T* operator->() { return &value(); }

 private:
  Status status_;
  std::optional<T> value_;
};

}  // namespace radiopt

// Returns from the enclosing function when `expr` (a Status) is not OK.
#define RADIOPT_RETURN_IF_ERROR(expr)                  \
  do {                                                 \
    ::radiopt::Status radiopt_status_ = (expr);        \
    if (!radiopt_status_.ok()) return radiopt_status_; \
  } while (false)

#define RADIOPT_STATUS_CONCAT_INNER_(a, b) a##b
#define RADIOPT_STATUS_CONCAT_(a, b) RADIOPT_STATUS_CONCAT_INNER_(a, b)

// `RADIOPT_ASSIGN_OR_RETURN(Scene scene, ReadGltfScene(path));` declares
// `scene` from the value, or returns the error.
#define RADIOPT_ASSIGN_OR_RETURN(lhs, expr) \
  RADIOPT_ASSIGN_OR_RETURN_IMPL_(RADIOPT_STATUS_CONCAT_(radiopt_statusor_, __LINE__), lhs, expr)
#define RADIOPT_ASSIGN_OR_RETURN_IMPL_(tmp, lhs, expr) \
  auto tmp = (expr);                                   \
  if (!tmp.ok()) return tmp.status();                  \
  lhs = std::move(tmp).value()

#endif  // RADIOPT_BASE_STATUS_H_
