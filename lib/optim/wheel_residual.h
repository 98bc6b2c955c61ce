// Ceres residuals of wheel odometry: the preintegrated relative pose of the wheel frame
// between two body poses, and the planar-motion soft prior, with analytic Jacobians.
//
// Written for inspectmap (the W-VSLAM / seed 3 design; no VINS or GTSAM code).
//
// Both act on body poses world_from_body (7-double SE3Manifold blocks, lifted Jacobians
// with respect to the right perturbation [rho; phi], see optim/pose_manifold.h); the
// wheel frame is world_from_wheel = world_from_body * body_from_wheel. A right
// perturbation of the body pose is the perturbation Ad(wheel_from_body) [rho; phi] of
// the wheel frame, which is how the Jacobians are chained.
#pragma once

#include <ceres/sized_cost_function.h>

#include <Eigen/Core>

#include "geometry/se3.h"
#include "inertial/wheel_preintegration.h"

namespace inspectmap {

// Relative-pose residual of a PreintegratedWheel. Parameter blocks:
//   pose_i [7] world_from_body at t0,  pose_j [7] world_from_body at t1,
//   calib  [3] calibration correction [d r_l, d r_r, d b] [m] relative to the nominal
//              WheelCalibration (hold it constant unless calibrating online).
// Residual (6) before whitening, with (R_i, p_i), (R_j, p_j) the wheel frames:
//   r_phi = Log(delta_R(c)^T R_i^T R_j),  r_p = R_i^T (p_j - p_i) - delta_p(c),
// whitened by L^-1, L L^T = pim.covariance.
class WheelResidual final : public ceres::SizedCostFunction<6, 7, 7, 3> {
 public:
  struct Jacobians {  // minimal, not whitened
    Eigen::Matrix<double, 6, 6> pose_i, pose_j;
    Eigen::Matrix<double, 6, 3> calib;
  };
  // Throws InputError if the covariance is not positive definite.
  //
  // nominal_baseline_m > 0 (the WheelCalibration's baseline the corrections refer to)
  // scales the yaw error by b / b_lin, b = nominal + c_b the current baseline and b_lin
  // the one the delta was integrated with. The wheel yaw's noise is in the rim speeds, so
  // its standard deviation goes as 1 / b; with the covariance fixed at b_lin, a baseline
  // being estimated would grow with the noise of every interval that hardly turns (an
  // errors-in-variables bias of sum(n^2) / (b sum(yaw^2)): 0.535 m for a true 0.51 m on
  // the simulated corridor run). The scaled error is the rim-distance error whitened, as
  // the noise is made, and unbiased. Leave it 0 when the calibration stays constant.
  //
  // baseline_min_turn_rad > 0: a delta that turns less than this leaves the baseline
  // correction out (its Jacobian is zero): such an interval observes the baseline only
  // through its noise, which pulls the estimate the same way through the lateral
  // position as through the yaw.
  //
  // baseline_in_rotation_only: the baseline correction enters the rotation rows alone;
  // the position rows keep the baseline the delta was integrated with (the heading
  // noise that reaches the position then cannot pull the baseline).
  WheelResidual(const PreintegratedWheel& pim, const SE3& body_from_wheel, double nominal_baseline_m = 0.0,
                double baseline_min_turn_rad = 0.0, bool baseline_in_rotation_only = false);

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;
  Eigen::Matrix<double, 6, 1> RawResidual(double const* const* parameters,
                                          Jacobians* jacobians = nullptr) const;
  const Matrix6d& sqrt_information() const { return sqrt_information_; }

 private:
  PreintegratedWheel pim_;
  SE3 body_from_wheel_;
  double nominal_baseline_m_ = 0.0;
  bool freeze_baseline_ = false;
  bool baseline_in_rotation_only_ = false;
  SE3::Matrix6d wheel_from_body_adjoint_;
  Matrix6d sqrt_information_;
};

// Planar-motion soft prior between two body poses: the relative motion of the wheel
// frame wheel_i_from_wheel_j = (R, d) should stay in the wheel plane. Residual (3):
//   [ d_z / sigma_z_m;  (R e_z)_x / sigma_tilt_rad;  (R e_z)_y / sigma_tilt_rad ]
// (height change, and the tilt of the z axis: ~pitch and ~-roll for small angles,
// independent of the yaw). Parameter blocks: pose_i [7], pose_j [7].
class PlanarMotionResidual final : public ceres::SizedCostFunction<3, 7, 7> {
 public:
  struct Jacobians {  // minimal, not whitened
    Eigen::Matrix<double, 3, 6> pose_i, pose_j;
  };
  // sigma_z_m [m] and sigma_tilt_rad [rad] must be finite and > 0 (InputError).
  PlanarMotionResidual(const SE3& body_from_wheel, double sigma_z_m, double sigma_tilt_rad);

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;
  Eigen::Vector3d RawResidual(double const* const* parameters,
                              Jacobians* jacobians = nullptr) const;

 private:
  SE3 body_from_wheel_;
  SE3::Matrix6d wheel_from_body_adjoint_;
  Eigen::Vector3d inv_sigma_;
};

}  // namespace inspectmap
