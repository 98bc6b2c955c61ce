#include "bag/bag_trajectory.h"
#include "eval/compare.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <map>
#include <optional>
#include <sstream>

#include "eval/report.h"
#include "util/atomic_file.h"
#include "util/error.h"

namespace inspectmap {
namespace {

std::string Fixed(double v, int precision) { return FormatMetric(v, precision); }

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

// Cell text without emphasis (the renderers add bold for the best).
std::string CellText(const CompareCell& c, int runs, int precision) {
  if (c.ok == 0) return ToString(c.status());
  std::string s = Fixed(c.median, precision);
  if (c.ok > 1) s += " (Δ " + Fixed(c.max - c.min, precision) + ")";
  if (c.ok < c.runs.size())
    s += " [" + std::to_string(c.ok) + "/" + std::to_string(c.runs.size()) + "]";
  (void)runs;
  return s;
}

std::string LatexEscape(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '_' || c == '%' || c == '&' || c == '#' || c == '$') out += '\\';
    out += c;
  }
  return out;
}

struct SystemSummary {
  size_t sequences_ok = 0, runs_ok = 0, runs = 0, wins = 0;
  std::vector<double> medians;
};

std::vector<SystemSummary> Summaries(const CompareTable& t) {
  std::vector<SystemSummary> out(t.systems.size());
  for (const auto& row : t.cells) {
    for (size_t s = 0; s < row.size(); ++s) {
      out[s].runs += row[s].runs.size();
      out[s].runs_ok += row[s].ok;
      if (row[s].ok > 0) {
        ++out[s].sequences_ok;
        out[s].medians.push_back(row[s].median);
      }
      out[s].wins += row[s].best;
    }
  }
  return out;
}

double Mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? std::nan("") : s / static_cast<double>(v.size());
}

std::string MetricLabel(const std::string& metric) {
  static const std::map<std::string, std::string> labels = {
      {"ate_rmse", "ATE rmse [m]"},
      {"ate_mean", "ATE mean [m]"},
      {"ate_median", "ATE median [m]"},
      {"ate_max", "ATE max [m]"},
      {"ate_rot_rmse", "ATE rot rmse [deg]"},
      {"rpe_trans_rmse", "RPE trans rmse [m]"},
      {"rpe_rot_rmse", "RPE rot rmse [deg]"},
      {"drift_trans", "KITTI drift [%]"},
      {"drift_rot", "KITTI drift [deg/100 m]"}};
  auto it = labels.find(metric);
  return it == labels.end() ? metric : it->second;
}

}  // namespace

CompareSystem ParseSystemSpec(std::string_view spec) {
  const size_t eq = spec.find('=');
  if (eq == std::string_view::npos || eq == 0 || eq + 1 == spec.size()) {
    throw InputError("--system '" + std::string(spec) +
                     "': expected NAME=PATTERN or "
                     "NAME:ALIGN=PATTERN");
  }
  CompareSystem s;
  std::string name(spec.substr(0, eq));
  s.pattern = std::string(spec.substr(eq + 1));
  if (const size_t colon = name.find(':'); colon != std::string::npos) {
    s.align = name.substr(colon + 1);
    name = name.substr(0, colon);
    try {
      (void)AlignModeFromString(s.align);
    } catch (const InputError& e) {
      throw InputError("--system '" + std::string(spec) + "': " + e.message());
    }
  }
  if (name.empty()) throw InputError("--system '" + std::string(spec) + "': empty name");
  s.name = name;
  return s;
}

std::string ExpandPattern(std::string_view pattern, const std::string& sequence, int run) {
  std::string out(pattern);
  auto replace = [&out](const std::string& key, const std::string& value) {
    for (size_t p = out.find(key); p != std::string::npos; p = out.find(key, p + value.size())) {
      out.replace(p, key.size(), value);
    }
  };
  replace("{seq}", sequence);
  replace("{run}", std::to_string(run));
  return out;
}

std::vector<CompareSequence> ListSequences(const std::filesystem::path& dir,
                                           const std::vector<std::string>& only) {
  if (!std::filesystem::is_directory(dir)) {
    throw InputError(dir.string(), 0, "reference folder does not exist");
  }
  std::map<std::string, CompareSequence> found;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (!entry.is_regular_file()) continue;
    const std::string file = entry.path().filename().string();
    const std::string ext = entry.path().extension().string();
    if (ext != ".txt" && ext != ".csv") continue;
    if (file.size() > 10 && file.ends_with(".times.txt")) continue;
    if (file == "README.txt" || file == "times.txt") continue;
    CompareSequence s;
    s.name = entry.path().stem().string();
    s.reference = entry.path();
    const std::filesystem::path times = dir / (s.name + ".times.txt");
    if (std::filesystem::is_regular_file(times)) s.kitti_times = times;
    found[s.name] = s;
  }
  std::vector<CompareSequence> out;
  if (only.empty()) {
    for (auto& [name, s] : found) out.push_back(s);
  } else {
    for (const std::string& name : only) {
      auto it = found.find(name);
      if (it == found.end()) {
        throw InputError(dir.string(), 0, "no reference file for sequence '" + name + "'");
      }
      out.push_back(it->second);
    }
  }
  if (out.empty()) throw InputError(dir.string(), 0, "no reference trajectories (*.txt, *.csv)");
  return out;
}

const std::vector<std::string>& CompareMetricNames() {
  static const std::vector<std::string> names = {"ate_rmse",     "ate_mean",     "ate_median",
                                                 "ate_max",      "ate_rot_rmse", "rpe_trans_rmse",
                                                 "rpe_rot_rmse", "drift_trans",  "drift_rot"};
  return names;
}

double MetricValue(const EvalResult& r, const std::string& metric) {
  const double nan = std::nan("");
  if (metric == "ate_rmse") return r.ate_trans_m.rmse;
  if (metric == "ate_mean") return r.ate_trans_m.mean;
  if (metric == "ate_median") return r.ate_trans_m.median;
  if (metric == "ate_max") return r.ate_trans_m.max;
  if (metric == "ate_rot_rmse") return r.ate_rot_deg.rmse;
  if (metric == "rpe_trans_rmse") return r.rpe.empty() ? nan : r.rpe.front().trans_m.rmse;
  if (metric == "rpe_rot_rmse") return r.rpe.empty() ? nan : r.rpe.front().rot_deg.rmse;
  if (metric == "drift_trans") return r.drift.available() ? r.drift.trans_percent : nan;
  if (metric == "drift_rot") return r.drift.available() ? r.drift.rot_deg_per_100m : nan;
  std::string list;
  for (const std::string& n : CompareMetricNames()) list += (list.empty() ? "" : ", ") + n;
  throw InputError("unknown metric '" + metric + "' (expected one of " + list + ")");
}

void CompareOptions::Visit(OptionVisitor& v) {
  v.Field("runs", &runs, "runs per system and sequence ({run} = 1..runs)");
  v.Field("metric", &metric, "table metric (ate_rmse, rpe_trans_rmse, drift_trans, ...)");
  v.Field("precision", &precision, "decimals in the tables");
  v.Section("eval", &eval);
}

void CompareOptions::Check() const {
  CheckOption(runs >= 1, "runs", "must be >= 1");
  CheckOption(precision >= 0 && precision <= 12, "precision", "must be in [0, 12]");
  try {
    (void)MetricValue(EvalResult{}, metric);
  } catch (const InputError& e) {
    CheckOption(false, "metric", "is invalid: " + e.message());
  }
  eval.Check();
}

std::string ToString(RunStatus status) {
  switch (status) {
    case RunStatus::kOk:
      return "ok";
    case RunStatus::kMissing:
      return "missing";
    case RunStatus::kFailed:
      return "failed";
    case RunStatus::kNoValue:
      return "n/a";
  }
  return "?";
}

RunStatus CompareCell::status() const {
  if (ok > 0) return RunStatus::kOk;
  bool no_value = false;
  for (const RunOutcome& r : runs) {
    if (r.status == RunStatus::kFailed) return RunStatus::kFailed;
    no_value |= r.status == RunStatus::kNoValue;
  }
  return no_value ? RunStatus::kNoValue : RunStatus::kMissing;
}

CompareTable RunCompare(const std::filesystem::path& ref_dir,
                        const std::vector<CompareSystem>& systems, const CompareOptions& options) {
  options.Check();
  if (systems.empty()) throw InputError("compare: no --system given");
  CompareTable t;
  t.metric = options.metric;
  t.runs = options.runs;
  t.systems = systems;
  t.sequences = ListSequences(ref_dir, options.sequences);
  for (const CompareSequence& seq : t.sequences) {
    std::vector<CompareCell> row(systems.size());
    std::optional<Trajectory> ref;
    std::string ref_error;
    try {
      TrajectoryReadOptions ro;
      ro.kitti_times_file = seq.kitti_times;
      ref = LoadTrajectory(seq.reference.string(), ro);
    } catch (const std::exception& e) {
      ref_error = std::string("reference: ") + e.what();
    }
    for (size_t s = 0; s < systems.size(); ++s) {
      const CompareSystem& sys = systems[s];
      const bool has_run = sys.pattern.find("{run}") != std::string::npos;
      const int runs = has_run ? options.runs : 1;
      EvalOptions eo = options.eval;
      if (!sys.align.empty()) eo.align = sys.align;
      CompareCell& cell = row[s];
      std::vector<double> values;
      for (int run = 1; run <= runs; ++run) {
        RunOutcome o;
        o.run = run;
        o.path = ExpandPattern(sys.pattern, seq.name, run);
        bool is_bag = false;
        try {
          is_bag = ParseBagTrajectorySpec(o.path).has_value();
        } catch (const InputError&) {
          is_bag = true;  // a malformed bag spec: let the read below say what is wrong
        }
        if (!is_bag && !std::filesystem::exists(o.path)) {
          o.status = RunStatus::kMissing;
          o.message = "no file " + o.path;
        } else if (!ref) {
          o.status = RunStatus::kFailed;
          o.message = ref_error;
        } else {
          try {
            TrajectoryReadOptions ro;
            ro.kitti_times_file = seq.kitti_times;
            TrajectoryReadInfo info;
            const Trajectory est = LoadTrajectory(o.path, ro, &info);
            const EvalResult result = EvaluateMaps(*ref, est, info.map_starts, eo);
            o.warnings = info.warnings;
            o.warnings.insert(o.warnings.end(), result.warnings.begin(), result.warnings.end());
            const double v = MetricValue(result, options.metric);
            if (std::isnan(v)) {
              o.status = RunStatus::kNoValue;
              o.message = options.metric + " is n/a for this run";
            } else {
              o.status = RunStatus::kOk;
              o.value = v;
              values.push_back(v);
            }
          } catch (const std::exception& e) {
            o.status = RunStatus::kFailed;
            o.message = e.what();
          }
        }
        cell.runs.push_back(o);
      }
      cell.ok = values.size();
      if (!values.empty()) {
        cell.median = Median(values);
        cell.min = *std::min_element(values.begin(), values.end());
        cell.max = *std::max_element(values.begin(), values.end());
      }
    }
    // Best per row: the smallest median (ties all marked).
    double best = std::numeric_limits<double>::infinity();
    for (const CompareCell& c : row) {
      if (c.ok > 0) best = std::min(best, c.median);
    }
    for (CompareCell& c : row) c.best = c.ok > 0 && c.median == best;
    t.cells.push_back(std::move(row));
  }
  return t;
}

std::string CompareMarkdown(const CompareTable& t, int precision) {
  std::ostringstream ss;
  ss << "| sequence |";
  for (const CompareSystem& s : t.systems) ss << " " << s.name << " |";
  ss << "\n|---|";
  for (size_t i = 0; i < t.systems.size(); ++i) ss << "---|";
  ss << "\n";
  for (size_t q = 0; q < t.sequences.size(); ++q) {
    ss << "| " << t.sequences[q].name << " |";
    for (const CompareCell& c : t.cells[q]) {
      const std::string text = CellText(c, t.runs, precision);
      ss << " " << (c.best ? "**" + text + "**" : text) << " |";
    }
    ss << "\n";
  }
  return ss.str();
}

std::string CompareCsv(const CompareTable& t) {
  std::ostringstream ss;
  ss << "sequence,system,status,ok_runs,runs,median,min,max,spread,best,message\n";
  auto quote = [](std::string s) {
    std::string out = "\"";
    for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
    return out + "\"";
  };
  ss << std::setprecision(10);
  for (size_t q = 0; q < t.sequences.size(); ++q) {
    for (size_t s = 0; s < t.systems.size(); ++s) {
      const CompareCell& c = t.cells[q][s];
      ss << t.sequences[q].name << "," << t.systems[s].name << "," << ToString(c.status()) << ","
         << c.ok << "," << c.runs.size() << ",";
      if (c.ok > 0) {
        ss << c.median << "," << c.min << "," << c.max << "," << c.max - c.min;
      } else {
        ss << ",,,";
      }
      std::string message;
      for (const RunOutcome& r : c.runs) {
        if (r.status == RunStatus::kOk) continue;
        if (!message.empty()) message += "; ";
        message += "run " + std::to_string(r.run) + " " + ToString(r.status) + ": " + r.message;
      }
      ss << "," << (c.best ? 1 : 0) << "," << quote(message) << "\n";
    }
  }
  return ss.str();
}

std::string CompareLatex(const CompareTable& t, int precision) {
  std::ostringstream ss;
  ss << "% " << MetricLabel(t.metric) << "; best per row in bold; generated by inspectmap compare\n"
     << "\\begin{tabular}{l" << std::string(t.systems.size(), 'r') << "}\n\\hline\nSequence";
  for (const CompareSystem& s : t.systems) ss << " & " << LatexEscape(s.name);
  ss << " \\\\\n\\hline\n";
  for (size_t q = 0; q < t.sequences.size(); ++q) {
    ss << LatexEscape(t.sequences[q].name);
    for (const CompareCell& c : t.cells[q]) {
      std::string text = CellText(c, t.runs, precision);
      // Δ is not in every LaTeX font encoding.
      for (size_t p = text.find("Δ"); p != std::string::npos; p = text.find("Δ")) {
        text.replace(p, std::string("Δ").size(), "$\\Delta$");
      }
      if (c.ok == 0) text = "\\textit{" + text + "}";
      ss << " & " << (c.best ? "\\textbf{" + text + "}" : text);
    }
    ss << " \\\\\n";
  }
  ss << "\\hline\n\\end{tabular}\n";
  return ss.str();
}

std::string CompareHtml(const CompareTable& t, int precision) {
  std::ostringstream ss;
  ss << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>inspectmap compare</title>"
        "<style>body{font-family:sans-serif}table{border-collapse:collapse}"
        "td,th{border:1px solid #ccc;padding:4px 8px;text-align:right}"
        "td:first-child{text-align:left}.missing,.failed,.na{color:#a40;font-style:italic}"
        "</style></head><body>\n<h1>"
     << HtmlEscape(MetricLabel(t.metric)) << "</h1>\n<table><tr><th>sequence</th>";
  for (const CompareSystem& s : t.systems) ss << "<th>" << HtmlEscape(s.name) << "</th>";
  ss << "</tr>\n";
  for (size_t q = 0; q < t.sequences.size(); ++q) {
    ss << "<tr><td>" << HtmlEscape(t.sequences[q].name) << "</td>";
    for (const CompareCell& c : t.cells[q]) {
      const std::string text = HtmlEscape(CellText(c, t.runs, precision));
      if (c.ok == 0) {
        const std::string cls = c.status() == RunStatus::kNoValue ? "na" : ToString(c.status());
        ss << "<td class=\"" << cls << "\">" << text << "</td>";
      } else {
        ss << "<td>" << (c.best ? "<b>" + text + "</b>" : text) << "</td>";
      }
    }
    ss << "</tr>\n";
  }
  ss << "</table>\n<h2>Per system</h2>\n<table><tr><th>system</th><th>sequences</th>"
        "<th>runs ok</th><th>best</th><th>mean</th><th>median</th></tr>\n";
  const auto sums = Summaries(t);
  for (size_t s = 0; s < t.systems.size(); ++s) {
    const SystemSummary& m = sums[s];
    ss << "<tr><td>" << HtmlEscape(t.systems[s].name) << "</td><td>" << m.sequences_ok << "/"
       << t.sequences.size() << "</td><td>" << m.runs_ok << "/" << m.runs << "</td><td>" << m.wins
       << "</td><td>" << Fixed(Mean(m.medians), precision) << "</td><td>"
       << (m.medians.empty() ? "n/a" : Fixed(Median(m.medians), precision)) << "</td></tr>\n";
  }
  ss << "</table>\n</body></html>\n";
  return ss.str();
}

std::string CompareSummaryMarkdown(const CompareTable& t, int precision) {
  std::ostringstream ss;
  ss << "| system | sequences with a value | runs ok | best in rows | mean of medians | "
        "median of medians |\n|---|---|---|---|---|---|\n";
  const auto sums = Summaries(t);
  for (size_t s = 0; s < t.systems.size(); ++s) {
    const SystemSummary& m = sums[s];
    ss << "| " << t.systems[s].name << " | " << m.sequences_ok << "/" << t.sequences.size() << " | "
       << m.runs_ok << "/" << m.runs << " | " << m.wins << " | "
       << Fixed(Mean(m.medians), precision) << " | "
       << (m.medians.empty() ? "n/a" : Fixed(Median(m.medians), precision)) << " |\n";
  }
  return ss.str();
}

std::string CompareSummaryCsv(const CompareTable& t) {
  std::ostringstream ss;
  ss << "system,sequences_ok,sequences,runs_ok,runs,best,mean_of_medians,median_of_medians\n"
     << std::setprecision(10);
  const auto sums = Summaries(t);
  for (size_t s = 0; s < t.systems.size(); ++s) {
    const SystemSummary& m = sums[s];
    ss << t.systems[s].name << "," << m.sequences_ok << "," << t.sequences.size() << ","
       << m.runs_ok << "," << m.runs << "," << m.wins << ",";
    if (!m.medians.empty())
      ss << Mean(m.medians) << "," << Median(m.medians);
    else
      ss << ",";
    ss << "\n";
  }
  return ss.str();
}

void WriteCompareOutputs(const std::filesystem::path& dir, const CompareTable& t,
                         const CompareOptions& options) {
  std::filesystem::create_directories(dir);
  const int p = options.precision;
  std::ostringstream md;
  md << "# " << MetricLabel(t.metric) << "\n\nBest per row in bold; cells are the median over "
     << "runs, (Δ spread = max - min), [k/N] when only k of N runs gave a value.\n\n"
     << CompareMarkdown(t, p) << "\n## Per system\n\n"
     << CompareSummaryMarkdown(t, p);
  std::string failures;
  for (size_t q = 0; q < t.sequences.size(); ++q) {
    for (size_t s = 0; s < t.systems.size(); ++s) {
      for (const RunOutcome& r : t.cells[q][s].runs) {
        if (r.status == RunStatus::kOk) continue;
        failures += "- " + t.systems[s].name + " / " + t.sequences[q].name + " run " +
                    std::to_string(r.run) + ": " + ToString(r.status) + " (" + r.message + ")\n";
      }
    }
  }
  if (!failures.empty()) md << "\n## Runs without a value\n\n" << failures;
  std::string warnings;
  for (size_t q = 0; q < t.sequences.size(); ++q)
    for (size_t s = 0; s < t.systems.size(); ++s)
      for (const RunOutcome& r : t.cells[q][s].runs)
        for (const std::string& w : r.warnings)
          warnings += "- " + t.systems[s].name + " / " + t.sequences[q].name + " run " +
                      std::to_string(r.run) + ": " + w + "\n";
  if (!warnings.empty()) md << "\n## Warnings\n\n" << warnings;
  WriteFileAtomic(dir / "table.md", md.str());
  WriteFileAtomic(dir / "table.csv", CompareCsv(t));
  WriteFileAtomic(dir / "table.tex", CompareLatex(t, p));
  WriteFileAtomic(dir / "table.html", CompareHtml(t, p));
  WriteFileAtomic(dir / "summary.csv", CompareSummaryCsv(t));
  WriteFileAtomic(dir / "config.yaml", OptionsToYaml(options));
}

}  // namespace inspectmap
