// inspectmap track --dataset DIR --out RUN [--system rgbd|stereo|mono|vio|wheel-rgbd|...]: the
// keyframe SLAM core (lib/slam) over a data set: RGB-D (TUM, inspection runs with depth),
// stereo (EuRoC, KITTI with image_1, inspection runs) or monocular (any camera), each also
// fused with the wheel odometry (wheel-*, seed 3); or the sliding-window visual-inertial
// odometry (lib/estimator, cam0 + imu0).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>

#include "cli_util.h"
#include "commands.h"
#include "export/export.h"
#include "io/dataset.h"
#include "estimator/vio_run.h"
#include "slam/slam_run.h"
#include "util/options.h"
#include "util/atomic_file.h"
#include "util/progress.h"

namespace inspectmap::tools {
namespace {

// The `track:` section of a --config file.
struct TrackSection {
  std::string system = "auto";
  int64_t max_frames = 0;
  void Visit(OptionVisitor& v) {
    v.Field("system", &system, "rgbd, stereo, mono, vio, wheel-rgbd, wheel-stereo, wheel-mono or auto");
    v.Field("max_frames", &max_frames, "process at most this many frames (0 = all)");
  }
  void Check() const {
    CheckOption(max_frames >= 0, "track.max_frames", "must be >= 0");
  }
};

// `track --system vio`: the sliding-window VIO (config section `vio:`).
int RunVioTrack(const Dataset& dataset, const std::string& config_file,
                const std::vector<std::string>& overrides, int64_t max_frames, const std::string& out,
                bool force, bool quiet) {
  VioRunOptions options;
  options.max_frames = max_frames;
  if (!config_file.empty()) ReadOptionsFile(config_file, "vio", &options.vio);
  ApplyOverrides(overrides, "--set", &options.vio);
  options.Check();
  AtomicOutputDir run_dir(out, force);
  Progress progress("track", quiet);
  const VioRunResult result =
      RunVio(dataset, options, [&](int64_t done, int64_t total) { progress.Update(done, total); });
  progress.Finish();
  WriteVioRun(result, options, run_dir.temp_path());
  ExportOptions cloud_options;
  ExportMap(result.map, {"ply"}, run_dir.temp_path(), cloud_options);
  run_dir.Commit();
  double ms = 0;
  for (const VioFrameResult& f : result.frames) ms += f.ms_total;
  std::printf(
      "vio: %lld of %lld images with a pose (%lld IMU-only), %lld initialising, %lld skipped, %d resets, "
      "%zu keyframes, %.1f ms per frame, %.1f s\n",
      static_cast<long long>(result.tracked + result.imu_only), static_cast<long long>(result.images),
      static_cast<long long>(result.imu_only), static_cast<long long>(result.initialising),
      static_cast<long long>(result.skipped), result.resets, result.map.keyframes.size(),
      result.frames.empty() ? 0.0 : ms / result.frames.size(), result.wall_s);
  if (result.init.done)
    std::printf("initialised %s at %.3f s\n", result.init.method.c_str(), NsToSeconds(result.init.t_ns));
  else
    std::printf("never initialised (see %s/log.txt)\n", out.c_str());
  std::printf("wrote %s (evaluate: inspectmap eval --est %s/trajectory.txt --ref GROUND_TRUTH)\n",
              out.c_str(), out.c_str());
  return result.tracked > 0 ? kExitOk : kExitFailure;
}

}  // namespace

int RunTrack(int argc, char** argv) {
  CLI::App app(
      "Track a run with the keyframe SLAM core (RGB-D, stereo or monocular) and build its "
      "keyframe map: writes trajectory.txt (every tracked frame, TUM format, body poses), "
      "keyframes.txt, map.bin, map.ply (coloured points), timing.csv, log.txt, summary.json, "
      "config.yaml and manifest.json into RUN. Monocular runs have an arbitrary scale: "
      "evaluate them with --align sim3.",
      "inspectmap track");
  std::string dataset_path, out;
  DatasetOptions dataset_options;
  SlamRunOptions options;
  std::vector<std::string> overrides;
  std::string system;
  bool force = false, quiet = false;
  app.add_option("--dataset", dataset_path,
                 "data set folder (TUM, EuRoC, KITTI, inspection run, simulated run)")
      ->required();
  app.add_option("--system", system,
                 "rgbd, stereo, mono, vio, wheel-rgbd, wheel-stereo, wheel-mono or auto (default: the "
                 "config's track.system, else auto: rgbd with a depth stream, stereo with two cameras, "
                 "else mono; vio: cam0 + imu0; wheel-*: that camera fused with wheel0/)");
  app.add_option("--out", out, "run folder to write")->required();
  AddDatasetOptions(app, &dataset_options);
  app.add_option("--set", overrides,
                 "override a tracker option of the slam: section, e.g. tracking.min_inliers=40 (repeatable)");
  int64_t max_frames = -1;
  app.add_option("--max-frames", max_frames, "process at most N frames (default: the config's, 0 = all)");
  app.add_flag("--force", force, "replace an existing, non-empty run folder");
  app.add_flag("--quiet", quiet, "no progress output");
  if (int code = ParseCli(app, argc, argv); code >= 0) return code;

  // --config FILE: its `dataset:` section (read while parsing), `track:` (system,
  // max_frames) and `slam:` (the tracker; `rgbd:`, its name before issue 14, is read too).
  // The tracker starts from the system's defaults (DefaultSlamOptions).
  std::string config_file;
  if (CLI::Option* config = app.get_option("--config"); config->count() > 0)
    config_file = config->as<std::string>();
  TrackSection track;
  if (!config_file.empty()) ReadOptionsFile(config_file, "track", &track);
  if (!system.empty()) track.system = system;
  if (max_frames >= 0) track.max_frames = max_frames;
  const auto dataset = OpenDataset(dataset_path, dataset_options);
  for (const std::string& w : dataset->warnings()) std::cerr << "warning: " << w << "\n";
  if (track.system == "vio") return RunVioTrack(*dataset, config_file, overrides, track.max_frames, out, force, quiet);
  const DepthSource source = ResolveSystem(*dataset, track.system);
  const bool wheels = IsWheelSystem(track.system);
  options.system = (wheels ? "wheel-" : "") + ToString(source);
  options.max_frames = track.max_frames;
  options.slam = DefaultSlamOptions(source, wheels);
  if (!config_file.empty()) {
    ReadOptionsFile(config_file, "rgbd", &options.slam);
    ReadOptionsFile(config_file, "slam", &options.slam);
  }
  ApplyOverrides(overrides, "--set", &options.slam);
  options.Check();
  AtomicOutputDir run_dir(out, force);
  Progress progress("track", quiet);
  const SlamRunResult result =
      RunSlam(*dataset, options, dataset_options.rgbd_max_gap_s,
              [&](int64_t done, int64_t total) { progress.Update(done, total); });
  progress.Finish();
  WriteSlamRun(result, options, run_dir.temp_path());
  // The coloured point cloud of the map points (and the route), as `export --to ply`.
  ExportOptions cloud_options;
  cloud_options.search_dirs = {dataset_path};
  ExportMap(result.map, {"ply"}, run_dir.temp_path(), cloud_options);
  run_dir.Commit();

  double ms = 0;
  for (const FrameResult& f : result.frames) ms += f.ms_features + f.ms_tracking + f.ms_mapping;
  std::printf(
      "%s: tracked %lld of %lld frames (%lld lost in %zu spans, %lld relocalised), %zu keyframes, "
      "%zu map points, %.1f ms per frame, %.1f s\n",
      options.system.c_str(), static_cast<long long>(result.tracked),
      static_cast<long long>(result.frames.size()),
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
