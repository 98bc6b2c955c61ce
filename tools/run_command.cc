// inspectmap run PIPELINE.yaml [--out RUN] [--dataset D] [--set name=value]... [--from S |
// --only S] [--force]: a pipeline of subcommands in one run folder (lib/pipeline,
// docs/pipelines.md). The stages run in this process through the Commands() table.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <optional>
#include <sstream>

#include "cli_util.h"
#include "commands.h"
#include "pipeline/pipeline.h"
#include "pipeline/runner.h"
#include "util/error.h"

namespace inspectmap::tools {
namespace {

// Runs one subcommand in-process: argv[0] is the command name.
int RunSubcommand(const std::vector<std::string>& args) {
  const Command* command = nullptr;
  for (const Command& c : Commands())
    if (args.at(0) == c.name) command = &c;
  if (!command) throw RuntimeError("no subcommand '" + args[0] + "'");
  std::vector<std::string> storage = args;
  storage[0] = "inspectmap " + args[0];
  std::vector<char*> argv;
  for (std::string& s : storage) argv.push_back(s.data());
  argv.push_back(nullptr);
  std::cout.flush();
  const int code = command->run(static_cast<int>(storage.size()), argv.data());
  std::fflush(stdout);
  std::cout.flush();
  return code;
}

// The options of a subcommand, read from its --help text (the "--name" of every option
// line); nullopt for commands whose options sit behind a sub-subcommand (baseline).
std::optional<std::vector<std::string>> ListOptions(const std::string& name) {
  if (name == "baseline") return std::nullopt;
  std::ostringstream help;
  std::streambuf* old = std::cout.rdbuf(help.rdbuf());
  int code = -1;
  try {
    code = RunSubcommand({name, "--help"});
  } catch (...) {
  }
  std::cout.rdbuf(old);
  if (code != 0) return std::nullopt;
  std::vector<std::string> options;
  std::istringstream lines(help.str());
  for (std::string line; std::getline(lines, line);) {
    const size_t start = line.find_first_not_of(' ');
    if (start == std::string::npos || line[start] != '-') continue;
    std::string first = line.substr(start, line.find(' ', start) - start);
    std::istringstream names(first);
    for (std::string n; std::getline(names, n, ',');)
      if (n.rfind("--", 0) == 0 && n.size() > 2) options.push_back(n.substr(2));
  }
  if (options.empty()) return std::nullopt;
  return options;
}

}  // namespace

int RunRun(int argc, char** argv) {
  CLI::App app(
      "Run a pipeline (pipelines/*.yaml): its stages in order in one run folder RUN, each "
      "in RUN/<stage>. A stage whose command, arguments and inputs are unchanged since its "
      "last successful run is skipped; an interrupted run resumes; a failed stage stops the "
      "pipeline and keeps the earlier results. Writes RUN/manifest.json and RUN/pipeline.log.",
      "inspectmap run");
  std::string file, out, dataset, from, only;
  std::vector<std::string> overrides;
  bool force = false;
  app.add_option("pipeline", file, "pipeline YAML file")->required();
  app.add_option("--out", out, "run folder (default runs/<pipeline name>)");
  app.add_option("--dataset", dataset, "data set folder: the value of ${dataset}");
  app.add_option("--set", overrides, "override a pipeline variable: name=value (repeatable)");
  app.add_option("--from", from, "run this stage and every later one, even if unchanged");
  app.add_option("--only", only, "run only this stage, even if unchanged");
  app.add_flag("--force", force,
               "re-run every stage; also needed to run into a folder holding another "
               "pipeline's results");
  if (int code = ParseCli(app, argc, argv); code >= 0) return code;

  const Pipeline pipeline = LoadPipeline(file);
  CheckStageOptions(pipeline, &ListOptions);
  PipelineSettings settings;
  settings.run_dir = out;
  settings.dataset = dataset;
  settings.overrides = overrides;
  const ResolvedPipeline resolved = ResolvePipeline(pipeline, settings);

  PipelineRunOptions options;
  options.from = from;
  options.only = only;
  options.force = force;
  std::string command_line = "inspectmap run";
  for (int i = 1; i < argc; ++i) command_line += std::string(" ") + argv[i];
  options.command_line = command_line;
  const PipelineRunResult result = RunPipeline(resolved, options, &RunSubcommand);
  for (const ResolvedStage& s : resolved.stages) {
    if (s.command != "report") continue;
    std::error_code ec;
    const auto html = s.out_dir / "index.html";
    if (std::filesystem::exists(html, ec)) std::cout << "report: " << html.string() << "\n";
  }
  return result.exit_code == 0 ? kExitOk : kExitFailure;
}

}  // namespace inspectmap::tools
