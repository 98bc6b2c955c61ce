// Relative-pose residual: zero at the measurement, whitening by the information, and
// numerical Jacobians of both blocks through the SE3 manifold (also far from zero).
#include "optim/relative_pose_residual.h"

#include <gtest/gtest.h>

#include "optim/jacobian_check.h"
#include "optim/pose_manifold.h"

namespace inspectmap {
namespace {

const SE3 kTa(SO3::Exp(Eigen::Vector3d(0.2, -0.4, 0.1)), Eigen::Vector3d(1.0, -0.5, 0.3));
const SE3 kTb(SO3::Exp(Eigen::Vector3d(-0.3, 0.1, 0.5)), Eigen::Vector3d(0.2, 0.7, -0.4));

std::vector<double> Params(const SE3& T) {
  std::vector<double> p(7);
  PoseToParams(T, p.data());
  return p;
}

TEST(RelativePoseResidual, ZeroAtMeasurementAndWhitened) {
  const SE3 M = kTa.inverse() * kTb;
  Eigen::Matrix<double, 6, 6> info = Eigen::Matrix<double, 6, 6>::Identity();
  info.diagonal() << 4, 4, 4, 100, 100, 100;  // 0.5 m, 0.1 rad
  RelativePoseResidual res(M, info);
  const std::vector<double> a = Params(kTa), b = Params(kTb);
  const double* params[] = {a.data(), b.data()};
  double r[6];
  ASSERT_TRUE(res.Evaluate(params, r, nullptr));
  for (double v : r) EXPECT_NEAR(v, 0, 1e-9);
  // b moved by 0.1 m along its own x axis: r = [2 * 0.1, 0, 0, 0, 0, 0].
  SE3::Tangent d = SE3::Tangent::Zero();
  d(0) = 0.1;
  const std::vector<double> b2 = Params(kTb * SE3::Exp(d));
  const double* params2[] = {a.data(), b2.data()};
  ASSERT_TRUE(res.Evaluate(params2, r, nullptr));
  EXPECT_NEAR(r[0], 0.2, 1e-9);
  for (int k = 1; k < 6; ++k) EXPECT_NEAR(r[k], 0, 1e-9);
}

TEST(RelativePoseResidual, JacobiansMatchNumericalDifferences) {
  SE3Manifold manifold;
  Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Random();
  const Eigen::Matrix<double, 6, 6> info = A * A.transpose() + Eigen::Matrix<double, 6, 6>::Identity();
  // Near the measurement and far from it (0.4 rad, 0.5 m off).
  for (const SE3& off : {SE3(), SE3(SO3::Exp(Eigen::Vector3d(0.3, -0.2, 0.2)), Eigen::Vector3d(0.3, 0.4, -0.1))}) {
    const SE3 M = kTa.inverse() * kTb * off;
    RelativePoseResidual res(M, info);
    const double worst =
        test::CheckCostFunctionJacobians(res, {Params(kTa), Params(kTb)}, {&manifold, &manifold}, 1e-7);
    EXPECT_LT(worst, 1e-7);
  }
}

}  // namespace
}  // namespace inspectmap
