#include "geometry/align.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "support/test_support.h"
#include "util/error.h"

namespace inspectmap {
namespace {

using Vec3 = Eigen::Vector3d;
using Points = std::vector<Vec3>;

Points RandomPoints(std::mt19937& rng, int n, double half_extent) {
  std::uniform_real_distribution<double> u(-half_extent, half_extent);
  Points out;
  for (int i = 0; i < n; ++i) out.emplace_back(u(rng), u(rng), u(rng));
  return out;
}

Points Apply(const Sim3& S, const Points& pts, std::mt19937* rng = nullptr, double noise = 0) {
  std::normal_distribution<double> n01;
  Points out;
  for (const Vec3& p : pts) {
    Vec3 q = S * p;
    if (rng) q += noise * Vec3(n01(*rng), n01(*rng), n01(*rng));
    out.push_back(q);
  }
  return out;
}

Sim3 RandomSim3(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  return Sim3(std::exp(u(rng)), SO3::Exp(3.0 * Vec3(u(rng), u(rng), u(rng))),
              20.0 * Vec3(u(rng), u(rng), u(rng)));
}

double Cost(const Sim3& S, const Points& src, const Points& dst) {
  double c = 0;
  for (size_t i = 0; i < src.size(); ++i) c += (dst[i] - S * src[i]).squaredNorm();
  return c;
}

TEST(AlignUmeyama, RecoversExactSim3) {
  std::mt19937 rng(41);
  for (int trial = 0; trial < 10; ++trial) {
    const Sim3 truth = RandomSim3(rng);
    const Points src = RandomPoints(rng, 30, 10.0);
    const Sim3 est = AlignUmeyama(src, Apply(truth, src), true);
    EXPECT_NEAR(est.scale(), truth.scale(), 1e-12);
    EXPECT_MATRIX_NEAR(est.rotation().matrix(), truth.rotation().matrix(), 1e-12);
    EXPECT_MATRIX_NEAR(est.translation(), truth.translation(), 1e-10);
  }
}

TEST(AlignUmeyama, RecoversSim3FromNoisyPoints) {
  std::mt19937 rng(42);
  const Sim3 truth = RandomSim3(rng);
  const Points src = RandomPoints(rng, 500, 10.0);
  const Points dst = Apply(truth, src, &rng, 1e-3);
  const Sim3 est = AlignUmeyama(src, dst, true);
  // Expected errors ~ noise / (sqrt(n) * extent): ~1e-5 (rotation, scale).
  EXPECT_NEAR(est.scale() / truth.scale(), 1.0, 1e-4);
  EXPECT_LT((est.rotation().inverse() * truth.rotation()).angle(), 1e-4);
  EXPECT_MATRIX_NEAR(est.translation(), truth.translation(), 1e-3);
  // It is the least-squares optimum: no better than the estimate, not even the truth.
  EXPECT_LE(Cost(est, src, dst), Cost(truth, src, dst));
  for (int k = 0; k < 7; ++k) {
    Sim3::Tangent d = Sim3::Tangent::Zero();
    d[k] = 1e-4;
    EXPECT_LT(Cost(est, src, dst), Cost(est * Sim3::Exp(d), src, dst));
    EXPECT_LT(Cost(est, src, dst), Cost(est * Sim3::Exp(-d), src, dst));
  }
}

TEST(AlignUmeyama, RigidWithoutScale) {
  std::mt19937 rng(43);
  const Sim3 rigid(1.0, RandomSim3(rng).rotation(), Vec3(1, -2, 3));
  const Points src = RandomPoints(rng, 20, 5.0);
  const Sim3 est = AlignUmeyama(src, Apply(rigid, src), false);
  EXPECT_EQ(est.scale(), 1.0);
  EXPECT_MATRIX_NEAR(est.matrix(), rigid.matrix(), 1e-10);
  // Without scale, a scaled target still yields scale 1 and the right rotation.
  const Sim3 scaled(3.0, rigid.rotation(), rigid.translation());
  const Sim3 est2 = AlignUmeyama(src, Apply(scaled, src), false);
  EXPECT_EQ(est2.scale(), 1.0);
  EXPECT_MATRIX_NEAR(est2.rotation().matrix(), rigid.rotation().matrix(), 1e-10);
}

TEST(AlignUmeyama, PlanarAndMinimalPoints) {
  std::mt19937 rng(44);
  const Sim3 truth = RandomSim3(rng);
  Points planar = RandomPoints(rng, 10, 5.0);
  for (Vec3& p : planar) p.z() = 0.0;
  EXPECT_MATRIX_NEAR(AlignUmeyama(planar, Apply(truth, planar), true).matrix(), truth.matrix(),
                     1e-10);
  const Points three = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 2, 0)};
  EXPECT_MATRIX_NEAR(AlignUmeyama(three, Apply(truth, three), true).matrix(), truth.matrix(),
                     1e-10);
}

TEST(AlignUmeyama, ReflectedTargetGivesProperRotation) {
  std::mt19937 rng(45);
  const Points src = RandomPoints(rng, 20, 5.0);
  Points mirrored = src;
  for (Vec3& p : mirrored) p.x() = -p.x();
  const Sim3 est = AlignUmeyama(src, mirrored, true);
  EXPECT_NEAR(est.rotation().matrix().determinant(), 1.0, 1e-12);
}

TEST(AlignUmeyama, RejectsBadInput) {
  const Points two = {Vec3(0, 0, 0), Vec3(1, 0, 0)};
  EXPECT_THROW(AlignUmeyama(two, two, true), InputError);
  const Points three = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  EXPECT_THROW(AlignUmeyama(three, two, true), InputError);
  const Points collinear = {Vec3(0, 0, 0), Vec3(1, 1, 1), Vec3(2, 2, 2), Vec3(5, 5, 5)};
  EXPECT_THROW(AlignUmeyama(collinear, collinear, true), InputError);
  const Points same(5, Vec3(100, 200, 300));
  EXPECT_THROW(AlignUmeyama(same, same, false), InputError);
  Points with_nan = three;
  with_nan[1].y() = std::nan("");
  EXPECT_THROW(AlignUmeyama(with_nan, three, true), InputError);
  // A target collapsed to a point leaves no rotation to estimate.
  EXPECT_THROW(AlignUmeyama(three, Points(3, Vec3(1, 2, 3)), true), InputError);
}

TEST(AlignPositionYaw, RecoversYawAndTranslation) {
  std::mt19937 rng(46);
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  for (int trial = 0; trial < 10; ++trial) {
    const SE3 truth(SO3::Exp(Vec3(0, 0, u(rng))), Vec3(u(rng), u(rng), u(rng)) * 10.0);
    const Points src = RandomPoints(rng, 50, 10.0);
    const SE3 est = AlignPositionYaw(src, Apply(Sim3(truth), src));
    EXPECT_MATRIX_NEAR(est.matrix(), truth.matrix(), 1e-10);
    // Noisy: still close; the rotation is exactly about z.
    const SE3 noisy = AlignPositionYaw(src, Apply(Sim3(truth), src, &rng, 1e-3));
    EXPECT_LT((noisy.rotation().inverse() * truth.rotation()).angle(), 1e-4);
    EXPECT_MATRIX_NEAR(noisy.translation(), truth.translation(), 1e-3);
    EXPECT_NEAR(noisy.rotation().matrix()(2, 2), 1.0, 1e-15);
    EXPECT_NEAR(noisy.quaternion().x(), 0.0, 1e-15);
    EXPECT_NEAR(noisy.quaternion().y(), 0.0, 1e-15);
  }
}

TEST(AlignPositionYaw, TwoPointsAndBadInput) {
  const SE3 truth(SO3::Exp(Vec3(0, 0, 2.0)), Vec3(1, 2, 3));
  const Points two = {Vec3(0, 0, 0), Vec3(1, 0, 5)};
  EXPECT_MATRIX_NEAR(AlignPositionYaw(two, Apply(Sim3(truth), two)).matrix(), truth.matrix(),
                     1e-12);
  EXPECT_THROW(AlignPositionYaw({Vec3(1, 2, 3)}, {Vec3(1, 2, 3)}), InputError);
  EXPECT_THROW(AlignPositionYaw(two, {Vec3(1, 2, 3)}), InputError);
  const Points vertical = {Vec3(100, 50, 0), Vec3(100, 50, 1), Vec3(100, 50, 7)};
  EXPECT_THROW(AlignPositionYaw(vertical, vertical), InputError);
}

}  // namespace
}  // namespace inspectmap
