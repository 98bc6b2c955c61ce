#include "geometry/triangulation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "support/test_support.h"

namespace inspectmap {
namespace {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;

Vec2 Project(const SE3& cam_from_world, const Vec3& p_world) {
  return (cam_from_world * p_world).hnormalized();
}

// A camera at `center` (world) looking roughly along world +z, slightly rotated.
SE3 CamFromWorld(const Vec3& center, const Vec3& rotvec) {
  const SE3 world_from_cam(SO3::Exp(rotvec), center);
  return world_from_cam.inverse();
}

TEST(Triangulation, RecoversKnownPoint) {
  std::mt19937 rng(51);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 50; ++i) {
    const SE3 c1 = CamFromWorld(Vec3(u(rng), u(rng), u(rng)), 0.1 * Vec3(u(rng), u(rng), u(rng)));
    const SE3 c2 = CamFromWorld(Vec3(u(rng) + 2.0, u(rng), u(rng)),
                                0.1 * Vec3(u(rng), u(rng), u(rng)));
    const Vec3 p(u(rng), u(rng), 8.0 + 3.0 * u(rng));
    const auto dlt = TriangulateDlt(c1, c2, Project(c1, p), Project(c2, p));
    const auto mid = TriangulateMidpoint(c1, c2, Project(c1, p), Project(c2, p));
    ASSERT_TRUE(dlt.has_value());
    ASSERT_TRUE(mid.has_value());
    EXPECT_MATRIX_NEAR(*dlt, p, 1e-9);
    EXPECT_MATRIX_NEAR(*mid, p, 1e-9);
  }
}

TEST(Triangulation, NoisyObservations) {
  const SE3 c1 = CamFromWorld(Vec3(0, 0, 0), Vec3(0, 0.05, 0));
  const SE3 c2 = CamFromWorld(Vec3(1, 0, 0), Vec3(0, -0.05, 0));
  const Vec3 p(0.5, 0.2, 5.0);
  const Vec2 noise(1e-4, -1e-4);  // ~0.05 px at f = 500
  const auto dlt = TriangulateDlt(c1, c2, Project(c1, p) + noise, Project(c2, p) - noise);
  const auto mid = TriangulateMidpoint(c1, c2, Project(c1, p) + noise, Project(c2, p) - noise);
  ASSERT_TRUE(dlt && mid);
  EXPECT_LT((*dlt - p).norm(), 0.01);
  EXPECT_LT((*mid - p).norm(), 0.01);
  EXPECT_LT((*dlt - *mid).norm(), 0.01);
}

TEST(Triangulation, CheiralityRejectsPointsBehind) {
  const SE3 c1 = CamFromWorld(Vec3(0, 0, 0), Vec3::Zero());
  const SE3 c2 = CamFromWorld(Vec3(1, 0, 0), Vec3::Zero());
  const Vec3 behind(0.3, 0.1, -4.0);  // behind both cameras, still projects
  EXPECT_FALSE(TriangulateDlt(c1, c2, Project(c1, behind), Project(c2, behind)));
  EXPECT_FALSE(TriangulateMidpoint(c1, c2, Project(c1, behind), Project(c2, behind)));
  // In front of camera 1 but behind camera 2 (camera 2 looks along -z).
  const SE3 c3 = CamFromWorld(Vec3(1, 0, 10), Vec3(0, M_PI, 0));
  const Vec3 between(0.5, 0.1, 12.0);
  EXPECT_LT((c3 * between).z(), 0.0);
  EXPECT_FALSE(TriangulateDlt(c1, c3, Project(c1, between), Project(c3, between)));
  EXPECT_FALSE(TriangulateMidpoint(c1, c3, Project(c1, between), Project(c3, between)));
  // min_depth: a point at depth 5 is rejected when 6 m are required.
  const Vec3 p(0.5, 0.0, 5.0);
  EXPECT_TRUE(TriangulateDlt(c1, c2, Project(c1, p), Project(c2, p), 4.0));
  EXPECT_FALSE(TriangulateDlt(c1, c2, Project(c1, p), Project(c2, p), 6.0));
  EXPECT_FALSE(TriangulateMidpoint(c1, c2, Project(c1, p), Project(c2, p), 6.0));
}

TEST(Triangulation, ParallelRaysAndZeroBaseline) {
  const SE3 c1 = CamFromWorld(Vec3(0, 0, 0), Vec3::Zero());
  const SE3 c2 = CamFromWorld(Vec3(1, 0, 0), Vec3::Zero());
  const Vec2 x(0.1, -0.2);
  EXPECT_FALSE(TriangulateDlt(c1, c2, x, x));  // point at infinity
  EXPECT_FALSE(TriangulateMidpoint(c1, c2, x, x));
  // Same centre, rotated camera: the rays only meet at the centre (depth 0).
  const SE3 c3 = CamFromWorld(Vec3(0, 0, 0), Vec3(0, 0.2, 0));
  const Vec3 p(0.3, 0.1, 5.0);
  EXPECT_FALSE(TriangulateDlt(c1, c3, Project(c1, p), Project(c3, p)));
  EXPECT_FALSE(TriangulateMidpoint(c1, c3, Project(c1, p), Project(c3, p)));
  EXPECT_FALSE(TriangulateDlt(c1, c2, Vec2(std::nan(""), 0), x));
}

TEST(Triangulation, Angle) {
  const SE3 c1 = CamFromWorld(Vec3(-1, 0, 0), Vec3::Zero());
  const SE3 c2 = CamFromWorld(Vec3(1, 0, 0), Vec3::Zero());
  EXPECT_NEAR(TriangulationAngle(c1, c2, Vec3(0, 0, 1)), M_PI / 2, 1e-12);
  EXPECT_NEAR(TriangulationAngle(c1, c2, Vec3(0, 0, std::sqrt(3.0))), M_PI / 3, 1e-12);
}

}  // namespace
}  // namespace inspectmap
