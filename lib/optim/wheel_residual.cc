// Wheel residuals (see wheel_residual.h).
#include "optim/wheel_residual.h"

#include <Eigen/Cholesky>
#include <cmath>

#include "optim/pose_manifold.h"
#include "util/error.h"

namespace inspectmap {

namespace {

using RowMajor6x7 = Eigen::Matrix<double, 6, 7, Eigen::RowMajor>;
using RowMajor6x3 = Eigen::Matrix<double, 6, 3, Eigen::RowMajor>;
using RowMajor3x7 = Eigen::Matrix<double, 3, 7, Eigen::RowMajor>;

}  // namespace

WheelResidual::WheelResidual(const PreintegratedWheel& pim, const SE3& body_from_wheel, double nominal_baseline_m,
                             double baseline_min_turn_rad, bool baseline_in_rotation_only)
    : pim_(pim),
      body_from_wheel_(body_from_wheel),
      nominal_baseline_m_(nominal_baseline_m),
      freeze_baseline_(baseline_min_turn_rad > 0 && std::abs(pim.delta_R.Log().z()) < baseline_min_turn_rad),
      baseline_in_rotation_only_(baseline_in_rotation_only),
      wheel_from_body_adjoint_(body_from_wheel.inverse().Adjoint()) {
  const Eigen::LLT<Matrix6d> llt(pim.covariance);
  if (!pim.covariance.allFinite() || llt.info() != Eigen::Success)
    throw InputError("wheel preintegration covariance is not positive definite");
  const Matrix6d L_inv = llt.matrixL().solve(Matrix6d::Identity());
  sqrt_information_ = L_inv.triangularView<Eigen::Lower>();
}

Eigen::Matrix<double, 6, 1> WheelResidual::RawResidual(double const* const* parameters,
                                                       Jacobians* jac) const {
  const SE3 T_i = PoseFromParams(parameters[0]) * body_from_wheel_;
  const SE3 T_j = PoseFromParams(parameters[1]) * body_from_wheel_;
  Eigen::Vector3d c = Eigen::Map<const Eigen::Vector3d>(parameters[2]);
  if (freeze_baseline_) c.z() = pim_.calibration_correction.z();
  const Eigen::Vector3d dc = c - pim_.calibration_correction;
  // The position rows without the baseline correction (baseline_in_rotation_only_).
  Eigen::Vector3d dc_p = dc;
  if (baseline_in_rotation_only_) dc_p.z() = 0;
  const Eigen::Matrix3d dR_dc = pim_.dR_dc();
  const SO3 dR_c = pim_.delta_R * SO3::Exp(dR_dc * dc);
  const Eigen::Vector3d dp_c = pim_.delta_p + pim_.dp_dc() * dc_p;
  const Eigen::Matrix3d Ri_t = T_i.rotation().matrix().transpose();
  const Eigen::Vector3d d = Ri_t * (T_j.translation() - T_i.translation());

  Eigen::Matrix<double, 6, 1> r;
  r.head<3>() = (dR_c.inverse() * (T_i.rotation().inverse() * T_j.rotation())).Log();
  r.tail<3>() = d - dp_c;
  if (jac == nullptr) {
    if (nominal_baseline_m_ > 0)
      r(2) *= (nominal_baseline_m_ + c.z()) / (nominal_baseline_m_ + pim_.calibration_correction.z());
    return r;
  }

  // Jacobians with respect to right perturbations [rho; phi] of the wheel frames.
  const Eigen::Matrix3d Jl_inv = SO3::LeftJacobianInverse(r.head<3>());
  Eigen::Matrix<double, 6, 6> Ji = Eigen::Matrix<double, 6, 6>::Zero(), Jj = Ji;
  Ji.block<3, 3>(0, 3) = -Jl_inv * dR_c.matrix().transpose();
  Ji.block<3, 3>(3, 0) = -Eigen::Matrix3d::Identity();
  Ji.block<3, 3>(3, 3) = Hat(d);
  Jj.block<3, 3>(0, 3) = SO3::RightJacobianInverse(r.head<3>());
  Jj.block<3, 3>(3, 0) = Ri_t * T_j.rotation().matrix();
  jac->pose_i = Ji * wheel_from_body_adjoint_;
  jac->pose_j = Jj * wheel_from_body_adjoint_;
  jac->calib.topRows<3>() = -Jl_inv * SO3::RightJacobian(dR_dc * dc) * dR_dc;
  jac->calib.bottomRows<3>() = -pim_.dp_dc();
  if (freeze_baseline_) jac->calib.col(2).setZero();
  if (baseline_in_rotation_only_) jac->calib.block<3, 1>(3, 2).setZero();
  if (nominal_baseline_m_ > 0) {
    // Yaw error in rim-distance units (see the constructor): r_z' = (b / b_lin) r_z.
    const double b_lin = nominal_baseline_m_ + pim_.calibration_correction.z();
    const double scale = (nominal_baseline_m_ + c.z()) / b_lin;
    const double r_z = r(2);
    r(2) *= scale;
    jac->pose_i.row(2) *= scale;
    jac->pose_j.row(2) *= scale;
    jac->calib.row(2) *= scale;
    if (!freeze_baseline_) jac->calib(2, 2) += r_z / b_lin;
  }
  return r;
}

bool WheelResidual::Evaluate(double const* const* parameters, double* residuals,
                             double** jacobians) const {
  const bool any = jacobians && (jacobians[0] || jacobians[1] || jacobians[2]);
  Jacobians J;
  const Eigen::Matrix<double, 6, 1> r = RawResidual(parameters, any ? &J : nullptr);
  Eigen::Map<Eigen::Matrix<double, 6, 1>> res(residuals);
  res = sqrt_information_ * r;
  if (!any) return true;
  for (int k = 0; k < 2; ++k) {
    if (!jacobians[k]) continue;
    Eigen::Map<RowMajor6x7> out(jacobians[k]);
    out.leftCols<6>() = sqrt_information_ * (k == 0 ? J.pose_i : J.pose_j);
    out.col(6).setZero();
  }
  if (jacobians[2]) {
    Eigen::Map<RowMajor6x3> out(jacobians[2]);
    out = sqrt_information_ * J.calib;
  }
  return true;
}

PlanarMotionResidual::PlanarMotionResidual(const SE3& body_from_wheel, double sigma_z_m,
                                           double sigma_tilt_rad)
    : body_from_wheel_(body_from_wheel),
      wheel_from_body_adjoint_(body_from_wheel.inverse().Adjoint()) {
  if (!(std::isfinite(sigma_z_m) && sigma_z_m > 0))
    throw InputError("planar prior sigma_z_m must be finite and > 0");
  if (!(std::isfinite(sigma_tilt_rad) && sigma_tilt_rad > 0))
    throw InputError("planar prior sigma_tilt_rad must be finite and > 0");
  inv_sigma_ = Eigen::Vector3d(1.0 / sigma_z_m, 1.0 / sigma_tilt_rad, 1.0 / sigma_tilt_rad);
}

Eigen::Vector3d PlanarMotionResidual::RawResidual(double const* const* parameters,
                                                  Jacobians* jac) const {
  const SE3 T_i = PoseFromParams(parameters[0]) * body_from_wheel_;
  const SE3 T_j = PoseFromParams(parameters[1]) * body_from_wheel_;
  const Eigen::Matrix3d Ri_t = T_i.rotation().matrix().transpose();
  const Eigen::Matrix3d R_ij = Ri_t * T_j.rotation().matrix();
  const Eigen::Vector3d d = Ri_t * (T_j.translation() - T_i.translation());
  const Eigen::Vector3d u = R_ij.col(2);  // R_ij e_z
  const Eigen::Vector3d r(d.z(), u.x(), u.y());
  if (jac == nullptr) return r;

  // d d = Hat(d) phi_i - rho_i + R_ij rho_j;  d u = Hat(u) phi_i - R_ij Hat(e_z) phi_j.
  Eigen::Matrix<double, 3, 6> Ji = Eigen::Matrix<double, 3, 6>::Zero(), Jj = Ji;
  Ji.block<1, 3>(0, 0) = -Eigen::RowVector3d::UnitZ();
  Ji.block<1, 3>(0, 3) = Hat(d).row(2);
  Ji.block<2, 3>(1, 3) = Hat(u).topRows<2>();
  Jj.block<1, 3>(0, 0) = R_ij.row(2);
  Jj.block<2, 3>(1, 3) = -(R_ij * Hat(Eigen::Vector3d::UnitZ())).topRows<2>();
  jac->pose_i = Ji * wheel_from_body_adjoint_;
  jac->pose_j = Jj * wheel_from_body_adjoint_;
  return r;
}

bool PlanarMotionResidual::Evaluate(double const* const* parameters, double* residuals,
                                    double** jacobians) const {
  const bool any = jacobians && (jacobians[0] || jacobians[1]);
  Jacobians J;
  const Eigen::Vector3d r = RawResidual(parameters, any ? &J : nullptr);
  Eigen::Map<Eigen::Vector3d> res(residuals);
  res = inv_sigma_.asDiagonal() * r;
  if (!any) return true;
  for (int k = 0; k < 2; ++k) {
    if (!jacobians[k]) continue;
    Eigen::Map<RowMajor3x7> out(jacobians[k]);
    out.leftCols<6>() = inv_sigma_.asDiagonal() * (k == 0 ? J.pose_i : J.pose_j);
    out.col(6).setZero();
  }
  return true;
}

}  // namespace inspectmap
