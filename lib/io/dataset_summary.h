// What `inspectmap info` prints: per-stream counts, rates, gaps and dropped
// frames, ground-truth coverage and a calibration summary of a Dataset.
#pragma once

#include <string>
#include <vector>

#include "io/dataset.h"

namespace inspectmap {

struct StreamSummary {
  std::string name;          // "cam0", "imu0", "rgb", ...
  std::string kind;          // camera | depth | imu | wheel
  size_t count = 0;          // entries listed in the index
  size_t missing = 0;        // listed images absent on disk
  TimeNs first_ns = 0;
  TimeNs last_ns = 0;
  double rate_hz = 0.0;      // from the median time step
  size_t gaps = 0;           // steps longer than 1.5x the median step
  double max_step_s = 0.0;   // longest step [s]
  size_t dropped = 0;        // samples missing in the gaps (round(step/median) - 1) + missing files
};

struct DatasetSummary {
  std::string root;
  DatasetType type = DatasetType::kAuto;
  std::vector<StreamSummary> streams;
  TimeNs start_ns = 0;
  TimeNs end_ns = 0;
  size_t rgbd_pairs = 0;              // colour/depth pairs within the max gap (RGB-D only)
  double rgbd_max_gap_s = 0.0;
  // Ground truth.
  bool has_ground_truth = false;
  std::string ground_truth_source;
  size_t ground_truth_poses = 0;
  TimeNs ground_truth_start_ns = 0;
  TimeNs ground_truth_end_ns = 0;
  double ground_truth_rate_hz = 0.0;
  double ground_truth_length_m = 0.0;
  bool has_images = false;             // coverage refers to the first camera's span if true
  double ground_truth_coverage = 0.0;  // share of the image (else sensor) time span inside the gt span
  size_t frames_with_ground_truth = 0; // images of the first camera inside the gt span
  std::string rig;                     // SensorRig::Summary()
  std::vector<std::string> warnings;
};

DatasetSummary Summarize(const Dataset& dataset, double rgbd_max_gap_s = 0.02);
// Human-readable multi-line text.
std::string FormatSummary(const DatasetSummary& summary);
// Machine-readable JSON (same fields).
std::string SummaryToJson(const DatasetSummary& summary);

// Text summary of a trajectory file: what was detected (format, unit, producer),
// pose count, span, mean rate, path length and the largest time step.
std::string FormatTrajectorySummary(const std::string& path, const Trajectory& trajectory,
                                    const TrajectoryReadInfo& info);

}  // namespace inspectmap
