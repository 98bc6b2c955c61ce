// In-motion initialisation of the monocular VIO (after VINS-Mono, Qin et al. T-RO 2018,
// sec. V; written for inspectmap from the paper, no VINS code):
//   1. visual SfM over the frames waiting for initialisation: the earliest frame with
//      enough parallax to the newest seeds a relative pose (essential matrix, OpenCV),
//      the others are added by PnP, points triangulated, then a Ceres BA (scale gauge:
//      the seed pair's first pose and the newest position fixed);
//   2. the gyro bias from the SfM's relative rotations and the preintegrated ones;
//   3. the visual-inertial alignment: velocities, gravity and metric scale by linear
//      least squares, then gravity refined on the sphere of radius g (2-DoF tangent);
//   4. the states rotated so that gravity is -z;
//   5. the inertial-only MAP of ORB-SLAM3 (Campos et al., T-RO 2021, sec. V-B; written
//      from the paper): the SfM's rotations and up-to-scale positions held, the scale,
//      the gravity direction, the velocities and one bias for the window (accelerometer
//      included, under a prior around zero) refined on the IMU terms (Ceres).
// The full visual-inertial BA of the window follows (sliding_window.h).
#pragma once

#include <Eigen/Core>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "estimator/vio_options.h"
#include "geometry/se3.h"
#include "inertial/imu_preintegration.h"

namespace inspectmap {

struct InitFrame {
  TimeNs t_ns = 0;
  std::map<int64_t, Eigen::Vector2d> obs;  // track id -> normalised coordinates
  PreintegratedImu pim;                    // from the previous frame (unused for the first)
};

struct InMotionInitResult {
  bool ok = false;
  std::string why;                   // the failure, or a summary
  std::vector<NavState> states;      // world_from_imu (z-up, first position 0), velocity
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();
  double scale = 0;                  // metric / SfM units (after the inertial-only MAP)
  double scale_linear = 0;           // of the linear alignment, before the MAP
  bool inertial_only_map = false;    // the MAP ran and was kept
  Eigen::Vector3d accel_bias = Eigen::Vector3d::Zero();  // [m/s^2] (zero without the MAP)
  Eigen::Vector3d gravity_in_first_imu = Eigen::Vector3d::Zero();  // [m/s^2]
};

// `reintegrate(k, bias)` returns frame k's preintegration (from frame k-1) for a new
// bias. Frames must be in time order with at least 4 of them.
InMotionInitResult InitialiseInMotion(
    std::vector<InitFrame>& frames, const SE3& imu_from_camera, double gravity_m_s2,
    const VioInitOptions& options,
    const std::function<PreintegratedImu(size_t k, const ImuBias& bias)>& reintegrate);

}  // namespace inspectmap
