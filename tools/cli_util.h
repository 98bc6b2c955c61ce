// Shared command-line plumbing for the subcommands (CLI11).
#pragma once

#include <CLI/CLI.hpp>

#include "eval/eval_options.h"
#include "io/dataset.h"
#include "io/trajectory.h"

namespace inspectmap::tools {

// Parses argv; returns -1 to continue, or the exit code to return at once
// (0 after --help, 2 after a usage error, with the message printed).
int ParseCli(CLI::App& app, int argc, char** argv);

// The options every command that reads a data set accepts: --type,
// --ground-truth, --calibration, --rgbd-max-gap, --tum-preset, --config.
void AddDatasetOptions(CLI::App& app, DatasetOptions* options);

// The evaluation options (`eval`, `compare`): association, alignment, RPE, drift, and
// --config FILE whose `eval:` section sets them (flags after it on the command line win).
void AddEvalOptions(CLI::App& app, EvalOptions* options);

// --<prefix>-format, --<prefix>-time-unit, --<prefix>-kitti-times for one trajectory
// file; the strings are checked when converted by MakeTrajectoryReadOptions.
struct TrajectoryArgs {
  std::string format = "auto";
  std::string time_unit = "auto";
  std::string kitti_times;
  std::string duplicates = "auto";
};
void AddTrajectoryArgs(CLI::App& app, const std::string& prefix, const std::string& what,
                       TrajectoryArgs* args);
TrajectoryReadOptions MakeTrajectoryReadOptions(const TrajectoryArgs& args);

}  // namespace inspectmap::tools
