// inspectmap track --dataset DIR --out RUN: the RGB-D tracking and mapping system
// (lib/rgbd) over a TUM folder, an inspection run with depth or a simulated run.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>

#include "cli_util.h"
#include "commands.h"
#include "export/export.h"
#include "io/dataset.h"
#include "rgbd/rgbd_run.h"
#include "util/atomic_file.h"
#include "util/progress.h"

namespace inspectmap::tools {

int RunTrack(int argc, char** argv) {
  CLI::App app(
      "Track an RGB-D run and build its keyframe map: writes trajectory.txt (every tracked "
      "frame, TUM format), keyframes.txt, map.bin, map.ply (coloured points), timing.csv, log.txt, "
      "summary.json and config.yaml into RUN.",
      "inspectmap track");
  std::string dataset_path, out;
  DatasetOptions dataset_options;
  RgbdRunOptions options;
  std::vector<std::string> overrides;
  bool force = false, quiet = false;
  app.add_option("--dataset", dataset_path, "data set folder (TUM, inspection run, simulated run)")
      ->required();
  app.add_option("--out", out, "run folder to write")->required();
  AddDatasetOptions(app, &dataset_options);
  app.add_option("--set", overrides, "override a tracker option of the rgbd: section, e.g. tracking.min_inliers=40 (repeatable)");
  app.add_option("--max-frames", options.max_frames, "process at most N RGB-D pairs (0 = all)")
      ->capture_default_str();
  app.add_flag("--force", force, "replace an existing, non-empty run folder");
  app.add_flag("--quiet", quiet, "no progress output");
  if (int code = ParseCli(app, argc, argv); code >= 0) return code;

  // --config FILE: its `dataset:` section (read while parsing) and its `rgbd:` section.
  if (CLI::Option* config = app.get_option("--config"); config->count() > 0)
    ReadOptionsFile(config->as<std::string>(), "rgbd", &options.rgbd);
  ApplyOverrides(overrides, "--set", &options.rgbd);
  options.Check();
  const auto dataset = OpenDataset(dataset_path, dataset_options);
  for (const std::string& w : dataset->warnings()) std::cerr << "warning: " << w << "\n";
  AtomicOutputDir run_dir(out, force);
  Progress progress("track", quiet);
  const RgbdRunResult result =
      RunRgbd(*dataset, options, dataset_options.rgbd_max_gap_s,
              [&](int64_t done, int64_t total) { progress.Update(done, total); });
  progress.Finish();
  WriteRgbdRun(result, options, run_dir.temp_path());
  // The coloured point cloud of the map points (and the route), as `export --to ply`.
  ExportOptions cloud_options;
  cloud_options.search_dirs = {dataset_path};
  ExportMap(result.map, {"ply"}, run_dir.temp_path(), cloud_options);
  run_dir.Commit();

  double ms = 0;
  for (const RgbdFrameResult& f : result.frames) ms += f.ms_features + f.ms_tracking + f.ms_mapping;
  std::printf(
      "tracked %lld of %lld frames (%lld lost in %zu spans, %lld relocalised), %zu keyframes, "
      "%zu map points, %.1f ms per frame, %.1f s\n",
      static_cast<long long>(result.tracked), static_cast<long long>(result.frames.size()),
      static_cast<long long>(result.lost), result.lost_spans.size(),
      static_cast<long long>(result.relocalised), result.map.keyframes.size(),
      result.map.points.size(), result.frames.empty() ? 0.0 : ms / result.frames.size(),
      result.wall_s);
  for (const LostSpan& s : result.lost_spans)
    std::printf("lost: frames %lld..%lld: %s\n", static_cast<long long>(s.first_index),
                static_cast<long long>(s.last_index), s.reason.c_str());
  std::printf("wrote %s (evaluate: inspectmap eval --est %s/trajectory.txt --ref GROUND_TRUTH)\n",
              out.c_str(), out.c_str());
  return result.tracked > 0 ? kExitOk : kExitFailure;
}

}  // namespace inspectmap::tools
