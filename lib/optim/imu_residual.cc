// IMU residual (see imu_residual.h).
#include "optim/imu_residual.h"

#include <Eigen/Cholesky>

#include "optim/pose_manifold.h"
#include "util/error.h"

namespace inspectmap {

namespace {

using RowMajor15x7 = Eigen::Matrix<double, 15, 7, Eigen::RowMajor>;
using RowMajor15x6 = Eigen::Matrix<double, 15, 6, Eigen::RowMajor>;
using RowMajor15x3 = Eigen::Matrix<double, 15, 3, Eigen::RowMajor>;

}  // namespace

ImuResidual::ImuResidual(const PreintegratedImu& pim, const Eigen::Vector3d& gravity_in_world)
    : pim_(pim), gravity_(gravity_in_world) {
  if (!pim.covariance.allFinite()) throw InputError("IMU preintegration covariance is not finite");
  const Eigen::LLT<Matrix15d> llt(pim.covariance);
  if (llt.info() != Eigen::Success || pim.dt_s <= 0)
    throw InputError("IMU preintegration covariance is not positive definite");
  const Matrix15d L_inv = llt.matrixL().solve(Matrix15d::Identity());
  sqrt_information_ = L_inv.triangularView<Eigen::Lower>();  // exact zeros above
}

Vector15d ImuResidual::RawResidual(double const* const* parameters, Jacobians* jac) const {
  const SE3 T_i = PoseFromParams(parameters[0]);
  const Eigen::Map<const Eigen::Vector3d> v_i(parameters[1]);
  const Eigen::Map<const Vector6d> b_i(parameters[2]);
  const SE3 T_j = PoseFromParams(parameters[3]);
  const Eigen::Map<const Eigen::Vector3d> v_j(parameters[4]);
  const Eigen::Map<const Vector6d> b_j(parameters[5]);

  const double dt = pim_.dt_s;
  const Eigen::Vector3d dbg = b_i.head<3>() - pim_.bias.gyro;
  const Eigen::Vector3d dba = b_i.tail<3>() - pim_.bias.accel;
  const Eigen::Matrix3d dR_dbg = pim_.dR_dbg();
  const SO3 dR_c = pim_.delta_R * SO3::Exp(dR_dbg * dbg);
  const Eigen::Vector3d dv_c = pim_.delta_v + pim_.dv_dbg() * dbg + pim_.dv_dba() * dba;
  const Eigen::Vector3d dp_c = pim_.delta_p + pim_.dp_dbg() * dbg + pim_.dp_dba() * dba;

  const Eigen::Matrix3d Ri_t = T_i.rotation().matrix().transpose();
  const Eigen::Matrix3d Rj = T_j.rotation().matrix();
  const Eigen::Vector3d dv_w = v_j - v_i - gravity_ * dt;
  const Eigen::Vector3d dp_w =
      T_j.translation() - T_i.translation() - v_i * dt - 0.5 * dt * dt * gravity_;
  const Eigen::Vector3d dv_i = Ri_t * dv_w;
  const Eigen::Vector3d dp_i = Ri_t * dp_w;
  const SO3 E = dR_c.inverse() * (T_i.rotation().inverse() * T_j.rotation());

  Vector15d r;
  r.segment<3>(0) = E.Log();
  r.segment<3>(3) = dv_i - dv_c;
  r.segment<3>(6) = dp_i - dp_c;
  r.segment<6>(9) = b_j - b_i;
  if (jac == nullptr) return r;

  const Eigen::Vector3d r_phi = r.head<3>();
  const Eigen::Matrix3d Jr_inv = SO3::RightJacobianInverse(r_phi);
  const Eigen::Matrix3d Jl_inv = SO3::LeftJacobianInverse(r_phi);
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  Jacobians& J = *jac;
  J.pose_i.setZero();
  J.pose_i.block<3, 3>(0, 3) = -Jl_inv * dR_c.matrix().transpose();
  J.pose_i.block<3, 3>(3, 3) = Hat(dv_i);
  J.pose_i.block<3, 3>(6, 0) = -I;
  J.pose_i.block<3, 3>(6, 3) = Hat(dp_i);
  J.vel_i.setZero();
  J.vel_i.block<3, 3>(3, 0) = -Ri_t;
  J.vel_i.block<3, 3>(6, 0) = -Ri_t * dt;
  J.bias_i.setZero();
  J.bias_i.block<3, 3>(0, 0) = -Jl_inv * SO3::RightJacobian(dR_dbg * dbg) * dR_dbg;
  J.bias_i.block<3, 3>(3, 0) = -pim_.dv_dbg();
  J.bias_i.block<3, 3>(3, 3) = -pim_.dv_dba();
  J.bias_i.block<3, 3>(6, 0) = -pim_.dp_dbg();
  J.bias_i.block<3, 3>(6, 3) = -pim_.dp_dba();
  J.bias_i.block<6, 6>(9, 0) = -Eigen::Matrix<double, 6, 6>::Identity();
  J.pose_j.setZero();
  J.pose_j.block<3, 3>(0, 3) = Jr_inv;
  J.pose_j.block<3, 3>(6, 0) = Ri_t * Rj;
  J.vel_j.setZero();
  J.vel_j.block<3, 3>(3, 0) = Ri_t;
  J.bias_j.setZero();
  J.bias_j.block<6, 6>(9, 0).setIdentity();
  return r;
}

bool ImuResidual::Evaluate(double const* const* parameters, double* residuals,
                           double** jacobians) const {
  const bool any = jacobians != nullptr &&
                   (jacobians[0] || jacobians[1] || jacobians[2] || jacobians[3] ||
                    jacobians[4] || jacobians[5]);
  Jacobians J;
  const Vector15d r = RawResidual(parameters, any ? &J : nullptr);
  const Matrix15d& W = sqrt_information_;
  Eigen::Map<Vector15d> res(residuals);
  res = W.triangularView<Eigen::Lower>() * r;
  if (!any) return true;

  // Whitening with the block sparsity of the raw Jacobians: rows [phi v p | bg ba]; W is
  // lower triangular, so columns 9..14 of W only touch rows 9..14.
  const auto W_nav = W.leftCols<9>();  // 15x9
  const auto W_bias = W.rightCols<6>();  // 15x6 (rows 0..8 zero)
  if (jacobians[0]) {
    Eigen::Map<RowMajor15x7> out(jacobians[0]);
    out.leftCols<6>().noalias() = W_nav * J.pose_i.topRows<9>();
    out.col(6).setZero();
  }
  if (jacobians[1]) {
    Eigen::Map<RowMajor15x3> out(jacobians[1]);
    out.noalias() = W.middleCols<6>(3) * J.vel_i.middleRows<6>(3);
  }
  if (jacobians[2]) {
    Eigen::Map<RowMajor15x6> out(jacobians[2]);
    out.noalias() = W_nav * J.bias_i.topRows<9>();
    out -= W_bias;
  }
  if (jacobians[3]) {
    Eigen::Map<RowMajor15x7> out(jacobians[3]);
    out.leftCols<3>().noalias() = W.middleCols<3>(6) * J.pose_j.block<3, 3>(6, 0);
    out.middleCols<3>(3).noalias() = W.leftCols<3>() * J.pose_j.block<3, 3>(0, 3);
    out.col(6).setZero();
  }
  if (jacobians[4]) {
    Eigen::Map<RowMajor15x3> out(jacobians[4]);
    out.noalias() = W.middleCols<3>(3) * J.vel_j.block<3, 3>(3, 0);
  }
  if (jacobians[5]) {
    Eigen::Map<RowMajor15x6> out(jacobians[5]);
    out = W_bias;
  }
  return true;
}

}  // namespace inspectmap
