#include "geometry/interpolation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "support/test_support.h"
#include "util/error.h"

namespace inspectmap {
namespace {

using Vec3 = Eigen::Vector3d;
constexpr double kExact = 1e-12;

SO3 Rz(double angle) { return SO3::Exp(Vec3(0, 0, angle)); }

SE3 RandomPose(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  return SE3(SO3::Exp(Vec3(u(rng), u(rng), u(rng))), Vec3(u(rng), u(rng), u(rng)) * 3.0);
}

TEST(Interpolation, EndpointsAndMidpoint) {
  std::mt19937 rng(31);
  for (int i = 0; i < 20; ++i) {
    const SE3 a = RandomPose(rng), b = RandomPose(rng);
    EXPECT_MATRIX_NEAR(Interpolate(a, b, 0.0).matrix(), a.matrix(), kExact);
    EXPECT_MATRIX_NEAR(Interpolate(a, b, 1.0).matrix(), b.matrix(), 1e-11);
    const SE3 mid = Interpolate(a, b, 0.5);
    EXPECT_MATRIX_NEAR(mid.translation(), 0.5 * (a.translation() + b.translation()), kExact);
    // Equal geodesic distance to both ends, half of the total.
    const double total = (a.rotation().inverse() * b.rotation()).angle();
    EXPECT_NEAR((a.rotation().inverse() * mid.rotation()).angle(), 0.5 * total, 1e-11);
    EXPECT_NEAR((mid.rotation().inverse() * b.rotation()).angle(), 0.5 * total, 1e-11);
  }
}

TEST(Interpolation, MatchesEigenSlerp) {
  std::mt19937 rng(32);
  for (int i = 0; i < 20; ++i) {
    const SO3 a = RandomPose(rng).rotation(), b = RandomPose(rng).rotation();
    for (double alpha : {0.1, 0.37, 0.5, 0.9}) {
      const Eigen::Quaterniond q = a.quaternion().slerp(alpha, b.quaternion());
      EXPECT_MATRIX_NEAR(Interpolate(a, b, alpha).matrix(), q.toRotationMatrix(), 1e-11);
    }
  }
}

TEST(Interpolation, KnownRotationsAndExtrapolation) {
  EXPECT_MATRIX_NEAR(Interpolate(SO3(), Rz(1.2), 0.25).matrix(), Rz(0.3).matrix(), kExact);
  EXPECT_MATRIX_NEAR(Interpolate(Rz(0.2), Rz(0.6), 2.0).matrix(), Rz(1.0).matrix(), kExact);
  EXPECT_MATRIX_NEAR(Interpolate(Rz(0.2), Rz(0.6), -1.0).matrix(), Rz(-0.2).matrix(), kExact);
  // Shortest arc, independent of the quaternion sign of b.
  const SO3 b(Eigen::Quaterniond(-Rz(3.0).quaternion().coeffs()));
  EXPECT_MATRIX_NEAR(Interpolate(SO3(), b, 0.5).matrix(), Rz(1.5).matrix(), kExact);
  EXPECT_MATRIX_NEAR(Interpolate(SO3(), Rz(-3.0), 0.5).matrix(), Rz(-1.5).matrix(), kExact);
  const SE3 pa(Rz(0.0), Vec3(1, 0, 0)), pb(Rz(0.4), Vec3(3, 2, -2));
  const SE3 ex = Interpolate(pa, pb, 1.5);
  EXPECT_MATRIX_NEAR(ex.translation(), Vec3(4, 3, -3), kExact);
  EXPECT_MATRIX_NEAR(ex.rotation().matrix(), Rz(0.6).matrix(), kExact);
}

TEST(Interpolation, InterpolatePoseNanoseconds) {
  // Unix-epoch stamps: alpha must come from differences, not raw doubles.
  const int64_t t_a = 1403715273262142976;
  const int64_t t_b = t_a + 50'000'000;  // 50 ms later
  const SE3 pa(Rz(0.1), Vec3(0, 0, 0)), pb(Rz(0.5), Vec3(4, 0, 0));
  EXPECT_MATRIX_NEAR(InterpolatePose(t_a, pa, t_b, pb, t_a).matrix(), pa.matrix(), kExact);
  EXPECT_MATRIX_NEAR(InterpolatePose(t_a, pa, t_b, pb, t_b).matrix(), pb.matrix(), kExact);
  const SE3 q = InterpolatePose(t_a, pa, t_b, pb, t_a + 12'500'000);  // alpha = 0.25
  EXPECT_MATRIX_NEAR(q.translation(), Vec3(1, 0, 0), kExact);
  EXPECT_MATRIX_NEAR(q.rotation().matrix(), Rz(0.2).matrix(), kExact);
  const SE3 one_ns = InterpolatePose(t_a, pa, t_b, pb, t_a + 1);
  EXPECT_NEAR(one_ns.translation().x(), 4.0 / 50'000'000, 1e-15);
  const SE3 ex = InterpolatePose(t_a, pa, t_b, pb, t_b + 50'000'000);  // alpha = 2
  EXPECT_MATRIX_NEAR(ex.translation(), Vec3(8, 0, 0), kExact);
  // Reversed order of the two stamps gives the same pose.
  EXPECT_MATRIX_NEAR(InterpolatePose(t_b, pb, t_a, pa, t_a + 12'500'000).matrix(), q.matrix(),
                     kExact);
}

TEST(Interpolation, EqualStampsThrow) {
  const SE3 pa, pb(Rz(0.5), Vec3(1, 2, 3));
  EXPECT_THROW(InterpolatePose(10, pa, 10, pb, 11), InputError);
  EXPECT_MATRIX_NEAR(InterpolatePose(10, pa, 10, pb, 10).matrix(), pa.matrix(), 0.0);
}

}  // namespace
}  // namespace inspectmap
