// A Gaussian prior with a diagonal covariance on one Euclidean parameter block, with its
// analytic Jacobian: r_i = (x_i - x0_i) / sigma_i. The VIO's zero-velocity update, the
// inertial-only MAP's bias prior and the wheel calibration's prior in the local BA.
#pragma once

#include <ceres/cost_function.h>

#include <Eigen/Core>

namespace inspectmap {

class DiagonalPrior final : public ceres::CostFunction {
 public:
  // `x0` and `sigma` of the same size; every sigma > 0.
  DiagonalPrior(const Eigen::VectorXd& x0, const Eigen::VectorXd& sigma);
  // Around zero.
  explicit DiagonalPrior(const Eigen::VectorXd& sigma);

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  Eigen::VectorXd x0_, inv_sigma_;
};

}  // namespace inspectmap
