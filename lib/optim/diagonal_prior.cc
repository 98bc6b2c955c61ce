#include "optim/diagonal_prior.h"

namespace inspectmap {

DiagonalPrior::DiagonalPrior(const Eigen::VectorXd& x0, const Eigen::VectorXd& sigma)
    : x0_(x0), inv_sigma_(sigma.cwiseInverse()) {
  set_num_residuals(static_cast<int>(x0.size()));
  mutable_parameter_block_sizes()->push_back(static_cast<int32_t>(x0.size()));
}

DiagonalPrior::DiagonalPrior(const Eigen::VectorXd& sigma) : DiagonalPrior(Eigen::VectorXd::Zero(sigma.size()), sigma) {}

bool DiagonalPrior::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const Eigen::Index n = x0_.size();
  for (Eigen::Index i = 0; i < n; ++i) residuals[i] = (parameters[0][i] - x0_[i]) * inv_sigma_[i];
  if (jacobians && jacobians[0]) {
    Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> J(jacobians[0], n, n);
    J.setZero();
    J.diagonal() = inv_sigma_;
  }
  return true;
}

}  // namespace inspectmap
