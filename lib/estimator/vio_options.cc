#include "estimator/vio_options.h"

#include <cmath>

#include "util/error.h"

namespace inspectmap {

void VioLineOptions::Check() const {
  tracker.Check();
  CheckOption(pixel_sigma_px > 0, "vio.lines.pixel_sigma_px", "must be > 0");
  CheckOption(cauchy > 0, "vio.lines.cauchy", "must be > 0");
  CheckOption(min_plane_angle_deg > 0 && min_plane_angle_deg < 90, "vio.lines.min_plane_angle_deg",
              "must be in (0, 90)");
  CheckOption(max_distance_m > min_distance_m && min_distance_m >= 0, "vio.lines.max_distance_m",
              "must be > min_distance_m >= 0");
  CheckOption(max_residual_px > 0, "vio.lines.max_residual_px", "must be > 0");
}

void VioInitOptions::Check() const {
  still.Check();
  CheckOption(position_std_m > 0 && yaw_std_deg > 0 && velocity_std_m_s > 0 &&
                  gyro_bias_std_rad_s > 0 && accel_bias_std_m_s2 > 0,
              "vio.init.position_std_m", "and the other prior sigmas must be > 0");
  CheckOption(vibration_scale >= 1 && still_flow_px > 0 && still_frames >= 1, "vio.init.vibration_scale",
              "must be >= 1 (still_flow_px > 0, still_frames >= 1)");
  CheckOption(min_frames >= 4, "vio.init.min_frames", "must be >= 4");
  CheckOption(sfm_min_parallax_px > 0 && sfm_min_matches >= 8, "vio.init.sfm_min_parallax_px",
              "must be > 0 (sfm_min_matches >= 8)");
  CheckOption(inertial_only_iterations >= 1 && inertial_only_accel_bias_std_m_s2 > 0 &&
                  inertial_only_position_std_m >= 0 && inertial_only_rotation_std_rad >= 0,
              "vio.init.inertial_only_iterations",
              "must be >= 1 (inertial_only_accel_bias_std_m_s2 > 0, the pose noises >= 0)");
  CheckOption(min_accel_excitation_m_s2 >= 0 && max_gravity_error_m_s2 > 0 && min_scale > 0,
              "vio.init.min_accel_excitation_m_s2", "must be >= 0 (max_gravity_error, min_scale > 0)");
}

void VioOptions::Visit(OptionVisitor& v) {
  v.Section("frontend", &frontend);
  v.Field("stereo", &stereo, "stereo + IMU: match the tracks into cam1 and use both cameras' reprojections");
  v.Section("stereo_matching", &stereo_matching);
  v.Field("stereo_pixel_sigma_px", &stereo_pixel_sigma_px,
          "reprojection noise of the right camera's observations [px] (0 = pixel_sigma_px)");
  v.Section("lines", &lines);
  v.Section("preintegration", &preintegration);
  v.Field("imu_noise_scale", &imu_noise_scale,
          "factor on the IMU white-noise densities of sensor.yaml (vibration, unmodelled effects)");
  v.Field("imu_walk_scale", &imu_walk_scale, "factor on the IMU bias random walks of sensor.yaml");
  v.Section("init", &init);
  v.Field("window_size", &window_size, "keyframes in the sliding window");
  v.Field("keyframe_parallax_px", &keyframe_parallax_px,
          "new keyframe at this rotation-compensated mean parallax to the last one [px]");
  v.Field("keyframe_min_tracked", &keyframe_min_tracked,
          "new keyframe when fewer tracks are shared with the last one");
  v.Field("keyframe_max_interval_s", &keyframe_max_interval_s, "new keyframe after this long [s]");
  v.Field("pixel_sigma_px", &pixel_sigma_px, "reprojection noise [px]");
  v.Field("cauchy_px", &cauchy_px, "Cauchy kernel scale on the whitened reprojection error");
  v.Field("min_track_frames", &min_track_frames, "frames a track needs to enter the window");
  v.Field("min_depth_m", &min_depth_m, "closer points are dropped [m]");
  v.Field("max_depth_m", &max_depth_m, "farther points are dropped [m]");
  v.Field("min_triangulation_angle_deg", &min_triangulation_angle_deg,
          "a point enters the window once two of its rays meet at this angle [deg]");
  v.Field("solver_iterations", &solver_iterations, "Ceres iterations per frame");
  v.Field("solver_max_time_s", &solver_max_time_s,
          "Ceres time per solve at most [s] (0 = no limit; a limit is not deterministic)");
  v.Field("covariance", &covariance,
          "after each keyframe solve, the newest state's covariance (covariance.csv; NEES with a ground truth)");
  v.Field("solve_window_every_frame", &solve_window_every_frame,
          "solve the whole window on every frame; off: at keyframes only, non-keyframes alone");
  v.Field("zupt_flow_px", &zupt_flow_px,
          "zero-velocity update below this rotation-compensated median flow [px] (0 = off)");
  v.Field("zupt_velocity_std_m_s", &zupt_velocity_std_m_s, "zero-velocity update sigma [m/s]");
  v.Field("zupt_rotation_std_rad", &zupt_rotation_std_rad,
          "zero relative rotation between consecutive still frames, sigma [rad]");
  v.Field("max_imu_only_s", &max_imu_only_s,
          "visual loss: IMU-only propagation at most this long, then re-initialisation [s]");
  v.Field("min_features", &min_features, "fewer tracks in a frame is a visual loss");
  v.Field("max_velocity_m_s", &max_velocity_m_s, "divergence: speed above this resets [m/s]");
  v.Field("max_gyro_bias_rad_s", &max_gyro_bias_rad_s, "divergence: gyro bias above this resets [rad/s]");
  v.Field("max_accel_bias_m_s2", &max_accel_bias_m_s2,
          "divergence: accelerometer bias above this resets [m/s^2]");
  v.Field("max_imu_gap_s", &max_imu_gap_s, "largest IMU sample gap integrated across [s]");
}

void VioOptions::Check() const {
  frontend.Check();
  stereo_matching.Check();
  lines.Check();
  preintegration.Check();
  init.Check();
  CheckOption(imu_noise_scale > 0 && imu_walk_scale > 0, "vio.imu_noise_scale",
              "must be > 0 (imu_walk_scale too)");
  CheckOption(window_size >= 3 && window_size <= 50, "vio.window_size", "must be in [3, 50]");
  CheckOption(keyframe_parallax_px > 0 && keyframe_min_tracked >= 0 && keyframe_max_interval_s > 0,
              "vio.keyframe_parallax_px", "must be > 0 (keyframe_max_interval_s > 0)");
  CheckOption(pixel_sigma_px > 0 && cauchy_px > 0, "vio.pixel_sigma_px", "must be > 0 (cauchy_px too)");
  CheckOption(stereo_pixel_sigma_px >= 0, "vio.stereo_pixel_sigma_px", "must be >= 0");
  CheckOption(min_track_frames >= 2, "vio.min_track_frames", "must be >= 2");
  CheckOption(min_depth_m > 0 && max_depth_m > min_depth_m, "vio.min_depth_m",
              "must satisfy 0 < min_depth_m < max_depth_m");
  CheckOption(min_triangulation_angle_deg >= 0 && min_triangulation_angle_deg < 90,
              "vio.min_triangulation_angle_deg", "must be in [0, 90)");
  CheckOption(solver_iterations >= 1 && solver_max_time_s >= 0, "vio.solver_iterations",
              "must be >= 1 (solver_max_time_s >= 0)");
  CheckOption(zupt_flow_px >= 0 && zupt_velocity_std_m_s > 0 && zupt_rotation_std_rad > 0, "vio.zupt_flow_px",
              "must be >= 0 (zupt_velocity_std_m_s, zupt_rotation_std_rad > 0)");
  CheckOption(max_imu_only_s > 0 && min_features >= 5, "vio.max_imu_only_s",
              "must be > 0 (min_features >= 5)");
  CheckOption(max_velocity_m_s > 0 && max_gyro_bias_rad_s > 0 && max_accel_bias_m_s2 > 0,
              "vio.max_velocity_m_s", "and the other divergence bounds must be > 0");
  CheckOption(max_imu_gap_s > 0, "vio.max_imu_gap_s", "must be > 0");
}

}  // namespace inspectmap
