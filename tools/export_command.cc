// inspectmap export --run RUN --to ply,pcd,colmap,octomap,grid,geojson,kml: the run's
// map (RUN/map.bin, and RUN/trajectory.txt as the route when present) in formats other
// software opens (docs/exports.md).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <optional>

#include "cli_util.h"
#include "commands.h"
#include "export/export.h"
#include "util/atomic_file.h"
#include "util/options.h"
#include "util/progress.h"

namespace inspectmap::tools {
namespace {

// The config file layout: the options under `export:` (as --config reads them).
struct ExportConfigFile {
  ExportOptions options;
  void Visit(OptionVisitor& v) { v.Section("export", &options); }
};

}  // namespace

int RunExport(int argc, char** argv) {
  CLI::App app(
      "Export a run's map: PLY and PCD point clouds, a COLMAP sparse model, OctoMap .bt/.ot, "
      "a ROS map_server occupancy grid (PGM + YAML + PNG) and the geo-referenced route "
      "(GeoJSON, KML). Writes into RUN/export/ with the effective config.yaml.",
      "inspectmap export");
  std::string run, out;
  std::vector<std::string> formats, overrides;
  ExportOptions options;
  std::string trajectory_file;
  app.add_option("--run", run, "run folder holding map.bin (and trajectory.txt)")->required();
  app.add_option("--to", formats,
                 "formats, comma-separated: ply, pcd, colmap, octomap, grid, geojson, kml, all")
      ->required()
      ->delimiter(',');
  app.add_option("--out", out, "output folder (default RUN/export)");
  bool quiet = false;
  app.add_flag("--quiet", quiet, "no progress line on stderr");
  app.add_option("--trajectory", trajectory_file,
                 "route as a TUM trajectory (default RUN/trajectory.txt if present, else the "
                 "keyframe positions)");
  std::vector<std::string> more_route_files;
  app.add_option("--route", more_route_files,
                 "another run's route in the map's frame (TUM trajectory, e.g. `inspectmap localise`'s "
                 "trajectory.txt), drawn over the grid in its own colour and written to GeoJSON/KML as \"route N\" "
                 "(repeatable)");
  app.add_option_function<std::string>(
         "--config",
         [&options](const std::string& file) { ReadOptionsFile(file, "export", &options); },
         "YAML file whose `export:` section sets the options (e.g. a previous "
         "RUN/export/config.yaml)")
      ->trigger_on_parse();
  app.add_option("--set", overrides,
                 "override an option: key.sub=value, e.g. octomap.resolution_m=0.1 or "
                 "geo.anchor=[47.37,8.54,408,0] (repeatable)");
  if (int code = ParseCli(app, argc, argv); code >= 0) return code;

  // Options and format names first: no file is read or written for a typo.
  ApplyExportOverrides(overrides, &options);
  const std::vector<std::string> wanted = ParseExportFormats(formats, options);

  const std::filesystem::path run_dir(run);
  std::error_code ec;
  if (!std::filesystem::is_directory(run_dir, ec))
    throw InputError(run, 0, "run folder does not exist");
  const std::filesystem::path map_path = run_dir / "map.bin";
  if (!std::filesystem::exists(map_path, ec))
    throw InputError(map_path.string(), 0,
                     "map file does not exist (write it with `inspectmap track`)");
  const Map map = ReadMap(map_path);

  std::optional<Trajectory> trajectory;
  std::filesystem::path traj_path = trajectory_file;
  if (traj_path.empty() && std::filesystem::exists(run_dir / "trajectory.txt", ec))
    traj_path = run_dir / "trajectory.txt";
  if (!traj_path.empty()) {
    TrajectoryReadOptions ro;
    ro.format = TrajectoryFormat::kTum;
    trajectory = ReadTrajectory(traj_path, ro);
  }

  const std::filesystem::path out_dir =
      out.empty() ? run_dir / "export" : std::filesystem::path(out);
  options.search_dirs = {run_dir};
  std::vector<Trajectory> more_routes;
  for (const std::string& f : more_route_files) {
    TrajectoryReadOptions ro;
    ro.format = TrajectoryFormat::kTum;
    more_routes.push_back(ReadTrajectory(f, ro));
  }
  Progress progress("export octree", quiet);
  const ExportReport report =
      ExportMap(map, wanted, out_dir, options, trajectory ? &*trajectory : nullptr, more_routes,
                [&](int64_t done, int64_t total) { progress.Update(done, total); });
  progress.Finish();
  ExportConfigFile config{options};
  WriteFileAtomic(out_dir / "config.yaml", OptionsToYaml(config));

  std::printf("exported %zu keyframes, %zu points, %zu lines (route: %s) to %s\n",
              map.keyframes.size(), map.points.size(), map.lines.size(),
              trajectory ? traj_path.string().c_str() : "keyframe positions",
              out_dir.string().c_str());
  std::cout << FormatExportReport(report);
  return kExitOk;
}

}  // namespace inspectmap::tools
