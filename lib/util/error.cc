#include "util/error.h"

#include <string>

namespace inspectmap {

namespace {
std::string Format(const std::string& file, int64_t line, const std::string& message) {
  std::string out;
  if (!file.empty()) {
    out += file;
    if (line > 0) out += ":" + std::to_string(line);
    out += ": ";
  }
  return out + message;
}
}  // namespace

InputError::InputError(std::string file, int64_t line, const std::string& message)
    : std::runtime_error(Format(file, line, message)),
      file_(std::move(file)),
      line_(line),
      message_(message) {}

namespace detail {
void CheckFailed(const char* expr, const char* file, int line) {
  throw std::logic_error(std::string("internal check failed: ") + expr + " at " + file + ":" +
                         std::to_string(line));
}
}  // namespace detail

}  // namespace inspectmap
