// Error handling for the famc library: Status and StatusOr, no exceptions.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <utility>

namespace famc {

enum class StatusCode {
  kOk = 0,
  kInvalidStream,    // the stream breaks a syntax or semantic rule
  kTruncated,        // the stream ends inside an element
  kInvalidArgument,  // the caller's data breaks a rule (writer side)
  kIoError,          // a file could not be read or written
  kUnsupported,      // valid, but not handled by this version
};

const char* status_code_name(StatusCode code);

class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message)
      : error_(std::make_shared<const Error>(Error{code, std::move(message)})) {}

  static Status ok_status() { return Status(); }
  bool ok() const { return error_ == nullptr; }
  StatusCode code() const { return error_ ? error_->code : StatusCode::kOk; }
  const std::string& message() const {
    static const std::string kEmpty;
    return error_ ? error_->message : kEmpty;
  }

 private:
  struct Error {
    StatusCode code;
    std::string message;
  };
  // Shared and immutable: copying a Status is cheap, and the OK path holds no allocation.
  std::shared_ptr<const Error> error_;
};

template <class T>
class [[nodiscard]] StatusOr {
 public:
  StatusOr(T value) : value_(std::move(value)) {}          // NOLINT: implicit by design
  StatusOr(Status status) : status_(std::move(status)) {}  // NOLINT

  bool ok() const { return status_.ok(); }
  const Status& status() const { return status_; }
  T& value() & { return *value_; }
  const T& value() const& { return *value_; }
  T&& value() && { return std::move(*value_); }
  T* operator->() { return &*value_; }
  const T* operator->() const { return &*value_; }
  T& operator*() { return *value_; }

 private:
  Status status_;
  std::optional<T> value_;
};

}  // namespace famc

#define FAMC_CONCAT_INNER(a, b) a##b
#define FAMC_CONCAT(a, b) FAMC_CONCAT_INNER(a, b)

// Returns the Status of `expr` from the enclosing function when it is an error.
#define FAMC_TRY(expr)                                   \
  do {                                                   \
    ::famc::Status famc_try_status_ = (expr);            \
    if (!famc_try_status_.ok()) return famc_try_status_; \
  } while (0)

// `FAMC_ASSIGN_OR_RETURN(auto x, f())`: unwraps a StatusOr or returns its error.
#define FAMC_ASSIGN_OR_RETURN(decl, expr)                                                       \
  auto FAMC_CONCAT(famc_sor_, __LINE__) = (expr);                                               \
  if (!FAMC_CONCAT(famc_sor_, __LINE__).ok()) return FAMC_CONCAT(famc_sor_, __LINE__).status(); \
  decl = std::move(FAMC_CONCAT(famc_sor_, __LINE__)).value()
