// inspectmap simulate --scenario S.yaml --out DIR: a synthetic recording with exact
// ground truth in a data set layout (docs/simulation.md).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>

#include "cli_util.h"
#include "commands.h"
#include "sim/simulator.h"
#include "util/atomic_file.h"
#include "util/progress.h"

namespace inspectmap::tools {

int RunSimulate(int argc, char** argv) {
  CLI::App app(
      "Simulate a run (world, motion, cameras, depth, IMU, wheels) and write it as "
      "EuRoC, inspection-run, TUM RGB-D or KITTI, with ground truth and calibration.",
      "inspectmap simulate");
  std::string scenario, out, format;
  int64_t seed = -1;
  double duration = -1;
  bool noise_free = false;
  bool force = false, quiet = false;
  app.add_option("--scenario", scenario, "scenario YAML (configs/sim/*.yaml)")->required();
  app.add_option("--out", out, "output folder")->required();
  app.add_option("--format", format, "euroc | inspection | tum | kitti (default: the scenario's)");
  app.add_option("--seed", seed, "noise seed (default: the scenario's)");
  app.add_option("--duration", duration, "seconds to simulate (default: the scenario's)");
  app.add_flag("--noise-free", noise_free, "no noise, biases, slip or calibration errors");
  app.add_flag("--force", force, "replace an existing, non-empty output folder");
  app.add_flag("--quiet", quiet, "no progress line on stderr");
  std::vector<std::string> overrides;
  app.add_option("--set", overrides,
                 "override a scenario option, e.g. trajectory.replay_start_s=30 or render.brightness=0.8 "
                 "(repeatable; a path given here is used as it is)");
  if (int code = ParseCli(app, argc, argv); code >= 0) return code;

  sim::ScenarioOptions options = sim::LoadScenario(scenario);
  ApplyOverrides(overrides, "--set", &options);
  if (!format.empty()) options.format = format;
  if (seed >= 0) options.seed = seed;
  if (duration >= 0) options.duration_s = duration;
  if (noise_free) options.noise_free = true;
  // Written into a temporary folder and renamed when complete: an interrupted run
  // leaves no folder that looks like a finished recording.
  AtomicOutputDir out_dir(out, force);
  Progress progress("simulate", quiet);
  const sim::SimulationReport r = sim::Simulate(options, out_dir.temp_path(),
                                                [&](int64_t done, int64_t total) { progress.Update(done, total); });
  progress.Finish();
  out_dir.Commit();
  std::printf(
      "simulated %.2f s (%s): %lld frames x %zu camera(s), %lld IMU, %lld wheel, %lld "
      "ground-truth poses; rendering %.1f ms/image\n",
      r.duration_s, options.format.c_str(), static_cast<long long>(r.frames),
      options.camera.stereo && options.format != "tum" ? size_t{2} : size_t{1},
      static_cast<long long>(r.imu_samples), static_cast<long long>(r.wheel_samples),
      static_cast<long long>(r.ground_truth_poses), r.render_ms_per_frame);
  if (options.format == "tum")
    std::printf("read it with: inspectmap info %s --calibration %s/calibration.yaml\n", out.c_str(),
                out.c_str());
  if (options.format == "kitti")
    std::printf("read it with: inspectmap info %s --ground-truth %s/poses.txt\n", out.c_str(),
                out.c_str());
  return kExitOk;
}

}  // namespace inspectmap::tools
