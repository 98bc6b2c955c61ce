// Ceres residual of a preintegrated IMU measurement between two states
// (Forster et al., T-RO 2017, eq. 45 and its bias random walk), with analytic Jacobians.
//
// Written for inspectmap (no GTSAM/VINS/ORB-SLAM3 code).
//
// Parameter blocks (in this order):
//   pose_i  [7]  world_from_imu at t0, SE3Manifold layout (optim/pose_manifold.h)
//   vel_i   [3]  velocity in the world at t0 [m/s]
//   bias_i  [6]  [gyro bias (rad/s); accel bias (m/s^2)] at t0
//   pose_j  [7]  world_from_imu at t1
//   vel_j   [3]
//   bias_j  [6]
// Residual (15), before whitening, with db = bias_i - pim.bias (first-order correction
// of inertial/imu_preintegration.h):
//   r_phi = Log(delta_R(b_i)^T R_i^T R_j)
//   r_v   = R_i^T (v_j - v_i - g dt) - delta_v(b_i)
//   r_p   = R_i^T (p_j - p_i - v_i dt - 1/2 g dt^2) - delta_p(b_i)
//   r_bg  = bg_j - bg_i,  r_ba = ba_j - ba_i
// whitened by L^-1 where L L^T is the preintegration's 15x15 covariance. Jacobians of
// pose blocks are taken with respect to the right perturbation [rho; phi] and written
// in the lifted convention of pose_manifold.h (7th column zero); use SE3Manifold on the
// pose blocks. The residual does not re-integrate: when bias_i moves far from
// pim.bias (ImuPreintegrator::NeedsReintegration) re-integrate and rebuild the residual.
#pragma once

#include <ceres/sized_cost_function.h>

#include <Eigen/Core>

#include "inertial/imu_preintegration.h"

namespace inspectmap {

class ImuResidual final : public ceres::SizedCostFunction<15, 7, 3, 6, 7, 3, 6> {
 public:
  // Minimal Jacobians (not whitened) of the raw residual, for tests and diagnostics.
  struct Jacobians {
    Eigen::Matrix<double, 15, 6> pose_i, bias_i, pose_j, bias_j;
    Eigen::Matrix<double, 15, 3> vel_i, vel_j;
  };

  // `gravity_in_world` [m/s^2], e.g. (0, 0, -9.81). Throws InputError if the
  // preintegration's covariance is not positive definite (e.g. an empty window).
  ImuResidual(const PreintegratedImu& pim, const Eigen::Vector3d& gravity_in_world);

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

  // The residual before whitening and, if `jacobians` is given, its minimal Jacobians.
  Vector15d RawResidual(double const* const* parameters, Jacobians* jacobians = nullptr) const;

  // Lower-triangular whitening matrix L^-1 (residual = L^-1 * raw).
  const Matrix15d& sqrt_information() const { return sqrt_information_; }
  const PreintegratedImu& preintegration() const { return pim_; }

 private:
  PreintegratedImu pim_;
  Eigen::Vector3d gravity_;
  Matrix15d sqrt_information_;
};

}  // namespace inspectmap
