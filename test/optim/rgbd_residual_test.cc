// RGB-D reprojection + inverse-depth residual: zero at the truth, whitening, and
// numerical Jacobians of both blocks through the SE3 manifold (radtan camera).
#include "optim/rgbd_residual.h"

#include <gtest/gtest.h>

#include "optim/jacobian_check.h"
#include "optim/pose_manifold.h"

namespace inspectmap {
namespace {

std::unique_ptr<CameraModel> Fr1Camera() {
  return MakeCameraModel(CameraModelType::kRadTan, 640, 480, 517.3, 516.5, 318.6, 255.3,
                         {0.2624, -0.9531, -0.0054, 0.0026, 1.1633});
}

struct Scene {
  SE3 T_wc = SE3(SO3::Exp(Eigen::Vector3d(0.2, -0.4, 0.1)), Eigen::Vector3d(1.0, -0.5, 0.3));
  Eigen::Vector3d p_c = Eigen::Vector3d(0.3, -0.2, 1.7);
  Eigen::Vector3d p_w() const { return T_wc * p_c; }
};

TEST(RgbdResidual, ZeroAtTruthAndWhitened) {
  const auto cam = Fr1Camera();
  Scene s;
  Eigen::Vector2d uv;
  ASSERT_TRUE(cam->Project(s.p_c, &uv));
  std::vector<double> pose(7), point(3);
  PoseToParams(s.T_wc, pose.data());
  Eigen::Map<Eigen::Vector3d>(point.data()) = s.p_w();
  const double* params[] = {pose.data(), point.data()};
  double r[3];
  RgbdResidual exact(cam.get(), uv, s.p_c.z(), 1.0, 0.002);
  ASSERT_TRUE(exact.Evaluate(params, r, nullptr));
  EXPECT_NEAR(r[0], 0, 1e-9);
  EXPECT_NEAR(r[1], 0, 1e-9);
  EXPECT_NEAR(r[2], 0, 1e-9);
  // 2 px off in u with sigma 0.5 px -> 4; depth 2 m measured vs 1.7 m true.
  RgbdResidual off(cam.get(), uv + Eigen::Vector2d(2.0, 0.0), 2.0, 0.5, 0.01);
  ASSERT_TRUE(off.Evaluate(params, r, nullptr));
  EXPECT_NEAR(r[0], -4.0, 1e-9);
  EXPECT_NEAR(r[1], 0.0, 1e-9);
  EXPECT_NEAR(r[2], (1 / 1.7 - 1 / 2.0) / 0.01, 1e-9);
  // No depth: the third row is zero.
  RgbdResidual mono(cam.get(), uv, 0.0, 1.0, 0.01);
  ASSERT_TRUE(mono.Evaluate(params, r, nullptr));
  EXPECT_EQ(r[2], 0.0);
}

TEST(RgbdResidual, BehindCameraFails) {
  const auto cam = Fr1Camera();
  Scene s;
  s.p_c = Eigen::Vector3d(0.1, 0.1, -1.0);
  std::vector<double> pose(7), point(3);
  PoseToParams(s.T_wc, pose.data());
  Eigen::Map<Eigen::Vector3d>(point.data()) = s.p_w();
  const double* params[] = {pose.data(), point.data()};
  double r[3];
  RgbdResidual res(cam.get(), Eigen::Vector2d(300, 200), 1.0, 1.0, 0.01);
  EXPECT_FALSE(res.Evaluate(params, r, nullptr));
}

TEST(RgbdResidual, JacobiansMatchNumeric) {
  const auto cam = Fr1Camera();
  Scene s;
  std::vector<double> pose(7), point(3);
  PoseToParams(s.T_wc, pose.data());
  Eigen::Map<Eigen::Vector3d>(point.data()) = s.p_w() + Eigen::Vector3d(0.01, -0.02, 0.03);
  RgbdResidual res(cam.get(), Eigen::Vector2d(400, 180), 1.6, 0.8, 0.003);
  SE3Manifold manifold;
  const double worst =
      test::CheckCostFunctionJacobians(res, {pose, point}, {&manifold, nullptr}, 1e-6);
  EXPECT_LT(worst, 1e-6);
}

}  // namespace
}  // namespace inspectmap
