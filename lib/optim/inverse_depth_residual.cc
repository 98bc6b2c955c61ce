#include "optim/inverse_depth_residual.h"

#include <Eigen/Geometry>

#include "geometry/so3.h"
#include "optim/pose_manifold.h"

namespace inspectmap {
namespace {

void ReadPose(const double* x, Eigen::Matrix3d* R, Eigen::Vector3d* t) {
  *t = Eigen::Map<const Eigen::Vector3d>(x);
  *R = Eigen::Quaterniond(x[6], x[3], x[4], x[5]).normalized().toRotationMatrix();
}

}  // namespace

InverseDepthResidual::InverseDepthResidual(const Eigen::Vector2d& obs_i, const Eigen::Vector2d& obs_j,
                                           const SE3& body_from_camera, double sqrt_info)
    : InverseDepthResidual(obs_i, obs_j, body_from_camera, body_from_camera, sqrt_info) {}

InverseDepthResidual::InverseDepthResidual(const Eigen::Vector2d& obs_i, const Eigen::Vector2d& obs_j,
                                           const SE3& body_from_camera_i, const SE3& body_from_camera_j,
                                           double sqrt_info)
    : m_i_(obs_i.x(), obs_i.y(), 1.0),
      obs_j_(obs_j),
      R_bci_(body_from_camera_i.rotation().matrix()),
      R_bcj_(body_from_camera_j.rotation().matrix()),
      t_bci_(body_from_camera_i.translation()),
      t_bcj_(body_from_camera_j.translation()),
      sqrt_info_(sqrt_info) {}

Eigen::Vector3d InverseDepthResidual::PointInCameraJ(const double* pose_i, const double* pose_j,
                                                     double rho) const {
  Eigen::Matrix3d R_i, R_j;
  Eigen::Vector3d t_i, t_j;
  ReadPose(pose_i, &R_i, &t_i);
  ReadPose(pose_j, &R_j, &t_j);
  const Eigen::Vector3d p_w = R_i * (R_bci_ * (m_i_ / rho) + t_bci_) + t_i;
  return R_bcj_.transpose() * (R_j.transpose() * (p_w - t_j) - t_bcj_);
}

bool InverseDepthResidual::Evaluate(double const* const* parameters, double* residuals,
                                    double** jacobians) const {
  Eigen::Matrix3d R_i, R_j;
  Eigen::Vector3d t_i, t_j;
  ReadPose(parameters[0], &R_i, &t_i);
  ReadPose(parameters[1], &R_j, &t_j);
  const double rho = parameters[2][0];
  // Homogeneous form (the point times rho), defined for rho -> 0 (a point at infinity):
  //   q = R_cjb (R_j^T (R_i (R_bci m + t_bci rho) + (t_i - t_j) rho) - t_bcj rho) = rho p_cj.
  const Eigen::Vector3d p_bi = R_bci_ * m_i_ + t_bci_ * rho;
  const Eigen::Vector3d p_w = R_i * p_bi + t_i * rho;
  const Eigen::Vector3d p_bj = R_j.transpose() * (p_w - t_j * rho);
  const Eigen::Matrix3d R_cb = R_bcj_.transpose();
  const Eigen::Vector3d q = R_cb * (p_bj - t_bcj_ * rho);
  const double z = q.z();
  if (std::abs(z) < 1e-12) return false;
  Eigen::Map<Eigen::Vector2d> r(residuals);
  r = sqrt_info_ * (q.head<2>() / z - obs_j_);
  if (!jacobians) return true;

  Eigen::Matrix<double, 2, 3> reduce;
  reduce << 1.0 / z, 0.0, -q.x() / (z * z), 0.0, 1.0 / z, -q.y() / (z * z);
  reduce *= sqrt_info_;
  const Eigen::Matrix3d dq_dpw = R_cb * R_j.transpose();
  if (jacobians[0]) {
    // T_i Exp(d): p_w ~ p_w + R_i rho_t rho - R_i [p_bi]x phi.
    Eigen::Map<Eigen::Matrix<double, 2, 7, Eigen::RowMajor>> J(jacobians[0]);
    J.leftCols<3>() = reduce * dq_dpw * R_i * rho;
    J.middleCols<3>(3) = -reduce * dq_dpw * R_i * Hat(p_bi);
    J.col(6).setZero();
  }
  if (jacobians[1]) {
    // T_j Exp(d): p_bj ~ p_bj - rho_t rho + [p_bj]x phi.
    Eigen::Map<Eigen::Matrix<double, 2, 7, Eigen::RowMajor>> J(jacobians[1]);
    J.leftCols<3>() = -reduce * R_cb * rho;
    J.middleCols<3>(3) = reduce * R_cb * Hat(p_bj);
    J.col(6).setZero();
  }
  if (jacobians[2]) {
    Eigen::Map<Eigen::Vector2d> J(jacobians[2]);
    J = reduce * (dq_dpw * (R_i * t_bci_ + t_i - t_j) - R_cb * t_bcj_);
  }
  return true;
}

StereoInverseDepthResidual::StereoInverseDepthResidual(const Eigen::Vector2d& obs_i, const Eigen::Vector2d& obs_j,
                                                       const SE3& camera_j_from_camera_i, double sqrt_info)
    : Rm_(camera_j_from_camera_i.rotation().matrix() * Eigen::Vector3d(obs_i.x(), obs_i.y(), 1.0)),
      t_ji_(camera_j_from_camera_i.translation()),
      obs_j_(obs_j),
      sqrt_info_(sqrt_info) {}

bool StereoInverseDepthResidual::Evaluate(double const* const* parameters, double* residuals,
                                          double** jacobians) const {
  const double rho = parameters[0][0];
  const Eigen::Vector3d q = Rm_ + t_ji_ * rho;
  const double z = q.z();
  if (std::abs(z) < 1e-12) return false;
  Eigen::Map<Eigen::Vector2d> r(residuals);
  r = sqrt_info_ * (q.head<2>() / z - obs_j_);
  if (jacobians && jacobians[0]) {
    Eigen::Matrix<double, 2, 3> reduce;
    reduce << 1.0 / z, 0.0, -q.x() / (z * z), 0.0, 1.0 / z, -q.y() / (z * z);
    Eigen::Map<Eigen::Vector2d> J(jacobians[0]);
    J = sqrt_info_ * reduce * t_ji_;
  }
  return true;
}

}  // namespace inspectmap
