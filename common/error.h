// The one error type of the library, in a home of its own (footholds::common, no dependency):
// every module throws it for bad input; the CLI maps its kind to an exit code
// (docs/INTERFACES.md): usage 2, input 3, internal 1.
#pragma once

#include <stdexcept>
#include <string>

namespace footholds {

enum class ErrorKind {
  kUsage = 2,     ///< an invalid option or parameter value (names the field)
  kInput = 3,     ///< a missing, unreadable or malformed input file, or one with no usable data
  kInternal = 1,  ///< a broken invariant: a bug
};

class Error : public std::runtime_error {
 public:
  Error(ErrorKind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
  [[nodiscard]] ErrorKind kind() const { return kind_; }
  [[nodiscard]] int exitCode() const { return static_cast<int>(kind_); }

 private:
  ErrorKind kind_;
};

}  // namespace footholds

/// Throws a usage Error with `message` unless `cond` holds. For validating options and
/// parameters; the message expression is evaluated only on failure (no cost when valid).
#define FOOTHOLDS_REQUIRE(cond, message)                                              \
  do {                                                                                \
    if (!(cond)) throw ::footholds::Error(::footholds::ErrorKind::kUsage, (message)); \
  } while (0)

/// Always-on invariant check for programmer errors (not for user input).
#define FOOTHOLDS_CHECK(cond)                                                               \
  do {                                                                                      \
    if (!(cond))                                                                            \
      throw ::footholds::Error(::footholds::ErrorKind::kInternal,                           \
                               std::string("internal error: check failed: " #cond " at ") + \
                                   __FILE__ + ":" + std::to_string(__LINE__));              \
  } while (0)
