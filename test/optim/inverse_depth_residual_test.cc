// Inverse-depth reprojection residual of the VIO window: zero at the truth, whitening,
// numerical Jacobians of the three blocks through the SE3 manifold, a point at infinity
// (rho = 0).
#include "optim/inverse_depth_residual.h"

#include <gtest/gtest.h>

#include "optim/jacobian_check.h"
#include "optim/pose_manifold.h"

namespace inspectmap {
namespace {

struct Scene {
  SE3 T_bc = SE3(SO3::Exp(Eigen::Vector3d(0.02, -1.55, 0.01)), Eigen::Vector3d(-0.02, -0.06, 0.01));
  SE3 T_wi = SE3(SO3::Exp(Eigen::Vector3d(-0.3, 0.2, 0.15)), Eigen::Vector3d(0.4, 1.2, -0.7));
  SE3 T_wj = SE3(SO3::Exp(Eigen::Vector3d(-0.25, 0.3, 0.1)), Eigen::Vector3d(0.7, 1.0, -0.6));
  Eigen::Vector3d p_ci = Eigen::Vector3d(-0.4, 0.25, 2.3);
  Eigen::Vector2d obs_i() const { return p_ci.head<2>() / p_ci.z(); }
  Eigen::Vector2d obs_j() const {
    const Eigen::Vector3d p = (T_wj * T_bc).inverse() * (T_wi * T_bc * p_ci);
    return p.head<2>() / p.z();
  }
};

std::vector<std::vector<double>> Params(const SE3& a, const SE3& b, double rho) {
  std::vector<std::vector<double>> p{std::vector<double>(7), std::vector<double>(7), {rho}};
  PoseToParams(a, p[0].data());
  PoseToParams(b, p[1].data());
  return p;
}

TEST(InverseDepthResidual, ZeroAtTruthAndWhitened) {
  Scene s;
  InverseDepthResidual r(s.obs_i(), s.obs_j(), s.T_bc, 300.0);
  auto p = Params(s.T_wi, s.T_wj, 1.0 / s.p_ci.z());
  const double* ptrs[3] = {p[0].data(), p[1].data(), p[2].data()};
  Eigen::Vector2d res;
  ASSERT_TRUE(r.Evaluate(ptrs, res.data(), nullptr));
  EXPECT_LT(res.norm(), 1e-9);
  // An observation off by 0.001 (normalised) gives 0.3 whitened.
  InverseDepthResidual off(s.obs_i(), s.obs_j() + Eigen::Vector2d(0.001, 0), s.T_bc, 300.0);
  ASSERT_TRUE(off.Evaluate(ptrs, res.data(), nullptr));
  EXPECT_NEAR(res.x(), -0.3, 1e-9);
  EXPECT_NEAR(res.y(), 0.0, 1e-9);
}

TEST(InverseDepthResidual, JacobiansMatchNumericalDifferences) {
  Scene s;
  SE3Manifold manifold;
  for (double rho : {1.0 / s.p_ci.z(), 0.9 / s.p_ci.z(), 0.02}) {
    InverseDepthResidual r(s.obs_i(), s.obs_j() + Eigen::Vector2d(0.01, -0.02), s.T_bc, 300.0);
    const double worst =
        test::CheckCostFunctionJacobians(r, Params(s.T_wi, s.T_wj, rho), {&manifold, &manifold, nullptr}, 1e-5);
    EXPECT_LT(worst, 1e-5) << "rho " << rho;
  }
}

TEST(InverseDepthResidual, PointAtInfinityProjectsByRotationOnly) {
  Scene s;
  // rho = 0: the ray of camera i rotated into camera j.
  const Eigen::Vector3d ray_j = ((s.T_wj * s.T_bc).rotation().inverse() * (s.T_wi * s.T_bc).rotation()) *
                                s.obs_i().homogeneous();
  InverseDepthResidual r(s.obs_i(), ray_j.head<2>() / ray_j.z(), s.T_bc, 300.0);
  auto p = Params(s.T_wi, s.T_wj, 0.0);
  const double* ptrs[3] = {p[0].data(), p[1].data(), p[2].data()};
  Eigen::Vector2d res;
  ASSERT_TRUE(r.Evaluate(ptrs, res.data(), nullptr));
  EXPECT_LT(res.norm(), 1e-9);
  SE3Manifold manifold;
  EXPECT_LT(test::CheckCostFunctionJacobians(r, Params(s.T_wi, s.T_wj, 0.0), {&manifold, &manifold, nullptr}, 1e-5),
            1e-5);
}

}  // namespace
}  // namespace inspectmap
