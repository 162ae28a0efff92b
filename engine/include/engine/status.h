// Status and StatusOr: how every fallible engine call reports failure.
//
// Contract: engine functions never throw across the library border. A call that can fail returns
// a Status (ok, or a code plus a one-line message naming the problem) or a StatusOr<T> holding
// either a value or a non-ok Status. Messages are meant for users: precise and self-contained.
// A failure about a structured input also carries its location (ErrorLocation: the field's
// ring and vertex, a mission segment and member, or a parameter), so that callers point at it
// without reading the message.
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <variant>

namespace furrow {

enum class StatusCode {
  kOk,
  kInvalidArgument,    // the input is malformed or violates a rule
  kOutOfRange,         // the input exceeds a documented limit
  kResourceExhausted,  // a work limit was hit while computing
  kFailedPrecondition,
  kNotFound,
  kUnavailable,  // a condition that may pass by itself (a busy resource): retry later
  kCancelled,    // the caller stopped the work (nobody waits for its result any more)
  kInternal,
};

const char* StatusCodeName(StatusCode code);

// Where in the input a failure lies.
struct ErrorLocation {
  enum class Part {
    kBoundary,   // the field's boundary ring
    kObstacles,  // the obstacles as a whole
    kObstacle,   // one obstacle ring: `index`
    kSegment,    // a mission segment: `index`, its member `name` ("" for the whole segment)
    kParameter,  // a plan parameter: `name`, dotted for a robot member ("robot.clearance_m")
  };
  Part part = Part::kParameter;
  int index = -1;      // the obstacle or segment
  int vertex = -1;     // a vertex of the ring; -1 for the whole ring
  std::string name;    // the parameter or the segment's member
  std::string detail;  // the message without the location's own words ("boundary: ")
};

class Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}

  static Status Ok() { return Status(); }
  static Status InvalidArgument(std::string m) {
    return {StatusCode::kInvalidArgument, std::move(m)};
  }
  static Status OutOfRange(std::string m) { return {StatusCode::kOutOfRange, std::move(m)}; }
  static Status ResourceExhausted(std::string m) {
    return {StatusCode::kResourceExhausted, std::move(m)};
  }
  static Status Internal(std::string m) { return {StatusCode::kInternal, std::move(m)}; }
  static Status NotFound(std::string m) { return {StatusCode::kNotFound, std::move(m)}; }
  static Status Unavailable(std::string m) { return {StatusCode::kUnavailable, std::move(m)}; }
  static Status Cancelled(std::string m) { return {StatusCode::kCancelled, std::move(m)}; }

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }
  std::string ToString() const;

  // The location, when the failure has one (else nullptr).
  const ErrorLocation* location() const { return location_.get(); }
  Status WithLocation(ErrorLocation location) const;

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
  std::shared_ptr<const ErrorLocation> location_;  // shared: statuses are copied freely
};

// Holds a T or an error E; the shared core of StatusOr and the api's ApiResult. Accessing
// value() of a failed result is a programming error.
template <typename T, typename E>
class ValueOr {
 public:
  ValueOr(E error) : data_(std::move(error)) {}  // NOLINT: implicit by design
  ValueOr(T value) : data_(std::move(value)) {}  // NOLINT: implicit by design

  bool ok() const { return std::holds_alternative<T>(data_); }
  const T& value() const& { return std::get<T>(data_); }
  T& value() & { return std::get<T>(data_); }
  T&& value() && { return std::get<T>(std::move(data_)); }
  const T& operator*() const& { return value(); }
  T& operator*() & { return value(); }
  const T* operator->() const { return &value(); }
  T* operator->() { return &value(); }

 protected:
  const E& error_value() const { return std::get<E>(data_); }

 private:
  std::variant<E, T> data_;
};

// Holds a T or a non-ok Status.
template <typename T>
class StatusOr : public ValueOr<T, Status> {
 public:
  using ValueOr<T, Status>::ValueOr;
  Status status() const { return this->ok() ? Status::Ok() : this->error_value(); }
};

}  // namespace furrow
