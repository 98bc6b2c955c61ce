#include "geometry/sim3.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <unsupported/Eigen/MatrixFunctions>
#include <vector>

#include "geometry/jacobians.h"
#include "support/test_support.h"

namespace inspectmap {
namespace {

using test::NumericalJacobian;
using Vec3 = Eigen::Vector3d;
using Vec7 = Sim3::Tangent;
using Fn37 = std::function<Vec3(const Vec7&)>;

constexpr double kExact = 1e-9;
constexpr double kJacTol = 1e-7;

Vec7 MakeTangent(const Vec3& rho, const Vec3& phi, double sigma) {
  Vec7 xi;
  xi << rho, phi, sigma;
  return xi;
}

// All combinations of angles and log scales around every branch of ExpW.
std::vector<Vec7> TestTangents() {
  std::mt19937 rng(21);
  std::normal_distribution<double> n01;
  std::vector<Vec7> out;
  for (double angle : {0.0, 1e-9, 5e-7, 2e-6, 1e-4, 0.3, 1.7, 3.0, M_PI - 1e-4}) {
    for (double sigma : {0.0, 1e-13, -1e-10, 1e-7, -5e-4, 2e-3, 0.2, -0.9, 2.5}) {
      const Vec3 axis = Vec3(n01(rng), n01(rng), n01(rng)).normalized();
      const Vec3 rho(n01(rng), n01(rng), n01(rng));
      out.push_back(MakeTangent(rho, angle * axis, sigma));
    }
  }
  return out;
}

Sim3 RandomSim3(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  return Sim3(std::exp(0.5 * u(rng)), SO3::Exp(Vec3(u(rng), u(rng), u(rng))),
              Vec3(u(rng), u(rng), u(rng)) * 3.0);
}

// The 4x4 generator [Hat(phi) + sigma I, rho; 0, 0].
Eigen::Matrix4d Generator(const Vec7& xi) {
  Eigen::Matrix4d X = Eigen::Matrix4d::Zero();
  X.topLeftCorner<3, 3>() = Hat(xi.segment<3>(3)) + xi[6] * Eigen::Matrix3d::Identity();
  X.topRightCorner<3, 1>() = xi.head<3>();
  return X;
}

TEST(Sim3, ExpMatchesMatrixExponential) {
  for (const Vec7& xi : TestTangents()) {
    SCOPED_TRACE(::testing::Message() << xi.transpose());
    const Eigen::Matrix4d expected = Generator(xi).exp();
    EXPECT_MATRIX_NEAR(Sim3::Exp(xi).matrix(), expected, 1e-12 * expected.norm());
  }
}

TEST(Sim3, ExpLogRoundTrip) {
  for (const Vec7& xi : TestTangents()) {
    SCOPED_TRACE(::testing::Message() << xi.transpose());
    EXPECT_MATRIX_NEAR(Sim3::Exp(xi).Log(), xi, kExact);
  }
  std::mt19937 rng(22);
  for (int i = 0; i < 50; ++i) {
    const Sim3 S = RandomSim3(rng);
    EXPECT_MATRIX_NEAR(Sim3::Exp(S.Log()).matrix(), S.matrix(), kExact);
  }
}

TEST(Sim3, ExpWBranchesAgree) {
  // Across |phi| = 1e-6 and |sigma| = 1e-3 (the thresholds of ExpW).
  const Vec3 axis = Vec3(0.3, 0.4, -0.8).normalized();
  for (double sigma : {0.0, 1e-8, -2e-4, 0.5}) {
    EXPECT_MATRIX_NEAR(Sim3::ExpW((1e-6 - 1e-15) * axis, sigma),
                       Sim3::ExpW((1e-6 + 1e-15) * axis, sigma), 4e-15);  // a few ulp
  }
  for (double theta : {0.0, 1e-7}) {
    EXPECT_MATRIX_NEAR(Sim3::ExpW(theta * axis, 1e-3 - 1e-16), Sim3::ExpW(theta * axis, 1e-3),
                       1e-15);
    EXPECT_MATRIX_NEAR(Sim3::ExpW(theta * axis, 1e-12 - 1e-25), Sim3::ExpW(theta * axis, 1e-12),
                       1e-15);
  }
}

TEST(Sim3, ZeroSigmaMatchesSE3) {
  std::mt19937 rng(23);
  std::normal_distribution<double> n01;
  for (int i = 0; i < 20; ++i) {
    SE3::Tangent xi6;
    for (int k = 0; k < 6; ++k) xi6[k] = n01(rng);
    const Vec7 xi7 = MakeTangent(xi6.head<3>(), xi6.tail<3>(), 0.0);
    EXPECT_MATRIX_NEAR(Sim3::Exp(xi7).matrix(), SE3::Exp(xi6).matrix(), kExact);
    EXPECT_MATRIX_NEAR(Sim3(SE3::Exp(xi6)).Log(), xi7, kExact);
    EXPECT_MATRIX_NEAR(Sim3::ExpW(xi6.tail<3>(), 0.0), SO3::LeftJacobian(xi6.tail<3>()), kExact);
  }
}

TEST(Sim3, SE3Conversion) {
  std::mt19937 rng(24);
  const Vec3 p(0.3, 2.0, -1.0);
  const SE3 T(SO3::Exp(Vec3(0.1, -0.4, 0.9)), Vec3(1, 2, 3));
  const Sim3 S(T);
  EXPECT_EQ(S.scale(), 1.0);
  EXPECT_MATRIX_NEAR(S * p, T * p, kExact);
  EXPECT_MATRIX_NEAR(S.ToSE3().matrix(), T.matrix(), kExact);
  const Sim3 scaled(2.5, T.rotation(), T.translation());
  EXPECT_MATRIX_NEAR(scaled.ToSE3().matrix(), T.matrix(), kExact);  // the scale is dropped
}

TEST(Sim3, GroupIdentities) {
  std::mt19937 rng(25);
  const Vec3 p(0.4, -1.1, 2.3);
  for (int i = 0; i < 20; ++i) {
    const Sim3 a = RandomSim3(rng), b = RandomSim3(rng), c = RandomSim3(rng);
    EXPECT_MATRIX_NEAR(((a * b) * c).matrix(), (a * (b * c)).matrix(), kExact);
    EXPECT_MATRIX_NEAR((a * a.inverse()).matrix(), Eigen::Matrix4d::Identity(), kExact);
    EXPECT_MATRIX_NEAR((a.inverse() * a).matrix(), Eigen::Matrix4d::Identity(), kExact);
    EXPECT_MATRIX_NEAR((a * b).inverse().matrix(), (b.inverse() * a.inverse()).matrix(), kExact);
    EXPECT_MATRIX_NEAR((a * b).matrix(), a.matrix() * b.matrix(), kExact);
    EXPECT_MATRIX_NEAR(a.inverse().matrix(), a.matrix().inverse(), kExact);
    EXPECT_MATRIX_NEAR((a * b) * p, a * (b * p), kExact);
    EXPECT_MATRIX_NEAR(a * p, a.matrix3x4() * p.homogeneous(), kExact);
    EXPECT_MATRIX_NEAR(a * p, a.scale() * (a.rotation() * p) + a.translation(), kExact);
  }
}

TEST(Sim3, Adjoint) {
  std::mt19937 rng(26);
  for (int i = 0; i < 20; ++i) {
    const Sim3 a = RandomSim3(rng), b = RandomSim3(rng);
    const Vec7 xi = 0.3 * RandomSim3(rng).Log();
    EXPECT_MATRIX_NEAR((a * Sim3::Exp(xi) * a.inverse()).matrix(),
                       Sim3::Exp(a.Adjoint() * xi).matrix(), kExact);
    EXPECT_MATRIX_NEAR((a * b).Adjoint(), a.Adjoint() * b.Adjoint(), kExact);
  }
}

TEST(Sim3, RejectsNonPositiveScale) {
  EXPECT_THROW(Sim3(0.0, SO3(), Vec3::Zero()), std::logic_error);
  EXPECT_THROW(Sim3(-1.0, SO3(), Vec3::Zero()), std::logic_error);
  Sim3 s;
  EXPECT_THROW(s.set_scale(std::nan("")), std::logic_error);
}

TEST(Sim3, PointJacobiansNumerical) {
  std::mt19937 rng(27);
  const Vec3 p(1.5, -0.3, 0.8);
  for (int i = 0; i < 10; ++i) {
    const Sim3 S = RandomSim3(rng);
    const Fn37 fr = [&](const Vec7& d) -> Vec3 { return S * Sim3::Exp(d) * p; };
    const Fn37 fl = [&](const Vec7& d) -> Vec3 { return Sim3::Exp(d) * S * p; };
    EXPECT_MATRIX_NEAR((NumericalJacobian<3, 7>(fr, Vec7::Zero())),
                       TransformPointJacobianRight(S, p), kJacTol);
    EXPECT_MATRIX_NEAR((NumericalJacobian<3, 7>(fl, Vec7::Zero())),
                       TransformPointJacobianLeft(S, p), kJacTol);
  }
}

}  // namespace
}  // namespace inspectmap
