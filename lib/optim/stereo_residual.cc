// Rectified-stereo reprojection residual (see stereo_residual.h).
#include "optim/stereo_residual.h"

#include <Eigen/Geometry>

#include "geometry/so3.h"
#include "optim/pose_manifold.h"

namespace inspectmap {

StereoResidual::StereoResidual(const CameraModel* camera, const Eigen::Vector2d& uv_left,
                               double u_right, double bf, double sigma_px)
    : camera_(camera),
      uv_left_(uv_left),
      u_right_(u_right),
      bf_(bf),
      inv_sigma_px_(1.0 / sigma_px) {}

bool StereoResidual::Evaluate(double const* const* parameters, double* residuals,
                              double** jacobians) const {
  const Eigen::Map<const Eigen::Vector3d> t_wc(parameters[0]);
  const Eigen::Quaterniond q_wc(parameters[0][6], parameters[0][3], parameters[0][4],
                                parameters[0][5]);
  const Eigen::Map<const Eigen::Vector3d> p_w(parameters[1]);
  const Eigen::Matrix3d R_cw = q_wc.normalized().toRotationMatrix().transpose();
  const Eigen::Vector3d p_c = R_cw * (p_w - t_wc);

  Eigen::Vector2d uv;
  Eigen::Matrix<double, 2, 3> J_proj;
  if (!camera_->Project(p_c, &uv, jacobians ? &J_proj : nullptr)) return false;
  const double inv_z = 1.0 / p_c.z();
  const double u_right = uv.x() - bf_ * inv_z;
  Eigen::Map<Eigen::Vector3d> r(residuals);
  r.head<2>() = (uv - uv_left_) * inv_sigma_px_;
  r[2] = (u_right - u_right_) * inv_sigma_px_;
  if (!jacobians) return true;

  // d r / d p_c (3x3): the third row is d u / d p_c plus d(-bf / z) / d z = bf / z^2.
  Eigen::Matrix3d J_c;
  J_c.topRows<2>() = J_proj;
  J_c.row(2) = J_proj.row(0);
  J_c(2, 2) += bf_ * inv_z * inv_z;
  J_c *= inv_sigma_px_;

  if (jacobians[0]) {
    // p_c(T Exp(d)) = Exp(d)^-1 p_c ~ p_c - rho + [p_c]x phi.
    Eigen::Map<Eigen::Matrix<double, 3, 7, Eigen::RowMajor>> J(jacobians[0]);
    J.leftCols<3>() = -J_c;
    J.middleCols<3>(3) = J_c * Hat(p_c);
    J.col(6).setZero();
  }
  if (jacobians[1]) {
    Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> J(jacobians[1]);
    J = J_c * R_cw;
  }
  return true;
}

}  // namespace inspectmap
