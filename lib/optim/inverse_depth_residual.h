// Ceres residual of a point observed in two frames of a sliding window, parametrised
// by its inverse depth in the first (anchor) frame, with analytic Jacobians.
//
// Written for inspectmap from the VINS-Mono formulation (Qin, Li, Shen, T-RO 2018,
// eq. 24-25); no VINS code. Parameter blocks (in this order):
//   pose_i  [7]  world_from_body of the anchor frame (SE3Manifold layout, pose_manifold.h)
//   pose_j  [7]  world_from_body of the observing frame
//   rho     [1]  inverse depth of the point along the anchor's ray [1/m] (z of camera i)
// The camera extrinsics are constant: body_from_camera of the anchor's camera (T_bci) and
// of the observing camera (T_bcj; a stereo rig's right camera observes with its own). With
// m_i = (x_i, y_i, 1) the anchor's normalised (undistorted) observation:
//   p_ci = m_i / rho, p_w = T_wbi T_bci p_ci, p_cj = (T_wbj T_bcj)^-1 p_w,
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
  // The observing frame sees the point through another camera of the rig.
  InverseDepthResidual(const Eigen::Vector2d& obs_i, const Eigen::Vector2d& obs_j,
                       const SE3& body_from_camera_i, const SE3& body_from_camera_j, double sqrt_info);

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

  // The point in the camera of frame j for the given parameters (for depth checks).
  Eigen::Vector3d PointInCameraJ(const double* pose_i, const double* pose_j, double rho) const;

 private:
  Eigen::Vector3d m_i_;
  Eigen::Vector2d obs_j_;
  Eigen::Matrix3d R_bci_, R_bcj_;
  Eigen::Vector3d t_bci_, t_bcj_;
  double sqrt_info_;
};

// The anchor frame's own second camera (stereo): the point's inverse depth alone, with
// T_ji = camera_j_from_camera_i fixed by the rig:
//   q = R_ji m_i + t_ji rho (= rho p_cj),  r = sqrt_info * (q.xy / q.z - (x_j, y_j)).
// One parameter block, rho [1]. Evaluate returns false on the plane z = 0 of camera j.
class StereoInverseDepthResidual final : public ceres::SizedCostFunction<2, 1> {
 public:
  StereoInverseDepthResidual(const Eigen::Vector2d& obs_i, const Eigen::Vector2d& obs_j,
                             const SE3& camera_j_from_camera_i, double sqrt_info);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  Eigen::Vector3d Rm_;  // R_ji m_i
  Eigen::Vector3d t_ji_;
  Eigen::Vector2d obs_j_;
  double sqrt_info_;
};

}  // namespace inspectmap
