// Inverse-depth reprojection residual of the VIO window: zero at the truth, whitening,
// numerical Jacobians of the three blocks through the SE3 manifold, a point at infinity
// (rho = 0); the same through a second camera of the rig (stereo), and the anchor's own
// second camera (StereoInverseDepthResidual).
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

// A stereo rig: camera 1 sits 0.11 m along camera 0's x axis, slightly turned.
SE3 BodyFromRight(const Scene& s) {
  return s.T_bc * SE3(SO3::Exp(Eigen::Vector3d(0.002, -0.003, 0.001)), Eigen::Vector3d(0.11, 0.001, -0.0005));
}

TEST(InverseDepthResidual, ASecondCameraOfTheRigObserves) {
  Scene s;
  const SE3 T_bc1 = BodyFromRight(s);
  const Eigen::Vector3d p = (s.T_wj * T_bc1).inverse() * (s.T_wi * s.T_bc * s.p_ci);
  const Eigen::Vector2d obs = p.head<2>() / p.z();
  InverseDepthResidual r(s.obs_i(), obs, s.T_bc, T_bc1, 300.0);
  auto params = Params(s.T_wi, s.T_wj, 1.0 / s.p_ci.z());
  const double* ptrs[3] = {params[0].data(), params[1].data(), params[2].data()};
  Eigen::Vector2d res;
  ASSERT_TRUE(r.Evaluate(ptrs, res.data(), nullptr));
  EXPECT_LT(res.norm(), 1e-9);
  // Through camera 0's extrinsic the same observation is off (the 0.11 m baseline).
  InverseDepthResidual wrong(s.obs_i(), obs, s.T_bc, 300.0);
  ASSERT_TRUE(wrong.Evaluate(ptrs, res.data(), nullptr));
  EXPECT_GT(res.norm(), 5.0);
  SE3Manifold manifold;
  for (double rho : {1.0 / s.p_ci.z(), 0.02, 0.0}) {
    InverseDepthResidual off(s.obs_i(), obs + Eigen::Vector2d(0.01, -0.02), s.T_bc, T_bc1, 300.0);
    EXPECT_LT(test::CheckCostFunctionJacobians(off, Params(s.T_wi, s.T_wj, rho), {&manifold, &manifold, nullptr},
                                               1e-5),
              1e-5)
        << "rho " << rho;
  }
}

TEST(StereoInverseDepthResidual, ZeroAtTheTrueDepthAndJacobian) {
  Scene s;
  const SE3 right_from_left = BodyFromRight(s).inverse() * s.T_bc;
  const Eigen::Vector3d p = right_from_left * s.p_ci;
  const Eigen::Vector2d obs = p.head<2>() / p.z();
  StereoInverseDepthResidual r(s.obs_i(), obs, right_from_left, 300.0);
  double rho = 1.0 / s.p_ci.z();
  const double* ptrs[1] = {&rho};
  Eigen::Vector2d res;
  ASSERT_TRUE(r.Evaluate(ptrs, res.data(), nullptr));
  EXPECT_LT(res.norm(), 1e-9);
  // Twice as near: the disparity doubles, the residual is about fx * b / z in pixels.
  double near = 2.0 / s.p_ci.z();
  ptrs[0] = &near;
  ASSERT_TRUE(r.Evaluate(ptrs, res.data(), nullptr));
  EXPECT_NEAR(std::abs(res.x()), 300.0 * 0.11 / s.p_ci.z(), 0.5);
  for (double x : {1.0 / s.p_ci.z(), 0.02, 0.0, 3.0})
    EXPECT_LT(test::CheckCostFunctionJacobians(r, {{x}}, {nullptr}, 1e-6), 1e-5) << "rho " << x;
}

}  // namespace
}  // namespace inspectmap
