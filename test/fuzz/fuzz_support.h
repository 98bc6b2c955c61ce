// Shared pieces of the libFuzzer targets (test/fuzz, docs/reliability.md).
//
// Every target writes the fuzzer's bytes to a file and calls one of inspectmap's
// parsers on it, as the command-line tools do. The contract under test: bad input
// gives an InputError (one line naming the file and what is wrong); anything else
// escaping a parser, a crash, a sanitizer report, a hang or a leak is a finding.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>

#include "util/error.h"

namespace inspectmap::fuzz {

// A scratch folder of this process, created once (removed by the OS's tmp cleaning;
// the fuzz script runs in a temporary folder).
inline const std::filesystem::path& Scratch() {
  static const std::filesystem::path dir = [] {
    const char* base = std::getenv("TMPDIR");
    std::filesystem::path d = std::filesystem::path(base && *base ? base : "/tmp") /
                              ("inspectmap_fuzz_" + std::to_string(getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

// Writes `size` bytes to `path` (replacing it).
inline void WriteBytes(const std::filesystem::path& path, const uint8_t* data, size_t size) {
  std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
}

// Writes the bytes to Scratch()/name and returns the path.
inline std::filesystem::path InputFile(const std::string& name, const uint8_t* data, size_t size) {
  const std::filesystem::path p = Scratch() / name;
  WriteBytes(p, data, size);
  return p;
}

// Runs `parse`; an InputError is the expected answer to bad input. Any other exception
// is reported and aborts, so the fuzzer keeps the input as a finding.
template <typename F>
void ExpectCleanParse(const char* what, F&& parse) {
  try {
    parse();
  } catch (const InputError&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz %s: not an InputError: %s\n", what, e.what());
    std::abort();
  }
}

}  // namespace inspectmap::fuzz
