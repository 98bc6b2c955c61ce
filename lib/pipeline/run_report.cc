// The run report (see run_report.h).
#include "pipeline/run_report.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>

#include "eval/report.h"
#include "util/run_summary.h"
#include "util/atomic_file.h"
#include "util/error.h"

namespace inspectmap {
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

json ReadJson(const fs::path& path) {
  std::ifstream in(path);
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    throw InputError(path.string(), 0, std::string("cannot parse JSON: ") + e.what());
  }
}

std::string ReadBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool IsFile(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}
bool IsDir(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec);
}

// A JSON number with `precision` decimals; "n/a" for null or absent.
std::string Num(const json& j, int precision = 4) {
  if (!j.is_number()) return "n/a";
  return FormatMetric(j.get<double>(), precision);
}
std::string Int(const json& j) {
  if (!j.is_number()) return "n/a";
  return std::to_string(j.get<long long>());
}
// An RPE delta: "1" for whole numbers, else as many decimals as it needs.
std::string Delta(const json& j) {
  if (!j.is_number()) return "n/a";
  const double v = j.get<double>();
  if (v == std::floor(v) && std::abs(v) < 1e15) return std::to_string(static_cast<long long>(v));
  std::ostringstream ss;
  ss << v;
  return ss.str();
}
std::string Str(const json& j) { return j.is_string() ? j.get<std::string>() : ""; }
// j[a][b]... or null.
const json& At(const json& j, std::initializer_list<const char*> keys) {
  static const json null;
  const json* cur = &j;
  for (const char* k : keys) {
    if (!cur->is_object() || !cur->contains(k)) return null;
    cur = &(*cur)[k];
  }
  return *cur;
}

std::string Bytes(uintmax_t n) {
  std::ostringstream ss;
  ss << std::fixed << std::setprecision(1);
  if (n >= (1u << 20)) ss << static_cast<double>(n) / (1 << 20) << " MB";
  else if (n >= 1024) ss << static_cast<double>(n) / 1024 << " kB";
  else ss << n << " B";
  return ss.str();
}

uintmax_t Size(const fs::path& p) {
  std::error_code ec;
  if (fs::is_regular_file(p, ec)) return fs::file_size(p, ec);
  uintmax_t total = 0;
  for (auto it = fs::recursive_directory_iterator(p, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec))
    if (it->is_regular_file(ec)) total += it->file_size(ec);
  return total;
}

struct StageInfo {
  std::string name, command, status, hash;
  double seconds = 0, last_seconds = -1;
  double peak_rss_mb = 0;  // this run's, else the last successful run's [MiB]
  fs::path dir;
};

// The HTML page and the Markdown file, written side by side.
class Doc {
 public:
  Doc(fs::path out_dir) : out_dir_(std::move(out_dir)) {}

  std::string Rel(const fs::path& target) const {
    std::error_code ec;
    fs::path rel = fs::relative(target, out_dir_, ec);
    if (ec || rel.empty()) rel = fs::absolute(target, ec);
    return rel.generic_string();
  }
  void Heading(int level, const std::string& text) {
    html_ << "<h" << level << ">" << HtmlEscape(text) << "</h" << level << ">\n";
    md_ << "\n" << std::string(level, '#') << " " << text << "\n\n";
  }
  void Para(const std::string& text, const std::string& cls = "") {
    html_ << "<p" << (cls.empty() ? "" : " class=\"" + cls + "\"") << ">" << HtmlEscape(text)
          << "</p>\n";
    md_ << text << "\n\n";
  }
  // Rows of cells; a cell "<link>path" becomes a relative link to path.
  void Table(const std::vector<std::string>& header,
             const std::vector<std::vector<std::string>>& rows) {
    html_ << "<table><tr>";
    for (const std::string& h : header) html_ << "<th>" << HtmlEscape(h) << "</th>";
    html_ << "</tr>\n";
    md_ << "|";
    for (const std::string& h : header) md_ << " " << h << " |";
    md_ << "\n|";
    for (size_t i = 0; i < header.size(); ++i) md_ << "---|";
    md_ << "\n";
    for (const auto& row : rows) {
      html_ << "<tr>";
      md_ << "|";
      for (const std::string& c : row) {
        html_ << "<td>" << HtmlCell(c) << "</td>";
        md_ << " " << MdCell(c) << " |";
      }
      html_ << "</tr>\n";
      md_ << "\n";
    }
    html_ << "</table>\n";
    md_ << "\n";
  }
  static std::string Link(const fs::path& target) { return "<link>" + target.string(); }
  void Image(const std::string& title, const fs::path& png) {
    html_ << "<figure><img alt=\"" << HtmlEscape(title) << "\" src=\"data:image/png;base64,"
          << Base64Encode(ReadBytes(png)) << "\"><figcaption>" << HtmlEscape(title)
          << "</figcaption></figure>\n";
    md_ << "![" << title << "](" << Rel(png) << ")\n\n";
  }
  void List(const std::vector<std::string>& items) {
    html_ << "<ul>";
    for (const std::string& i : items) {
      html_ << "<li>" << HtmlCell(i) << "</li>";
      md_ << "- " << MdCell(i) << "\n";
    }
    html_ << "</ul>\n";
    md_ << "\n";
  }
  std::string html() const { return html_.str(); }
  std::string md() const { return md_.str(); }

 private:
  std::string HtmlCell(const std::string& c) const {
    if (c.rfind("<link>", 0) == 0) {
      const fs::path target = c.substr(6);
      const std::string rel = Rel(target);
      std::string label = target.filename().string();
      if (label.empty()) label = rel;
      return "<a href=\"" + HtmlEscape(rel) + (IsDir(target) ? "/" : "") + "\">" + HtmlEscape(rel) +
             "</a>";
    }
    if (c == "not produced") return "<span class=\"missing\">not produced</span>";
    return HtmlEscape(c);
  }
  std::string MdCell(const std::string& c) const {
    if (c.rfind("<link>", 0) == 0) {
      const std::string rel = Rel(c.substr(6));
      return "[" + rel + "](" + rel + ")";
    }
    std::string s = c;
    for (size_t p = 0; (p = s.find('|', p)) != std::string::npos; p += 2) s.replace(p, 1, "\\|");
    return s;
  }

  fs::path out_dir_;
  std::ostringstream html_, md_;
};

std::vector<StageInfo> StagesFromManifest(const json& m, const fs::path& run_dir) {
  std::vector<StageInfo> out;
  if (!m.contains("stages") || !m["stages"].is_array()) return out;
  for (const json& s : m["stages"]) {
    StageInfo x;
    x.name = Str(s.value("name", json()));
    x.command = Str(s.value("command", json()));
    x.status = Str(s.value("status", json()));
    x.hash = Str(s.value("config_hash", json()));
    x.seconds = s.value("seconds", 0.0);
    if (s.contains("last_success") && s["last_success"].is_object())
      x.last_seconds = s["last_success"].value("seconds", -1.0);
    x.peak_rss_mb = s.value("peak_rss_mb", 0.0);
    if (x.peak_rss_mb <= 0 && s.contains("last_success") && s["last_success"].is_object())
      x.peak_rss_mb = s["last_success"].value("peak_rss_mb", 0.0);
    x.dir = run_dir / x.name;
    if (!x.name.empty()) out.push_back(x);
  }
  return out;
}

bool LooksLikeExport(const fs::path& d) {
  for (const char* f : {"grid.yaml", "map.pcd", "octomap.bt", "route.geojson", "colmap"})
    if (fs::exists(d / f)) return true;
  return false;
}

// Without a manifest: RUN itself, its sub-folders and their export/ folders, by the files
// each holds.
std::vector<StageInfo> StagesFromFiles(const fs::path& run_dir) {
  std::vector<StageInfo> out;
  auto add = [&](const fs::path& d, const std::string& name) {
    StageInfo x;
    x.name = name;
    x.dir = d;
    x.status = "found";
    if (IsFile(d / "summary.json")) x.command = "track";
    else if (IsFile(d / "metrics.json")) x.command = "eval";
    else if (LooksLikeExport(d)) x.command = "export";
    else if (IsDir(d / "mav0") || IsFile(d / "world.yaml")) x.command = "simulate";
    if (!x.command.empty()) out.push_back(x);
  };
  add(run_dir, ".");
  std::vector<fs::path> dirs;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(run_dir, ec))
    if (e.is_directory() && e.path().filename() != "report" &&
        e.path().filename().string().front() != '.')
      dirs.push_back(e.path());
  std::sort(dirs.begin(), dirs.end());
  for (const fs::path& d : dirs) {
    add(d, d.filename().string());
    if (IsFile(d / "summary.json") && IsDir(d / "export")) add(d / "export", d.filename().string() + "/export");
  }
  return out;
}

void RunSection(Doc& doc, const json& m, const fs::path& run_dir, bool have_manifest,
                const std::vector<StageInfo>& stages) {
  std::vector<std::vector<std::string>> rows;
  rows.push_back({"run folder", Doc::Link(run_dir)});
  if (have_manifest) {
    rows.push_back({"pipeline", Str(At(m, {"pipeline", "name"})) + " (" +
                                    Str(At(m, {"pipeline", "file"})) + ", sha256 " +
                                    Str(At(m, {"pipeline", "sha256"})).substr(0, 12) + ")"});
    const std::string status = Str(m.value("status", json()));
    if (status == "running") {
      // Written by a report stage of the pipeline itself: the stages before it are done.
      size_t done = 0, ran = 0;
      double seconds = 0;
      for (const StageInfo& s : stages) {
        done += s.status == "ran" || s.status == "skipped";
        ran += s.status == "ran";
        if (s.status == "ran") seconds += s.seconds;
      }
      rows.push_back({"status", "running when this report was written: " + std::to_string(done) +
                                    " of " + std::to_string(stages.size()) + " stages done (" +
                                    std::to_string(ran) + " ran, " + std::to_string(done - ran) +
                                    " skipped as unchanged)"});
      rows.push_back({"started (UTC)", Str(m.value("started", json()))});
      rows.push_back({"seconds of the stages run", FormatMetric(seconds, 1)});
    } else {
      rows.push_back({"status", status});
      rows.push_back({"started / ended (UTC)",
                      Str(m.value("started", json())) + " / " + Str(m.value("ended", json()))});
      rows.push_back({"seconds", Num(m.value("seconds", json()), 1)});
    }
    rows.push_back({"inspectmap", Str(m.value("inspectmap_version", json())) + ", built with " +
                                      Str(m.value("compiler", json()))});
    const std::string dataset = Str(m.value("dataset", json()));
    rows.push_back({"data set", dataset.empty() ? "none (simulated or not used)" : dataset});
    std::string seeds;
    if (m.contains("seeds") && m["seeds"].is_object())
      for (const auto& [k, v] : m["seeds"].items())
        seeds += (seeds.empty() ? "" : ", ") + k + ": " + (v.is_string() ? v.get<std::string>() : v.dump());
    rows.push_back({"seeds", seeds.empty() ? "none given (scenario defaults)" : seeds});
    if (m.contains("command_line")) rows.push_back({"command", Str(m["command_line"])});
  } else {
    rows.push_back({"manifest.json", "not produced"});
  }
  doc.Table({"run", ""}, rows);
}

void StagesSection(Doc& doc, const std::vector<StageInfo>& stages, bool have_manifest) {
  doc.Heading(2, "Stages");
  std::vector<std::vector<std::string>> rows;
  for (size_t i = 0; i < stages.size(); ++i) {
    const StageInfo& s = stages[i];
    std::string seconds = "-";
    if (s.status == "ran" || s.status == "failed") seconds = FormatMetric(s.seconds, 1);
    const std::string last = s.last_seconds >= 0 ? FormatMetric(s.last_seconds, 1) : "-";
    const std::string status =
        s.status == "running" && s.command == "report" ? "writing this report" : s.status;
    const std::string mib = s.peak_rss_mb > 0 ? FormatMetric(s.peak_rss_mb, 0) : "-";
    rows.push_back({std::to_string(i + 1), s.name, s.command, status, seconds, last, mib,
                    s.hash.substr(0, 12), IsDir(s.dir) ? Doc::Link(s.dir) : "not produced"});
  }
  doc.Table({"#", "stage", "command", "status", "seconds", "last successful run [s]", "peak memory [MiB]",
             "config hash", "output"},
            rows);
  if (!have_manifest) doc.Para("Stages found by their files (no manifest.json).");
}

void TrackSection(Doc& doc, const StageInfo& s, RunReportResult* result) {
  doc.Heading(2, "Tracking: " + s.name);
  const fs::path summary = s.dir / "summary.json";
  if (!IsFile(summary)) {
    doc.Para(summary.string() + ": not produced", "missing");
    result->not_produced.push_back(s.name + "/summary.json");
    return;
  }
  result->included.push_back("track: " + s.name);
  const json j = ReadSummaryFiles(s.dir);
  const json& ms = At(j, {"ms_per_frame"});
  doc.Table({"tracking", ""},
            {{"RGB-D pairs", Int(At(j, {"pairs"}))},
             {"frames processed", Int(At(j, {"frames_processed"}))},
             {"tracked", Int(At(j, {"tracked"}))},
             {"lost", Int(At(j, {"lost"}))},
             {"relocalised", Int(At(j, {"relocalised"}))},
             {"keyframes", Int(At(j, {"keyframes"}))},
             {"map points", Int(At(j, {"map_points"}))},
             {"wall time [s]", Num(At(j, {"wall_s"}), 1)}});
  doc.Heading(3, "Milliseconds per frame");
  doc.Table({"features", "tracking", "mapping", "total (mean)", "total (median)", "total (p95)"},
            {{Num(At(ms, {"features_mean"}), 1), Num(At(ms, {"tracking_mean"}), 1),
              Num(At(ms, {"mapping_mean"}), 1), Num(At(ms, {"total_mean"}), 1),
              Num(At(ms, {"total_median"}), 1), Num(At(ms, {"total_p95"}), 1)}});
  doc.Heading(3, "Lost spans");
  const json& spans = At(j, {"lost_spans"});
  if (!spans.is_array() || spans.empty()) {
    doc.Para("No lost spans: every processed frame was tracked.");
  } else {
    std::vector<std::vector<std::string>> rows;
    for (const json& sp : spans)
      rows.push_back({Int(At(sp, {"first_index"})) + ".." + Int(At(sp, {"last_index"})),
                      Num(At(sp, {"first_t_s"}), 3) + ".." + Num(At(sp, {"last_t_s"}), 3),
                      Str(At(sp, {"reason"}))});
    doc.Table({"frames", "time [s]", "reason"}, rows);
  }
  // A refine stage (inspectmap refine, docs/loop.md): its loops and global BA.
  const json& refine = At(j, {"refine"});
  if (refine.is_object()) {
    doc.Heading(3, "Loop closure and global BA");
    std::vector<std::vector<std::string>> rows = {
        {"loop candidates", Int(At(refine, {"loops", "candidates"}))},
        {"verified", Int(At(refine, {"loops", "verified"}))},
        {"accepted", Int(At(refine, {"loops", "accepted"}))},
        {"observations fused", Int(At(refine, {"loops", "fused_observations"}))},
        {"pose graph", Str(At(refine, {"pose_graph"})).empty() ? "none (no loop)" : Str(At(refine, {"pose_graph"}))},
        {"global BA", Str(At(refine, {"ba", "backend"})).empty() ? "none" : Str(At(refine, {"ba", "backend"}))},
        {"mean reprojection error before / after [px]",
         Num(At(refine, {"ba", "mean_error_before_px"}), 3) + " / " + Num(At(refine, {"ba", "mean_error_after_px"}), 3)}};
    const json& g = At(refine, {"ground_truth"});
    if (g.is_object()) {
      rows.push_back({"loops correct (ground truth)", Int(At(g, {"accepted_correct"})) + " of " +
                                                          Int(At(refine, {"loops", "accepted"}))});
      rows.push_back({"revisits to find, found", Int(At(g, {"revisit_keyframes"})) + ", " + Int(At(g, {"found_keyframes"}))});
    }
    doc.Table({"refine", ""}, rows);
  }
  std::vector<std::vector<std::string>> files;
  std::vector<const char*> names = {"map.ply", "trajectory.txt", "keyframes.txt", "map.bin", "timing.csv", "log.txt"};
  if (refine.is_object()) names = {"trajectory.txt", "trajectory_odometry.txt", "keyframes.txt", "map.bin", "loops.csv",
                                   "bow_scores.csv", "log.txt"};
  for (const char* f : names) {
    const fs::path p = s.dir / f;
    files.push_back({f, IsFile(p) ? Doc::Link(p) : "not produced", IsFile(p) ? Bytes(Size(p)) : ""});
  }
  doc.Table({"file", "link", "size"}, files);
}

// A localise stage (inspectmap localise, docs/localise.md): a run localised in a saved map.
void LocaliseSection(Doc& doc, const StageInfo& s, RunReportResult* result) {
  doc.Heading(2, "Localisation in a saved map: " + s.name);
  const fs::path summary = s.dir / "summary.json";
  if (!IsFile(summary)) {
    doc.Para(summary.string() + ": not produced", "missing");
    result->not_produced.push_back(s.name + "/summary.json");
    return;
  }
  result->included.push_back("localise: " + s.name);
  const json j = ReadSummaryFiles(s.dir);
  const json& l = At(j, {"localise"});
  const json& ms = At(l, {"ms_per_frame"});
  const json& ratio = At(l, {"localised_ratio"});
  const double percent = ratio.is_number() ? 100.0 * ratio.get<double>() : 0.0;
  doc.Table({"localisation", ""},
            {{"map", Str(At(j, {"map", "path"})) + " (id " + Str(At(j, {"map", "id"})) + ")"},
             {"map keyframes / points", Int(At(j, {"map", "keyframes"})) + " / " + Int(At(j, {"map", "points"}))},
             {"odometry", Str(At(j, {"odometry", "source"}))},
             {"frames", Int(At(l, {"frames"}))},
             {"localised", Int(At(l, {"localised"})) + " (" + Num(percent, 1) +
                               " %; " + Int(At(l, {"tracked"})) + " tracked, " + Int(At(l, {"relocalised"})) +
                               " relocalised)"},
             {"posed by the odometry", Int(At(l, {"odometry"}))},
             {"lost", Int(At(l, {"lost"}))},
             {"first localised after [s]", Num(At(l, {"first_localised_s"}), 2)},
             {"ms per frame: reading / features / localisation (the odometry's own)",
              Num(At(ms, {"read_mean"}), 1) + " / " + Num(At(ms, {"features_mean"}), 1) + " / " +
                  Num(At(ms, {"localise_mean"}), 1) + " (" + Num(At(ms, {"odometry_mean"}), 1) + ")"}});
  const json& spans = At(l, {"spans"});
  if (spans.is_array() && !spans.empty()) {
    doc.Heading(3, "Odometry spans");
    std::vector<std::vector<std::string>> rows;
    for (const json& sp : spans)
      rows.push_back({Int(At(sp, {"first_index"})) + ".." + Int(At(sp, {"last_index"})),
                      Num(At(sp, {"first_t_s"}), 3) + ".." + Num(At(sp, {"last_t_s"}), 3),
                      At(sp, {"reattached"}).is_boolean() && At(sp, {"reattached"}).get<bool>() ? "yes" : "no",
                      Num(At(sp, {"correction_m"}), 3) + " m, " + Num(At(sp, {"correction_deg"}), 2) + " deg"});
    doc.Table({"frames", "time [s]", "re-attached", "correction"}, rows);
  }
  std::vector<std::vector<std::string>> files;
  for (const char* f : {"trajectory.txt", "frames.csv", "log.txt", "manifest.json"}) {
    const fs::path p = s.dir / f;
    files.push_back({f, IsFile(p) ? Doc::Link(p) : "not produced", IsFile(p) ? Bytes(Size(p)) : ""});
  }
  doc.Table({"file", "link", "size"}, files);
}

void EvalSection(Doc& doc, const StageInfo& s, RunReportResult* result) {
  doc.Heading(2, "Evaluation: " + s.name);
  const fs::path metrics = s.dir / "metrics.json";
  if (!IsFile(metrics)) {
    doc.Para(metrics.string() + ": not produced", "missing");
    result->not_produced.push_back(s.name + "/metrics.json");
    return;
  }
  result->included.push_back("eval: " + s.name);
  const json j = ReadJson(metrics);
  const json& ate = At(j, {"ate", "translation_m"});
  const json& ater = At(j, {"ate", "rotation_deg"});
  doc.Table({"evaluation", ""},
            {{"reference", Str(At(j, {"reference", "path"})) + " (" + Int(At(j, {"reference", "poses"})) +
                               " poses)"},
             {"estimate", Str(At(j, {"estimate", "path"})) + " (" + Int(At(j, {"estimate", "poses"})) +
                              " poses)"},
             {"matched poses", Int(At(j, {"association", "matched"}))},
             {"alignment", Str(At(j, {"alignment", "mode"})) + ", scale " + Num(At(j, {"alignment", "scale"}))},
             {"ATE translation RMSE [m]", Num(At(ate, {"rmse"}))},
             {"ATE translation mean / median [m]", Num(At(ate, {"mean"})) + " / " + Num(At(ate, {"median"}))},
             {"ATE translation std / max [m]", Num(At(ate, {"std"})) + " / " + Num(At(ate, {"max"}))},
             {"ATE rotation RMSE [deg]", Num(At(ater, {"rmse"}), 3)},
             {"completeness", At(j, {"completeness"}).is_number()
                                  ? FormatMetric(100.0 * At(j, {"completeness"}).get<double>(), 1) + " %"
                                  : "n/a"},
             {"reference path length [m]", Num(At(j, {"ref_path_length_m"}), 2)}});
  const json& rpe = At(j, {"rpe"});
  if (rpe.is_array() && !rpe.empty()) {
    std::vector<std::vector<std::string>> rows;
    for (const json& r : rpe)
      rows.push_back({Delta(At(r, {"delta"})) + " " + Str(At(r, {"unit"})), Int(At(r, {"pairs"})),
                      Num(At(r, {"translation_m", "rmse"})), Num(At(r, {"rotation_deg", "rmse"}), 3)});
    doc.Heading(3, "RPE");
    doc.Table({"delta", "pairs", "translation RMSE [m]", "rotation RMSE [deg]"}, rows);
  }
  if (At(j, {"warnings"}).is_array())
    for (const json& w : At(j, {"warnings"})) doc.Para("warning: " + Str(w), "warn");
  std::vector<fs::path> plots;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(s.dir / "plots", ec))
    if (e.path().extension() == ".png") plots.push_back(e.path());
  // The plots of reports/plot_eval.py in its order, with its titles; others after them.
  static const std::vector<std::pair<std::string, std::string>> kTitles = {
      {"trajectory_top", "Trajectory, top view (x-y)"},
      {"trajectory_side", "Trajectory, side view (x-z)"},
      {"error_colour", "ATE along the path"},
      {"error_time", "ATE over time"},
      {"rpe_box", "RPE per delta"},
  };
  auto rank = [&](const fs::path& p) {
    for (size_t i = 0; i < kTitles.size(); ++i)
      if (kTitles[i].first == p.stem().string()) return i;
    return kTitles.size();
  };
  std::sort(plots.begin(), plots.end(), [&](const fs::path& a, const fs::path& b) {
    return std::make_pair(rank(a), a.filename()) < std::make_pair(rank(b), b.filename());
  });
  doc.Heading(3, "Plots");
  if (plots.empty()) {
    doc.Para(s.name + "/plots: not produced", "missing");
    result->not_produced.push_back(s.name + "/plots");
  }
  for (const fs::path& p : plots) {
    const size_t i = rank(p);
    doc.Image(i < kTitles.size() ? kTitles[i].second : p.stem().string(), p);
  }
  const fs::path html = s.dir / "report.html";
  if (IsFile(html)) doc.Table({"full evaluation report"}, {{Doc::Link(html)}});
}

struct ExportFile {
  const char* file;
  const char* what;
};

void ExportSection(Doc& doc, const StageInfo& s, RunReportResult* result) {
  doc.Heading(2, "Map exports: " + s.name);
  result->included.push_back("export: " + s.name);
  const fs::path png = s.dir / "grid.png";
  if (IsFile(png)) {
    doc.Image("Occupancy grid of the route (grid.png: occupied black, free white, unknown grey; "
              "route red (other runs' routes blue, magenta, ...), start green, end blue)",
              png);
  } else {
    doc.Para(s.name + "/grid.png: not produced", "missing");
    result->not_produced.push_back(s.name + "/grid.png");
  }
  static const ExportFile kFiles[] = {
      {"map.ply", "coloured point cloud (MeshLab, CloudCompare)"},
      {"map.pcd", "point cloud for PCL (pcl_viewer)"},
      {"colmap", "COLMAP sparse model, text (colmap gui: File > Import model)"},
      {"colmap_bin", "COLMAP sparse model, binary"},
      {"octomap.bt", "OctoMap, maximum likelihood (octovis)"},
      {"octomap.ot", "OctoMap with probabilities"},
      {"grid.yaml", "occupancy grid, ROS map_server"},
      {"grid.pgm", "occupancy grid image"},
      {"route.geojson", "geo-referenced route and footprint (GeoJSON)"},
      {"route.kml", "geo-referenced route and footprint (KML)"},
      {"config.yaml", "effective export options"},
  };
  std::vector<std::vector<std::string>> rows;
  for (const ExportFile& f : kFiles) {
    const fs::path p = s.dir / f.file;
    const bool have = fs::exists(p);
    if (!have) result->not_produced.push_back(s.name + "/" + f.file);
    rows.push_back({f.file, f.what, have ? Doc::Link(p) : "not produced", have ? Bytes(Size(p)) : ""});
  }
  doc.Table({"file", "what", "link", "size"}, rows);
}

}  // namespace

RunReportResult WriteRunReport(const fs::path& run_dir, const fs::path& out_dir_arg) {
  if (!IsDir(run_dir)) throw InputError(run_dir.string(), 0, "run folder does not exist");
  const fs::path out_dir = out_dir_arg.empty() ? run_dir / "report" : out_dir_arg;
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw RuntimeError("cannot create " + out_dir.string() + ": " + ec.message());

  RunReportResult result;
  result.html = out_dir / "index.html";
  result.markdown = out_dir / "report.md";
  const fs::path manifest_path = run_dir / "manifest.json";
  const bool have_manifest = IsFile(manifest_path);
  const json manifest = have_manifest ? ReadJson(manifest_path) : json::object();
  std::vector<StageInfo> stages =
      have_manifest ? StagesFromManifest(manifest, run_dir) : StagesFromFiles(run_dir);
  if (!have_manifest) result.not_produced.push_back("manifest.json");

  const std::string title =
      have_manifest ? "Run report: " + Str(At(manifest, {"pipeline", "name"})) : "Run report: " + run_dir.filename().string();
  Doc doc(out_dir);
  doc.Heading(1, title);
  RunSection(doc, manifest, run_dir, have_manifest, stages);
  StagesSection(doc, stages, have_manifest);

  auto of = [&](std::initializer_list<const char*> commands) {
    std::vector<const StageInfo*> out;
    for (const StageInfo& s : stages)
      if (std::find_if(commands.begin(), commands.end(), [&](const char* c) { return s.command == c; }) !=
          commands.end())
        out.push_back(&s);
    return out;
  };
  const auto tracks = of({"track", "baseline", "refine"});
  const auto evals = of({"eval"});
  const auto exports = of({"export"});

  // The files a person opens first.
  doc.Heading(2, "Open these");
  std::vector<std::vector<std::string>> key_files;
  auto key = [&](const std::string& what, const std::vector<fs::path>& candidates) {
    for (const fs::path& p : candidates)
      if (fs::exists(p)) {
        key_files.push_back({what, Doc::Link(p)});
        return;
      }
    key_files.push_back({what, "not produced"});
  };
  std::vector<fs::path> ply, colmap, octo, grid, eval_html;
  for (const StageInfo* s : exports) {
    ply.push_back(s->dir / "map.ply");
    colmap.push_back(s->dir / "colmap");
    octo.push_back(s->dir / "octomap.bt");
    grid.push_back(s->dir / "grid.yaml");
  }
  for (const StageInfo* s : tracks) ply.push_back(s->dir / "map.ply");
  for (const StageInfo* s : evals) eval_html.push_back(s->dir / "report.html");
  key("point cloud (PLY)", ply);
  key("COLMAP model (folder)", colmap);
  key("OctoMap", octo);
  key("occupancy grid (map_server YAML)", grid);
  key("evaluation report", eval_html);
  doc.Table({"what", "link"}, key_files);

  for (const StageInfo* s : tracks) TrackSection(doc, *s, &result);
  if (tracks.empty()) {
    doc.Heading(2, "Tracking");
    doc.Para("Tracking: not produced (no track stage in this run)", "missing");
    result.not_produced.push_back("tracking");
  }
  for (const StageInfo* s : of({"localise"})) LocaliseSection(doc, *s, &result);
  for (const StageInfo* s : exports) ExportSection(doc, *s, &result);
  if (exports.empty()) {
    doc.Heading(2, "Map exports");
    doc.Para("Map exports: not produced (no export stage in this run)", "missing");
    result.not_produced.push_back("map exports");
  }
  for (const StageInfo* s : evals) EvalSection(doc, *s, &result);
  if (evals.empty()) {
    doc.Heading(2, "Evaluation");
    doc.Para("Evaluation: not produced (no eval stage in this run)", "missing");
    result.not_produced.push_back("evaluation");
  }
  doc.Heading(2, "Not produced");
  if (result.not_produced.empty()) doc.Para("Everything listed above was produced.");
  else doc.List(result.not_produced);

  std::ostringstream html;
  html << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>" << HtmlEscape(title)
       << "</title>\n<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em}"
          "table{border-collapse:collapse;margin:0.5em 0}td,th{border:1px solid #ccc;padding:4px 8px;"
          "text-align:left}th{background:#f4f4f4}img{max-width:100%;border:1px solid #ddd}"
          "figure{margin:1em 0}figcaption{color:#555;font-size:90%}.missing{color:#a40}"
          ".warn{color:#a40}</style></head><body>\n"
       << doc.html() << "<p style=\"color:#777\">Written by inspectmap report; report.md beside "
       << "this page has the same numbers.</p>\n</body></html>\n";
  WriteFileAtomic(result.html, html.str());
  WriteFileAtomic(result.markdown, doc.md());
  return result;
}

}  // namespace inspectmap
