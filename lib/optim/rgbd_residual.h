// Ceres residual of an RGB-D observation: the reprojection of a world point into a
// camera (2 px) and its measured depth (1, as inverse depth), with analytic Jacobians.
//
// Written for inspectmap, after ORB-SLAM's RGB-D "stereo" edge (which uses a virtual
// right-image coordinate u - bf/z); here the third row is the inverse depth, whose
// noise is nearly constant for a Kinect-like sensor (sigma_z ~ k z^2, so
// sigma_{1/z} ~ k).
//
// Parameter blocks: pose [7] world_from_camera (SE3Manifold, lifted Jacobians with
// respect to the right perturbation [rho; phi], optim/pose_manifold.h), point [3]
// in the world frame [m]. With p_c = T_wc^-1 p_w:
//   r = [ (project(p_c) - uv) / sigma_px ;  (1/z_c - 1/depth) / sigma_inv_depth ]
// A measurement without depth (depth <= 0) has a zero third row.
#pragma once

#include <ceres/sized_cost_function.h>

#include <Eigen/Core>

#include "sensors/camera.h"

namespace inspectmap {

class RgbdResidual final : public ceres::SizedCostFunction<3, 7, 3> {
 public:
  // `camera` must outlive the residual. sigma_px > 0 [px], sigma_inv_depth > 0 [1/m].
  RgbdResidual(const CameraModel* camera, const Eigen::Vector2d& uv, double depth_m,
               double sigma_px, double sigma_inv_depth);

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  const CameraModel* camera_;
  Eigen::Vector2d uv_;
  double inv_depth_;  // 0 if no depth
  double inv_sigma_px_;
  double inv_sigma_inv_depth_;
};

}  // namespace inspectmap
