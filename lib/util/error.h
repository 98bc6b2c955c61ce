// Typed errors of inspectmap.
//
// The library never exits the process. Bad user data (a malformed file, missing
// calibration, non-monotonic timestamps, ...) throws InputError, which the command
// line turns into one clear line and exit code 2. Failures while running a valid
// job throw RuntimeError (exit code 1). Programmer errors are asserted with
// IM_CHECK, which throws std::logic_error.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

namespace inspectmap {

// Bad input: names the file (may be empty), the 1-based line (0 = not line-specific)
// and what is wrong. what() returns the formatted one-line message
// "FILE:LINE: MESSAGE".
class InputError : public std::runtime_error {
 public:
  InputError(std::string file, int64_t line, const std::string& message);
  explicit InputError(const std::string& message) : InputError("", 0, message) {}

  const std::string& file() const { return file_; }
  int64_t line() const { return line_; }
  // The message without the file/line prefix.
  const std::string& message() const { return message_; }

 private:
  std::string file_;
  int64_t line_ = 0;
  std::string message_;
};

// Bad usage of a command (unknown option, missing argument): exit code 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A failure while running on valid input (tracking lost for good, solver failure,
// an output that cannot be written): exit code 1.
class RuntimeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace detail {
[[noreturn]] void CheckFailed(const char* expr, const char* file, int line);
}  // namespace detail

}  // namespace inspectmap

// Programmer-error check (always on, also in Release builds).
#define IM_CHECK(expr)                                                    \
  do {                                                                    \
    if (!(expr)) ::inspectmap::detail::CheckFailed(#expr, __FILE__, __LINE__); \
  } while (false)
