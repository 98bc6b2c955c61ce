// Peer baseline: OpenCV contrib's frame-to-frame RGB-D odometry (cv::rgbd::RgbdOdometry,
// ICPOdometry, RgbdICPOdometry) run over the colour/depth pairs of a Dataset, so that
// inspectmap's own RGB-D tracker (issue 6) can be compared with it on the same frames.
// OpenCV is used as a library here, not re-implemented; its headers stay in the .cc.
//
// What a run does (docs/baselines.md):
//   - pairs colour and depth images with Dataset::AssociateRgbd (rgbd_max_gap_s of the
//     DatasetOptions); colour images without a depth partner are counted as unpaired;
//   - per pair: loads the colour image as grey (8-bit) and the depth in metres (the
//     rig's depth_factor), optionally undistorts both with the camera's distortion
//     (bilinear for grey, nearest for depth), marks depth 0, NaN and beyond the rig's
//     max_depth_m as invalid, and prepares OpenCV's frame cache once (pyramids,
//     normals) so that each frame serves as source and then as destination;
//   - estimates reference_from_current with compute(current, reference) and chains
//     world_from_current = world_from_reference * reference_from_current, with the
//     first good frame at the identity (the trajectory is world_from_camera, camera
//     = the colour camera's optical frame);
//   - a frame whose compute() returns false (too few correspondences, a motion above
//     max_translation_m / max_rotation_deg, ...), throws, or whose images cannot be
//     read, or that has no valid depth pixel is LOST: it gets no pose (it is absent
//     from the trajectory) and the reference stays the last good frame, so the next
//     frame is matched against the last good frame and its pose chains from the last
//     good pose. A frame that fails after max_consecutive_lost lost frames in a row
//     (and has valid depth) is RE-ANCHORED instead: it becomes the reference, placed
//     at the last good pose (an assumption of no motion across the gap, counted and
//     reported); it is itself written without a pose, and the frames after it chain
//     from it. No pose is ever interpolated or predicted into the trajectory.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "io/dataset.h"
#include "io/trajectory.h"
#include "util/options.h"
#include "util/progress.h"
#include "util/time.h"

namespace inspectmap {

struct OpenCvRgbdOdometryOptions {
  // rgbd = cv::rgbd::RgbdOdometry (photometric, Steinbruecker et al. 2011),
  // icp = ICPOdometry (point-to-plane, KinectFusion), rgbdicp = RgbdICPOdometry (both).
  std::string method = "rgbd";
  // OpenCV's parameters; defaults are OpenCV 4.6's own.
  double min_depth_m = 0.0;        // pixels nearer than this are not used [m]
  double max_depth_m = 4.0;        // pixels farther than this are not used [m]
  double max_depth_diff_m = 0.07;  // correspondences with a larger depth gap are dropped [m]
  double max_points_part = 0.07;   // share of the pixels sampled per level (icp, rgbdicp) [0, 1]
  // Iterations per pyramid level, finest (full resolution) first; the number of
  // entries is the number of levels.
  std::vector<double> iteration_counts = {7, 7, 7, 10};
  // Per level (rgbd, rgbdicp): pixels with a smaller intensity gradient are not used
  // [grey levels per pixel, Sobel / 8]; same length as iteration_counts.
  std::vector<double> min_gradient_magnitudes = {10, 10, 10, 10};
  double max_translation_m = 0.15;  // a larger frame-to-frame translation fails [m]
  double max_rotation_deg = 15.0;   // a larger frame-to-frame rotation fails [deg]
  // Undistort colour and depth with the camera's distortion before odometry (OpenCV's
  // odometry models a pinhole K only).
  bool undistort = true;
  // Start each compute() from the previous frame-to-frame motion (constant velocity)
  // instead of the identity (OpenCV's default).
  bool constant_velocity_init = false;
  // Lost frames in a row after which the next frame is re-anchored (see the top).
  int max_consecutive_lost = 10;
  // Threads OpenCV may use (cv::setNumThreads); 1 = the one-core timing of issue 6.
  int threads = 1;
  // Stop after this many RGB-D pairs (0 = all).
  int max_frames = 0;

  void Visit(OptionVisitor& v);
  void Check() const;
};

// What happened to one colour/depth pair.
enum class OdometryFrameStatus {
  kFirst,     // the first good frame: the origin of the trajectory
  kTracked,   // pose from compute() against the reference
  kLost,      // no pose (compute() failed or threw, images unreadable)
  kReanchor,  // no pose; became the new reference at the last good pose
};
// "first", "tracked", "lost", "reanchor".
std::string ToString(OdometryFrameStatus status);

struct OdometryFrameRecord {
  size_t pair_index = 0;  // index of the RGB-D pair
  TimeNs t_ns = 0;        // colour stamp (the stamp of the trajectory pose)
  TimeNs depth_t_ns = 0;
  OdometryFrameStatus status = OdometryFrameStatus::kLost;
  std::string reason;           // why a frame is lost / re-anchored ("" otherwise)
  int64_t valid_depth_pixels = 0;  // pixels with usable depth
  double load_ms = 0.0;         // reading + decoding + undistortion (I/O, not odometry)
  double prepare_ms = 0.0;      // prepareFrameCache (pyramids, normals)
  double compute_ms = 0.0;      // compute() against the reference
  double odometry_ms() const { return prepare_ms + compute_ms; }
};

struct OpenCvRgbdOdometryRun {
  Trajectory trajectory;  // world_from_camera of every frame with a pose
  std::vector<OdometryFrameRecord> frames;
  size_t color_frames = 0;   // colour images listed by the data set
  size_t unpaired = 0;       // colour images without a depth partner (no pose)
  size_t pairs = 0;          // RGB-D pairs processed
  size_t tracked = 0;        // frames with a pose (first + tracked)
  size_t lost = 0;           // lost + re-anchored frames
  size_t reanchors = 0;
  // Odometry time per frame (prepare + compute) over the frames that were processed
  // by OpenCV [ms], and the mean load time [ms].
  double odometry_ms_mean = 0.0;
  double odometry_ms_median = 0.0;
  double odometry_ms_max = 0.0;
  double load_ms_mean = 0.0;
  double wall_s = 0.0;  // whole run [s]
  std::vector<std::string> warnings;
};

// Runs the odometry over `dataset` (colour/depth pairs within `rgbd_max_gap_s`).
// Throws InputError when the data set has no camera or no depth stream, when no pair
// exists, or when an image's size differs from the calibration's (naming the file);
// options are checked first. Per-frame failures never throw (they are lost frames).
// `progress` is told the pairs done so far.
OpenCvRgbdOdometryRun RunOpenCvRgbdOdometry(const Dataset& dataset,
                                            const OpenCvRgbdOdometryOptions& options,
                                            double rgbd_max_gap_s, const ProgressFn& progress = {});

// Everything a run reads from a --config file and writes to config.yaml: the data set
// options (section `dataset:`) and the odometry options (section `opencv_rgbd:`).
struct OpenCvRgbdRunConfig {
  DatasetOptions dataset;
  OpenCvRgbdOdometryOptions opencv_rgbd;
  void Visit(OptionVisitor& v) {
    v.Section("dataset", &dataset);
    v.Section("opencv_rgbd", &opencv_rgbd);
  }
  void Check() const {
    dataset.Check();
    opencv_rgbd.Check();
  }
};

// Per-frame CSV: pair,t_s,depth_t_s,status,valid_depth_pixels,load_ms,prepare_ms,
// compute_ms,odometry_ms,reason.
std::string OdometryTimingCsv(const OpenCvRgbdOdometryRun& run);

// Summary as JSON text: counts, timing, options and, when `ground_truth` is given,
// ATE/RPE of the trajectory (se3 alignment, 1-frame RPE) from eval.
std::string OdometrySummaryJson(const OpenCvRgbdOdometryRun& run,
                                const OpenCvRgbdOdometryOptions& options,
                                const Trajectory* ground_truth);

// Writes trajectory.txt (TUM), timing.csv, config.yaml (the effective `config`) and
// summary.json into `dir` (atomically per file).
void WriteOpenCvRgbdOdometryRun(const std::filesystem::path& dir,
                                const OpenCvRgbdOdometryRun& run,
                                const OpenCvRgbdRunConfig& config,
                                const Trajectory* ground_truth);

}  // namespace inspectmap
