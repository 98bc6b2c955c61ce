// The pose split into translation and rotation blocks (optim/split_pose_residual.h) and
// the rotation manifold (optim/pose_manifold.h): the same residual as the 7-double pose,
// Jacobians against central differences through the blocks' manifolds, and Plus / Minus
// as inverses on the right.
#include "optim/split_pose_residual.h"

#include <gtest/gtest.h>

#include "optim/jacobian_check.h"
#include "optim/pose_manifold.h"
#include "optim/rgbd_residual.h"
#include "optim/stereo_residual.h"

namespace inspectmap {
namespace {

const SE3 kPose(SO3::Exp(Eigen::Vector3d(-0.3, 0.2, 0.15)), Eigen::Vector3d(0.4, 1.2, -0.7));

std::unique_ptr<CameraModel> Camera() {
  return MakeCameraModel(CameraModelType::kPinhole, 752, 480, 435.2, 435.2, 367.2, 252.2);
}

// Checks `wrapped` against its split form at kPose and a point 2.3 m ahead.
void CheckSplit(const ceres::SizedCostFunction<3, 7, 3>& wrapped) {
  std::vector<double> pose(7), point(3);
  PoseToParams(kPose, pose.data());
  Eigen::Map<Eigen::Vector3d> p_w(point.data());
  p_w = kPose * Eigen::Vector3d(-0.4, 0.25, 2.3) + Eigen::Vector3d(0.02, -0.01, 0.03);
  const SplitPoseResidual<3> split(&wrapped);
  const std::vector<double> t(pose.begin(), pose.begin() + 3), q(pose.begin() + 3, pose.end());
  // The residual: the same as on the 7 doubles.
  const double* whole[2] = {pose.data(), point.data()};
  const double* parts[3] = {t.data(), q.data(), point.data()};
  double r7[3], r_split[3];
  ASSERT_TRUE(wrapped.Evaluate(whole, r7, nullptr));
  ASSERT_TRUE(split.Evaluate(parts, r_split, nullptr));
  for (int k = 0; k < 3; ++k) EXPECT_EQ(r7[k], r_split[k]);
  EXPECT_GT(std::abs(r7[0]) + std::abs(r7[1]), 0.1);  // off the truth: a non-trivial check
  // The Jacobians, through RotationManifold on the rotation and plainly on the rest.
  RotationManifold rotation;
  const double worst = test::CheckCostFunctionJacobians(split, {t, q, point}, {nullptr, &rotation, nullptr}, 1e-6);
  EXPECT_LT(worst, 1e-6);
  // Only some blocks asked for (Ceres leaves the constant ones null): the same values.
  double j_t[9], j_q[12], j_p[9], j_q_only[12];
  double* all[3] = {j_t, j_q, j_p};
  double* rotation_only[3] = {nullptr, j_q_only, nullptr};
  ASSERT_TRUE(split.Evaluate(parts, r_split, all));
  ASSERT_TRUE(split.Evaluate(parts, r_split, rotation_only));
  for (int k = 0; k < 12; ++k) EXPECT_EQ(j_q[k], j_q_only[k]);
}

TEST(SplitPoseResidual, StereoObservationMatchesTheWholePose) {
  const auto cam = Camera();
  CheckSplit(StereoResidual(cam.get(), Eigen::Vector2d(250, 310), 231.5, 435.2 * 0.11, 0.8));
}

TEST(SplitPoseResidual, DepthObservationMatchesTheWholePose) {
  const auto cam = Camera();
  CheckSplit(RgbdResidual(cam.get(), Eigen::Vector2d(250, 310), 2.2, 0.8, 0.01));
}

TEST(SplitPoseResidual, BehindTheCameraFailsAsTheWrappedOne) {
  const auto cam = Camera();
  const StereoResidual wrapped(cam.get(), Eigen::Vector2d(250, 310), 231.5, 435.2 * 0.11, 0.8);
  const SplitPoseResidual<3> split(&wrapped);
  std::vector<double> pose(7);
  PoseToParams(kPose, pose.data());
  const Eigen::Vector3d behind = kPose * Eigen::Vector3d(0.1, 0.1, -2.0);
  const double* parts[3] = {pose.data(), pose.data() + 3, behind.data()};
  double r[3], j[9 + 12 + 9];
  double* jac[3] = {j, j + 9, j + 21};
  EXPECT_FALSE(split.Evaluate(parts, r, nullptr));
  EXPECT_FALSE(split.Evaluate(parts, r, jac));
}

TEST(RotationManifold, PlusIsARightPerturbationAndMinusItsInverse) {
  RotationManifold m;
  const Eigen::Quaterniond q0 = kPose.quaternion();
  const Eigen::Vector3d phi(0.05, -0.2, 0.1);
  double x[4], y[4], back[3];
  Eigen::Map<Eigen::Vector4d> x_map(x);
  x_map = q0.coeffs();
  ASSERT_TRUE(m.Plus(x, phi.data(), y));
  const Eigen::Quaterniond expected = q0 * SO3::Exp(phi).quaternion();
  EXPECT_NEAR(std::abs(Eigen::Quaterniond(y[3], y[0], y[1], y[2]).dot(expected)), 1.0, 1e-12);
  ASSERT_TRUE(m.Minus(y, x, back));
  EXPECT_LT((Eigen::Map<Eigen::Vector3d>(back) - phi).norm(), 1e-12);
  // Lifted Jacobians: [I; 0] and [I, 0].
  double plus_j[12], minus_j[12];
  ASSERT_TRUE(m.PlusJacobian(x, plus_j));
  ASSERT_TRUE(m.MinusJacobian(x, minus_j));
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(plus_j[r * 3 + c], r == c ? 1.0 : 0.0);
      EXPECT_EQ(minus_j[c * 4 + r], r == c ? 1.0 : 0.0);
    }
}

}  // namespace
}  // namespace inspectmap
