// Subcommands of the inspectmap binary. Each Run* function parses its own
// arguments, calls the library and returns an exit code; no algorithm lives here.
#pragma once

#include <string>
#include <vector>

namespace inspectmap::tools {

// Exit codes shared by every subcommand.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;  // failure while running on valid input
inline constexpr int kExitBadInput = 2;  // bad usage or bad input

struct Command {
  const char* name;
  const char* summary;
  int (*run)(int argc, char** argv);  // argv[0] is "inspectmap <name>"
};

int RunInfo(int argc, char** argv);
int RunTrack(int argc, char** argv);
int RunEval(int argc, char** argv);
int RunCompare(int argc, char** argv);
int RunSimulate(int argc, char** argv);
int RunFeatures(int argc, char** argv);
int RunExport(int argc, char** argv);
int RunBaseline(int argc, char** argv);
int RunRun(int argc, char** argv);
int RunReport(int argc, char** argv);
int RunRefine(int argc, char** argv);
int RunVocab(int argc, char** argv);
int RunLocalise(int argc, char** argv);
int RunMerge(int argc, char** argv);
int RunImport(int argc, char** argv);
int RunBatch(int argc, char** argv);

// All subcommands, in the order `inspectmap help` lists them.
const std::vector<Command>& Commands();

}  // namespace inspectmap::tools
