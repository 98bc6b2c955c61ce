// Many sequences x many systems (`inspectmap compare`): each system's runs are
// evaluated against each sequence's reference, summarised by median and spread, and
// written as paper-style tables (rows = sequences, columns = systems, best per row
// marked) in Markdown, CSV, LaTeX and HTML, plus a per-system summary.
//
// Sequences are the reference files of a folder: `<seq>.txt` / `<seq>.csv` (any
// trajectory format; an untimed KITTI file takes its stamps from `<seq>.times.txt`
// beside it). A system is NAME=PATTERN (or NAME:ALIGN=PATTERN to override the
// alignment for that system, e.g. sim3 for a monocular system). PATTERN is a path
// with the placeholders
//   {seq}   the sequence name (the reference file's name without extension)
//   {run}   the run number 1..N (--runs N); a pattern without {run} has one run.
// A run whose file does not exist is "missing", one that cannot be read or evaluated
// is "failed" (with the reason); neither is ever dropped silently.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "eval/eval_options.h"
#include "eval/evaluate.h"

namespace inspectmap {

struct CompareSystem {
  std::string name;
  std::string pattern;
  std::string align;  // "" = CompareOptions::eval.align
};
// Parses "NAME=PATTERN" or "NAME:ALIGN=PATTERN". Throws InputError.
CompareSystem ParseSystemSpec(std::string_view spec);
// Replaces {seq} and {run} in `pattern`.
std::string ExpandPattern(std::string_view pattern, const std::string& sequence, int run);

struct CompareSequence {
  std::string name;
  std::filesystem::path reference;
  std::filesystem::path kitti_times;  // empty unless <name>.times.txt exists
};
// The reference files in `dir` sorted by name; `only` (if not empty) keeps those
// names, in that order, and an unknown name is an InputError.
std::vector<CompareSequence> ListSequences(const std::filesystem::path& dir,
                                           const std::vector<std::string>& only = {});

// Table metrics (lower is better): ate_rmse [m], ate_mean [m], ate_median [m],
// ate_max [m], ate_rot_rmse [deg], rpe_trans_rmse [m], rpe_rot_rmse [deg] (first
// RPE delta), drift_trans [%], drift_rot [deg/100 m].
const std::vector<std::string>& CompareMetricNames();
// The metric of one evaluation; NaN when n/a. Throws InputError for an unknown name.
double MetricValue(const EvalResult& result, const std::string& metric);

struct CompareOptions {
  int runs = 1;                        // runs per system and sequence ({run} = 1..runs)
  std::string metric = "ate_rmse";     // see CompareMetricNames()
  std::vector<std::string> sequences;  // empty = every reference in the folder
  int precision = 4;                   // decimals in the tables
  EvalOptions eval;

  void Visit(OptionVisitor& v);
  void Check() const;
};

enum class RunStatus { kOk, kMissing, kFailed, kNoValue };
// "ok", "missing", "failed", "n/a".
std::string ToString(RunStatus status);

struct RunOutcome {
  int run = 1;
  std::string path;
  RunStatus status = RunStatus::kMissing;
  double value = 0.0;   // the metric when status == kOk
  std::string message;  // why it failed / has no value
  // What the reader and the evaluation warned about (dropped repeated stamps, maps of
  // an ORB-SLAM3 atlas evaluated one by one, ...).
  std::vector<std::string> warnings;
};

struct CompareCell {
  std::vector<RunOutcome> runs;
  size_t ok = 0;        // runs with a value
  double median = 0.0;  // over the ok runs
  double min = 0.0, max = 0.0;
  bool best = false;  // smallest median of its row
  // The status shown when no run has a value: failed > n/a > missing.
  RunStatus status() const;
};

struct CompareTable {
  std::string metric;
  int runs = 1;
  std::vector<CompareSequence> sequences;
  std::vector<CompareSystem> systems;
  std::vector<std::vector<CompareCell>> cells;  // [sequence][system]
};

// Evaluates everything. Only bad options / an unreadable reference folder throw; a
// bad reference file or run becomes a "failed" cell.
CompareTable RunCompare(const std::filesystem::path& ref_dir,
                        const std::vector<CompareSystem>& systems, const CompareOptions& options);

// Table renderings. The cell text is "median" for one run, "median (Δ spread)" with
// spread = max - min over the ok runs, "[k/N]" appended when only k of N runs have a
// value; best per row in bold; "missing", "failed", "n/a" otherwise.
std::string CompareMarkdown(const CompareTable& table, int precision = 4);
// Long form: sequence,system,status,ok_runs,runs,median,min,max,spread,best,message.
std::string CompareCsv(const CompareTable& table);
std::string CompareLatex(const CompareTable& table, int precision = 4);
std::string CompareHtml(const CompareTable& table, int precision = 4);
// Per system: sequences with a value, ok runs, rows won, mean and median of medians.
std::string CompareSummaryMarkdown(const CompareTable& table, int precision = 4);
std::string CompareSummaryCsv(const CompareTable& table);

// Writes table.md (table + summary + failures), table.csv, table.tex, table.html,
// summary.csv and config.yaml into `dir`, atomically.
void WriteCompareOutputs(const std::filesystem::path& dir, const CompareTable& table,
                         const CompareOptions& options);

}  // namespace inspectmap
