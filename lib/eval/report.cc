#include "eval/report.h"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>

#include "util/atomic_file.h"
#include "util/error.h"
#include "util/log.h"

extern char** environ;

namespace inspectmap {
namespace {

using nlohmann::json;

// Plot files reports/plot_eval.py writes into <dir>/plots/, with their titles.
const std::vector<std::pair<std::string, std::string>>& PlotFiles() {
  static const std::vector<std::pair<std::string, std::string>> files = {
      {"trajectory_top.png", "Trajectory, top view (x-y)"},
      {"trajectory_side.png", "Trajectory, side view (x-z)"},
      {"error_colour.png", "ATE along the path"},
      {"error_time.png", "ATE over time"},
      {"rpe_box.png", "RPE per delta"},
  };
  return files;
}

json StatsJson(const ErrorStats& s) {
  if (!s.available())
    return json{{"count", 0},     {"rmse", nullptr}, {"mean", nullptr}, {"median", nullptr},
                {"std", nullptr}, {"min", nullptr},  {"max", nullptr}};
  return json{{"count", s.count}, {"rmse", s.rmse}, {"mean", s.mean}, {"median", s.median},
              {"std", s.std},     {"min", s.min},   {"max", s.max}};
}

std::string DeltaLabel(const RpeResult& r) {
  std::ostringstream ss;
  ss << r.delta << " " << ToString(r.unit);
  return ss.str();
}

// Rows (label, value) shared by the terminal, Markdown and HTML summaries.
std::vector<std::pair<std::string, std::string>> SummaryRows(const EvalResult& r) {
  std::vector<std::pair<std::string, std::string>> rows;
  rows.emplace_back("matched poses", std::to_string(r.matched) + " of " +
                                         std::to_string(r.est_poses) + " (ref " +
                                         std::to_string(r.ref_poses) + ")");
  rows.emplace_back(
      "alignment",
      ToString(r.align) +
          (r.align == AlignMode::kNone ? "" : " on " + std::to_string(r.align_poses) + " poses"));
  rows.emplace_back("ATE trans rmse [m]", FormatMetric(r.ate_trans_m.rmse));
  rows.emplace_back("ATE trans mean / median [m]",
                    FormatMetric(r.ate_trans_m.mean) + " / " + FormatMetric(r.ate_trans_m.median));
  rows.emplace_back("ATE trans std / min / max [m]", FormatMetric(r.ate_trans_m.std) + " / " +
                                                         FormatMetric(r.ate_trans_m.min) + " / " +
                                                         FormatMetric(r.ate_trans_m.max));
  rows.emplace_back("ATE rot rmse [deg]", FormatMetric(r.ate_rot_deg.rmse, 3));
  for (const RpeResult& rpe : r.rpe) {
    rows.emplace_back(
        "RPE " + DeltaLabel(rpe) + " trans rmse [m]",
        FormatMetric(rpe.trans_m.rmse) + " (" + std::to_string(rpe.pairs.size()) + " pairs)");
    rows.emplace_back("RPE " + DeltaLabel(rpe) + " rot rmse [deg]",
                      FormatMetric(rpe.rot_deg.rmse, 3));
  }
  rows.emplace_back("KITTI drift trans [%]",
                    r.drift.available() ? FormatMetric(r.drift.trans_percent, 3) + " (" +
                                              std::to_string(r.drift.segments) + " segments)"
                                        : "n/a (path too short)");
  rows.emplace_back("KITTI drift rot [deg/100 m]",
                    r.drift.available() ? FormatMetric(r.drift.rot_deg_per_100m, 3) : "n/a");
  rows.emplace_back("scale", FormatMetric(r.scale, 4));
  rows.emplace_back("completeness [%]", FormatMetric(100.0 * r.completeness, 1));
  rows.emplace_back("reference path [m]", FormatMetric(r.ref_path_length_m, 2));
  for (size_t m = 0; m < r.maps.size(); ++m) {
    const MapEvalResult& x = r.maps[m];
    std::string v = std::to_string(x.poses) + " poses, " + FormatSeconds(x.start_ns, 3) + "-" +
                    FormatSeconds(x.end_ns, 3) + " s: ";
    v += x.evaluated ? "ATE " + FormatMetric(x.ate_trans_m.rmse) + " m, scale " +
                           FormatMetric(x.scale, 4) + ", " +
                           FormatMetric(100.0 * x.completeness, 1) + " % of the reference" +
                           (m == r.largest_map ? " (the rows above)" : "")
                     : "not evaluated (" + x.note + ")";
    rows.emplace_back("map " + std::to_string(m), v);
  }
  if (!r.maps.empty())
    rows.emplace_back("all maps, completeness [%]", FormatMetric(100.0 * r.maps_completeness, 1));
  return rows;
}

std::string ReadBinary(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string OptionsLine(const EvalOptions& o) {
  std::ostringstream ss;
  ss << "align " << o.align << ", max_diff " << o.max_diff_s << " s, offset " << o.offset_s << " s"
     << (o.interpolate_ref ? ", reference interpolated" : "")
     << (o.est_body_from_cam.empty() ? "" : ", hand-eye body_from_cam applied");
  return ss.str();
}

}  // namespace

std::string FormatMetric(double value, int precision) {
  if (std::isnan(value)) return "n/a";
  std::ostringstream ss;
  ss << std::fixed << std::setprecision(precision) << value;
  return ss.str();
}

std::string FormatEvalSummary(const EvalResult& result, const EvalInputs& inputs) {
  std::ostringstream ss;
  ss << "reference: " << inputs.ref_path << " (" << inputs.ref_description << ")\n"
     << "estimate:  " << inputs.est_path << " (" << inputs.est_description << ")\n";
  const auto rows = SummaryRows(result);
  size_t width = 0;
  for (const auto& [k, v] : rows) width = std::max(width, k.size());
  for (const auto& [k, v] : rows)
    ss << "  " << std::left << std::setw(static_cast<int>(width)) << k << "  " << v << "\n";
  for (const std::string& w : result.warnings) ss << "warning: " << w << "\n";
  return ss.str();
}

std::string EvalMetricsJson(const EvalResult& r, const EvalInputs& inputs,
                            const EvalOptions& options) {
  json j;
  j["reference"] = {
      {"path", inputs.ref_path}, {"format", inputs.ref_description}, {"poses", r.ref_poses}};
  j["estimate"] = {
      {"path", inputs.est_path}, {"format", inputs.est_description}, {"poses", r.est_poses}};
  j["association"] = {{"matched", r.matched},
                      {"max_diff_s", options.max_diff_s},
                      {"offset_s", options.offset_s},
                      {"interpolate_ref", options.interpolate_ref}};
  const Eigen::Quaterniond q = r.ref_from_est.quaternion();
  const Eigen::Vector3d t = r.ref_from_est.translation();
  j["alignment"] = {{"mode", ToString(r.align)},
                    {"poses", r.align_poses},
                    {"scale", r.scale},
                    {"ref_from_est_translation", {t.x(), t.y(), t.z()}},
                    {"ref_from_est_quaternion_xyzw", {q.x(), q.y(), q.z(), q.w()}}};
  j["ate"] = {{"translation_m", StatsJson(r.ate_trans_m)},
              {"rotation_deg", StatsJson(r.ate_rot_deg)}};
  json rpe = json::array();
  for (const RpeResult& x : r.rpe) {
    rpe.push_back({{"delta", x.delta},
                   {"unit", ToString(x.unit)},
                   {"pairs", x.pairs.size()},
                   {"translation_m", StatsJson(x.trans_m)},
                   {"rotation_deg", StatsJson(x.rot_deg)}});
  }
  j["rpe"] = rpe;
  j["drift"] = {
      {"segments", r.drift.segments},
      {"lengths_m", options.drift_lengths_m},
      {"translation_percent", r.drift.available() ? json(r.drift.trans_percent) : json(nullptr)},
      {"rotation_deg_per_100m",
       r.drift.available() ? json(r.drift.rot_deg_per_100m) : json(nullptr)}};
  j["scale"] = r.scale;
  j["completeness"] = r.completeness;
  j["overlap_fraction"] = r.overlap_fraction;
  j["ref_path_length_m"] = r.ref_path_length_m;
  j["warnings"] = r.warnings;
  if (!r.maps.empty()) {
    json maps = json::array();
    for (const MapEvalResult& m : r.maps) {
      json x = {{"first_pose", m.first_pose},
                {"poses", m.poses},
                {"start_s", NsToSeconds(m.start_ns)},
                {"end_s", NsToSeconds(m.end_ns)},
                {"evaluated", m.evaluated}};
      if (m.evaluated) {
        x["matched"] = m.matched;
        x["scale"] = m.scale;
        x["ate_translation_m"] = StatsJson(m.ate_trans_m);
        x["completeness"] = m.completeness;
      } else {
        x["note"] = m.note;
      }
      maps.push_back(x);
    }
    j["maps"] = maps;
    j["largest_map"] = r.largest_map;
    j["maps_completeness"] = r.maps_completeness;
  }
  return j.dump(2) + "\n";
}

namespace {

// Appends `v` with `digits` significant digits (std::to_chars: several times faster
// than printf, which matters for a million RPE rows).
void AppendNumber(std::string* out, double v, int digits) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof(buf), v, std::chars_format::general, digits);
  out->append(buf, res.ptr);
}
void AppendInt(std::string* out, size_t v) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof(buf), v);
  out->append(buf, res.ptr);
}

}  // namespace

std::string PoseErrorsCsv(const EvalResult& r) {
  std::string out = "t_s,ref_x,ref_y,ref_z,est_x,est_y,est_z,trans_error_m,rot_error_deg\n";
  out.reserve(out.size() + r.per_pose.size() * 120);
  for (const PoseError& p : r.per_pose) {
    out += FormatSeconds(p.t_ns);
    for (int k = 0; k < 3; ++k) {
      out += ',';
      AppendNumber(&out, p.ref_position[k], 9);
    }
    for (int k = 0; k < 3; ++k) {
      out += ',';
      AppendNumber(&out, p.est_position[k], 9);
    }
    out += ',';
    AppendNumber(&out, p.trans_m, 9);
    out += ',';
    AppendNumber(&out, p.rot_deg, 9);
    out += '\n';
  }
  return out;
}

std::string RpeErrorsCsv(const EvalResult& r) {
  // Compact on purpose: 10 deltas over 100 000 poses are a million rows. i and j are
  // 0-based rows of pose_errors.csv; errors with 6 significant digits (metrics.json
  // holds the statistics at full precision); the unit is rpe_unit of config.yaml.
  std::string out = "delta,i,j,trans_error_m,rot_error_deg\n";
  size_t rows = 0;
  for (const RpeResult& x : r.rpe) rows += x.pairs.size();
  out.reserve(out.size() + rows * 40);
  for (const RpeResult& x : r.rpe) {
    std::string delta;
    AppendNumber(&delta, x.delta, 9);
    for (const RpePair& p : x.pairs) {
      out += delta;
      out += ',';
      AppendInt(&out, p.i);
      out += ',';
      AppendInt(&out, p.j);
      out += ',';
      AppendNumber(&out, p.trans_m, 6);
      out += ',';
      AppendNumber(&out, p.rot_deg, 6);
      out += '\n';
    }
  }
  return out;
}

std::string EvalReportMarkdown(const EvalResult& r, const EvalInputs& inputs,
                               const EvalOptions& options,
                               const std::vector<std::string>& plot_files,
                               const std::string& plots_note) {
  std::ostringstream ss;
  ss << "# Trajectory evaluation\n\n"
     << "- reference: `" << inputs.ref_path << "` (" << inputs.ref_description << ")\n"
     << "- estimate: `" << inputs.est_path << "` (" << inputs.est_description << ")\n"
     << "- settings: " << OptionsLine(options) << " (full set in `config.yaml`)\n\n"
     << "| metric | value |\n|---|---|\n";
  for (const auto& [k, v] : SummaryRows(r)) ss << "| " << k << " | " << v << " |\n";
  for (const std::string& w : r.warnings) ss << "\n> warning: " << w << "\n";
  ss << "\nDefinitions: docs/evaluation.md. Per-pose errors: `pose_errors.csv`; RPE pairs: "
        "`rpe_errors.csv`.\n\n## Plots\n\n";
  if (plot_files.empty()) ss << "Plots skipped: " << plots_note << "\n";
  for (const std::string& f : plot_files) ss << "![" << f << "](plots/" << f << ")\n\n";
  return ss.str();
}

std::string EvalReportHtml(const EvalResult& r, const EvalInputs& inputs,
                           const EvalOptions& options,
                           const std::vector<std::pair<std::string, std::string>>& plots,
                           const std::string& plots_note) {
  std::ostringstream ss;
  ss << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>inspectmap eval</title>\n"
        "<style>body{font-family:sans-serif;max-width:1000px;margin:2em auto}"
        "table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:4px 8px}"
        "img{max-width:100%}.warn{color:#a40}</style></head><body>\n"
     << "<h1>Trajectory evaluation</h1>\n<ul><li>reference: <code>" << HtmlEscape(inputs.ref_path)
     << "</code> (" << HtmlEscape(inputs.ref_description) << ")</li><li>estimate: <code>"
     << HtmlEscape(inputs.est_path) << "</code> (" << HtmlEscape(inputs.est_description)
     << ")</li><li>settings: " << HtmlEscape(OptionsLine(options)) << "</li></ul>\n"
     << "<table><tr><th>metric</th><th>value</th></tr>\n";
  for (const auto& [k, v] : SummaryRows(r)) {
    ss << "<tr><td>" << HtmlEscape(k) << "</td><td>" << HtmlEscape(v) << "</td></tr>\n";
  }
  ss << "</table>\n";
  for (const std::string& w : r.warnings)
    ss << "<p class=\"warn\">warning: " << HtmlEscape(w) << "</p>\n";
  ss << "<h2>Plots</h2>\n";
  if (plots.empty()) ss << "<p>Plots skipped: " << HtmlEscape(plots_note) << "</p>\n";
  for (const auto& [title, png] : plots) {
    ss << "<h3>" << HtmlEscape(title) << "</h3>\n<img alt=\"" << HtmlEscape(title)
       << "\" src=\"data:image/png;base64," << Base64Encode(png) << "\">\n";
  }
  ss << "</body></html>\n";
  return ss.str();
}

std::string Base64Encode(std::string_view bytes) {
  static const char* kTable = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const uint32_t v = (static_cast<uint8_t>(bytes[i]) << 16) |
                       (static_cast<uint8_t>(bytes[i + 1]) << 8) |
                       static_cast<uint8_t>(bytes[i + 2]);
    out += kTable[(v >> 18) & 63];
    out += kTable[(v >> 12) & 63];
    out += kTable[(v >> 6) & 63];
    out += kTable[v & 63];
  }
  if (i < bytes.size()) {
    uint32_t v = static_cast<uint8_t>(bytes[i]) << 16;
    if (i + 1 < bytes.size()) v |= static_cast<uint8_t>(bytes[i + 1]) << 8;
    out += kTable[(v >> 18) & 63];
    out += kTable[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? kTable[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

std::string HtmlEscape(std::string_view text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

int RunProgram(const std::vector<std::string>& argv, std::string* output) {
  IM_CHECK(!argv.empty());
  int fds[2];
  if (pipe(fds) != 0) return -1;
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[1], STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, fds[1], STDERR_FILENO);
  posix_spawn_file_actions_addclose(&actions, fds[0]);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv[0].c_str(), &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(fds[1]);
  if (rc != 0) {
    close(fds[0]);
    if (output) *output = "cannot start " + argv[0];
    return -1;
  }
  char buf[4096];
  ssize_t n;
  std::string text;
  while ((n = read(fds[0], buf, sizeof(buf))) > 0) text.append(buf, static_cast<size_t>(n));
  close(fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (output) *output = text;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string ResolvePython(const ReportOptions& options) {
  if (!options.python.empty()) return options.python;
  if (const char* env = std::getenv("INSPECTMAP_PYTHON"); env && *env) return env;
  return "/usr/bin/python3";
}

std::filesystem::path ResolveReportsDir(const ReportOptions& options) {
  if (!options.reports_dir.empty()) return options.reports_dir;
  if (const char* env = std::getenv("INSPECTMAP_REPORTS_DIR"); env && *env) return env;
  return INSPECTMAP_REPORTS_DIR;
}

EvalOutputs WriteEvalOutputs(const std::filesystem::path& dir, const EvalResult& result,
                             const EvalInputs& inputs, const EvalOptions& options,
                             const ReportOptions& report_options) {
  EvalOutputs out;
  std::filesystem::create_directories(dir);
  auto write = [&](const std::string& name, const std::string& content) {
    WriteFileAtomic(dir / name, content);
    out.files.push_back(dir / name);
  };
  write("config.yaml", OptionsToYaml(options));
  write("metrics.json", EvalMetricsJson(result, inputs, options));
  write("pose_errors.csv", PoseErrorsCsv(result));
  write("rpe_errors.csv", RpeErrorsCsv(result));

  std::vector<std::string> plot_names;
  std::vector<std::pair<std::string, std::string>> plots;
  if (!report_options.plots) {
    out.plots_note = "disabled (--no-plots)";
  } else {
    const std::string python = ResolvePython(report_options);
    const std::filesystem::path script = ResolveReportsDir(report_options) / "plot_eval.py";
    std::string log_text;
    int code = -1;
    if (access(python.c_str(), X_OK) != 0) {
      out.plots_note = python + " not found";
    } else if (!std::filesystem::is_regular_file(script)) {
      out.plots_note = script.string() + " not found";
    } else if ((code = RunProgram({python, script.string(), dir.string()}, &log_text)) != 0) {
      // Exit 3: matplotlib/numpy missing (the script says so on its last line).
      std::string last = log_text;
      while (!last.empty() && last.back() == '\n') last.pop_back();
      if (const size_t nl = last.rfind('\n'); nl != std::string::npos) last = last.substr(nl + 1);
      out.plots_note =
          (code == 3 ? "" : "plot_eval.py failed (exit " + std::to_string(code) + "): ") + last;
    }
    if (out.plots_note.empty()) {
      for (const auto& [file, title] : PlotFiles()) {
        const std::filesystem::path p = dir / "plots" / file;
        if (!std::filesystem::is_regular_file(p)) continue;
        plot_names.push_back(file);
        plots.emplace_back(title, ReadBinary(p));
        out.files.push_back(p);
      }
      out.plots_drawn = !plots.empty();
      if (!out.plots_drawn) out.plots_note = "plot_eval.py wrote no plots";
    }
    if (!out.plots_drawn) log::Warn("plots skipped: " + out.plots_note);
  }
  write("report.md", EvalReportMarkdown(result, inputs, options, plot_names, out.plots_note));
  write("report.html", EvalReportHtml(result, inputs, options, plots, out.plots_note));
  return out;
}

}  // namespace inspectmap
