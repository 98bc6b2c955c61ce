// Ceres residual of a rectified-stereo observation: a world point seen by the left
// camera at (u_left, v) and by the right camera at u_right on the same row, with
// analytic Jacobians. The stereo edge of ORB-SLAM2, written for inspectmap in the
// conventions of optim/rgbd_residual.h.
//
// Parameter blocks: pose [7] world_from_camera of the LEFT camera (SE3Manifold, lifted
// Jacobians with respect to the right perturbation [rho; phi], optim/pose_manifold.h),
// point [3] in the world frame [m]. With p_c = T_wc^-1 p_w, uv_pred = project(p_c) and
// the rectified right camera a pure translation of baseline b along x (bf = fx * b):
//   u_right_pred = u_pred - bf / z_c
//   r = [ (uv_pred - uv_left) / sigma_px ;  (u_right_pred - u_right) / sigma_px ]
// The camera is the rectified left camera (normally pinhole; a distorted model is
// accepted, but then the u - bf/z right coordinate is only an approximation).
#pragma once

#include <ceres/sized_cost_function.h>

#include <Eigen/Core>

#include "sensors/camera.h"

namespace inspectmap {

class StereoResidual final : public ceres::SizedCostFunction<3, 7, 3> {
 public:
  // `camera` must outlive the residual. uv_left, u_right [px]; bf = fx * baseline
  // [px m] (> 0); sigma_px > 0 [px], the same for all three rows.
  StereoResidual(const CameraModel* camera, const Eigen::Vector2d& uv_left, double u_right,
                 double bf, double sigma_px);

  // Returns false when the point is not in front of the camera (Project fails).
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  const CameraModel* camera_;
  Eigen::Vector2d uv_left_;
  double u_right_;
  double bf_;
  double inv_sigma_px_;
};

}  // namespace inspectmap
