// The wheels of a saved visual-wheel run, for the offline back ends' bundle adjustment
// (loop/merge.h): a map file keeps keyframes and points but not the wheel factors the
// tracker held them with, and a visual-only BA bends a long corridor (docs/localise.md).
// The run's data set (the map's "dataset" entry) is read again for its wheel stream and
// calibration, the run's options from RUN/config.yaml and its calibration estimate from
// RUN/summary.json, and each keyframe of the loaded map gets the wheel factor from its
// predecessor in time, as the tracker made it (slam/local_ba.h WheelBaTerms).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "inertial/wheel_preintegration.h"
#include "map/map.h"
#include "slam/local_ba.h"
#include "slam/slam_options.h"
#include "slam/working_map.h"

namespace inspectmap::slam {

struct SavedRunWheels {
  SlamOptions options;                 // the run's (its wheel section is used)
  std::vector<WheelSample> samples;    // the cleaned stream (CleanWheelSamples)
  WheelCalibration nominal;
  Eigen::Vector3d correction = Eigen::Vector3d::Zero();  // the run's estimate, held [m]
  SE3 camera_from_wheel;               // of the tracked (for stereo: rectified left) camera
  // The BA's wheel terms (calibration held; points into `correction`).
  WheelBaTerms Terms();
};

// nullopt, with the reason in `why`, for a map that is not of a visual-wheel run or
// whose data set, wheel stream or calibration cannot be read.
std::optional<SavedRunWheels> LoadSavedRunWheels(const std::filesystem::path& run_dir, const Map& map,
                                                 std::string* why);

// Each keyframe of `keyframes` (ids in time order) without a wheel factor gets one from
// its predecessor in the list where the stream covers the span. Returns how many.
int AttachWheelFactors(const SavedRunWheels& wheels, const std::vector<int64_t>& keyframes, WorkingMap* map);

}  // namespace inspectmap::slam
