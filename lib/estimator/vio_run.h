// Runs the sliding-window VIO over a data set (cam0 + imu0) and writes its run folder:
// the RGB-D/stereo/mono run files (trajectory.txt, keyframes.txt, map.bin, timing.csv,
// log.txt, summary.json, config.yaml, manifest.json) plus states.csv (velocity and
// biases per frame). Poses are world_from_body; the world is gravity-aligned (z up)
// with the heading of the first estimated frame.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "estimator/sliding_window.h"
#include "estimator/vio_consistency.h"
#include "io/dataset.h"
#include "map/map.h"

namespace inspectmap {

struct VioRunOptions {
  VioOptions vio;
  int64_t max_frames = 0;  // process at most this many images (0 = all) [-]
  // Accelerometer readings with an axis at or beyond this magnitude are flagged as
  // saturated (ADIS16448: +-18 g) [m/s^2].
  double accel_saturation_m_s2 = 176;
  // A measured IMU rate further than this fraction from sensor.yaml's is warned about.
  double imu_rate_tolerance = 0.1;
  // vio.stereo: a left image is paired with the right image nearest in time within this;
  // one without a partner is tracked monocular [s].
  double stereo_max_gap_s = 0.003;

  void Visit(OptionVisitor& v) {
    v.Section("vio", &vio);
    v.Field("max_frames", &max_frames, "process at most this many images (0 = all)");
    v.Field("accel_saturation_m_s2", &accel_saturation_m_s2,
            "accelerometer axis magnitude flagged as saturated [m/s^2]");
    v.Field("imu_rate_tolerance", &imu_rate_tolerance,
            "warn when the measured IMU rate differs from sensor.yaml's by more than this fraction");
    v.Field("stereo_max_gap_s", &stereo_max_gap_s,
            "vio.stereo: largest left/right image stamp difference of a pair [s]");
  }
  void Check() const;
};

struct VioRunResult {
  std::vector<VioFrameResult> frames;
  Trajectory trajectory;  // frames with a pose (world_from_body, velocity, biases)
  Trajectory keyframes;
  Map map;
  VioInitReport init;
  std::vector<std::string> log;
  int64_t images = 0, tracked = 0, imu_only = 0, initialising = 0, skipped = 0, unreadable = 0;
  int resets = 0;
  int64_t saturated_samples = 0;
  bool stereo = false;
  // stereo: left images without a right partner, or whose right image is missing or
  // unreadable (logged), tracked monocular
  int64_t unpaired = 0;
  StereoMatchStats stereo_stats;  // stereo: matching summed over the run
  // vio.covariance with a ground truth in the data set: the NEES of the keyframes.
  std::optional<VioConsistency> consistency;
  double imu_rate_hz = 0;  // measured (median sample interval)
  std::vector<double> marginalization_ms;
  VioLineStats lines;  // vio.lines.enabled
  bool lines_enabled = false;
  double wall_s = 0;
};

// Throws InputError if the data set has no camera, no IMU, no images, or IMU samples
// that are unsorted or duplicate (the reader already rejects those with file:line), or
// vio.stereo without a second camera.
VioRunResult RunVio(const Dataset& dataset, const VioRunOptions& options,
                    const std::function<void(int64_t done, int64_t total)>& progress = {});

// Writes the run folder (see the top of this file) into `dir`, which must exist.
void WriteVioRun(const VioRunResult& result, const VioRunOptions& options, const std::filesystem::path& dir);

}  // namespace inspectmap
