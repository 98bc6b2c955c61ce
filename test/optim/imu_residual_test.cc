// IMU residual: value at the truth, numerical Jacobians of every block through the
// SE3 manifold, whitening, and a small Ceres solve.
#include "optim/imu_residual.h"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <cstdio>

#include "inertial/simulation.h"
#include "optim/jacobian_check.h"
#include "optim/pose_manifold.h"
#include "support/test_support.h"

namespace inspectmap {
namespace {

const Eigen::Vector3d kGravity(0.0, 0.0, -9.81);

SE3::Tangent Xi(double a, double b, double c, double d, double e, double f) {
  SE3::Tangent xi;
  xi << a, b, c, d, e, f;
  return xi;
}

// x = x0 * Exp(xi) in the 7-double layout.
void Perturb(const std::vector<double>& x0, const SE3::Tangent& xi, std::vector<double>* x) {
  SE3Manifold().Plus(x0.data(), xi.data(), x->data());
}

struct Blocks {
  std::vector<double> pose_i = std::vector<double>(7), vel_i = std::vector<double>(3),
                      bias_i = std::vector<double>(6), pose_j = std::vector<double>(7),
                      vel_j = std::vector<double>(3), bias_j = std::vector<double>(6);
  std::vector<std::vector<double>> All() const {
    return {pose_i, vel_i, bias_i, pose_j, vel_j, bias_j};
  }
};

void Fill(const NavState& s, const ImuBias& b, std::vector<double>* pose, std::vector<double>* vel,
          std::vector<double>* bias) {
  PoseToParams(s.world_from_imu, pose->data());
  Eigen::Map<Eigen::Vector3d> v(vel->data());
  v = s.velocity_in_world;
  Eigen::Map<Vector6d> bb(bias->data());
  bb = b.vector();
}

class ImuResidualTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const ImuBias bias{Eigen::Vector3d(0.01, -0.005, 0.02), Eigen::Vector3d(0.05, 0.1, -0.08)};
    data_ = test::SimulateImu(motion_, 3.0, 200.0, ImuNoise{}, bias, kGravity, 21, false);
    ImuPreintegrator pre;
    pre.Integrate(data_.samples, 500'000'000, 1'700'000'000, bias);
    pim_ = pre.result();
    Fill(motion_.State(0.5), bias, &truth_.pose_i, &truth_.vel_i, &truth_.bias_i);
    Fill(motion_.State(1.7), bias, &truth_.pose_j, &truth_.vel_j, &truth_.bias_j);
  }
  test::SimImuMotion motion_;
  test::SimImuData data_;
  PreintegratedImu pim_;
  Blocks truth_;
};

TEST_F(ImuResidualTest, NearZeroAtTheTruth) {
  const ImuResidual cost(pim_, kGravity);
  const auto p = truth_.All();
  const double* ptrs[6] = {p[0].data(), p[1].data(), p[2].data(),
                           p[3].data(), p[4].data(), p[5].data()};
  const Vector15d raw = cost.RawResidual(ptrs);
  EXPECT_LT(raw.head<3>().norm(), 1e-5);
  EXPECT_LT(raw.segment<6>(3).norm(), 2e-4);
  EXPECT_TRUE(raw.tail<6>().isZero());
  Vector15d whitened;
  cost.Evaluate(ptrs, whitened.data(), nullptr);
  EXPECT_LT((whitened - cost.sqrt_information() * raw).norm(), 1e-9);
  // sqrt_information^T sqrt_information is the inverse covariance.
  const Matrix15d info = cost.sqrt_information().transpose() * cost.sqrt_information();
  EXPECT_LT((info * pim_.covariance - Matrix15d::Identity()).cwiseAbs().maxCoeff(), 1e-6);
}

// With RK4 preintegration the residual at the noiseless truth drops from the midpoint
// scheme's integration error (~1e-5) to ~1e-10; Jacobians are unchanged in form.
TEST_F(ImuResidualTest, Rk4PreintegrationIsNearExactAtTheTruth) {
  ImuPreintegratorOptions o;
  o.integration = "rk4";
  ImuPreintegrator pre(o);
  pre.Integrate(data_.samples, 500'000'000, 1'700'000'000,
                ImuBias::FromVector(Eigen::Map<const Vector6d>(truth_.bias_i.data())));
  const ImuResidual cost(pre.result(), kGravity);
  const auto p = truth_.All();
  const double* ptrs[6] = {p[0].data(), p[1].data(), p[2].data(),
                           p[3].data(), p[4].data(), p[5].data()};
  const Vector15d raw = cost.RawResidual(ptrs);
  const Vector15d raw_mid = ImuResidual(pim_, kGravity).RawResidual(ptrs);
  std::printf("raw residual at the truth: midpoint %.2e, rk4 %.2e\n", raw_mid.head<9>().norm(),
              raw.head<9>().norm());
  EXPECT_LT(raw.head<9>().norm(), 1e-8);
  EXPECT_LT(raw.head<9>().norm(), 1e-3 * raw_mid.head<9>().norm());
  const SE3Manifold se3;
  Blocks x = truth_;
  Perturb(truth_.pose_j, Xi(-0.05, 0.1, 0.2, -0.04, 0.05, 0.02), &x.pose_j);
  x.bias_i[1] += 0.004;
  x.bias_i[4] -= 0.03;
  test::CheckCostFunctionJacobians(cost, x.All(),
                                   {&se3, nullptr, nullptr, &se3, nullptr, nullptr}, 1e-5);
}

TEST_F(ImuResidualTest, AnalyticJacobiansMatchNumericThroughManifold) {
  const ImuResidual cost(pim_, kGravity);
  const SE3Manifold se3;
  // Away from the truth, with a bias different from the linearisation bias, so every
  // term of every block is exercised.
  Blocks x = truth_;
  Perturb(truth_.pose_i, Xi(0.1, -0.2, 0.05, 0.03, -0.02, 0.04), &x.pose_i);
  Perturb(truth_.pose_j, Xi(-0.05, 0.1, 0.2, -0.04, 0.05, 0.02), &x.pose_j);
  for (int k = 0; k < 3; ++k) {
    x.vel_i[k] += 0.1 * (k + 1);
    x.vel_j[k] -= 0.05 * (k + 1);
  }
  for (int k = 0; k < 6; ++k) {
    x.bias_i[k] += (k < 3 ? 0.004 : 0.03) * (k % 2 ? 1 : -1);
    x.bias_j[k] += 0.01 * (k + 1);
  }
  const double worst =
      test::CheckCostFunctionJacobians(cost, x.All(), {&se3, nullptr, nullptr, &se3, nullptr, nullptr}, 1e-5);
  std::printf("IMU residual: worst relative Jacobian error %.2e\n", worst);
}

TEST_F(ImuResidualTest, CeresRecoversTheEndStateFromAPerturbedGuess) {
  auto* cost = new ImuResidual(pim_, kGravity);  // owned by the problem
  Blocks x = truth_;
  Perturb(truth_.pose_j, Xi(0.3, -0.2, 0.1, 0.1, -0.1, 0.2), &x.pose_j);
  for (int k = 0; k < 3; ++k) x.vel_j[k] += 0.5;
  ceres::Problem problem;
  problem.AddResidualBlock(cost, nullptr, x.pose_i.data(), x.vel_i.data(),
                           x.bias_i.data(), x.pose_j.data(), x.vel_j.data(), x.bias_j.data());
  problem.SetManifold(x.pose_i.data(), new SE3Manifold);
  problem.SetManifold(x.pose_j.data(), new SE3Manifold);
  problem.SetParameterBlockConstant(x.pose_i.data());
  problem.SetParameterBlockConstant(x.vel_i.data());
  problem.SetParameterBlockConstant(x.bias_i.data());
  ceres::Solver::Options options;
  options.max_num_iterations = 20;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  EXPECT_TRUE(summary.IsSolutionUsable());
  const SE3 est = PoseFromParams(x.pose_j.data()), gt = PoseFromParams(truth_.pose_j.data());
  EXPECT_LT((est.translation() - gt.translation()).norm(), 3e-4);
  EXPECT_LT((est.rotation().inverse() * gt.rotation()).Log().norm(), 1e-5);
  EXPECT_LT(summary.final_cost, 1e-3);
}

TEST(ImuResidual, RejectsDegenerateCovariance) {
  PreintegratedImu pim;  // zero covariance
  EXPECT_THROW(ImuResidual(pim, kGravity), InputError);
}

TEST(SE3Manifold, PlusMinusRoundTrip) {
  const SE3Manifold m;
  std::vector<double> x(7), y(7);
  PoseToParams(SE3(SO3::Exp(Eigen::Vector3d(0.3, -0.2, 1.0)), Eigen::Vector3d(1, 2, 3)), x.data());
  const SE3::Tangent d = Xi(0.1, -0.3, 0.2, 0.05, 0.4, -0.1);
  m.Plus(x.data(), d.data(), y.data());
  SE3::Tangent back;
  m.Minus(y.data(), x.data(), back.data());
  EXPECT_LT((back - d).norm(), 1e-12);
  const SE3 expected = PoseFromParams(x.data()) * SE3::Exp(d);
  EXPECT_LT((PoseFromParams(y.data()).matrix() - expected.matrix()).norm(), 1e-12);
}

}  // namespace
}  // namespace inspectmap
