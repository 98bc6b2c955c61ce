// Wheel dead reckoning: the differential-drive wheel stream (wheel0/) integrated alone
// with its nominal calibration, the "wheel odometry" row of the seed 3 tables. Poses at
// the camera's stamps (cam0) where the stream covers them, as world_from_body with the
// world = the body at the first pose. Written for inspectmap (inertial/wheel_preintegration.h).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "io/dataset.h"
#include "io/trajectory.h"

namespace inspectmap {

struct WheelOdometryRun {
  Trajectory trajectory;  // world_from_body at the camera stamps
  int64_t stamps = 0;     // camera stamps asked for
  int64_t covered = 0;    // ... covered by the wheel stream
  int dropped_samples = 0;  // removed by CleanWheelSamples
  double distance_m = 0;
  std::vector<std::string> log;
};

// Throws InputError (naming the data set) without a wheel stream or calibration, or
// without camera stamps.
WheelOdometryRun RunWheelOdometry(const Dataset& dataset, double max_speed_rad_s = 200.0);

// RUN/trajectory.txt (TUM), log.txt, summary.json (with ATE when `ground_truth`).
void WriteWheelOdometryRun(const std::filesystem::path& dir, const WheelOdometryRun& run,
                           const Trajectory* ground_truth);

}  // namespace inspectmap
