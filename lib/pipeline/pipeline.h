// Pipeline files (`inspectmap run PIPELINE.yaml`, docs/pipelines.md): a YAML file
// naming stages that each run one inspectmap subcommand with its arguments, inside one
// run folder RUN (stage S writes RUN/S). This header reads and checks the file and
// resolves it for one run: variables substituted, --set overrides applied, stage
// references and external inputs checked, every stage's argument vector built. All
// errors come out here, before any stage runs; the runner is in pipeline/runner.h.
//
//   name: demo
//   variables:
//     duration: 10
//   dataset: data/run1            # optional default of ${dataset} (--dataset wins)
//   stages:
//     - name: simulate
//       command: simulate
//       args: {scenario: "${source_dir}/configs/sim/corridor_robot.yaml", duration: "${duration}"}
//       inputs: ["${source_dir}/configs/sim"]
//     - name: track
//       command: track
//       args: {dataset: "${stage:simulate}", set: [a=1, b=2], quiet: true}
//
// `args` render as `--name value` in file order (a list repeats the option, `true` is
// a bare flag, `false` drops it) and the runner appends `--out RUN/<stage>`.
// `${stage:NAME}` is RUN/NAME and makes NAME an input of the stage; `inputs` lists
// more: `stage:NAME` or paths (files or folders that must exist).
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace inspectmap {

// The subcommands a stage may run: simulate, track, refine, localise, export, eval, report, baseline.
const std::vector<std::string>& PipelineCommands();

// Built-in variables, always defined: run, dataset, pipeline_dir, source_dir.
const std::vector<std::string>& PipelineBuiltinVariables();

// Text with the file line it came from (1-based).
struct PipelineText {
  std::string text;
  int64_t line = 0;
};

// One `args:` entry as written (variables not yet substituted).
struct PipelineArg {
  std::string name;                  // option name without "--"
  std::vector<PipelineText> values;  // one `--name value` each; empty for a flag
  bool flag = false;                 // `name: true`: rendered as `--name` alone
  int64_t line = 0;
};

struct PipelineStage {
  std::string name;
  std::string command;
  std::vector<PipelineText> positional;  // right after the command, e.g. [opencv-rgbd]
  std::vector<PipelineArg> args;
  std::vector<PipelineText> inputs;  // "stage:NAME" or a path
  int64_t line = 0;                  // the line of the stage's `name:`
};

struct PipelineVariable {
  std::string name;
  std::string value;  // may hold ${...} of built-ins and other variables
  int64_t line = 0;
};

struct Pipeline {
  std::filesystem::path file;  // as given
  std::string file_sha256;     // of the file's bytes
  std::string name;
  std::vector<PipelineVariable> variables;
  PipelineText dataset;  // default of ${dataset}; text empty when absent
  std::vector<PipelineStage> stages;

  // The stage called `name`, or nullptr.
  const PipelineStage* Find(const std::string& name) const;
  // Index of stage `name` in `stages`, or -1.
  int Index(const std::string& name) const;
};

// Reads and checks a pipeline file: YAML syntax, unknown or duplicate keys at any
// level, types, stage names (letters, digits, '_' and '-'; unique), commands, `out`
// in args, and stage references (`stage:NAME` inputs, `${stage:NAME}` in args) to
// unknown or later stages. Throws InputError(file, line, what).
Pipeline LoadPipeline(const std::filesystem::path& file);
// The same from YAML text; `file` names it in errors and is ${pipeline_dir}'s base.
Pipeline ParsePipeline(const std::string& yaml, const std::filesystem::path& file);

// The option names (without "--") that `command` accepts, or nullopt when unknown (no
// check). Given by the command line tool, which knows the subcommands.
using OptionLister = std::function<std::optional<std::vector<std::string>>(const std::string& command)>;

// Checks every stage's argument names against its command's options: an unknown one
// is an InputError at the argument's line, naming the command's options.
void CheckStageOptions(const Pipeline& pipeline, const OptionLister& lister);

// What one run sets from the command line.
struct PipelineSettings {
  std::filesystem::path run_dir;       // --out; empty = runs/<name>
  std::string dataset;                 // --dataset; empty = the file's `dataset:`
  std::vector<std::string> overrides;  // --set name=value (variables only)
  std::filesystem::path source_dir;    // ${source_dir}; empty = the compiled-in source tree
};

// One input of a resolved stage.
struct ResolvedInput {
  std::string stage;           // the producing stage; empty for an external path
  std::filesystem::path path;  // RUN/<stage>, or the external file or folder
  bool is_directory = false;   // external inputs only
};

struct ResolvedStage {
  std::string name;
  std::string command;
  // The command line without the program: command, positional..., --name value...,
  // --out RUN/<name>.
  std::vector<std::string> argv;
  std::filesystem::path out_dir;  // RUN/<name>
  std::vector<ResolvedInput> inputs;  // stage inputs first (in first-use order), then paths
  std::string seed;  // the value of a `seed` arg ("" if none)
};

struct ResolvedPipeline {
  std::filesystem::path file;
  std::string file_sha256;
  std::string name;
  std::filesystem::path run_dir;
  std::map<std::string, std::string> variables;  // effective values, built-ins included
  std::vector<ResolvedStage> stages;

  const ResolvedStage* Find(const std::string& name) const;
  int Index(const std::string& name) const;
};

// Substitutes variables, applies the overrides and checks what needs the file system:
// external inputs must exist. Throws InputError (file:line of the offending text) for
// an unknown variable, a --set of a variable the file does not declare, a cycle among
// variables, ${dataset} used while no data set is given, or a missing input; UsageError
// for a --set item that is not name=value.
ResolvedPipeline ResolvePipeline(const Pipeline& pipeline, const PipelineSettings& settings);

// The compiled-in source tree (INSPECTMAP_SOURCE_DIR), version (PROJECT_VERSION) and
// compiler ("GNU 12.2.0"), for ${source_dir} and the manifest.
std::filesystem::path InspectmapSourceDir();
std::string InspectmapVersion();
std::string InspectmapCompiler();

}  // namespace inspectmap
