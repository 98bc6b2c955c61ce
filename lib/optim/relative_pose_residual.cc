// Relative-pose residual (see relative_pose_residual.h).
#include "optim/relative_pose_residual.h"

#include <Eigen/Cholesky>

#include "optim/pose_manifold.h"

namespace inspectmap {

RelativePoseResidual::RelativePoseResidual(const SE3& a_from_b,
                                           const Eigen::Matrix<double, 6, 6>& information)
    : measured_inverse_(a_from_b.inverse()) {
  const Eigen::LLT<Eigen::Matrix<double, 6, 6>> llt(0.5 * (information + information.transpose()));
  sqrt_information_ = llt.matrixU();  // U^T U = Info
}

bool RelativePoseResidual::Evaluate(double const* const* parameters, double* residuals,
                                    double** jacobians) const {
  const SE3 T_a = PoseFromParams(parameters[0]);
  const SE3 T_b = PoseFromParams(parameters[1]);
  const SE3 E = measured_inverse_ * T_a.inverse() * T_b;
  const SE3::Tangent e = E.Log();
  Eigen::Map<Eigen::Matrix<double, 6, 1>> r(residuals);
  r = sqrt_information_ * e;
  if (jacobians) {
    const Eigen::Matrix<double, 6, 6> LJ = sqrt_information_ * SE3::RightJacobianInverse(e);
    if (jacobians[0]) {
      Eigen::Map<Eigen::Matrix<double, 6, 7, Eigen::RowMajor>> J(jacobians[0]);
      J.leftCols<6>() = -LJ * (T_b.inverse() * T_a).Adjoint();
      J.col(6).setZero();
    }
    if (jacobians[1]) {
      Eigen::Map<Eigen::Matrix<double, 6, 7, Eigen::RowMajor>> J(jacobians[1]);
      J.leftCols<6>() = LJ;
      J.col(6).setZero();
    }
  }
  return true;
}

}  // namespace inspectmap
