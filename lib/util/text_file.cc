#include "util/text_file.h"

#include <charconv>
#include <cmath>
#include <cstdlib>

namespace inspectmap {

TextFileReader::TextFileReader(const std::filesystem::path& path) : path_(path.string()) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError(path_, 0, "file does not exist");
  if (std::filesystem::is_directory(path, ec))
    throw InputError(path_, 0, "is a directory, expected a file");
  stream_.open(path);
  if (!stream_) throw InputError(path_, 0, "cannot open file for reading");
}

bool TextFileReader::Next(std::vector<std::string_view>* fields) {
  while (std::getline(stream_, line_)) {
    ++line_number_;
    if (!line_.empty() && line_.back() == '\r') line_.pop_back();
    size_t first = line_.find_first_not_of(" \t");
    if (first == std::string::npos || line_[first] == '#') continue;
    *fields = SplitFields(line_);
    if (fields->empty()) continue;
    return true;
  }
  return false;
}

void TextFileReader::Fail(const std::string& message) const {
  throw InputError(path_, line_number_, message);
}

void TextFileReader::RequireFields(const std::vector<std::string_view>& fields, size_t n) const {
  if (fields.size() < n)
    Fail("expected at least " + std::to_string(n) + " fields, found " +
         std::to_string(fields.size()));
}

double TextFileReader::ParseDouble(std::string_view field, int column) const {
  double value = 0.0;
  const char* end = field.data() + field.size();
  // from_chars rejects a leading '+'; accept one, like strtod (not "++1", nor "+-1").
  const char* begin = field.data();
  if (!field.empty() && field[0] == '+' && field.size() > 1 && field[1] != '-' && field[1] != '+') ++begin;
  auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec != std::errc() || ptr != end)
    Fail("column " + std::to_string(column) + ": '" + std::string(field) + "' is not a number");
  if (!std::isfinite(value))
    Fail("column " + std::to_string(column) + ": value '" + std::string(field) +
         "' is not finite (NaN or Inf)");
  return value;
}

int64_t TextFileReader::ParseInt(std::string_view field, int column) const {
  int64_t value = 0;
  const char* end = field.data() + field.size();
  auto [ptr, ec] = std::from_chars(field.data(), end, value);
  if (ec != std::errc() || ptr != end)
    Fail("column " + std::to_string(column) + ": '" + std::string(field) +
         "' is not an integer");
  return value;
}

TimeNs TextFileReader::ParseSeconds(std::string_view field, int column) const {
  auto t = ParseSecondsExact(field);
  if (!t) {
    // Scientific notation such as 1.4e9 is legal but rare; fall back to double.
    double s = ParseDouble(field, column);
    return SecondsToNs(s);
  }
  return *t;
}

TimeNs TextFileReader::ParseNanoseconds(std::string_view field, int column) const {
  auto t = inspectmap::ParseNanoseconds(field);
  if (!t)
    Fail("column " + std::to_string(column) + ": '" + std::string(field) +
         "' is not an integer nanosecond timestamp");
  return *t;
}

std::vector<std::string_view> SplitFields(std::string_view line) {
  std::vector<std::string_view> out;
  size_t i = 0;
  const auto is_sep = [](char c) { return c == ',' || c == ' ' || c == '\t'; };
  while (i < line.size()) {
    while (i < line.size() && is_sep(line[i])) ++i;
    if (i >= line.size()) break;
    size_t j = i;
    while (j < line.size() && !is_sep(line[j])) ++j;
    out.push_back(line.substr(i, j - i));
    i = j;
  }
  return out;
}

bool LooksNumeric(std::string_view text) {
  if (text.empty()) return false;
  std::string s(text);
  char* end = nullptr;
  std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size();
}

}  // namespace inspectmap
