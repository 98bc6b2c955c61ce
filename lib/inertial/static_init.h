// Static initialisation of an IMU: detects that a recording starts at rest and
// estimates the gravity direction (roll and pitch of world_from_imu in a z-up world)
// and the gyro bias from the still samples.
//
// Written for inspectmap. At rest the accelerometer measures the specific force
// f = R^T (0, 0, g) + b_a + noise (R = world_from_imu), so the mean accelerometer
// reading points "up" in the IMU frame, and the mean gyro reading is the gyro bias
// (the Earth rate, 7.3e-5 rad/s, is below the bias uncertainty of MEMS IMUs and is
// ignored). The accelerometer bias is not observable from one attitude: its component
// across gravity tilts the estimate by about |b_a,perp| / g rad (EuRoC V1_01: 0.55 m/s^2,
// a 2.8 degree tilt; docs/inertial.md). The options therefore carry an accelerometer bias
// prior (subtracted before the direction is taken) and its uncertainty, and the result
// reports the resulting 1-sigma uncertainty of the gravity direction, so an estimator
// can initialise roll/pitch with an honest covariance and refine them with the bias
// once the platform moves. Only a bias from the same power-on of the IMU helps (the
// estimator's converged value, a calibration right before): on EuRoC the bias of
// V1_02, recorded minutes later, is 0.45 m/s^2 away from V1_01's.
//
// Detection slides a window of `window_s` over the stream from its first sample in
// steps of `hop_s`. A window is still when the norms of the per-axis standard
// deviations of the gyro and accelerometer readings are below the thresholds and the
// mean accelerometer norm is within `max_gravity_error_m_s2` of `gravity_m_s2`. The still
// start is the union of the consecutive still windows from the first one on.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <span>
#include <vector>

#include "geometry/so3.h"
#include "io/dataset.h"
#include "util/options.h"
#include "util/time.h"

namespace inspectmap {

struct StaticInitOptions {
  double window_s = 0.5;                 // Length of the test window [s].
  double hop_s = 0.05;                   // Step between test windows [s].
  double max_gyro_std_rad_s = 0.05;      // Norm of the per-axis gyro std in a window [rad/s].
  double max_accel_std_m_s2 = 0.5;       // Norm of the per-axis accel std in a window [m/s^2].
  double max_gravity_error_m_s2 = 0.5;   // Largest | |mean accel| - gravity_m_s2 | [m/s^2].
  double min_still_s = 1.0;              // Shortest still start accepted [s].
  double gravity_m_s2 = 9.81;            // Local gravity magnitude [m/s^2].
  // Accelerometer bias prior in the IMU frame [m/s^2], x y z; empty = zero (no prior).
  std::vector<double> accel_bias_prior;
  // 1-sigma uncertainty of that prior per axis [m/s^2]. The default without a prior is
  // the spread seen on EuRoC's ADIS16448 between runs (b_a,y 0.10 vs 0.55 m/s^2); set it
  // to the prior's own uncertainty when one is given.
  double accel_bias_prior_std_m_s2 = 0.5;

  void Visit(OptionVisitor& v);
  // Throws InputError naming the field unless every value is finite and > 0,
  // hop_s <= window_s <= min_still_s, and accel_bias_prior has 0 or 3 finite entries.
  void Check() const;
  // accel_bias_prior as a vector (zero when empty).
  Eigen::Vector3d AccelBiasPrior() const;
};

struct StaticInitResult {
  TimeNs start_ns = 0;  // first sample of the still window
  TimeNs end_ns = 0;    // last sample of the still window
  int num_samples = 0;  // samples averaged
  // Smallest rotation taking the measured up direction onto world +z. Roll and pitch
  // are observable; yaw is arbitrary (the heading of a z-up world is a gauge freedom).
  SO3 world_from_imu;
  Eigen::Vector3d up_in_imu = Eigen::Vector3d::UnitZ();      // unit vector, IMU frame
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();       // mean gyro [rad/s]
  Eigen::Vector3d mean_accel = Eigen::Vector3d::Zero();      // raw mean [m/s^2]
  Eigen::Vector3d gyro_std = Eigen::Vector3d::Zero();        // per axis [rad/s]
  Eigen::Vector3d accel_std = Eigen::Vector3d::Zero();       // per axis [m/s^2]
  Eigen::Vector3d accel_bias_used = Eigen::Vector3d::Zero();  // prior subtracted [m/s^2]
  // 1-sigma angle of the up direction about each horizontal axis [deg]: the bias prior
  // uncertainty and the standard error of the mean (white-noise assumption) across
  // gravity, divided by the measured gravity.
  double gravity_direction_std_deg = 0.0;
};

// Detects a still start (see the top of this file) and estimates from it. Returns
// nullopt if the first window is not still or the still start is shorter than
// min_still_s. Throws InputError for unsorted stamps, non-finite values or bad options.
// options.accel_bias_prior is subtracted from the readings before the gravity direction.
std::optional<StaticInitResult> DetectStaticStart(std::span<const ImuSample> imu,
                                                  const StaticInitOptions& options = {});

// Estimates gravity direction and gyro bias from the samples in [t0_ns, t1_ns],
// assumed still (options: the bias prior, its std and gravity_m_s2). Throws InputError
// if fewer than 2 samples fall inside, or for unsorted stamps, non-finite values, bad
// options or a zero mean acceleration.
StaticInitResult EstimateStatic(std::span<const ImuSample> imu, TimeNs t0_ns, TimeNs t1_ns,
                                const StaticInitOptions& options = {});

}  // namespace inspectmap
