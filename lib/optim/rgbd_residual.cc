// RGB-D reprojection + inverse-depth residual (see rgbd_residual.h).
#include "optim/rgbd_residual.h"

#include <Eigen/Geometry>

#include "geometry/so3.h"
#include "optim/pose_manifold.h"

namespace inspectmap {

RgbdResidual::RgbdResidual(const CameraModel* camera, const Eigen::Vector2d& uv, double depth_m,
                           double sigma_px, double sigma_inv_depth)
    : camera_(camera),
      uv_(uv),
      inv_depth_(depth_m > 0 ? 1.0 / depth_m : 0.0),
      inv_sigma_px_(1.0 / sigma_px),
      inv_sigma_inv_depth_(1.0 / sigma_inv_depth) {}

bool RgbdResidual::Evaluate(double const* const* parameters, double* residuals,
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
  Eigen::Map<Eigen::Vector3d> r(residuals);
  r.head<2>() = (uv - uv_) * inv_sigma_px_;
  const bool has_depth = inv_depth_ > 0;
  const double inv_z = 1.0 / p_c.z();
  r[2] = has_depth ? (inv_z - inv_depth_) * inv_sigma_inv_depth_ : 0.0;
  if (!jacobians) return true;

  // d r / d p_c (3x3).
  Eigen::Matrix3d J_c;
  J_c.topRows<2>() = J_proj * inv_sigma_px_;
  J_c.row(2).setZero();
  if (has_depth) J_c(2, 2) = -inv_z * inv_z * inv_sigma_inv_depth_;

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
