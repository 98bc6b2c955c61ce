#include "geometry/se3.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <unsupported/Eigen/MatrixFunctions>
#include <vector>

#include "geometry/jacobians.h"
#include "support/test_support.h"

namespace inspectmap {
namespace {

using test::NumericalJacobian;
using Vec3 = Eigen::Vector3d;
using Vec6 = SE3::Tangent;
using Mat6 = SE3::Matrix6d;
using Fn66 = std::function<Vec6(const Vec6&)>;
using Fn36 = std::function<Vec3(const Vec6&)>;

constexpr double kExact = 1e-9;
constexpr double kJacTol = 1e-7;

Vec6 MakeTangent(const Vec3& rho, const Vec3& phi) {
  Vec6 xi;
  xi << rho, phi;
  return xi;
}

// Tangents covering the series branch (|phi| < 0.1), its boundary, generic and
// near-pi rotations.
std::vector<Vec6> TestTangents() {
  std::mt19937 rng(11);
  std::normal_distribution<double> n01;
  std::vector<Vec6> out;
  for (double angle : {0.0, 1e-9, 1e-5, 1e-3, 0.05, 0.0999, 0.1001, 0.5, 1.5, 2.8,
                       M_PI - 1e-3}) {
    const Vec3 axis = Vec3(n01(rng), n01(rng), n01(rng)).normalized();
    const Vec3 rho(n01(rng), n01(rng), n01(rng));
    out.push_back(MakeTangent(2.0 * rho, angle * axis));
  }
  return out;
}

SE3 RandomPose(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  return SE3(SO3::Exp(Vec3(u(rng), u(rng), u(rng))), Vec3(u(rng), u(rng), u(rng)) * 3.0);
}

// The 4x4 generator of xi = [rho; phi].
Eigen::Matrix4d Generator(const Vec6& xi) {
  Eigen::Matrix4d X = Eigen::Matrix4d::Zero();
  X.topLeftCorner<3, 3>() = Hat(xi.tail<3>());
  X.topRightCorner<3, 1>() = xi.head<3>();
  return X;
}

TEST(SE3, ExpMatchesMatrixExponential) {
  for (const Vec6& xi : TestTangents()) {
    SCOPED_TRACE(::testing::Message() << xi.transpose());
    EXPECT_MATRIX_NEAR(SE3::Exp(xi).matrix(), Generator(xi).exp(), 1e-12);
  }
}

TEST(SE3, ExpLogRoundTrip) {
  for (const Vec6& xi : TestTangents()) {
    SCOPED_TRACE(::testing::Message() << xi.transpose());
    EXPECT_MATRIX_NEAR(SE3::Exp(xi).Log(), xi, kExact);
  }
  std::mt19937 rng(12);
  for (int i = 0; i < 50; ++i) {
    const SE3 T = RandomPose(rng);
    EXPECT_MATRIX_NEAR(SE3::Exp(T.Log()).matrix(), T.matrix(), kExact);
  }
}

TEST(SE3, GroupIdentities) {
  std::mt19937 rng(13);
  const Vec3 p(0.4, -1.1, 2.3);
  for (int i = 0; i < 20; ++i) {
    const SE3 a = RandomPose(rng), b = RandomPose(rng), c = RandomPose(rng);
    EXPECT_MATRIX_NEAR(((a * b) * c).matrix(), (a * (b * c)).matrix(), kExact);
    EXPECT_MATRIX_NEAR((a * a.inverse()).matrix(), Eigen::Matrix4d::Identity(), kExact);
    EXPECT_MATRIX_NEAR((a.inverse() * a).matrix(), Eigen::Matrix4d::Identity(), kExact);
    EXPECT_MATRIX_NEAR((a * b).inverse().matrix(), (b.inverse() * a.inverse()).matrix(), kExact);
    EXPECT_MATRIX_NEAR((a * b).matrix(), a.matrix() * b.matrix(), kExact);
    EXPECT_MATRIX_NEAR(a.inverse().matrix(), a.matrix().inverse(), kExact);
    EXPECT_MATRIX_NEAR((a * b) * p, a * (b * p), kExact);
    EXPECT_MATRIX_NEAR(a * p, a.matrix3x4() * p.homogeneous(), kExact);
    EXPECT_MATRIX_NEAR(SE3(a.matrix()).matrix(), a.matrix(), kExact);
    EXPECT_MATRIX_NEAR(SE3(a.quaternion(), a.translation()).matrix(), a.matrix(), kExact);
  }
}

TEST(SE3, AdjointIdentities) {
  std::mt19937 rng(14);
  for (int i = 0; i < 20; ++i) {
    const SE3 a = RandomPose(rng), b = RandomPose(rng);
    const Vec6 xi = 0.3 * RandomPose(rng).Log();
    EXPECT_MATRIX_NEAR((a * SE3::Exp(xi) * a.inverse()).matrix(),
                       SE3::Exp(a.Adjoint() * xi).matrix(), kExact);
    EXPECT_MATRIX_NEAR((a * b).Adjoint(), a.Adjoint() * b.Adjoint(), kExact);
    EXPECT_MATRIX_NEAR(a.inverse().Adjoint(), a.Adjoint().inverse(), kExact);
  }
}

TEST(SE3, RightJacobianNumerical) {
  for (const Vec6& xi : TestTangents()) {
    SCOPED_TRACE(::testing::Message() << xi.transpose());
    const SE3 T_inv = SE3::Exp(xi).inverse();
    const Fn66 f = [&](const Vec6& d) -> Vec6 { return (T_inv * SE3::Exp(xi + d)).Log(); };
    EXPECT_MATRIX_NEAR((NumericalJacobian<6, 6>(f, Vec6::Zero())), SE3::RightJacobian(xi),
                       kJacTol);
  }
}

TEST(SE3, LeftJacobianNumerical) {
  for (const Vec6& xi : TestTangents()) {
    SCOPED_TRACE(::testing::Message() << xi.transpose());
    const SE3 T_inv = SE3::Exp(xi).inverse();
    const Fn66 f = [&](const Vec6& d) -> Vec6 { return (SE3::Exp(xi + d) * T_inv).Log(); };
    EXPECT_MATRIX_NEAR((NumericalJacobian<6, 6>(f, Vec6::Zero())), SE3::LeftJacobian(xi),
                       kJacTol);
  }
}

TEST(SE3, JacobianInversesNumerical) {
  for (const Vec6& xi : TestTangents()) {
    SCOPED_TRACE(::testing::Message() << xi.transpose());
    const SE3 T = SE3::Exp(xi);
    const Fn66 fr = [&](const Vec6& d) -> Vec6 { return (T * SE3::Exp(d)).Log(); };
    const Fn66 fl = [&](const Vec6& d) -> Vec6 { return (SE3::Exp(d) * T).Log(); };
    EXPECT_MATRIX_NEAR((NumericalJacobian<6, 6>(fr, Vec6::Zero())), SE3::RightJacobianInverse(xi),
                       kJacTol);
    EXPECT_MATRIX_NEAR((NumericalJacobian<6, 6>(fl, Vec6::Zero())), SE3::LeftJacobianInverse(xi),
                       kJacTol);
    EXPECT_MATRIX_NEAR(SE3::RightJacobian(xi) * SE3::RightJacobianInverse(xi),
                       Mat6::Identity(), kExact);
    EXPECT_MATRIX_NEAR(SE3::LeftJacobian(xi) * SE3::LeftJacobianInverse(xi), Mat6::Identity(),
                       kExact);
    // Jl(xi) = Adj(Exp(xi)) Jr(xi).
    EXPECT_MATRIX_NEAR(SE3::LeftJacobian(xi), T.Adjoint() * SE3::RightJacobian(xi), kExact);
    EXPECT_MATRIX_NEAR(LogJacobianRight(T), SE3::RightJacobianInverse(xi), kExact);
    EXPECT_MATRIX_NEAR(LogJacobianLeft(T), SE3::LeftJacobianInverse(xi), kExact);
  }
}

TEST(SE3, QSeriesMatchesClosedFormAtBranch) {
  // The series and closed-form coefficients must agree across |phi| = 0.1.
  const Vec3 rho(1.0, -2.0, 0.5), axis = Vec3(0.3, 0.4, -0.8).normalized();
  const Vec3 lo = 0.1 * (1.0 - 1e-13) * axis, hi = 0.1 * (1.0 + 1e-13) * axis;
  ASSERT_LT(lo.squaredNorm(), 1e-2);
  ASSERT_GE(hi.squaredNorm(), 1e-2);
  EXPECT_MATRIX_NEAR(SE3::LeftJacobianQ(rho, lo), SE3::LeftJacobianQ(rho, hi), 1e-13);
}

TEST(SE3, JacobianFirstOrderAccuracy) {
  Vec6 d;
  d << 1e-5, -2e-5, 1e-5, 2e-5, -1e-5, 1.5e-5;
  for (const Vec6& xi : TestTangents()) {
    SCOPED_TRACE(::testing::Message() << xi.transpose());
    const SE3 lhs_inv = SE3::Exp(xi + d).inverse();
    EXPECT_LT((lhs_inv * SE3::Exp(xi) * SE3::Exp(SE3::RightJacobian(xi) * d)).Log().norm(), 1e-8);
    EXPECT_LT((lhs_inv * SE3::Exp(SE3::LeftJacobian(xi) * d) * SE3::Exp(xi)).Log().norm(), 1e-8);
  }
}

TEST(SE3, PointJacobiansNumerical) {
  std::mt19937 rng(15);
  const Vec3 p(1.5, -0.3, 0.8);
  for (int i = 0; i < 10; ++i) {
    const SE3 T = RandomPose(rng);
    const Fn36 fr = [&](const Vec6& d) -> Vec3 { return T * SE3::Exp(d) * p; };
    const Fn36 fl = [&](const Vec6& d) -> Vec3 { return SE3::Exp(d) * T * p; };
    const Fn36 fir = [&](const Vec6& d) -> Vec3 { return (T * SE3::Exp(d)).inverse() * p; };
    const Fn36 fil = [&](const Vec6& d) -> Vec3 { return (SE3::Exp(d) * T).inverse() * p; };
    EXPECT_MATRIX_NEAR((NumericalJacobian<3, 6>(fr, Vec6::Zero())),
                       TransformPointJacobianRight(T, p), kJacTol);
    EXPECT_MATRIX_NEAR((NumericalJacobian<3, 6>(fl, Vec6::Zero())),
                       TransformPointJacobianLeft(T, p), kJacTol);
    EXPECT_MATRIX_NEAR((NumericalJacobian<3, 6>(fir, Vec6::Zero())),
                       InverseTransformPointJacobianRight(T, p), kJacTol);
    EXPECT_MATRIX_NEAR((NumericalJacobian<3, 6>(fil, Vec6::Zero())),
                       InverseTransformPointJacobianLeft(T, p), kJacTol);
  }
}

TEST(SE3, LogJacobiansNumericalAtRandomPoses) {
  std::mt19937 rng(16);
  for (int i = 0; i < 10; ++i) {
    const SE3 T = RandomPose(rng);
    const Fn66 fr = [&](const Vec6& d) -> Vec6 { return (T * SE3::Exp(d)).Log(); };
    const Fn66 fl = [&](const Vec6& d) -> Vec6 { return (SE3::Exp(d) * T).Log(); };
    EXPECT_MATRIX_NEAR((NumericalJacobian<6, 6>(fr, Vec6::Zero())), LogJacobianRight(T), kJacTol);
    EXPECT_MATRIX_NEAR((NumericalJacobian<6, 6>(fl, Vec6::Zero())), LogJacobianLeft(T), kJacTol);
  }
}

}  // namespace
}  // namespace inspectmap
