// A residual on a (pose [7], point [3]) block pair, written in the lifted convention of
// optim/pose_manifold.h, evaluated on the pose split into two blocks: translation [3]
// (Euclidean, x[0..3] of the pose) and rotation [4] (RotationManifold, x[3..7]); the two
// may be the same 7 doubles. Every block's tangent is then 3, so a problem of 3-row
// residuals gets Ceres's fixed-size Schur eliminator <3, 3, 3> (Ceres has none for the
// pose's 6, <3, 3, 6>, and falls back to its dynamic one).
//
// Jacobians: the rotation columns are those of the pose's (x * Exp([0; phi]) =
// (R Exp(phi), t)), the translation ones d r / d t = (d r / d rho) R^T (a right
// perturbation moves t by R rho), the point's unchanged.
#pragma once

#include <ceres/sized_cost_function.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace inspectmap {

template <int kRows>
class SplitPoseResidual final : public ceres::SizedCostFunction<kRows, 3, 4, 3> {
 public:
  using Wrapped = ceres::SizedCostFunction<kRows, 7, 3>;
  // `residual` must outlive this one.
  explicit SplitPoseResidual(const Wrapped* residual) : r_(residual) {}

  bool Evaluate(double const* const* p, double* residuals, double** jacobians) const override {
    const double pose[7] = {p[0][0], p[0][1], p[0][2], p[1][0], p[1][1], p[1][2], p[1][3]};
    const double* params[2] = {pose, p[2]};
    if (!jacobians || (!jacobians[0] && !jacobians[1] && !jacobians[2]))
      return r_->Evaluate(params, residuals, nullptr);
    double j_pose[kRows * 7];
    double* j[2] = {jacobians[0] || jacobians[1] ? j_pose : nullptr, jacobians[2]};
    if (!r_->Evaluate(params, residuals, j)) return false;
    using Rows3 = Eigen::Matrix<double, kRows, 3, Eigen::RowMajor>;
    const Eigen::Map<const Eigen::Matrix<double, kRows, 7, Eigen::RowMajor>> J(j_pose);
    if (jacobians[0]) {
      const Eigen::Quaterniond q(pose[6], pose[3], pose[4], pose[5]);
      Eigen::Map<Rows3> J_t(jacobians[0]);
      J_t = J.template leftCols<3>() * q.normalized().toRotationMatrix().transpose();
    }
    if (jacobians[1]) {
      Eigen::Map<Eigen::Matrix<double, kRows, 4, Eigen::RowMajor>> J_q(jacobians[1]);
      J_q.template leftCols<3>() = J.template middleCols<3>(3);
      J_q.col(3).setZero();
    }
    return true;
  }

 private:
  const Wrapped* r_;
};

}  // namespace inspectmap
