// Rectified-stereo reprojection residual: zero at the truth, whitening of all three
// rows, numerical Jacobians of both blocks through the SE3 manifold (a rectified
// pinhole camera and a radtan one), and failure behind the camera.
#include "optim/stereo_residual.h"

#include <gtest/gtest.h>

#include "optim/jacobian_check.h"
#include "optim/pose_manifold.h"

namespace inspectmap {
namespace {

// A rectified EuRoC-like left camera: 752x480, fx = 435.2 px, baseline 0.11 m.
constexpr double kFx = 435.2;
constexpr double kBf = kFx * 0.11;  // [px m]

std::unique_ptr<CameraModel> RectifiedCamera() {
  return MakeCameraModel(CameraModelType::kPinhole, 752, 480, kFx, kFx, 367.2, 252.2);
}

std::unique_ptr<CameraModel> DistortedCamera() {
  return MakeCameraModel(CameraModelType::kRadTan, 752, 480, 458.654, 457.296, 367.215, 248.375,
                         {-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05});
}

struct Scene {
  SE3 T_wc = SE3(SO3::Exp(Eigen::Vector3d(-0.3, 0.2, 0.15)), Eigen::Vector3d(0.4, 1.2, -0.7));
  Eigen::Vector3d p_c = Eigen::Vector3d(-0.4, 0.25, 2.3);
  Eigen::Vector3d p_w() const { return T_wc * p_c; }
};

struct Params {
  std::vector<double> pose = std::vector<double>(7);
  std::vector<double> point = std::vector<double>(3);
  Params(const SE3& T_wc, const Eigen::Vector3d& p_w) {
    PoseToParams(T_wc, pose.data());
    Eigen::Map<Eigen::Vector3d>(point.data()) = p_w;
  }
  const double* ptrs[2] = {nullptr, nullptr};
  const double* const* get() {
    ptrs[0] = pose.data();
    ptrs[1] = point.data();
    return ptrs;
  }
};

TEST(StereoResidual, ZeroAtTruthAndWhitened) {
  const auto cam = RectifiedCamera();
  Scene s;
  const Eigen::Vector2d uv(cam->fx() * s.p_c.x() / s.p_c.z() + cam->cx(),
                           cam->fy() * s.p_c.y() / s.p_c.z() + cam->cy());
  const double u_right = uv.x() - kBf / s.p_c.z();
  Params p(s.T_wc, s.p_w());
  double r[3];
  StereoResidual exact(cam.get(), uv, u_right, kBf, 1.0);
  ASSERT_TRUE(exact.Evaluate(p.get(), r, nullptr));
  EXPECT_NEAR(r[0], 0, 1e-9);
  EXPECT_NEAR(r[1], 0, 1e-9);
  EXPECT_NEAR(r[2], 0, 1e-9);
  // Measured 2 px right of and 1 px below the truth in the left image, 3 px left of
  // the truth in the right image, sigma 0.5 px: the predictions are smaller in the
  // first two rows, larger in the third.
  StereoResidual off(cam.get(), uv + Eigen::Vector2d(2.0, 1.0), u_right - 3.0, kBf, 0.5);
  ASSERT_TRUE(off.Evaluate(p.get(), r, nullptr));
  EXPECT_NEAR(r[0], -4.0, 1e-9);
  EXPECT_NEAR(r[1], -2.0, 1e-9);
  EXPECT_NEAR(r[2], 6.0, 1e-9);
  // The third row sees the depth: the same left pixel with the disparity of a point at
  // 2 m instead of 2.3 m gives (bf / 2 - bf / 2.3) / sigma.
  StereoResidual nearer(cam.get(), uv, uv.x() - kBf / 2.0, kBf, 0.5);
  ASSERT_TRUE(nearer.Evaluate(p.get(), r, nullptr));
  EXPECT_NEAR(r[0], 0.0, 1e-9);
  EXPECT_NEAR(r[1], 0.0, 1e-9);
  EXPECT_NEAR(r[2], (kBf / 2.0 - kBf / 2.3) / 0.5, 1e-9);
}

TEST(StereoResidual, BehindCameraFails) {
  const auto cam = RectifiedCamera();
  Scene s;
  s.p_c = Eigen::Vector3d(0.1, 0.1, -1.0);
  Params p(s.T_wc, s.p_w());
  double r[3];
  double J0[21], J1[9];
  double* jac[] = {J0, J1};
  StereoResidual res(cam.get(), Eigen::Vector2d(300, 200), 280, kBf, 1.0);
  EXPECT_FALSE(res.Evaluate(p.get(), r, nullptr));
  EXPECT_FALSE(res.Evaluate(p.get(), r, jac));
}

TEST(StereoResidual, JacobiansMatchNumeric) {
  Scene s;
  std::vector<std::unique_ptr<CameraModel>> cams;
  cams.push_back(RectifiedCamera());
  cams.push_back(DistortedCamera());
  for (const auto& cam : cams) {
    SCOPED_TRACE(cam->Summary());
    Params p(s.T_wc, s.p_w() + Eigen::Vector3d(0.02, -0.01, 0.03));
    StereoResidual res(cam.get(), Eigen::Vector2d(250, 310), 231.5, kBf, 0.8);
    SE3Manifold manifold;
    const double worst =
        test::CheckCostFunctionJacobians(res, {p.pose, p.point}, {&manifold, nullptr}, 1e-6);
    EXPECT_LT(worst, 1e-6);
  }
}

// A nearby point (0.4 m, disparity ~120 px) makes the bf / z^2 term dominate the third
// row: the Jacobians must still agree.
TEST(StereoResidual, JacobiansMatchNumericNearPoint) {
  const auto cam = RectifiedCamera();
  Scene s;
  s.p_c = Eigen::Vector3d(0.05, -0.03, 0.4);
  Params p(s.T_wc, s.p_w());
  StereoResidual res(cam.get(), Eigen::Vector2d(420, 220), 300, kBf, 1.5);
  SE3Manifold manifold;
  const double worst =
      test::CheckCostFunctionJacobians(res, {p.pose, p.point}, {&manifold, nullptr}, 1e-6);
  EXPECT_LT(worst, 1e-6);
}

}  // namespace
}  // namespace inspectmap
