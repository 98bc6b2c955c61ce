// On-manifold IMU preintegration (Forster, Carlone, Dellaert, Scaramuzza, "On-Manifold
// Preintegration for Real-Time Visual-Inertial Odometry", T-RO 2017).
//
// Written for inspectmap from the paper (no GTSAM/Basalt/OKVIS code). The IMU frame is
// the body frame here: a rig with body_from_imu != identity composes that extrinsic
// outside (the estimator's states are world_from_imu).
//
// Between two stamps t0 < t1 the preintegrator summarises the IMU samples as
//   delta_R = R_i^T R_j,
//   delta_v = R_i^T (v_j - v_i - g dt),
//   delta_p = R_i^T (p_j - p_i - v_i dt - 1/2 g dt^2),
// computed with a fixed bias estimate b_bar (the linearisation bias), where (R, p) is
// world_from_imu, v the velocity in the world [m/s], g the gravity vector in the world
// [m/s^2] (e.g. (0, 0, -9.81) for a z-up world) and dt = t1 - t0 [s].
//
// Error conventions (used by the covariance, the Jacobians and optim/imu_residual.h):
//   - rotation errors are right perturbations, delta_R_true = delta_R Exp(e_phi);
//   - velocity and position errors are additive in the frame of the IMU at t0;
//   - the 15-dimensional error vector is ordered [phi, v, p, bg, ba] (3 each).
// A bias b = b_bar + db corrects the deltas to first order without re-integration:
//   delta_R(b) = delta_R Exp(dR_dbg db_g),
//   delta_v(b) = delta_v + dv_dbg db_g + dv_dba db_a,
//   delta_p(b) = delta_p + dp_dbg db_g + dp_dba db_a.
// The Jacobians are the exact derivatives of the discrete integration scheme (Euler,
// midpoint or RK4), so the first-order correction error is quadratic in db.
//
// Noise: ImuNoise holds continuous-time densities. For a sample interval dt the
// discrete white-noise standard deviations are sigma / sqrt(dt) and the bias random walk
// increments sigma_walk * sqrt(dt). With propagate_bias_walk the covariance is the full
// 15x15 of [delta errors; bias change over the window] including the effect of the bias
// drifting inside the window on the deltas (predictions use the start bias); without it
// the delta block ignores that drift (as in Forster's paper) and the bias block is the
// plain random walk diag(sigma_bg^2 dt, sigma_ba^2 dt).
#pragma once

#include <Eigen/Core>
#include <span>
#include <string>
#include <vector>

#include "geometry/se3.h"
#include "geometry/so3.h"
#include "io/dataset.h"
#include "sensors/calibration.h"
#include "util/options.h"
#include "util/time.h"

namespace inspectmap {

using Matrix9d = Eigen::Matrix<double, 9, 9>;
using Matrix15d = Eigen::Matrix<double, 15, 15>;
using Matrix96d = Eigen::Matrix<double, 9, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;
using Vector9d = Eigen::Matrix<double, 9, 1>;
using Vector15d = Eigen::Matrix<double, 15, 1>;

// Gyroscope and accelerometer biases (measurement = truth + bias + noise).
struct ImuBias {
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();   // [rad/s]
  Eigen::Vector3d accel = Eigen::Vector3d::Zero();  // [m/s^2]
  // [gyro; accel].
  Vector6d vector() const {
    Vector6d b;
    b << gyro, accel;
    return b;
  }
  static ImuBias FromVector(const Vector6d& b) { return {b.head<3>(), b.tail<3>()}; }
};

enum class ImuIntegration {
  kEuler,     // zero-order hold of sample k over [t_k, t_k+1]
  kMidpoint,  // mean angular rate, mean of the rotated accelerations at both ends
  // Classic 4th-order Runge-Kutta on velocity and position (Simpson's rule here) with a
  // 4th-order Magnus step for the rotation; gyro/accel at the half step and at window
  // boundaries by cubic interpolation of the raw samples (one extra sample each side
  // is used when the span passed to Integrate has it).
  kRk4,
};
// "euler", "midpoint", "rk4".
std::string ToString(ImuIntegration method);
// Inverse of ToString; throws InputError listing the accepted names.
ImuIntegration ImuIntegrationFromString(const std::string& name);

struct ImuPreintegratorOptions {
  std::string integration = "midpoint";  // euler | midpoint | rk4
  ImuNoise noise;                        // continuous-time densities (section "noise")
  // Propagate the joint 15x15 covariance (deltas + in-window bias random walk). Off:
  // Forster's 9x9 plus an uncorrelated bias random-walk block (a little faster).
  bool propagate_bias_walk = true;
  // UpdateBias() re-integrates when the new bias differs from the linearisation bias by
  // more than these (Euclidean norms); below them the first-order correction is used.
  double reintegrate_gyro_bias_rad_s = 0.005;  // [rad/s]
  double reintegrate_accel_bias_m_s2 = 0.05;   // [m/s^2]
  // Two consecutive samples further apart than this are an InputError (a hole in the
  // IMU stream); 0 disables the check. [s]
  double max_sample_gap_s = 0.1;

  void Visit(OptionVisitor& v);
  // Throws InputError naming the field (unknown integration, non-positive noise, ...).
  void Check() const;
};

// The preintegrated measurement between t0 and t1.
struct PreintegratedImu {
  TimeNs t0_ns = 0;
  TimeNs t1_ns = 0;
  double dt_s = 0.0;      // t1 - t0 [s]
  int num_intervals = 0;  // sample intervals integrated
  ImuBias bias;           // linearisation bias b_bar

  SO3 delta_R;                                         // R_i^T R_j
  Eigen::Vector3d delta_v = Eigen::Vector3d::Zero();   // [m/s], IMU frame at t0
  Eigen::Vector3d delta_p = Eigen::Vector3d::Zero();   // [m], IMU frame at t0

  // Covariance of [phi, v, p, bg, ba] (rad, m/s, m, rad/s, m/s^2 squared).
  Matrix15d covariance = Matrix15d::Zero();
  // d[phi; v; p] / d[bg; ba] at b_bar (the dR/dba block is always zero).
  Matrix96d bias_jacobian = Matrix96d::Zero();

  Eigen::Matrix3d dR_dbg() const { return bias_jacobian.block<3, 3>(0, 0); }
  Eigen::Matrix3d dv_dbg() const { return bias_jacobian.block<3, 3>(3, 0); }
  Eigen::Matrix3d dv_dba() const { return bias_jacobian.block<3, 3>(3, 3); }
  Eigen::Matrix3d dp_dbg() const { return bias_jacobian.block<3, 3>(6, 0); }
  Eigen::Matrix3d dp_dba() const { return bias_jacobian.block<3, 3>(6, 3); }
  // Covariance of the deltas alone [phi, v, p].
  Matrix9d DeltaCovariance() const { return covariance.topLeftCorner<9, 9>(); }

  // The deltas corrected to first order for `new_bias` (see the top of this file).
  SO3 CorrectedDeltaR(const ImuBias& new_bias) const;
  Eigen::Vector3d CorrectedDeltaV(const ImuBias& new_bias) const;
  Eigen::Vector3d CorrectedDeltaP(const ImuBias& new_bias) const;
};

// Pose and velocity of the IMU.
struct NavState {
  SE3 world_from_imu;
  Eigen::Vector3d velocity_in_world = Eigen::Vector3d::Zero();  // [m/s]
};

// Predicts the state at t1 from the state at t0 with the deltas corrected for `bias`:
//   R_j = R_i delta_R(b), v_j = v_i + g dt + R_i delta_v(b),
//   p_j = p_i + v_i dt + 1/2 g dt^2 + R_i delta_p(b).
// `gravity_in_world` is the gravity vector [m/s^2], e.g. (0, 0, -9.81).
NavState PredictNavState(const NavState& start, const PreintegratedImu& pim, const ImuBias& bias,
                         const Eigen::Vector3d& gravity_in_world);

// The 9-dimensional error of `predicted` with respect to `truth` in the preintegration's
// error convention [phi, v, p]: phi = Log(R_pred^T R_true), v and p rotated into the
// frame of `start` (R_i^T (x_true - x_pred)). Used to compute NEES.
Vector9d NavStateError(const NavState& start, const NavState& predicted, const NavState& truth);

// Integrates IMU samples between two stamps; keeps the samples so it can re-integrate
// with a new bias.
class ImuPreintegrator {
 public:
  // Throws InputError if the options fail Check().
  explicit ImuPreintegrator(const ImuPreintegratorOptions& options = {});

  // Resets and integrates [t0_ns, t1_ns] with linearisation bias `bias`. `samples`
  // must be strictly increasing in time, finite, and bracket the window (a sample at
  // or before t0 and one at or after t1); the boundary values are interpolated
  // linearly. Pass a sub-span around the window for long streams (the whole span is
  // checked). Throws InputError for t1 <= t0, unsorted or duplicate stamps, NaN/Inf,
  // a window the samples do not cover, or a gap larger than max_sample_gap_s.
  void Integrate(std::span<const ImuSample> samples, TimeNs t0_ns, TimeNs t1_ns,
                 const ImuBias& bias = {});

  // Re-integrates the stored samples with a new linearisation bias.
  void Reintegrate(const ImuBias& new_bias);
  // True if `new_bias` is further from the linearisation bias than the thresholds.
  bool NeedsReintegration(const ImuBias& new_bias) const;
  // Re-integrates if NeedsReintegration(new_bias); returns whether it did.
  bool UpdateBias(const ImuBias& new_bias);

  const PreintegratedImu& result() const { return result_; }
  // The samples integrated, with the boundary samples interpolated at t0 and t1.
  const std::vector<ImuSample>& samples() const { return samples_; }
  const ImuPreintegratorOptions& options() const { return options_; }

 private:
  void Run(const ImuBias& bias);

  ImuPreintegratorOptions options_;
  ImuIntegration method_ = ImuIntegration::kMidpoint;
  std::vector<ImuSample> samples_;
  std::vector<ImuSample> raw_;  // RK4: the raw samples around the window (interpolation)
  PreintegratedImu result_;
};

}  // namespace inspectmap
