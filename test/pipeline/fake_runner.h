// A stand-in for the subcommands in the pipeline runner tests: it records which stages
// were run, writes RUN/<stage>/argv.txt, and can be told to fail or throw at a stage.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "pipeline/runner.h"
#include "util/error.h"

namespace inspectmap::test {

struct FakeRunner {
  std::vector<std::string> calls;  // stage names, in the order run
  std::string fail_at;             // this stage writes a partial file and returns 1
  std::string throw_at;            // this stage throws RuntimeError
  std::string silent_at;           // this stage returns 0 and writes nothing

  int operator()(const std::vector<std::string>& argv) {
    std::filesystem::path out;
    for (size_t i = 0; i + 1 < argv.size(); ++i)
      if (argv[i] == "--out") out = argv[i + 1];
    const std::string stage = out.filename().string();
    calls.push_back(stage);
    if (stage == silent_at) return 0;
    std::filesystem::create_directories(out);
    if (stage == fail_at) {
      std::ofstream(out / "partial.txt") << "half\n";
      return 1;
    }
    if (stage == throw_at) throw RuntimeError("boom in " + stage);
    std::ofstream f(out / "argv.txt");
    for (const std::string& a : argv) f << a << "\n";
    return 0;
  }

  StageRunner Fn() {
    return [this](const std::vector<std::string>& argv) { return (*this)(argv); };
  }
};

}  // namespace inspectmap::test
