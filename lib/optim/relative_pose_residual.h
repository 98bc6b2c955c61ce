// Ceres residual of a measured relative pose between two pose blocks, with a full
// 6x6 information matrix (e.g. the Gauss-Newton Hessian of a dense depth alignment),
// with analytic Jacobians. Written for inspectmap (the role of g2o's EdgeSE3).
//
// Parameter blocks: pose a [7] and pose b [7], world_from_a and world_from_b
// (SE3Manifold, lifted Jacobians w.r.t. right perturbations, optim/pose_manifold.h).
// With the measurement M = a_from_b and the square-root information L (L^T L = Info):
//   E = M^-1 T_a^-1 T_b,   r = L Log(E)   (Log = [rho; phi], geometry/se3.h)
//   dr/d(delta_b) =  L Jr^-1(Log E)
//   dr/d(delta_a) = -L Jr^-1(Log E) Adj(T_b^-1 T_a)
#pragma once

#include <ceres/sized_cost_function.h>

#include <Eigen/Core>

#include "geometry/se3.h"

namespace inspectmap {

class RelativePoseResidual final : public ceres::SizedCostFunction<6, 7, 7> {
 public:
  // `information` must be symmetric positive definite (its Cholesky factor is used).
  RelativePoseResidual(const SE3& a_from_b, const Eigen::Matrix<double, 6, 6>& information);

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  SE3 measured_inverse_;
  Eigen::Matrix<double, 6, 6> sqrt_information_;
};

}  // namespace inspectmap
