// Options of the sliding-window visual-inertial odometry (issue 15): front end, IMU
// preintegration, initialisation, window, robust kernels, failure handling.
#pragma once

#include <string>

#include "features/line_matching.h"
#include "frontend/feature_frontend.h"
#include "frontend/stereo_matcher.h"
#include "inertial/imu_preintegration.h"
#include "inertial/static_init.h"
#include "util/options.h"

namespace inspectmap {

struct VioInitOptions {
  // Still start: inertial/static_init on the IMU around the image (the past min_still_s,
  // or at the start of a recording the next).
  StaticInitOptions still;
  // When the camera confirms the platform is still (median track flow below
  // still_flow_px on still_frames consecutive frames), the IMU's spread thresholds are
  // multiplied by this: a MAV on the ground with spinning rotors vibrates (EuRoC V1_01:
  // gyro spread 0.11 rad/s, accelerometer 1.5 m/s^2 in its first second) without moving.
  double vibration_scale = 4.0;
  double still_flow_px = 0.5;  // [px]
  int still_frames = 3;        // [-]
  // 1-sigma of the initial state prior (the first frame after initialisation).
  double position_std_m = 1e-3;      // [m]
  double yaw_std_deg = 0.1;          // heading (a gauge freedom) [deg]
  double velocity_std_m_s = 0.02;    // still start: at rest [m/s]
  double gyro_bias_std_rad_s = 0.005;  // around the static estimate [rad/s]
  // Around zero: the still start cannot separate it from tilt (static_init.h), so the
  // window estimates it once there is motion [m/s^2].
  double accel_bias_std_m_s2 = 0.3;
  // In motion (no still start): visual SfM over the first window, gyro bias, then
  // velocity, gravity and scale by the visual-inertial alignment.
  bool in_motion = true;
  int min_frames = 6;               // keyframe-spaced frames before the first attempt [-]
  int sfm_min_parallax_px = 30;     // mean parallax of the SfM's two seed frames [px]
  int sfm_min_matches = 30;         // common tracks of the two seed frames [-]
  double min_accel_excitation_m_s2 = 0.15;  // std of |accel| over the window [m/s^2]
  double max_gravity_error_m_s2 = 1.0;  // | |g_est| - 9.81 | before refinement [m/s^2]
  double min_scale = 1e-3;          // SfM scale below this is a failure [-]
  double in_motion_roll_pitch_std_deg = 2.0;  // prior on the aligned gravity direction [deg]
  double in_motion_velocity_std_m_s = 0.2;    // prior on the aligned first velocity [m/s]
  // The inertial-only MAP after the linear alignment (ORB-SLAM3): scale, gravity
  // direction, velocities and the biases on the IMU terms, the SfM poses held.
  bool inertial_only_map = true;
  int inertial_only_iterations = 10;  // Ceres iterations [-]
  // Its prior on the accelerometer bias around zero [m/s^2]: tight, as ORB-SLAM3's first
  // monocular initialisation (information 1e10); a loose one lets the bias trade
  // against the scale over the first second of motion. The window estimates the bias.
  double inertial_only_accel_bias_std_m_s2 = 0.01;
  // The noise of the SfM's poses, which that MAP holds, added to each IMU term [m, rad].
  double inertial_only_position_std_m = 0.002;
  double inertial_only_rotation_std_rad = 0.0005;

  void Visit(OptionVisitor& v) {
    v.Section("still", &still);
    v.Field("vibration_scale", &vibration_scale,
            "still start confirmed by the camera: factor on the IMU spread thresholds");
    v.Field("still_flow_px", &still_flow_px, "camera still below this median track flow [px]");
    v.Field("still_frames", &still_frames, "consecutive still frames that confirm a still camera");
    v.Field("position_std_m", &position_std_m, "initial state prior: position [m]");
    v.Field("yaw_std_deg", &yaw_std_deg, "initial state prior: heading [deg]");
    v.Field("velocity_std_m_s", &velocity_std_m_s, "initial state prior at rest: velocity [m/s]");
    v.Field("gyro_bias_std_rad_s", &gyro_bias_std_rad_s, "initial prior: gyro bias [rad/s]");
    v.Field("accel_bias_std_m_s2", &accel_bias_std_m_s2,
            "initial prior: accelerometer bias around zero [m/s^2]");
    v.Field("in_motion", &in_motion, "initialise in motion (visual SfM + alignment) without a still start");
    v.Field("min_frames", &min_frames, "in-motion init: keyframe-spaced frames before the first attempt");
    v.Field("sfm_min_parallax_px", &sfm_min_parallax_px, "SfM seed pair: mean parallax [px]");
    v.Field("sfm_min_matches", &sfm_min_matches, "SfM seed pair: common tracks");
    v.Field("min_accel_excitation_m_s2", &min_accel_excitation_m_s2,
            "in-motion init: std of |accel| over the window at least [m/s^2]");
    v.Field("max_gravity_error_m_s2", &max_gravity_error_m_s2,
            "in-motion init: largest | |g| - 9.81 | of the linear alignment [m/s^2]");
    v.Field("min_scale", &min_scale, "in-motion init: smallest accepted scale");
    v.Field("in_motion_roll_pitch_std_deg", &in_motion_roll_pitch_std_deg,
            "in-motion init: prior on the aligned gravity direction [deg]");
    v.Field("in_motion_velocity_std_m_s", &in_motion_velocity_std_m_s,
            "in-motion init: prior on the aligned first velocity [m/s]");
    v.Field("inertial_only_map", &inertial_only_map,
            "in-motion init: the inertial-only MAP (scale, gravity, velocities, biases) after the alignment");
    v.Field("inertial_only_iterations", &inertial_only_iterations, "in-motion init: iterations of that MAP");
    v.Field("inertial_only_accel_bias_std_m_s2", &inertial_only_accel_bias_std_m_s2,
            "in-motion init: that MAP's prior on the accelerometer bias around zero [m/s^2]");
    v.Field("inertial_only_position_std_m", &inertial_only_position_std_m,
            "in-motion init: noise of the SfM positions that MAP holds [m]");
    v.Field("inertial_only_rotation_std_rad", &inertial_only_rotation_std_rad,
            "in-motion init: noise of the SfM rotations that MAP holds [rad]");
  }
  void Check() const;
};

// Line landmarks in the window (issue 16): LSD + LBD at keyframes, matched keyframe to
// keyframe (features/line_matching.h), triangulated from two keyframes (plane
// intersection), Plücker lines with the orthonormal update (optim/line_residual.h), the
// endpoint-to-line residual in the window and in its marginalisation.
struct VioLineOptions {
  bool enabled = false;
  LineTrackerOptions tracker;
  double pixel_sigma_px = 3.0;       // endpoint-to-line noise [px]
  double cauchy = 1.0;               // Cauchy kernel scale on the whitened residual [-]
  double min_plane_angle_deg = 8.0;  // two-view triangulation: planes closer are degenerate [deg]
  double max_distance_m = 30.0;      // lines farther from the first camera are rejected [m]
  double min_distance_m = 0.1;       // nearer ones too [m]
  double max_residual_px = 6.0;      // after a solve, a line observation beyond this is dropped [px]

  void Visit(OptionVisitor& v) {
    v.Field("enabled", &enabled, "line landmarks in the window");
    v.Section("tracker", &tracker);
    v.Field("pixel_sigma_px", &pixel_sigma_px, "endpoint-to-line noise [px]");
    v.Field("cauchy", &cauchy, "Cauchy kernel scale on the whitened line residual");
    v.Field("min_plane_angle_deg", &min_plane_angle_deg,
            "two-view triangulation: planes closer than this are degenerate [deg]");
    v.Field("max_distance_m", &max_distance_m, "lines farther from the first camera are rejected [m]");
    v.Field("min_distance_m", &min_distance_m, "lines nearer than this are rejected [m]");
    v.Field("max_residual_px", &max_residual_px, "line observations beyond this after a solve are dropped [px]");
  }
  void Check() const;
};

struct VioOptions {
  FeatureFrontendOptions frontend;
  // Stereo + IMU: each frame's tracks are matched into the second camera (cam1) of the
  // same instant (frontend/stereo_matcher.h); a match adds the right camera's reprojection
  // of the point (at its anchor frame: on the inverse depth alone), so the depth and the
  // scale are observed from the first frame. Off: monocular + IMU, as the seed.
  bool stereo = false;
  StereoMatcherOptions stereo_matching;
  // Reprojection noise of the right camera's observations [px]; 0 = pixel_sigma_px. The
  // right observation shares the corner noise of its left track (the same corner, the same
  // instant), so it is weighted as less than an independent one: 1.5 px x sqrt(2), chosen
  // on the 18 stereo replays (docs/vio.md: 1.5 px 0.0159 / 0.0449 m mean ATE synthetic /
  // real IMU, 2.1 px 0.0131 / 0.0398, 3.0 px 0.0156 / 0.0446).
  double stereo_pixel_sigma_px = 2.1;
  VioLineOptions lines;
  ImuPreintegratorOptions preintegration;  // noise: from the rig's sensor.yaml, times noise_scale
  double imu_noise_scale = 2.0;  // white-noise densities are multiplied by this (vibration) [-]
  double imu_walk_scale = 2.0;   // bias random walks are multiplied by this [-]
  VioInitOptions init;
  int window_size = 10;              // keyframes in the window [-]
  double keyframe_parallax_px = 10;  // rotation-compensated mean parallax to the last keyframe [px]
  int keyframe_min_tracked = 30;     // fewer tracks shared with the last keyframe: keyframe [-]
  double keyframe_max_interval_s = 0.5;  // [s]
  double pixel_sigma_px = 1.5;       // reprojection noise [px]
  double cauchy_px = 1.0;            // Cauchy kernel scale on whitened reprojection [-]
  int min_track_frames = 2;          // frames a track needs before it enters the window [-]
  double min_depth_m = 0.1;          // closer points are dropped [m]
  double max_depth_m = 80;           // farther points are dropped [m]
  // A point enters the window once two of its rays meet at this angle [deg].
  double min_triangulation_angle_deg = 1.0;
  int solver_iterations = 8;         // Ceres iterations per frame [-]
  // Ceres time per solve at most [s]; 0 = no limit. A limit makes results depend on the
  // machine's speed (not deterministic), so it is off by default.
  double solver_max_time_s = 0;
  // After each keyframe solve, the marginal covariance of the newest state (pose in the
  // world, velocity; ceres::Covariance, SPARSE_QR), for consistency checks: RunVio then
  // writes covariance.csv and, with a ground truth, the NEES in summary.json. Off by
  // default (it costs a covariance per keyframe).
  bool covariance = false;
  // Solve the whole window on every frame (VINS); off: only at keyframes, and a
  // non-keyframe solves its own state against the IMU and the window's fixed points.
  bool solve_window_every_frame = false;
  // Zero-velocity update: a frame whose rotation-compensated median flow is below this
  // gets a velocity prior of zero (still platform) [px]; 0 disables.
  double zupt_flow_px = 0.15;
  double zupt_velocity_std_m_s = 0.005;  // [m/s]
  // ... and a zero relative rotation between two consecutive still frames [rad].
  double zupt_rotation_std_rad = 0.001;
  // Visual loss: IMU-only propagation for at most this long, then re-initialisation [s].
  double max_imu_only_s = 5.0;  // ORB-SLAM3 keeps an IMU-only "recently lost" state for 5 s
  // Fewer tracks in a frame: visual loss [-]. 5 (was 10): a textureless view keeps its
  // few tracks in the window rather than the IMU alone (docs/vio.md, chosen on the 36
  // rows of the mono and stereo suites).
  int min_features = 5;
  // Divergence: any of these exceeded resets the estimator (logged).
  double max_velocity_m_s = 15;
  double max_gyro_bias_rad_s = 0.5;
  double max_accel_bias_m_s2 = 2.0;
  // Largest gap between IMU samples integrated across; longer is a break [s].
  double max_imu_gap_s = 0.05;

  void Visit(OptionVisitor& v);
  // Throws InputError naming the first bad option.
  void Check() const;
};

}  // namespace inspectmap
