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
  Eigen::Matrix3d R_cw;
  const Eigen::Vector3d p_c = CameraPointFromParams(parameters[0], parameters[1], &R_cw);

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

  WritePosePointJacobians(J_c, p_c, R_cw, jacobians);
  return true;
}

}  // namespace inspectmap
