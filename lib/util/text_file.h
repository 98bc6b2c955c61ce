// Line-oriented reading of text data files (CSV, whitespace-separated tables) with
// errors that name the file and line. Every reader in io/ goes through this, so
// "file:line: what is wrong" is the same everywhere.
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include "util/error.h"
#include "util/time.h"

namespace inspectmap {

// Reads a text file line by line. Skips empty lines and lines starting with '#'
// (and, optionally, a first header line that is not numeric).
class TextFileReader {
 public:
  // Throws InputError if the file cannot be opened.
  explicit TextFileReader(const std::filesystem::path& path);

  // Reads the next data line (comments and blank lines skipped) into fields split
  // at commas and/or whitespace. Returns false at end of file.
  bool Next(std::vector<std::string_view>* fields);

  // 1-based number of the line last returned.
  int64_t line_number() const { return line_number_; }
  const std::string& path() const { return path_; }
  // The raw text of the line last returned.
  const std::string& line() const { return line_; }

  // Throws InputError("<file>:<line>: <message>") for the current line.
  [[noreturn]] void Fail(const std::string& message) const;

  // Field parsers that fail with the file, line and column named.
  double ParseDouble(std::string_view field, int column) const;         // finite only
  int64_t ParseInt(std::string_view field, int column) const;
  TimeNs ParseSeconds(std::string_view field, int column) const;       // "123.456" s
  TimeNs ParseNanoseconds(std::string_view field, int column) const;   // "123456789"

  // Requires at least `n` fields on the current line.
  void RequireFields(const std::vector<std::string_view>& fields, size_t n) const;

 private:
  std::string path_;
  std::ifstream stream_;
  std::string line_;
  int64_t line_number_ = 0;
};

// Splits `line` at commas and whitespace (runs of separators count once).
std::vector<std::string_view> SplitFields(std::string_view line);

// True if the text parses completely as a finite or non-finite number.
bool LooksNumeric(std::string_view text);

}  // namespace inspectmap
