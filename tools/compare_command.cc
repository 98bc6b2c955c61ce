// inspectmap compare --ref-dir DIR --system NAME=PATTERN ... [--runs N]: tables of
// sequences x systems.
#include <CLI/CLI.hpp>
#include <iostream>

#include "cli_util.h"
#include "commands.h"
#include "eval/compare.h"

namespace inspectmap::tools {

int RunCompare(int argc, char** argv) {
  CLI::App app(
      "Evaluate many systems on many sequences and write paper-style tables "
      "(Markdown, CSV, LaTeX, HTML). PATTERN is a path with {seq} (the reference "
      "file's name without extension) and {run} (1..N); see docs/evaluation.md.",
      "inspectmap compare");
  std::string ref_dir, out_dir;
  std::vector<std::string> system_specs;
  CompareOptions options;
  app.add_option("--ref-dir", ref_dir,
                 "folder of reference trajectories <seq>.txt / <seq>.csv "
                 "(untimed KITTI: <seq>.times.txt beside it)")
      ->required();
  app.add_option("--system", system_specs, "NAME=PATTERN or NAME:ALIGN=PATTERN (repeat)")
      ->required();
  app.add_option("--runs", options.runs, "runs per system and sequence ({run} = 1..N)")
      ->capture_default_str();
  app.add_option("--metric", options.metric,
                 "table metric: ate_rmse, ate_mean, ate_median, ate_max, ate_rot_rmse, "
                 "rpe_trans_rmse, rpe_rot_rmse, drift_trans, drift_rot")
      ->capture_default_str();
  app.add_option("--sequences", options.sequences, "only these sequences (comma-separated)")
      ->delimiter(',');
  app.add_option("--precision", options.precision, "decimals in the tables")->capture_default_str();
  app.add_option("--out", out_dir,
                 "write table.md, table.csv, table.tex, table.html, "
                 "summary.csv and config.yaml here");
  AddEvalOptions(app, &options.eval);
  if (int code = ParseCli(app, argc, argv); code >= 0) return code;

  std::vector<CompareSystem> systems;
  for (const std::string& spec : system_specs) systems.push_back(ParseSystemSpec(spec));
  const CompareTable table = inspectmap::RunCompare(ref_dir, systems, options);
  std::cout << CompareMarkdown(table, options.precision) << "\n"
            << CompareSummaryMarkdown(table, options.precision);
  size_t bad = 0;
  for (const auto& row : table.cells) {
    for (const auto& cell : row) {
      for (const auto& run : cell.runs) bad += run.status != RunStatus::kOk;
    }
  }
  if (bad > 0) std::cout << "\n" << bad << " runs without a value (see table.md / table.csv)\n";
  if (!out_dir.empty()) {
    WriteCompareOutputs(out_dir, table, options);
    std::cout << "wrote table.md, table.csv, table.tex, table.html, summary.csv, config.yaml to "
              << out_dir << "\n";
  }
  return kExitOk;
}

}  // namespace inspectmap::tools
