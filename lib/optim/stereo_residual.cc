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
  Eigen::Matrix3d R_cw;
  const Eigen::Vector3d p_c = CameraPointFromParams(parameters[0], parameters[1], &R_cw);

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

  WritePosePointJacobians(J_c, p_c, R_cw, jacobians);
  return true;
}

}  // namespace inspectmap
