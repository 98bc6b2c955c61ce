// Runs the real `inspectmap` binary (INSPECTMAP_BINARY, set by test/tools/CMakeLists.txt)
// for the end-to-end command-line tests.
#pragma once

#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "support/test_support.h"

namespace inspectmap::test {

struct CliResult {
  int code = -1;    // exit code, -1 if the process did not exit normally
  std::string out;  // stdout and stderr, merged
};

// Runs `[env] inspectmap ARGS` through the shell; `env` is e.g. "VAR=value".
inline CliResult RunCli(const std::string& args, const std::string& env = "") {
  const std::string cmd = env + " " + std::string(INSPECTMAP_BINARY) + " " + args + " 2>&1";
  CliResult r;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) r.out.append(buf.data(), n);
  const int status = pclose(pipe);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// Number of lines (newline characters) in `s`.
inline size_t Lines(const std::string& s) {
  return static_cast<size_t>(std::count(s.begin(), s.end(), '\n'));
}

// A path inside the shared data folder, as a string for command lines.
inline std::string Shared(const std::string& rel) { return (SharedDataDir() / rel).string(); }

}  // namespace inspectmap::test
