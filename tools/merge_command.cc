// inspectmap merge RUN_A RUN_B ... --out MAP: the maps of several runs of one site as one
// map in RUN_A's frame (lib/loop/merge.h, docs/localise.md).
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_util.h"
#include "commands.h"
#include "loop/merge.h"
#include "util/run_summary.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/options.h"

namespace inspectmap::tools {
namespace {

struct MergeConfigFile {
  MergeOptions options;
  void Visit(OptionVisitor& v) { v.Section("merge", &options); }
  void Check() const { options.Check(); }
};

}  // namespace

int RunMerge(int argc, char** argv) {
  CLI::App app(
      "Merge the maps of several runs of one site into one map in the first run's frame: each further "
      "run's keyframes localised in the map (bag of words, PnP, projection), its alignment (SE(3), Sim(3) "
      "with a monocular map) by RANSAC over them, the points both runs saw fused, one global BA. Writes "
      "MAP/map.bin, trajectory.txt (the first run's route), routes/ (every run's trajectory in the merged "
      "frame), merge.csv, summary.json, config.yaml and log.txt.",
      "inspectmap merge");
  std::vector<std::string> runs;
  std::string out;
  std::vector<std::string> overrides;
  bool force = false, partial = false, quiet = false;
  MergeOptions options;
  app.add_option("runs", runs, "run folders holding map.bin (and trajectory.txt); the first gives the frame")
      ->required()
      ->expected(2, -1);
  app.add_option("--out", out, "folder to write")->required();
  app.add_option_function<std::string>(
         "--config", [&options](const std::string& f) { ReadOptionsFile(f, "merge", &options); },
         "YAML file whose `merge:` section sets the options")
      ->trigger_on_parse();
  app.add_option("--set", overrides, "override an option, e.g. min_agreeing_keyframes=6 (repeatable)");
  app.add_flag("--allow-partial", partial, "write the map even if some runs could not be aligned (exit 0)");
  app.add_flag("--force", force, "replace an existing, non-empty output folder");
  app.add_flag("--quiet", quiet, "no summary on stdout");
  if (int code = ParseCli(app, argc, argv); code >= 0) return code;
  ApplyOverrides(overrides, "--set", &options);
  options.Check();

  std::vector<Map> maps;
  std::vector<std::string> names;
  std::vector<std::vector<std::filesystem::path>> roots;
  std::vector<std::optional<Trajectory>> trajectories;
  std::error_code ec;
  for (const std::string& r : runs) {
    std::filesystem::path dir(r), map_path = dir / "map.bin";
    if (!std::filesystem::is_directory(dir, ec)) {
      map_path = dir;
      dir = dir.parent_path();
    }
    if (!std::filesystem::exists(map_path, ec))
      throw InputError(map_path.string(), 0, "map file does not exist (write it with `inspectmap track`)");
    maps.push_back(ReadMap(map_path));
    names.push_back(r);
    roots.push_back({dir});
    trajectories.emplace_back();
    if (std::filesystem::exists(dir / "trajectory.txt", ec)) {
      TrajectoryReadOptions ro;
      ro.format = TrajectoryFormat::kTum;
      trajectories.back() = ReadTrajectory(dir / "trajectory.txt", ro);
    }
  }
  // Visual-wheel runs bring their wheel factors to the BA (their data sets read again).
  std::vector<std::optional<slam::SavedRunWheels>> wheels;
  for (size_t i = 0; i < maps.size(); ++i) {
    std::string why;
    // (A held reference run's keyframes do not move: its data set is not read.)
    const bool moves = options.ba_iterations > 0 && !(i == 0 && options.ba_hold_reference);
    wheels.push_back(moves ? slam::LoadSavedRunWheels(roots[i].front(), maps[i], &why) : std::nullopt);
    if (moves && !wheels.back() && why != "not a visual-wheel run" && !quiet)
      std::fprintf(stderr, "warning: %s: the BA holds it without its wheels: %s\n", names[i].c_str(), why.c_str());
  }
  const MergeResult result = MergeMaps(maps, names, roots, options, std::move(wheels));
  std::vector<std::string> failed;
  for (const MergeRunReport& r : result.runs)
    if (!r.merged) failed.push_back(r.name + " (" + r.reason + ")");
  if (failed.size() == result.runs.size() - 1 || (!failed.empty() && !partial)) {
    std::string list;
    for (const std::string& f : failed) list += (list.empty() ? "" : "; ") + f;
    std::fprintf(stderr, "error: could not align %s%s\n", list.c_str(),
                 failed.size() < result.runs.size() - 1 ? " (--allow-partial writes the rest)" : "");
    return kExitFailure;
  }

  AtomicOutputDir dir(out, force);
  const std::filesystem::path tmp = dir.temp_path();
  WriteMap(result.map, tmp / "map.bin");
  std::filesystem::create_directories(tmp / "routes");
  std::ostringstream csv;
  csv << "run,name,keyframes,localised,agreeing,merged,reason,scale,tx,ty,tz,qx,qy,qz,qw,fused\n";
  nlohmann::json j;
  j["system"] = "merge";
  j["merge"]["runs"] = nlohmann::json::array();
  for (size_t i = 0; i < result.runs.size(); ++i) {
    const MergeRunReport& r = result.runs[i];
    const Eigen::Quaterniond q = r.map_from_run.quaternion();
    const Eigen::Vector3d t = r.map_from_run.translation();
    csv << fmt::format("{},{},{},{},{},{},\"{}\",{:.6f},{:.6f},{:.6f},{:.6f},{:.9f},{:.9f},{:.9f},{:.9f},{}\n", i,
                       r.name, r.keyframes, r.localised, r.agreeing, r.merged ? 1 : 0, r.reason, r.map_from_run.scale(),
                       t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w(), r.fused);
    std::string route;
    if (r.merged && trajectories[i]) {
      route = fmt::format("routes/{}.txt", i);
      const Trajectory moved = MergedRoute(*trajectories[i], r, result.map);
      WriteTrajectory(tmp / route, moved, TrajectoryFormat::kTum);
      if (i == 0) WriteTrajectory(tmp / "trajectory.txt", moved, TrajectoryFormat::kTum);
    }
    j["merge"]["runs"].push_back({{"name", r.name}, {"keyframes", r.keyframes}, {"localised", r.localised},
                                  {"agreeing", r.agreeing}, {"merged", r.merged}, {"reason", r.reason},
                                  {"scale", r.map_from_run.scale()}, {"fused_points", r.fused}, {"route", route}});
  }
  j["merge"]["keyframes"] = result.map.keyframes.size();
  j["merge"]["points"] = result.map.points.size();
  j["merge"]["ba"] = {{"observations", result.ba_observations},
                      {"removed", result.ba_removed},
                      {"odometry_priors", result.odometry_priors},
                      {"wheel_factors", result.wheel_factors},
                      {"mean_error_before_px", result.error_before_px},
                      {"mean_error_after_px", result.error_after_px}};
  j["merge"]["ms"] = {{"localise", result.ms_localise}, {"fusion_ba", result.ms_ba}};
  WriteFileAtomic(tmp / "merge.csv", csv.str());
  WriteSummaryFiles(tmp, std::move(j));
  WriteFileAtomic(tmp / "config.yaml", OptionsToYaml(MergeConfigFile{options}));
  std::string log;
  for (const std::string& l : result.log) log += l + "\n";
  WriteFileAtomic(tmp / "log.txt", log);
  dir.Commit();
  if (!quiet) {
    for (const MergeRunReport& r : result.runs)
      std::printf("%s: %s\n", r.name.c_str(),
                  r.merged ? fmt::format("{} keyframes, {} localised, {} agreeing, {} points fused", r.keyframes,
                                         r.localised, r.agreeing, r.fused)
                                 .c_str()
                           : ("not merged: " + r.reason).c_str());
    std::printf("merged map: %zu keyframes, %zu points; global BA %.3f -> %.3f px; %.1f s\nwrote %s\n",
                result.map.keyframes.size(), result.map.points.size(), result.error_before_px, result.error_after_px,
                (result.ms_localise + result.ms_ba) / 1000.0, out.c_str());
  }
  return kExitOk;
}

}  // namespace inspectmap::tools
