// Differential-drive wheel-odometry preintegration on SE(3) (the W-VSLAM / seed 3
// visual-wheel design): the relative pose of the wheel frame between two keyframes
// from left/right wheel speeds, its covariance from the speed noise, and first-order
// Jacobians with respect to corrections of the wheel radii and the baseline.
//
// Written for inspectmap (no GTSAM/Basalt/VINS code).
//
// Frames: the wheel-odometry frame "wheel" sits at the axle centre, x forward, y left,
// z up; WheelCalibration::body_from_wheel maps it into the body frame. The delta is
// wheel_i_from_wheel_j = (delta_R, delta_p) between t0 and t1.
//
// Model for one sample interval of length dt with left/right wheel angular speeds
// w_l, w_r [rad/s] and radii r_l, r_r, baseline b [m]:
//   s_l = r_l w_l, s_r = r_r w_r              (rim speeds [m/s])
//   v = (s_l + s_r) / 2, w = (s_r - s_l) / b  (forward speed [m/s], yaw rate [rad/s])
//   R_k+1 = R_k Exp(w dt e_z)
//   p_k+1 = p_k + R_k Exp(w dt e_z / 2) (v dt e_x)   (midpoint heading; exact for arcs
//                                                      to second order)
// The interval speeds are the mean of the two bracketing samples (wheel speeds input),
// or the tick difference over the interval (ticks input, WheelCalibration::
// ticks_per_revolution > 0: speed = 2 pi dticks / (ticks_per_revolution dt)).
//
// Error conventions (shared with optim/wheel_residual.h): the 6-dim error is
// [phi, p] with delta_R_true = delta_R Exp(phi) and p additive in wheel_i. The
// calibration correction c = [d r_l, d r_r, d b] [m] corrects the delta to first order:
//   delta_R(c) = delta_R Exp(dR_dc c), delta_p(c) = delta_p + dp_dc c.
// The Jacobians are exact derivatives of the discrete scheme (quadratic correction
// error).
//
// Noise: each rim speed has white noise of density speed_noise_density [m/s/sqrt(Hz)],
// i.e. variance density^2 / dt per interval. The model itself is planar, which would
// leave roll, pitch, z and the lateral position with zero variance; the options add
// random walks on them (rough floor, suspension, side slip) so the covariance is
// invertible. The stronger planar-motion constraint between keyframes is a separate
// soft prior (optim/wheel_residual.h, PlanarMotionResidual).
#pragma once

#include <Eigen/Core>
#include <optional>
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

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Matrix63d = Eigen::Matrix<double, 6, 3>;

struct WheelPreintegratorOptions {
  // Roll/pitch random walk of the wheel frame [rad/sqrt(s)] (floor unevenness).
  double off_plane_rotation_noise = 0.01;
  // Vertical position random walk [m/sqrt(s)].
  double off_plane_position_noise = 0.01;
  // Lateral (side slip) position random walk in the wheel frame [m/sqrt(s)].
  double lateral_slip_noise = 0.005;
  // Two consecutive wheel samples further apart than this are an InputError [s]; 0 = any.
  double max_sample_gap_s = 0.2;

  void Visit(OptionVisitor& v);
  // Throws InputError naming the field unless the noises are finite and > 0 and the gap
  // is finite and >= 0.
  void Check() const;
};

// The preintegrated wheel measurement between t0 and t1.
struct PreintegratedWheel {
  TimeNs t0_ns = 0;
  TimeNs t1_ns = 0;
  double dt_s = 0.0;
  int num_intervals = 0;
  // The calibration correction [d r_l, d r_r, d b] [m] the deltas were integrated with
  // (relative to the nominal WheelCalibration; usually zero).
  Eigen::Vector3d calibration_correction = Eigen::Vector3d::Zero();

  SO3 delta_R;                                        // wheel_i_from_wheel_j rotation
  Eigen::Vector3d delta_p = Eigen::Vector3d::Zero();  // [m], in wheel_i
  Matrix6d covariance = Matrix6d::Zero();             // of [phi, p] (rad^2, m^2)
  Matrix63d calibration_jacobian = Matrix63d::Zero(); // d[phi; p] / d[r_l, r_r, b]
  double distance_m = 0.0;                            // path length of the axle centre

  Eigen::Matrix<double, 3, 3> dR_dc() const { return calibration_jacobian.topRows<3>(); }
  Eigen::Matrix<double, 3, 3> dp_dc() const { return calibration_jacobian.bottomRows<3>(); }
  // The delta corrected to first order for the calibration correction `c` (same frame as
  // calibration_correction: relative to the nominal calibration).
  SO3 CorrectedDeltaR(const Eigen::Vector3d& c) const;
  Eigen::Vector3d CorrectedDeltaP(const Eigen::Vector3d& c) const;
  SE3 CorrectedDelta(const Eigen::Vector3d& c) const {
    return SE3(CorrectedDeltaR(c), CorrectedDeltaP(c));
  }
};

// A wheel stream made fit for preintegration: encoder tick counters that wrap around
// (16- or 32-bit) are unwrapped, and a sample whose implied speed exceeds
// max_speed_rad_s (a tick jump, a glitch, a corrupt speed) is dropped; a counter that
// jumps and stays there (a reset) is re-based so the jump counts as one interval at
// the previous speed. Samples must already be strictly increasing (the readers check).
struct CleanedWheelStream {
  std::vector<WheelSample> samples;
  int dropped = 0;     // implausible samples removed
  int unwrapped = 0;   // counter wrap-arounds undone
  int rebased = 0;     // persistent counter jumps re-based
  std::vector<std::string> events;  // one line per repair (the first 20)
};
CleanedWheelStream CleanWheelSamples(std::span<const WheelSample> samples, const WheelCalibration& calibration,
                                     double max_speed_rad_s);

// The preintegrated wheel odometry of `samples` (strictly increasing) over [t0, t1] with
// the calibration correction `correction` [m], or nothing where the stream does not
// cover the span or has a gap beyond options.max_sample_gap_s (the span is then visual
// only). The samples around the span are found by bisection.
std::optional<PreintegratedWheel> IntegrateWheelSpan(std::span<const WheelSample> samples,
                                                            const WheelCalibration& calibration,
                                                            const WheelPreintegratorOptions& options,
                                                            TimeNs t0, TimeNs t1,
                                                            const Eigen::Vector3d& correction);

class WheelPreintegrator {
 public:
  // Throws InputError if the calibration or the options fail Check().
  WheelPreintegrator(const WheelCalibration& calibration,
                     const WheelPreintegratorOptions& options = {});

  // Resets and integrates [t0_ns, t1_ns]. `samples` must be strictly increasing in
  // time, finite, and bracket the window; boundary values (speeds, or tick counts) are
  // interpolated linearly. Throws InputError for t1 <= t0, unsorted or duplicate
  // stamps, NaN/Inf, a window the samples do not cover, or a gap > max_sample_gap_s.
  void Integrate(std::span<const WheelSample> samples, TimeNs t0_ns, TimeNs t1_ns,
                 const Eigen::Vector3d& calibration_correction = Eigen::Vector3d::Zero());
  // Re-integrates the stored intervals with a new calibration correction [m].
  void Reintegrate(const Eigen::Vector3d& calibration_correction);

  const PreintegratedWheel& result() const { return result_; }
  const WheelCalibration& calibration() const { return calibration_; }

 private:
  struct Interval {
    double dt = 0.0;       // [s]
    double w_left = 0.0;   // [rad/s]
    double w_right = 0.0;  // [rad/s]
  };
  void Run(const Eigen::Vector3d& correction);

  WheelCalibration calibration_;
  WheelPreintegratorOptions options_;
  TimeNs t0_ns_ = 0, t1_ns_ = 0;
  std::vector<Interval> intervals_;
  PreintegratedWheel result_;
};

}  // namespace inspectmap
