#include "geometry/so3.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <vector>

#include "geometry/jacobians.h"
#include "support/test_support.h"

namespace inspectmap {
namespace {

using test::NumericalJacobian;
using Vec3 = Eigen::Vector3d;
using Fn33 = std::function<Vec3(const Vec3&)>;

constexpr double kExact = 1e-9;
constexpr double kJacTol = 1e-7;

// Rotation vectors spanning the small-angle branches, generic angles and pi.
std::vector<Vec3> TestTangents() {
  std::mt19937 rng(7);
  std::normal_distribution<double> n01;
  std::vector<Vec3> out;
  for (double angle : {0.0, 1e-12, 1e-9, 3e-6, 1e-5, 2e-5, 1e-3, 0.1, 0.7, 1.5, 2.5, 3.0,
                       M_PI - 1e-3, M_PI - 1e-7}) {
    const Vec3 axis = Vec3(n01(rng), n01(rng), n01(rng)).normalized();
    out.push_back(angle * axis);
  }
  return out;
}

SO3 RandomRotation(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  return SO3::Exp(Vec3(u(rng), u(rng), u(rng)));
}

TEST(SO3, HatVee) {
  const Vec3 v(0.3, -1.2, 2.0), w(-0.7, 0.1, 0.4);
  EXPECT_MATRIX_NEAR(Hat(v) * w, v.cross(w), 1e-15);
  EXPECT_MATRIX_NEAR(Vee(Hat(v)), v, 0.0);
  EXPECT_MATRIX_NEAR(Hat(v).transpose(), -Hat(v), 0.0);
}

TEST(SO3, ExpMatchesAngleAxis) {
  for (const Vec3& phi : TestTangents()) {
    SCOPED_TRACE(phi.norm());
    const double angle = phi.norm();
    const Eigen::Matrix3d expected =
        angle > 0 ? Eigen::AngleAxisd(angle, phi / angle).toRotationMatrix()
                  : Eigen::Matrix3d::Identity();
    EXPECT_MATRIX_NEAR(SO3::Exp(phi).matrix(), expected, 1e-14);
  }
}

TEST(SO3, ExpLogRoundTrip) {
  for (const Vec3& phi : TestTangents()) {
    SCOPED_TRACE(phi.norm());
    EXPECT_MATRIX_NEAR(SO3::Exp(phi).Log(), phi, kExact);
    EXPECT_NEAR(SO3::Exp(phi).angle(), phi.norm(), kExact);
  }
  // Exactly pi: the axis sign is ambiguous, the rotation is not.
  const Vec3 pi_phi = M_PI * Vec3(1, 2, -2).normalized();
  const Vec3 log_pi = SO3::Exp(pi_phi).Log();
  EXPECT_NEAR(log_pi.norm(), M_PI, kExact);
  EXPECT_NEAR(std::abs(log_pi.normalized().dot(pi_phi.normalized())), 1.0, kExact);
  EXPECT_MATRIX_NEAR(SO3::Exp(log_pi).matrix(), SO3::Exp(pi_phi).matrix(), kExact);
  // Beyond pi the logarithm wraps to the shorter rotation.
  const Vec3 axis = Vec3(0.2, -0.5, 1).normalized();
  EXPECT_MATRIX_NEAR(SO3::Exp((2 * M_PI - 0.1) * axis).Log(), -0.1 * axis, kExact);
}

TEST(SO3, LogExpRoundTripFromMatrix) {
  std::mt19937 rng(1);
  for (int i = 0; i < 50; ++i) {
    const SO3 R = RandomRotation(rng);
    EXPECT_MATRIX_NEAR(SO3::Exp(R.Log()).matrix(), R.matrix(), kExact);
    EXPECT_MATRIX_NEAR(SO3(R.matrix()).matrix(), R.matrix(), kExact);
    EXPECT_NEAR(R.matrix().determinant(), 1.0, kExact);
  }
}

TEST(SO3, GroupIdentities) {
  std::mt19937 rng(2);
  const Vec3 p(0.4, -1.1, 2.3);
  for (int i = 0; i < 20; ++i) {
    const SO3 a = RandomRotation(rng), b = RandomRotation(rng), c = RandomRotation(rng);
    EXPECT_MATRIX_NEAR(((a * b) * c).matrix(), (a * (b * c)).matrix(), kExact);
    EXPECT_MATRIX_NEAR((a * a.inverse()).matrix(), Eigen::Matrix3d::Identity(), kExact);
    EXPECT_MATRIX_NEAR((a * b).inverse().matrix(), (b.inverse() * a.inverse()).matrix(), kExact);
    EXPECT_MATRIX_NEAR((a * b).matrix(), a.matrix() * b.matrix(), kExact);
    EXPECT_MATRIX_NEAR((a * b) * p, a * (b * p), kExact);
    EXPECT_MATRIX_NEAR(a * p, a.matrix() * p, kExact);
    EXPECT_MATRIX_NEAR(a.inverse().matrix(), a.matrix().transpose(), kExact);
  }
}

TEST(SO3, Adjoint) {
  std::mt19937 rng(3);
  for (int i = 0; i < 20; ++i) {
    const SO3 R = RandomRotation(rng);
    const Vec3 phi = RandomRotation(rng).Log() * 0.5;
    EXPECT_MATRIX_NEAR((R * SO3::Exp(phi) * R.inverse()).matrix(),
                       SO3::Exp(R.Adjoint() * phi).matrix(), kExact);
  }
}

TEST(SO3, RightJacobianNumerical) {
  for (const Vec3& phi : TestTangents()) {
    SCOPED_TRACE(phi.norm());
    const SO3 R_inv = SO3::Exp(phi).inverse();
    // Exp(phi + d) = Exp(phi) Exp(Jr d)  =>  Jr = d Log(Exp(phi)^-1 Exp(phi + d))/dd.
    const Fn33 f = [&](const Vec3& d) -> Vec3 { return (R_inv * SO3::Exp(phi + d)).Log(); };
    EXPECT_MATRIX_NEAR((NumericalJacobian<3, 3>(f, Vec3::Zero())), SO3::RightJacobian(phi),
                       kJacTol);
  }
}

TEST(SO3, LeftJacobianNumerical) {
  for (const Vec3& phi : TestTangents()) {
    SCOPED_TRACE(phi.norm());
    const SO3 R_inv = SO3::Exp(phi).inverse();
    const Fn33 f = [&](const Vec3& d) -> Vec3 { return (SO3::Exp(phi + d) * R_inv).Log(); };
    EXPECT_MATRIX_NEAR((NumericalJacobian<3, 3>(f, Vec3::Zero())), SO3::LeftJacobian(phi),
                       kJacTol);
  }
}

TEST(SO3, JacobianInversesNumerical) {
  for (const Vec3& phi : TestTangents()) {
    SCOPED_TRACE(phi.norm());
    const SO3 R = SO3::Exp(phi);
    EXPECT_MATRIX_NEAR(SO3::RightJacobian(phi) * SO3::RightJacobianInverse(phi),
                       Eigen::Matrix3d::Identity(), kExact);
    EXPECT_MATRIX_NEAR(SO3::LeftJacobian(phi) * SO3::LeftJacobianInverse(phi),
                       Eigen::Matrix3d::Identity(), kExact);
    // Jl(phi) = R Jr(phi).
    EXPECT_MATRIX_NEAR(SO3::LeftJacobian(phi), R.matrix() * SO3::RightJacobian(phi), kExact);
    // Finite differences of Log would cross the cut at pi.
    if (phi.norm() > M_PI - 1e-5) continue;
    // Jr^-1 = d Log(R Exp(d))/dd, Jl^-1 = d Log(Exp(d) R)/dd.
    const Fn33 fr = [&](const Vec3& d) -> Vec3 { return (R * SO3::Exp(d)).Log(); };
    const Fn33 fl = [&](const Vec3& d) -> Vec3 { return (SO3::Exp(d) * R).Log(); };
    EXPECT_MATRIX_NEAR((NumericalJacobian<3, 3>(fr, Vec3::Zero())),
                       SO3::RightJacobianInverse(phi), kJacTol);
    EXPECT_MATRIX_NEAR((NumericalJacobian<3, 3>(fl, Vec3::Zero())),
                       SO3::LeftJacobianInverse(phi), kJacTol);
    // The log Jacobians of jacobians.h are the same matrices.
    EXPECT_MATRIX_NEAR(LogJacobianRight(R), SO3::RightJacobianInverse(phi), kExact);
    EXPECT_MATRIX_NEAR(LogJacobianLeft(R), SO3::LeftJacobianInverse(phi), kExact);
  }
}

TEST(SO3, JacobianSeriesMatchesClosedFormAtBranch) {
  // The Taylor and closed-form branches must agree across |phi| = 1e-2.
  const Vec3 axis = Vec3(0.3, 0.4, -0.8).normalized();
  const Vec3 lo = 1e-2 * (1.0 - 1e-13) * axis, hi = 1e-2 * (1.0 + 1e-13) * axis;
  ASSERT_LT(lo.squaredNorm(), 1e-4);
  ASSERT_GE(hi.squaredNorm(), 1e-4);
  EXPECT_MATRIX_NEAR(SO3::RightJacobian(lo), SO3::RightJacobian(hi), 1e-15);
  EXPECT_MATRIX_NEAR(SO3::RightJacobianInverse(lo), SO3::RightJacobianInverse(hi), 1e-15);
}

TEST(SO3, JacobianFirstOrderAccuracy) {
  // Exp(phi + d) vs Exp(phi) Exp(Jr d): the residual is O(|d|^2).
  const Vec3 d(2e-5, -1e-5, 1.5e-5);
  for (const Vec3& phi : TestTangents()) {
    SCOPED_TRACE(phi.norm());
    const SO3 lhs = SO3::Exp(phi + d);
    EXPECT_LT((lhs.inverse() * SO3::Exp(phi) * SO3::Exp(SO3::RightJacobian(phi) * d)).angle(),
              1e-9);
    EXPECT_LT((lhs.inverse() * SO3::Exp(SO3::LeftJacobian(phi) * d) * SO3::Exp(phi)).angle(),
              1e-9);
    // Without the Jacobian the error is first order (sanity check of the test).
    if (phi.norm() > 0.5) {
      EXPECT_GT((lhs.inverse() * SO3::Exp(phi) * SO3::Exp(d)).angle(), 1e-7);
    }
  }
}

TEST(SO3, RotatePointJacobiansNumerical) {
  std::mt19937 rng(4);
  const Vec3 p(1.5, -0.3, 0.8);
  for (int i = 0; i < 10; ++i) {
    const SO3 R = RandomRotation(rng);
    const Fn33 fr = [&](const Vec3& d) -> Vec3 { return R * SO3::Exp(d) * p; };
    const Fn33 fl = [&](const Vec3& d) -> Vec3 { return SO3::Exp(d) * R * p; };
    EXPECT_MATRIX_NEAR((NumericalJacobian<3, 3>(fr, Vec3::Zero())), RotatePointJacobianRight(R, p),
                       kJacTol);
    EXPECT_MATRIX_NEAR((NumericalJacobian<3, 3>(fl, Vec3::Zero())), RotatePointJacobianLeft(R, p),
                       kJacTol);
  }
}

TEST(SO3, LogJacobiansNumericalAtRandomRotations) {
  std::mt19937 rng(5);
  for (int i = 0; i < 10; ++i) {
    const SO3 R = RandomRotation(rng);
    const Fn33 fr = [&](const Vec3& d) -> Vec3 { return (R * SO3::Exp(d)).Log(); };
    const Fn33 fl = [&](const Vec3& d) -> Vec3 { return (SO3::Exp(d) * R).Log(); };
    EXPECT_MATRIX_NEAR((NumericalJacobian<3, 3>(fr, Vec3::Zero())), LogJacobianRight(R), kJacTol);
    EXPECT_MATRIX_NEAR((NumericalJacobian<3, 3>(fl, Vec3::Zero())), LogJacobianLeft(R), kJacTol);
  }
}

}  // namespace
}  // namespace inspectmap
