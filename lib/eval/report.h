// Outputs of `inspectmap eval`: metrics.json, per-pose and per-pair error CSVs,
// report.md, a self-contained report.html (plots embedded as base64 PNG), the
// effective config.yaml, and the short terminal summary.
//
// Plots are drawn by reports/plot_eval.py with matplotlib through /usr/bin/python3
// (override with INSPECTMAP_PYTHON; the script folder with INSPECTMAP_REPORTS_DIR).
// When the interpreter or matplotlib is missing, everything else is still written and
// the outputs say that the plots were skipped.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "eval/eval_options.h"
#include "eval/evaluate.h"

namespace inspectmap {

// Where the inputs came from, for the reports.
struct EvalInputs {
  std::string ref_path;
  std::string est_path;
  std::string ref_description;  // TrajectoryReadInfo::description (+ producer)
  std::string est_description;
};

struct ReportOptions {
  bool plots = true;  // run reports/plot_eval.py
  // Interpreter; empty = $INSPECTMAP_PYTHON or /usr/bin/python3.
  std::string python;
  // Folder holding plot_eval.py; empty = $INSPECTMAP_REPORTS_DIR or the source tree's
  // reports/ (compiled in).
  std::filesystem::path reports_dir;
};

// What WriteEvalOutputs produced.
struct EvalOutputs {
  std::vector<std::filesystem::path> files;
  bool plots_drawn = false;
  std::string plots_note;  // why the plots were skipped ("" when drawn)
};

// A number with `precision` decimals, or "n/a" for NaN.
std::string FormatMetric(double value, int precision = 4);

// The terminal summary: a small aligned table of ATE, RPE, drift, scale, completeness.
std::string FormatEvalSummary(const EvalResult& result, const EvalInputs& inputs);

// The single-file outputs (also used by tests).
std::string EvalMetricsJson(const EvalResult& result, const EvalInputs& inputs,
                            const EvalOptions& options);
// t_s, ref xyz, aligned est xyz, trans_error_m, rot_error_deg: one row per matched pose.
std::string PoseErrorsCsv(const EvalResult& result);
// delta, i, j (0-based rows of pose_errors.csv), trans_error_m, rot_error_deg: one
// row per RPE pair (the delta's unit is rpe_unit in config.yaml).
std::string RpeErrorsCsv(const EvalResult& result);
std::string EvalReportMarkdown(const EvalResult& result, const EvalInputs& inputs,
                               const EvalOptions& options,
                               const std::vector<std::string>& plot_files,
                               const std::string& plots_note);
// `plots` = (title, PNG bytes), embedded as data: URIs.
std::string EvalReportHtml(const EvalResult& result, const EvalInputs& inputs,
                           const EvalOptions& options,
                           const std::vector<std::pair<std::string, std::string>>& plots,
                           const std::string& plots_note);

// Writes everything into `dir` (created), each file atomically. Plot failures are
// not errors: they are reported in plots_note (and logged as a warning).
EvalOutputs WriteEvalOutputs(const std::filesystem::path& dir, const EvalResult& result,
                             const EvalInputs& inputs, const EvalOptions& options,
                             const ReportOptions& report_options = {});

// RFC 4648 base64.
std::string Base64Encode(std::string_view bytes);
// HTML-escapes &, <, >, ".
std::string HtmlEscape(std::string_view text);

// Runs argv[0] with arguments (no shell); returns its exit code (-1 if it could not be
// started or was killed) and its merged stdout/stderr in *output.
int RunProgram(const std::vector<std::string>& argv, std::string* output);

// The interpreter and the reports folder ReportOptions resolve to.
std::string ResolvePython(const ReportOptions& options);
std::filesystem::path ResolveReportsDir(const ReportOptions& options);

}  // namespace inspectmap
