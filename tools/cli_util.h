// Shared command-line plumbing for the subcommands (CLI11).
#pragma once

#include <CLI/CLI.hpp>

#include "io/dataset.h"

namespace inspectmap::tools {

// Parses argv; returns -1 to continue, or the exit code to return at once
// (0 after --help, 2 after a usage error, with the message printed).
int ParseCli(CLI::App& app, int argc, char** argv);

// The options every command that reads a data set accepts: --type,
// --ground-truth, --calibration, --rgbd-max-gap, --tum-preset, --config.
void AddDatasetOptions(CLI::App& app, DatasetOptions* options);

}  // namespace inspectmap::tools
