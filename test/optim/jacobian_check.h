// Test helper: checks every parameter block of a Ceres cost function against central
// differences taken through the blocks' manifolds (Plus), in tangent coordinates.
#pragma once

#include <ceres/cost_function.h>
#include <ceres/manifold.h>
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <string>
#include <vector>

namespace inspectmap::test {

using DynMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// `manifolds[k]` is nullptr for a Euclidean block. Returns the largest deviation
// relative to max(1, |J|) over all blocks; fails the test above `tol`.
inline double CheckCostFunctionJacobians(const ceres::CostFunction& cost,
                                         std::vector<std::vector<double>> params,
                                         const std::vector<const ceres::Manifold*>& manifolds,
                                         double tol, double eps = 1e-6) {
  const int m = cost.num_residuals();
  const std::vector<int32_t>& sizes = cost.parameter_block_sizes();
  const size_t nb = sizes.size();
  std::vector<const double*> ptrs(nb);
  for (size_t k = 0; k < nb; ++k) ptrs[k] = params[k].data();

  std::vector<DynMatrix> ambient(nb);
  std::vector<double*> jac(nb);
  for (size_t k = 0; k < nb; ++k) {
    ambient[k].resize(m, sizes[k]);
    jac[k] = ambient[k].data();
  }
  Eigen::VectorXd r0(m);
  EXPECT_TRUE(cost.Evaluate(ptrs.data(), r0.data(), jac.data()));

  double worst = 0.0;
  for (size_t k = 0; k < nb; ++k) {
    const ceres::Manifold* man = manifolds[k];
    const int tangent = man ? man->TangentSize() : sizes[k];
    DynMatrix analytic(m, tangent);
    if (man) {
      EXPECT_TRUE(man->RightMultiplyByPlusJacobian(params[k].data(), m, ambient[k].data(),
                                                   analytic.data()));
    } else {
      analytic = ambient[k];
    }
    DynMatrix numeric(m, tangent);
    const std::vector<double> x0 = params[k];
    for (int i = 0; i < tangent; ++i) {
      Eigen::VectorXd r_plus(m), r_minus(m);
      for (double sign : {1.0, -1.0}) {
        std::vector<double> delta(tangent, 0.0);
        delta[i] = sign * eps;
        if (man) {
          man->Plus(x0.data(), delta.data(), params[k].data());
        } else {
          params[k] = x0;
          params[k][i] += delta[i];
        }
        ptrs[k] = params[k].data();
        EXPECT_TRUE(cost.Evaluate(ptrs.data(), sign > 0 ? r_plus.data() : r_minus.data(), nullptr));
      }
      numeric.col(i) = (r_plus - r_minus) / (2.0 * eps);
    }
    params[k] = x0;
    ptrs[k] = params[k].data();
    const double scale = std::max(1.0, analytic.cwiseAbs().maxCoeff());
    const double err = (analytic - numeric).cwiseAbs().maxCoeff() / scale;
    worst = std::max(worst, err);
    EXPECT_LE(err, tol) << "parameter block " << k << "\nanalytic:\n"
                        << analytic << "\nnumeric:\n"
                        << numeric;
  }
  return worst;
}

}  // namespace inspectmap::test
