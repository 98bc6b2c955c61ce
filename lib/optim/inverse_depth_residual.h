// Ceres residual of a point observed in two frames of a sliding window, parametrised
// by its inverse depth in the first (anchor) frame, with analytic Jacobians.
//
// Written for inspectmap from the VINS-Mono formulation (Qin, Li, Shen, T-RO 2018,
// eq. 24-25); no VINS code. Parameter blocks (in this order):
//   pose_i  [7]  world_from_body of the anchor frame (SE3Manifold layout, pose_manifold.h)
//   pose_j  [7]  world_from_body of the observing frame
//   rho     [1]  inverse depth of the point along the anchor's ray [1/m] (z of camera i)
// The camera extrinsic body_from_camera is constant. With m_i = (x_i, y_i, 1) the
// anchor's normalised (undistorted) observation:
//   p_ci = m_i / rho, p_w = T_wbi T_bc p_ci, p_cj = (T_wbj T_bc)^-1 p_w,
//   r = sqrt_info * (p_cj.xy / p_cj.z - (x_j, y_j))            (2 rows)
// Pose Jacobians are lifted (pose_manifold.h): right perturbations [rho; phi] in the
// first 6 columns, the 7th zero. The projection is computed in homogeneous form,
// q = rho * p_cj, so it stays defined for rho -> 0 (a point at infinity) and a step that
// makes rho negative is not rejected by the residual (such points are dropped by the
// estimator between solves); Evaluate returns false only on the plane z = 0 of camera j.
#pragma once

#include <ceres/sized_cost_function.h>

#include <Eigen/Core>

#include "geometry/se3.h"

namespace inspectmap {

class InverseDepthResidual final : public ceres::SizedCostFunction<2, 7, 7, 1> {
 public:
  // `obs_i`, `obs_j`: normalised image coordinates (x/z, y/z) of the point in the anchor
  // and observing cameras; `sqrt_info` whitens both rows [1/normalised unit], e.g.
  // focal_px / pixel_sigma.
  InverseDepthResidual(const Eigen::Vector2d& obs_i, const Eigen::Vector2d& obs_j,
                       const SE3& body_from_camera, double sqrt_info);

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

  // The point in the camera of frame j for the given parameters (for depth checks).
  Eigen::Vector3d PointInCameraJ(const double* pose_i, const double* pose_j, double rho) const;

 private:
  Eigen::Vector3d m_i_;
  Eigen::Vector2d obs_j_;
  Eigen::Matrix3d R_bc_;
  Eigen::Vector3d t_bc_;
  double sqrt_info_;
};

}  // namespace inspectmap
