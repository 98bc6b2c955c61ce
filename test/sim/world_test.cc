// Worlds, textures, rendering and motions of the simulator.
#include "sim/world.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>

#include "io/trajectory.h"
#include "sim/motion.h"
#include "sim/render.h"
#include "sim_test_util.h"
#include "support/test_support.h"

namespace inspectmap::sim {
namespace {

TEST(World, PrimitiveIntersections) {
  Primitive quad;
  quad.type = PrimitiveType::kQuad;
  quad.origin = {0, 0, 2};
  quad.u = {1, 0, 0};
  quad.v = {0, 2, 0};
  World w;
  w.Add(quad);
  Primitive box;
  box.type = PrimitiveType::kBox;
  box.origin = {0, 0, 0};
  box.half = {5, 5, 5};
  w.Add(box);
  Primitive cyl;
  cyl.type = PrimitiveType::kCylinder;
  cyl.origin = {3, 0, -1};
  cyl.u = {0, 0, 1};
  cyl.length = 2;
  cyl.radius = 0.5;
  w.Add(cyl);
  w.Build();
  Hit hit;
  // Up through the quad.
  ASSERT_TRUE(w.Intersect({0.5, 1.0, 0}, {0, 0, 1}, 1e-6, 100, &hit));
  EXPECT_NEAR(hit.t, 2.0, 1e-12);
  EXPECT_EQ(hit.primitive, 0);
  EXPECT_NEAR(hit.u, 0.5, 1e-12);
  EXPECT_NEAR(hit.v, 1.0, 1e-12);
  EXPECT_NEAR(hit.normal.z(), -1.0, 1e-12);
  // Inside the box (a room): the far wall.
  ASSERT_TRUE(w.Intersect({0, 0, 0}, {-1, 0, 0}, 1e-6, 100, &hit));
  EXPECT_NEAR(hit.t, 5.0, 1e-12);
  EXPECT_EQ(hit.primitive, 1);
  EXPECT_NEAR(hit.normal.x(), 1.0, 1e-12);
  // The cylinder side at x = 2.5.
  ASSERT_TRUE(w.Intersect({0, 0, 0}, {1, 0, 0}, 1e-6, 100, &hit));
  EXPECT_NEAR(hit.t, 2.5, 1e-12);
  EXPECT_EQ(hit.primitive, 2);
  // Above the cylinder's top: the box wall.
  ASSERT_TRUE(w.Intersect({0, 0, 1.5}, {1, 0, 0}, 1e-6, 100, &hit));
  EXPECT_NEAR(hit.t, 5.0, 1e-12);
}

TEST(World, YamlErrorsNameTheLine) {
  try {
    ParseWorld(
        "primitives:\n  - type: box\n    center: [0, 0, 0]\n    size: [1, 1, 1]\n    colour: 3\n",
        "w.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 5);
    EXPECT_NE(std::string(e.what()).find("colour"), std::string::npos);
  }
  EXPECT_THROW(ParseWorld("primitives:\n  - {type: sphere}\n", "w.yaml"), InputError);
  EXPECT_THROW(
      ParseWorld("primitives:\n  - {type: quad, origin: [0,0,0], u: [1,0,0], v: [1,1,0]}\n", "w"),
      InputError);
  EXPECT_THROW(ParseWorld("primitives:\n  - {type: quad, origin: [0,0,0], u: [1,0,0], v: [0,1,0], "
                          "texture: {type: x}}\n",
                          "w"),
               InputError);
}

TEST(World, RepeatCopiesWithNewSeeds) {
  const World w = ParseWorld(
      "primitives:\n  - {type: box, center: [0,0,0], size: [1,1,1], repeat: {count: 3, step: "
      "[2,0,0]}}\n",
      "w");
  ASSERT_EQ(w.primitives().size(), 3u);
  EXPECT_DOUBLE_EQ(w.primitives()[2].origin.x(), 4.0);
  EXPECT_NE(w.primitives()[1].texture.seed, w.primitives()[2].texture.seed);
}

struct View {
  const char* world;
  Eigen::Vector3d position;
  double yaw_deg;
};

// Each shipped world, seen from inside: no large textureless areas (fraction of 8x8
// patches with grey-level std < 1.5 DN), and a noise-free image is thread-count invariant.
TEST(World, ShippedWorldsAreTextured) {
  const View views[] = {{"corridor", {5, 0, 1.2}, 0},
                        {"vicon_room", {-2, -2, 1.2}, 45},
                        {"machine_hall", {0, -8, 2}, 90},
                        {"office_desk", {0, -0.6, 1.4}, 90}};
  RenderOptions ro;
  ro.supersampling = 1;
  const auto camera = MakeCameraModel(CameraModelType::kPinhole, 160, 120, 100, 100, 79.5, 59.5);
  const CameraRays rays = MakeCameraRays(*camera, ro);
  for (const View& v : views) {
    const World world = LoadWorld(test::WorldPath(v.world));
    EXPECT_GE(world.primitives().size(), 20u) << v.world;
    const double yaw = v.yaw_deg * M_PI / 180;
    Eigen::Matrix3d r;  // camera z forward along yaw, y down
    r.col(2) = Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0);
    r.col(1) = Eigen::Vector3d(0, 0, -1);
    r.col(0) = r.col(1).cross(r.col(2));
    const SE3 pose(SO3(r), v.position);
    Frame a, b;
    {
      tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
      RenderFrame(world, rays, pose, 1.0, ro, true, 7, true, &a);
    }
    RenderFrame(world, rays, pose, 1.0, ro, true, 7, true, &b);
    EXPECT_EQ(a.rgb, b.rgb) << v.world;
    int flat = 0, total = 0, holes = 0;
    RenderFrame(world, rays, pose, 1.0, ro, false, 0, false, &b);
    for (int y0 = 0; y0 + 8 <= 120; y0 += 8)
      for (int x0 = 0; x0 + 8 <= 160; x0 += 8) {
        double s = 0, s2 = 0;
        for (int y = y0; y < y0 + 8; ++y)
          for (int x = x0; x < x0 + 8; ++x) {
            s += b.Gray(x, y);
            s2 += b.Gray(x, y) * b.Gray(x, y);
          }
        const double var = s2 / 64 - (s / 64) * (s / 64);
        flat += var < 1.5 * 1.5;
        ++total;
      }
    for (float z : a.depth_m) holes += z <= 0;
    EXPECT_LT(flat, total / 5) << v.world << ": " << flat << " of " << total << " patches flat";
    EXPECT_EQ(holes, 0) << v.world << " is not closed";
  }
}

TEST(Motion, SplineDerivativesAreExact) {
  TrajectoryOptions o;
  o.profile = "handheld";
  const auto m = MakeMotion(o, 0, 3);
  const double h = 1e-5;
  for (double t : {1.0, 2.3, 4.7, 7.9}) {
    const MotionState s = m->At(t), a = m->At(t - h), b = m->At(t + h);
    EXPECT_MATRIX_NEAR(
        s.velocity_world,
        (b.world_from_body.translation() - a.world_from_body.translation()) / (2 * h), 1e-7);
    EXPECT_MATRIX_NEAR(s.accel_world, (b.velocity_world - a.velocity_world) / (2 * h), 1e-6);
    const Eigen::Vector3d omega =
        (a.world_from_body.rotation().inverse() * b.world_from_body.rotation()).Log() / (2 * h);
    EXPECT_MATRIX_NEAR(s.omega_body, omega, 1e-7);
  }
}

TEST(Motion, UnicycleIsPlanarAndConsistent) {
  TrajectoryOptions o;
  o.profile = "ground_robot";
  const auto m = MakeMotion(o, 0, 1);
  const double h = 1e-5;
  for (double t : {0.5, 3.0, 9.2, 11.0, 14.5, 20.0}) {
    const MotionState s = m->At(t), a = m->At(t - h), b = m->At(t + h);
    EXPECT_MATRIX_NEAR(
        s.velocity_world,
        (b.world_from_body.translation() - a.world_from_body.translation()) / (2 * h), 1e-7);
    EXPECT_MATRIX_NEAR(s.accel_world, (b.velocity_world - a.velocity_world) / (2 * h), 1e-6);
    const Eigen::Vector3d omega =
        (a.world_from_body.rotation().inverse() * b.world_from_body.rotation()).Log() / (2 * h);
    EXPECT_MATRIX_NEAR(s.omega_body, omega, 1e-7);
    EXPECT_DOUBLE_EQ(s.world_from_body.translation().z(), 0.3);
    // Non-holonomic: the velocity is along body x.
    const Eigen::Vector3d vb = s.world_from_body.rotation().inverse() * s.velocity_world;
    EXPECT_NEAR(vb.y(), 0, 1e-12);
  }
  // The default drive: 8 s at 0.6 m/s, a 180 deg turn in place, 8 s back.
  const MotionState end = m->At(m->duration());
  EXPECT_LT(end.world_from_body.translation().head<2>().norm(), 0.1);
}

TEST(Motion, ReplayFitsRealTrajectory) {
  IM_REQUIRE_SHARED_DATA("euroc/groundtruth/V1_01_easy.txt");
  TrajectoryOptions o;
  o.profile = "replay";
  o.replay_file = (inspectmap::test::SharedDataDir() / "euroc/groundtruth/V1_01_easy.txt").string();
  const auto m = MakeMotion(o, 20, 1);
  const Trajectory gt = ReadTrajectory(o.replay_file);
  double sum = 0, rot = 0;
  int n = 0;
  for (const TrajectoryPose& p : gt.poses) {
    const double t = static_cast<double>(p.t_ns - gt.start_ns()) * 1e-9;
    if (t < 0.5 || t > 19.5) continue;
    const MotionState s = m->At(t);
    sum += (s.world_from_body.translation() - p.world_from_body.translation()).squaredNorm();
    rot +=
        (s.world_from_body.rotation().inverse() * p.world_from_body.rotation()).Log().squaredNorm();
    ++n;
  }
  EXPECT_LT(std::sqrt(sum / n), 0.005);  // [m]
  EXPECT_LT(std::sqrt(rot / n), 0.01);   // [rad]
}

}  // namespace
}  // namespace inspectmap::sim
