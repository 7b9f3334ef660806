#pragma once
// Status and Summary: how bad input and expected outcomes come back (never exceptions).

#include <string>
#include <utility>

namespace fringe::base {

enum class StatusCode {
  kOk = 0,
  kInvalidArgument,  ///< bad options or configuration
  kBadInput,         ///< a file or data set is missing, malformed or inconsistent
  kIoError,          ///< reading or writing failed
  kNoSignal,         ///< e.g. no fringe contrast, board not found
  kNotConverged,     ///< an optimisation diverged or did not converge
  kCancelled,        ///< the user (or a progress callback) stopped the job
  kUnsupported,      ///< a feature not available in this build or device
};

const char* StatusCodeName(StatusCode code);

/// Ok or a code with a message that names the file/field and what is wrong.
class Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}

  static Status Ok() { return {}; }
  static Status InvalidArgument(std::string m) { return {StatusCode::kInvalidArgument, std::move(m)}; }
  static Status BadInput(std::string m) { return {StatusCode::kBadInput, std::move(m)}; }
  static Status IoError(std::string m) { return {StatusCode::kIoError, std::move(m)}; }
  static Status NoSignal(std::string m) { return {StatusCode::kNoSignal, std::move(m)}; }
  static Status Cancelled(std::string m = "cancelled") { return {StatusCode::kCancelled, std::move(m)}; }
  static Status Unsupported(std::string m) { return {StatusCode::kUnsupported, std::move(m)}; }

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }
  /// "bad input: frame_003.png: image is 640x480, expected 1280x1024".
  std::string ToString() const;

  /// Returns a copy whose message is "<context>: <message>".
  Status WithContext(const std::string& context) const;

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

/// A value or a failed Status (a small std::expected).
template <typename T>
class StatusOr {
 public:
  StatusOr(T value) : value_(std::move(value)) {}  // NOLINT: implicit by design
  StatusOr(Status status) : status_(std::move(status)) {}  // NOLINT
  bool ok() const { return status_.ok(); }
  const Status& status() const { return status_; }
  const T& value() const& { return value_; }
  T& value() & { return value_; }
  T&& value() && { return std::move(value_); }
  const T& operator*() const& { return value_; }
  T& operator*() & { return value_; }
  const T* operator->() const { return &value_; }
  T* operator->() { return &value_; }

 private:
  Status status_;
  T value_{};
};

/// `text` safe to print on a terminal or in a dialog: control characters (C0, DEL, C1) and bytes
/// that are not UTF-8 become \xNN, so a message quoting a file's contents (a PLY element name, a
/// YAML key) cannot move the cursor or clear the screen. Valid UTF-8 text is kept.
std::string Printable(const std::string& text);

}  // namespace fringe::base

/// Returns early from a function returning Status / StatusOr when `expr` fails.
#define FRINGE_RETURN_IF_ERROR(expr)                 \
  do {                                               \
    ::fringe::base::Status fringe_status_ = (expr);  \
    if (!fringe_status_.ok()) return fringe_status_; \
  } while (0)
