// Scenario -> simulated recording in a data set layout (EuRoC ASL, inspection run,
// TUM RGB-D, KITTI odometry), readable by io::OpenDataset. docs/simulation.md.
//
// A scenario YAML (configs/sim/*.yaml) is one ScenarioOptions: the world file, the
// trajectory profile and every sensor's model and noise. Paths inside it (world,
// trajectory.replay_file) are relative to the scenario file.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "sensors/calibration.h"
#include "sim/motion.h"
#include "sim/render.h"
#include "util/options.h"
#include "util/progress.h"
#include "util/time.h"

namespace inspectmap::sim {

struct CameraSimOptions {
  std::string model = "pinhole";  // pinhole | radtan | equidistant
  int width = 752;                // [px]
  int height = 480;               // [px]
  std::vector<double> intrinsics = {458.654, 457.296, 367.215, 248.375};  // fx fy cx cy [px]
  std::vector<double> distortion;  // radtan k1 k2 p1 p2 [k3]; equidistant k1..k4
  double rate_hz = 20;             // frame rate [Hz]
  bool stereo = true;              // add cam1 (the same model) at baseline_m along cam0 x
  double baseline_m = 0.11;        // stereo baseline [m]
  // body_from_cam0 as 16 row-major numbers; empty = forward-looking (camera z = body
  // x, camera x = -body y) at mount_xyz.
  std::vector<double> body_from_camera;
  std::vector<double> mount_xyz = {0.05, 0.0, 0.0};  // default mount position in body [m]
  double mount_pitch_deg = 0;  // default mount tilted down by this angle [deg]
  // Motion blur: each image is the mean of motion_blur_samples renders at sub-frame
  // poses spread evenly over exposure_time_s centred on the stamp (1 = none).
  int motion_blur_samples = 1;
  double exposure_time_s = 0.01;  // exposure for motion blur [s], < the frame period

  void Visit(OptionVisitor& v);
  void Check() const;
};

struct DepthSimOptions {
  bool enabled = false;               // depth0 (inspection) / depth/ (TUM), registered to cam0
  double depth_factor = 5000;         // PNG units per metre
  double min_depth_m = 0.4;           // nearer is a hole [m]
  double max_depth_m = 8.0;           // farther is a hole [m]
  double noise_coefficient = 1.5e-3;  // std = coefficient * z^2 [1/m] (Kinect-like)
  double edge_threshold = 0.05;       // hole where a 4-neighbour differs by > threshold * z
  double dropout = 0.003;             // random missing-pixel fraction
  // The depth camera captures this long after the colour camera (negative: before), and
  // its images are stamped with their own capture time, as a Kinect's unsynchronised
  // streams (TUM fr1: depth stamps 10-20 ms from the colour ones). |offset| < the frame
  // period [s].
  double time_offset_s = 0;
  // Added to the depth stamps only (the capture stays at time_offset_s): a stamp that
  // lies about the capture, as a driver's unknown latency [s].
  double stamp_error_s = 0;

  void Visit(OptionVisitor& v);
  void Check() const;
};

struct ImuSimOptions {
  bool enabled = true;
  double rate_hz = 200;  // [Hz]
  ImuNoise noise;        // densities and random walks (EuRoC ADIS16448 defaults)
  std::vector<double> initial_gyro_bias = {0.002, -0.001, 0.0015};  // [rad/s]
  std::vector<double> initial_accel_bias = {0.03, -0.02, 0.05};     // [m/s^2]
  // A REAL IMU stream (EuRoC imu0/data.csv, relative to the scenario) written instead of
  // the synthetic one, so that a replayed motion is seen through the real sensor's noise,
  // biases and vibration. Needs trajectory.profile replay: real stamp t maps to
  // start_time_ns + (t - first stamp of the replay file - replay_start_s) + replay_time_offset_s,
  // the samples keep their own (real) timing, and rate_hz/noise only describe the sensor in
  // sensor.yaml. The ground truth then has no bias columns (the real biases are unknown).
  std::string replay_file;
  double replay_time_offset_s = 0;  // added to the mapped stamps [s]

  void Visit(OptionVisitor& v);
  void Check() const;
};

struct WheelSimOptions {
  bool enabled = false;              // wheel0 (inspection layout)
  double rate_hz = 100;              // [Hz]
  double radius_m = 0.1;             // nominal radius written to sensor.yaml [m]
  double baseline_m = 0.5;           // nominal baseline written to sensor.yaml [m]
  double radius_error_left = 0.004;  // true/nominal - 1 (calibration error)
  double radius_error_right = -0.003;
  double baseline_error = 0.02;       // true/nominal - 1
  double speed_noise_density = 0.01;  // [m/s/sqrt(Hz)] at the wheel rim
  double speed_quantum_rad_s = 0.01;  // output quantisation [rad/s] (0 = none)
  int ticks_per_revolution = 0;       // > 0: write cumulative encoder ticks instead of speeds
  double slip_rate_per_min = 1.0;     // mean slip episodes per minute (Poisson)
  double slip_duration_s = 0.4;       // [s]
  double slip_factor = 0.3;  // one wheel reads (1 + factor) x its true speed while slipping

  void Visit(OptionVisitor& v);
  void Check() const;
};

struct ScenarioOptions {
  std::string world = "worlds/corridor.yaml";  // world YAML (relative to the scenario)
  // World edits: quadruples (primitive index, dx, dy, dz) moving that primitive of the
  // world file (repeats expanded) [-, m]; e.g. objects moved between a mapping run and a
  // later one.
  std::vector<double> world_moves;
  std::string format = "euroc";                // euroc | inspection | tum | kitti
  double duration_s = 0;                       // 0 = the whole trajectory [s]
  int64_t seed = 1;                            // noise, wobble and slip realisation
  bool noise_free = false;  // no sensor noise, biases, slip or calibration errors
  int64_t start_time_ns = 1600000000000000000;  // stamp of t = 0 [ns]
  double ground_truth_rate_hz = 200;            // [Hz]
  TrajectoryOptions trajectory;
  CameraSimOptions camera;
  RenderOptions render;
  DepthSimOptions depth;
  ImuSimOptions imu;
  WheelSimOptions wheel;

  void Visit(OptionVisitor& v);
  void Check() const;
};

// Reads a scenario and resolves world/replay paths against its folder.
ScenarioOptions LoadScenario(const std::filesystem::path& path);

// The simulated rig (cameras, IMU, wheel, depth) of a scenario, as written.
SensorRig MakeSimRig(const ScenarioOptions& options);

struct SimulationReport {
  int64_t frames = 0;  // per camera
  int64_t imu_samples = 0;
  int64_t wheel_samples = 0;
  int64_t ground_truth_poses = 0;
  double duration_s = 0;
  double render_ms_per_frame = 0;  // wall time per rendered image (all cameras, depth)
  std::vector<std::string> files;  // main index files written
};

// Simulates `options` and writes the layout into out_dir (created; existing files of
// the same names are replaced): sensor data, calibration, ground truth, and the
// effective scenario as config.yaml (+ world.yaml) so the run can be reproduced.
// `progress` is told the camera frames rendered so far.
SimulationReport Simulate(const ScenarioOptions& options, const std::filesystem::path& out_dir,
                          const ProgressFn& progress = {});

// The stamp of camera frame k [ns] and its period (rounded to whole microseconds so
// TUM/KITTI second stamps are exact).
TimeNs FramePeriodNs(double rate_hz);

}  // namespace inspectmap::sim
