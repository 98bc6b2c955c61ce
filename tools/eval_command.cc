// inspectmap eval --ref GT --est EST [--align ...] [--out DIR]: ATE, RPE, drift.
#include <CLI/CLI.hpp>
#include <iostream>

#include "cli_util.h"
#include "commands.h"
#include "bag/bag_trajectory.h"
#include "eval/evaluate.h"
#include "eval/report.h"

namespace inspectmap::tools {
namespace {

std::string Describe(const TrajectoryReadInfo& info) {
  return info.producer.empty() ? info.description : info.producer + "; " + info.description;
}

}  // namespace

int RunEval(int argc, char** argv) {
  CLI::App app(
      "Evaluate an estimated trajectory against a reference: ATE, RPE, KITTI drift, "
      "scale and completeness (definitions: docs/evaluation.md).",
      "inspectmap eval");
  std::string ref_path, est_path, out_dir;
  TrajectoryArgs ref_args, est_args;
  EvalOptions options;
  bool no_plots = false;
  app.add_option("--ref", ref_path, "reference (ground-truth) trajectory: TUM, EuRoC csv, KITTI, or BAG:/topic "
                 "and BAG:/tf:PARENT.CHILD of a ROS 1/2 or MCAP bag")
      ->required();
  app.add_option("--est", est_path, "estimated trajectory (any format, ORB-SLAM3 files as written, BAG:/topic)")
      ->required();
  app.add_option("--out", out_dir,
                 "write metrics.json, pose_errors.csv, rpe_errors.csv, "
                 "report.md, report.html and config.yaml here");
  app.add_flag("--no-plots", no_plots, "do not run reports/plot_eval.py");
  AddEvalOptions(app, &options);
  AddTrajectoryArgs(app, "ref", "reference", &ref_args);
  AddTrajectoryArgs(app, "est", "estimate", &est_args);
  if (int code = ParseCli(app, argc, argv); code >= 0) return code;
  options.Check();

  EvalInputs inputs{ref_path, est_path, "", ""};
  TrajectoryReadInfo ref_info, est_info;
  const Trajectory ref = LoadTrajectory(ref_path, MakeTrajectoryReadOptions(ref_args), &ref_info);
  const Trajectory est = LoadTrajectory(est_path, MakeTrajectoryReadOptions(est_args), &est_info);
  inputs.ref_description = Describe(ref_info);
  inputs.est_description = Describe(est_info);
  EvalResult result = EvaluateMaps(ref, est, est_info.map_starts, options);
  std::vector<std::string> read_warnings = ref_info.warnings;
  read_warnings.insert(read_warnings.end(), est_info.warnings.begin(), est_info.warnings.end());
  result.warnings.insert(result.warnings.begin(), read_warnings.begin(), read_warnings.end());
  std::cout << FormatEvalSummary(result, inputs);
  if (!out_dir.empty()) {
    ReportOptions ro;
    ro.plots = !no_plots;
    const EvalOutputs outputs = WriteEvalOutputs(out_dir, result, inputs, options, ro);
    std::cout << "wrote " << outputs.files.size() << " files to " << out_dir
              << (outputs.plots_drawn ? "" : " (plots skipped: " + outputs.plots_note + ")")
              << "\n";
  }
  return kExitOk;
}

}  // namespace inspectmap::tools
