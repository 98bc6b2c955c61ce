// inspectmap baseline opencv-rgbd --dataset DIR --method rgbd|icp|rgbdicp --out RUN, and
// inspectmap baseline wheel-odometry --dataset DIR --out RUN: peer systems run on the same
// frames as inspectmap's own (docs/baselines.md).
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <iostream>

#include "baselines/opencv_rgbd_odometry.h"
#include "baselines/wheel_odometry.h"
#include "cli_util.h"
#include "commands.h"
#include "io/dataset.h"
#include "util/atomic_file.h"
#include "util/options.h"
#include "util/progress.h"

namespace inspectmap::tools {

int RunBaseline(int argc, char** argv) {
  CLI::App app("Peer baselines on a data set, written like inspectmap's own runs.",
               "inspectmap baseline");
  app.require_subcommand(1);
  CLI::App* rgbd = app.add_subcommand(
      "opencv-rgbd",
      "OpenCV contrib frame-to-frame RGB-D odometry (RgbdOdometry, ICPOdometry, "
      "RgbdICPOdometry) over the colour/depth pairs: RUN/trajectory.txt (TUM, lost frames "
      "omitted), timing.csv, config.yaml, summary.json (with ATE/RPE when the data set has "
      "ground truth).");
  OpenCvRgbdRunConfig config;
  std::string dataset_dir, out;
  bool force = false;
  rgbd->add_option("--dataset", dataset_dir, "data set folder with colour and depth")->required();
  rgbd->add_option("--out", out, "run folder (written complete or not at all)")->required();
  AddDatasetOptions(*rgbd, &config.dataset);
  // One --config for both sections: `dataset:` and `opencv_rgbd:` (a run's config.yaml).
  rgbd->remove_option(rgbd->get_option("--config"));
  rgbd->add_option_function<std::string>(
          "--config", [&config](const std::string& file) { ReadOptionsFile(file, "", &config); },
          "YAML with `dataset:` and/or `opencv_rgbd:` sections, e.g. a run's config.yaml (flags on "
          "the command line win)")
      ->trigger_on_parse();
  rgbd->add_option("--method", config.opencv_rgbd.method, "rgbd | icp | rgbdicp")
      ->capture_default_str();
  rgbd->add_option("--max-frames", config.opencv_rgbd.max_frames,
                   "stop after this many RGB-D pairs (0 = all)");
  rgbd->add_option("--threads", config.opencv_rgbd.threads, "OpenCV threads")->capture_default_str();
  rgbd->add_flag("--force", force, "replace an existing, non-empty run folder");
  bool quiet = false;
  rgbd->add_flag("--quiet", quiet, "no progress line on stderr");
  CLI::App* wheel = app.add_subcommand(
      "wheel-odometry",
      "Dead reckoning of the wheel stream (wheel0/) with its nominal calibration, poses at the "
      "camera stamps: RUN/trajectory.txt (TUM, body poses), log.txt, summary.json.");
  std::string wheel_dataset, wheel_out;
  bool wheel_force = false;
  wheel->add_option("--dataset", wheel_dataset, "data set folder with wheel0/")->required();
  wheel->add_option("--out", wheel_out, "run folder (written complete or not at all)")->required();
  wheel->add_flag("--force", wheel_force, "replace an existing, non-empty run folder");
  if (int code = ParseCli(app, argc, argv); code >= 0) return code;

  if (wheel->parsed()) {
    const auto dataset = OpenDataset(wheel_dataset);
    AtomicOutputDir run_dir(wheel_out, wheel_force);
    const WheelOdometryRun run = RunWheelOdometry(*dataset);
    const Trajectory* gt = dataset->ground_truth() ? &*dataset->ground_truth() : nullptr;
    WriteWheelOdometryRun(run_dir.temp_path(), run, gt);
    run_dir.Commit();
    std::printf("wheel-odometry: %lld of %lld camera stamps covered, %.2f m driven, %d samples dropped\n",
                static_cast<long long>(run.covered), static_cast<long long>(run.stamps), run.distance_m,
                run.dropped_samples);
    std::printf("wrote %s/{trajectory.txt,log.txt,summary.json}\n", wheel_out.c_str());
    return kExitOk;
  }

  config.Check();
  const auto dataset = OpenDataset(dataset_dir, config.dataset);
  for (const std::string& w : dataset->warnings()) std::cerr << "warning: " << w << "\n";
  AtomicOutputDir run_dir(out, force);
  Progress progress("opencv-rgbd", quiet);
  const OpenCvRgbdOdometryRun run =
      RunOpenCvRgbdOdometry(*dataset, config.opencv_rgbd, config.dataset.rgbd_max_gap_s,
                            [&](int64_t done, int64_t total) { progress.Update(done, total); });
  progress.Finish();
  const Trajectory* gt = dataset->ground_truth() ? &*dataset->ground_truth() : nullptr;
  WriteOpenCvRgbdOdometryRun(run_dir.temp_path(), run, config, gt);
  run_dir.Commit();

  for (const std::string& w : run.warnings) std::cerr << "warning: " << w << "\n";
  std::printf(
      "opencv-rgbd %s: %zu pairs, %zu with a pose, %zu lost (%zu re-anchored); odometry %.2f ms "
      "per frame (median %.2f, max %.2f, %d thread(s)), loading %.2f ms\n",
      config.opencv_rgbd.method.c_str(), run.pairs, run.tracked, run.lost, run.reanchors,
      run.odometry_ms_mean, run.odometry_ms_median, run.odometry_ms_max, config.opencv_rgbd.threads,
      run.load_ms_mean);
  std::printf("wrote %s/{trajectory.txt,timing.csv,config.yaml,summary.json}\n", out.c_str());
  std::printf("evaluate with: inspectmap eval --ref GROUND_TRUTH --est %s/trajectory.txt\n",
              out.c_str());
  return kExitOk;
}

}  // namespace inspectmap::tools
