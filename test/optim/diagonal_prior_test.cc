// The diagonal Gaussian prior: whitened residual and its Jacobian (numeric check), around
// a point and around zero.
#include "optim/diagonal_prior.h"

#include <gtest/gtest.h>

#include "optim/jacobian_check.h"

namespace inspectmap {
namespace {

TEST(DiagonalPrior, WhitensTheOffsetAndHasTheExactJacobian) {
  Eigen::VectorXd x0(3), sigma(3);
  x0 << 0.1, -2.0, 5.0;
  sigma << 0.5, 0.01, 2.0;
  const DiagonalPrior prior(x0, sigma);
  EXPECT_EQ(prior.num_residuals(), 3);
  ASSERT_EQ(prior.parameter_block_sizes().size(), 1u);
  EXPECT_EQ(prior.parameter_block_sizes()[0], 3);
  const double x[3] = {0.6, -2.0, 1.0};
  const double* params[1] = {x};
  double r[3];
  ASSERT_TRUE(prior.Evaluate(params, r, nullptr));
  EXPECT_DOUBLE_EQ(r[0], 1.0);
  EXPECT_DOUBLE_EQ(r[1], 0.0);
  EXPECT_DOUBLE_EQ(r[2], -2.0);
  EXPECT_LT(test::CheckCostFunctionJacobians(prior, {{0.6, -2.0, 1.0}}, {nullptr}, 1e-6), 1e-7);
  // Around zero: r = x / sigma.
  Eigen::VectorXd s6 = Eigen::VectorXd::Constant(6, 0.25);
  const DiagonalPrior zero(s6);
  const double y[6] = {1, -1, 0.5, 0, 2, -0.25};
  const double* py[1] = {y};
  double ry[6];
  ASSERT_TRUE(zero.Evaluate(py, ry, nullptr));
  for (int i = 0; i < 6; ++i) EXPECT_DOUBLE_EQ(ry[i], y[i] * 4);
}

}  // namespace
}  // namespace inspectmap
