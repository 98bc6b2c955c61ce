// Running a resolved pipeline (pipeline.h) in its run folder RUN: each stage in order
// through a caller-given callback that runs one subcommand in-process (the library
// knows no command table), with skip, resume, failure and the run records.
//
// - Config hash of a stage: SHA-256 of its command, its argument vector and, per
//   input, the config hash of the producing stage (as recorded for its current
//   output) or, for an external file, its path, size and modification time; for an
//   external folder its sorted recursive listing with sizes and modification times.
// - Skip: a stage whose hash equals the one recorded after its last successful run,
//   and whose folder RUN/<stage> exists, is skipped ("skipped (unchanged)"). So a
//   changed stage re-runs, and so does every later stage that (transitively) uses it.
// - State: RUN/.pipeline/state.json, rewritten atomically before (status "running")
//   and after every stage; a stage is successful only once recorded "ok", so an
//   interrupted run resumes at the first stage not recorded as successful.
// - A stage about to run loses its old folder first; a stage that returns non-zero or
//   throws is recorded "failed", stops the pipeline, and earlier stages' folders stay.
// - RUN/manifest.json (rewritten after each stage): pipeline file and its SHA-256,
//   variables, external inputs with their fingerprints, inspectmap version and
//   compiler, per-stage argument vectors, config hashes, status and seconds, seeds,
//   start and end times. RUN/pipeline.log gets every line printed here.
#pragma once

#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

#include "pipeline/pipeline.h"

namespace inspectmap {

// Runs one subcommand: argv = command, then its arguments (ResolvedStage::argv).
// Returns its exit code (0 = success); may throw.
using StageRunner = std::function<int(const std::vector<std::string>& argv)>;

struct PipelineRunOptions {
  std::string from;    // run this stage and every later one, even if unchanged
  std::string only;    // run only this stage, even if unchanged
  bool force = false;  // run every stage; also allows a RUN holding another pipeline
  std::ostream* out = nullptr;    // progress lines and the timing table; nullptr = std::cout
  std::string command_line;       // recorded in the manifest (informative)
};

struct StageOutcome {
  std::string name;
  std::string command;
  std::string status;  // "ran", "skipped", "failed", "not run"
  std::string hash;    // config hash (empty when not computed)
  double seconds = 0;  // this invocation's wall time
  double peak_rss_mb = 0;  // peak resident memory while it ran [MiB] (0: not run)
  std::string error;   // for "failed"
};

struct PipelineRunResult {
  int exit_code = 0;  // 0 every selected stage ran or was skipped, 1 a stage failed
  std::vector<StageOutcome> stages;
  std::string error;  // the failed stage's error
  double seconds = 0;
};

// Checks the run folder and the --from/--only selection (InputError/UsageError before
// any stage runs: another pipeline's results in RUN without force, a non-empty folder
// that is no pipeline run without force, an unknown stage, a stage not run that a
// selected stage needs and that has no successful run), then runs the stages.
PipelineRunResult RunPipeline(const ResolvedPipeline& pipeline, const PipelineRunOptions& options,
                              const StageRunner& runner);

// The config hash of an external file or folder as used in stage hashes (throws
// RuntimeError if it cannot be read); also the manifest's input fingerprint.
struct InputFingerprint {
  std::string sha256;
  uint64_t files = 0;  // 1 for a file
  uint64_t bytes = 0;
};
InputFingerprint FingerprintInput(const std::filesystem::path& path);

// The per-stage timing table printed at the end (stage, command, status, seconds).
std::string FormatTimingTable(const PipelineRunResult& result);

// Where the runner keeps its state: RUN/.pipeline/state.json.
std::filesystem::path PipelineStatePath(const std::filesystem::path& run_dir);

}  // namespace inspectmap
