// Wheel relative-pose residual and planar-motion prior: value at the truth, numerical
// Jacobians of every block through the SE3 manifold, calibration correction.
#include "optim/wheel_residual.h"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <cstdio>

#include "inertial/simulation.h"
#include "optim/jacobian_check.h"
#include "optim/pose_manifold.h"
#include "support/test_support.h"

namespace inspectmap {
namespace {

constexpr TimeNs kSec = kNsPerSecond;

SE3::Tangent Xi(double a, double b, double c, double d, double e, double f) {
  SE3::Tangent xi;
  xi << a, b, c, d, e, f;
  return xi;
}

WheelCalibration Calib() {
  WheelCalibration c;
  c.radius_left_m = 0.1;
  c.radius_right_m = 0.1;
  c.baseline_m = 0.5;
  // A tilted, offset wheel frame so the extrinsic chain is exercised.
  c.body_from_wheel =
      SE3(SO3::Exp(Eigen::Vector3d(0.1, -0.2, 0.3)), Eigen::Vector3d(0.2, -0.1, -0.3));
  return c;
}

class WheelResidualTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto samples = test::SimulateWheel(motion_, Calib(), 4.0, 100.0, 1, false);
    WheelPreintegrator pre(Calib());
    pre.Integrate(samples, kSec, 3 * kSec);
    pim_ = pre.result();
    // Body poses whose wheel frames move by the true delta from an arbitrary start.
    const SE3 world_from_wheel_i(SO3::Exp(Eigen::Vector3d(0.05, 0.02, 0.7)), Eigen::Vector3d(3, -1, 0.2));
    const SE3 world_from_wheel_j = world_from_wheel_i * motion_.Delta(1.0, 3.0);
    const SE3 wheel_from_body = Calib().body_from_wheel.inverse();
    PoseToParams(world_from_wheel_i * wheel_from_body, pose_i_.data());
    PoseToParams(world_from_wheel_j * wheel_from_body, pose_j_.data());
  }
  test::SimWheelMotion motion_;
  PreintegratedWheel pim_;
  std::vector<double> pose_i_ = std::vector<double>(7), pose_j_ = std::vector<double>(7);
  std::vector<double> calib_ = std::vector<double>(3, 0.0);
};

TEST_F(WheelResidualTest, NearZeroAtTheTruth) {
  const WheelResidual cost(pim_, Calib().body_from_wheel);
  const double* p[3] = {pose_i_.data(), pose_j_.data(), calib_.data()};
  EXPECT_LT(cost.RawResidual(p).norm(), 1e-4);
  const PlanarMotionResidual planar(Calib().body_from_wheel, 0.01, 0.01);
  EXPECT_LT(planar.RawResidual(p).norm(), 1e-12);
}

TEST_F(WheelResidualTest, AnalyticJacobiansMatchNumericThroughManifold) {
  const SE3Manifold se3;
  std::vector<double> pi(7), pj(7);
  se3.Plus(pose_i_.data(), Xi(0.1, -0.05, 0.2, 0.04, -0.03, 0.1).data(), pi.data());
  se3.Plus(pose_j_.data(), Xi(-0.2, 0.1, 0.05, 0.02, 0.05, -0.1).data(), pj.data());
  const std::vector<double> c = {0.003, -0.002, 0.01};
  const WheelResidual cost(pim_, Calib().body_from_wheel);
  const double worst = test::CheckCostFunctionJacobians(cost, {pi, pj, c}, {&se3, &se3, nullptr}, 1e-5);
  const PlanarMotionResidual planar(Calib().body_from_wheel, 0.02, 0.01);
  const double worst_planar = test::CheckCostFunctionJacobians(planar, {pi, pj}, {&se3, &se3}, 1e-5);
  // The yaw error in rim-distance units (estimated baseline): its Jacobians too, and it
  // is the plain yaw error scaled by b / b_lin.
  const WheelResidual scaled(pim_, Calib().body_from_wheel, Calib().baseline_m);
  const double worst_scaled = test::CheckCostFunctionJacobians(scaled, {pi, pj, c}, {&se3, &se3, nullptr}, 1e-5);
  const double* p[3] = {pi.data(), pj.data(), c.data()};
  const Eigen::Matrix<double, 6, 1> r0 = cost.RawResidual(p), r1 = scaled.RawResidual(p);
  EXPECT_NEAR(r1(2), r0(2) * (Calib().baseline_m + c[2]) / Calib().baseline_m, 1e-12);
  EXPECT_EQ(r1.tail<3>(), r0.tail<3>());
  // A delta that turns less than the threshold leaves the baseline out: zero column,
  // Jacobians still exact.
  const WheelResidual frozen(pim_, Calib().body_from_wheel, Calib().baseline_m, 10.0);
  const double worst_frozen = test::CheckCostFunctionJacobians(frozen, {pi, pj, c}, {&se3, &se3, nullptr}, 1e-5);
  EXPECT_LT(worst_frozen, 1e-5);
  std::vector<double> c2 = c;
  c2[2] += 0.05;
  const double* p2[3] = {pi.data(), pj.data(), c2.data()};
  EXPECT_EQ(frozen.RawResidual(p), frozen.RawResidual(p2));
  // The baseline in the rotation rows alone: exact Jacobians, position rows independent
  // of it, rotation rows as with it everywhere.
  const WheelResidual rotation_only(pim_, Calib().body_from_wheel, Calib().baseline_m, 0.0, true);
  const double worst_rotation_only =
      test::CheckCostFunctionJacobians(rotation_only, {pi, pj, c}, {&se3, &se3, nullptr}, 1e-5);
  EXPECT_LT(worst_rotation_only, 1e-5);
  const Eigen::Matrix<double, 6, 1> q1 = rotation_only.RawResidual(p), q2 = rotation_only.RawResidual(p2);
  EXPECT_EQ(q1.tail<3>(), q2.tail<3>());
  EXPECT_EQ(q1.head<3>(), r1.head<3>());
  EXPECT_NE(q1.head<3>(), q2.head<3>());
  std::vector<double> c_b0 = c;
  c_b0[2] = 0;  // at the integration's baseline, the same residual as the full one
  const double* p3[3] = {pi.data(), pj.data(), c_b0.data()};
  EXPECT_EQ(rotation_only.RawResidual(p3), scaled.RawResidual(p3));
  std::printf("wheel residual: worst relative Jacobian error %.2e (yaw scaled %.2e), planar prior %.2e\n", worst,
              worst_scaled, worst_planar);
}

TEST_F(WheelResidualTest, CalibrationCorrectionExplainsARadiusError) {
  // Integrate with a wrong nominal right radius; the correction block recovers it.
  WheelCalibration wrong = Calib();
  wrong.radius_right_m = 0.102;
  const auto samples = test::SimulateWheel(motion_, Calib(), 4.0, 100.0, 1, false);
  WheelPreintegrator pre(wrong);
  pre.Integrate(samples, kSec, 3 * kSec);
  const WheelResidual cost(pre.result(), Calib().body_from_wheel);
  std::vector<double> c = {0, 0, 0};
  const double* p0[3] = {pose_i_.data(), pose_j_.data(), c.data()};
  const double r_before = cost.RawResidual(p0).norm();
  c = {0.0, -0.002, 0.0};
  const double* p1[3] = {pose_i_.data(), pose_j_.data(), c.data()};
  const double r_after = cost.RawResidual(p1).norm();
  EXPECT_GT(r_before, 0.01);
  EXPECT_LT(r_after, 0.05 * r_before);  // first order: ~4% left for a 2% radius error
}

TEST(PlanarMotionResidual, PenalisesTiltAndHeight) {
  const SE3 body_from_wheel;
  const PlanarMotionResidual planar(body_from_wheel, 0.01, 0.02);
  std::vector<double> pi(7), pj(7);
  PoseToParams(SE3(), pi.data());
  PoseToParams(SE3(SO3::Exp(Eigen::Vector3d(0, 0, 0.5)) * SO3::Exp(Eigen::Vector3d(0.01, 0, 0)),
                   Eigen::Vector3d(1.0, 0.5, 0.003)),
               pj.data());
  const double* p[2] = {pi.data(), pj.data()};
  const Eigen::Vector3d r = planar.RawResidual(p);
  EXPECT_NEAR(r.x(), 0.003, 1e-12);
  EXPECT_NEAR(std::hypot(r.y(), r.z()), std::sin(0.01), 1e-6);  // tilt, yaw-independent
  EXPECT_THROW(PlanarMotionResidual(body_from_wheel, 0.0, 0.01), InputError);
}

}  // namespace
}  // namespace inspectmap
