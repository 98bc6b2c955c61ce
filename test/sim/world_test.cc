// Worlds, textures, rendering and motions of the simulator.
#include "sim/world.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <opencv2/imgcodecs.hpp>

#include "io/trajectory.h"
#include "sim/motion.h"
#include "sim/render.h"
#include "sim/simulator.h"
#include "sim_test_util.h"
#include "support/test_support.h"
#include "util/error.h"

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
                        {"office_desk", {0, -0.6, 1.4}, 90},
                        {"hall", {0, 0, 0.9}, 135},
                        {"office_loop", {-6, -5.5, 0.9}, 0}};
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

// Sum of squared central-difference gradients of the grey image (interior pixels).
double GradientEnergy(const Frame& f) {
  double e = 0;
  for (int y = 1; y + 1 < f.height; ++y)
    for (int x = 1; x + 1 < f.width; ++x) {
      const double gx = 0.5 * (f.Gray(x + 1, y) - f.Gray(x - 1, y));
      const double gy = 0.5 * (f.Gray(x, y + 1) - f.Gray(x, y - 1));
      e += gx * gx + gy * gy;
    }
  return e;
}

TEST(Render, MotionBlurSmoothsMovingAndKeepsStatic) {
  const World world = LoadWorld(test::WorldPath("vicon_room"));
  RenderOptions ro;
  const auto camera = MakeCameraModel(CameraModelType::kPinhole, 160, 120, 100, 100, 79.5, 59.5);
  const CameraRays rays = MakeCameraRays(*camera, ro);
  Eigen::Matrix3d r;  // camera z along world x, y down
  r.col(2) = Eigen::Vector3d(1, 0, 0);
  r.col(1) = Eigen::Vector3d(0, 0, -1);
  r.col(0) = r.col(1).cross(r.col(2));
  const SE3 pose(SO3(r), Eigen::Vector3d(-1.5, 0, 1.3));
  Frame sharp, still, moving;
  RenderFrame(world, rays, pose, 1.0, ro, false, 0, true, &sharp);
  // Static: 8 copies of the same pose give exactly the same image and depth (the
  // average is summed in double).
  RenderFrame(world, rays, std::vector<SE3>(8, pose), 1.0, ro, false, 0, true, &still);
  EXPECT_EQ(sharp.rgb, still.rgb);
  EXPECT_EQ(sharp.depth_m, still.depth_m);
  EXPECT_NEAR(GradientEnergy(still), GradientEnergy(sharp), 1e-3 * GradientEnergy(sharp));
  // Moving: 3 deg of yaw across the exposure (~5 px at f = 100 px), 8 sub-frame
  // poses: the gradient energy drops clearly.
  std::vector<SE3> sweep;
  for (int i = 0; i < 8; ++i) {
    const double a = (i / 7.0 - 0.5) * 3.0 * M_PI / 180;
    const Eigen::Matrix3d rz = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    sweep.push_back(SE3(SO3(rz * r), pose.translation()));
  }
  RenderFrame(world, rays, sweep, 1.0, ro, false, 0, false, &moving);
  const double ratio = GradientEnergy(moving) / GradientEnergy(sharp);
  std::printf("gradient energy blurred / sharp = %.3f\n", ratio);
  EXPECT_LT(ratio, 0.7);
  EXPECT_GT(ratio, 0.05);
  EXPECT_THROW(RenderFrame(world, rays, std::vector<SE3>{}, 1.0, ro, false, 0, false, &moving),
               UsageError);
}

TEST(Render, MotionBlurOptionInSimulate) {
  // The scenario option: a fast yaw (45 -> 135 deg in ~0.5 s) is blurrier with the
  // exposure averaged, a hover (the same waypoint twice) is not.
  inspectmap::test::TempDir dir;
  ScenarioOptions o = test::SmallScenario("euroc", 0);
  o.noise_free = true;
  o.camera.width = 160;
  o.camera.height = 120;
  o.camera.intrinsics = {100, 100, 79.5, 59.5};
  o.camera.rate_hz = 10;
  o.camera.stereo = false;
  o.imu.enabled = false;
  o.render.exposure_amplitude = 0;
  // The middle frame's gradient energy, blurred / sharp, and the changed pixel fraction.
  double changed = 0;
  const auto blur_ratio = [&](const std::string& name, const std::vector<double>& waypoints) {
    o.trajectory.waypoints = waypoints;
    o.camera.motion_blur_samples = 1;
    Simulate(o, dir / (name + "_sharp"));
    o.camera.motion_blur_samples = 8;
    o.camera.exposure_time_s = 0.02;
    Simulate(o, dir / (name + "_blur"));
    double e[2];
    cv::Mat images[2];
    for (int k = 0; k < 2; ++k) {
      std::vector<std::filesystem::path> files;
      for (const auto& f : std::filesystem::directory_iterator(
               dir / (name + (k ? "_blur" : "_sharp")) / "mav0/cam0/data"))
        files.push_back(f.path());
      std::sort(files.begin(), files.end());
      const cv::Mat g = cv::imread(files.at(files.size() / 2).string(), cv::IMREAD_GRAYSCALE);
      images[k] = g;
      Frame f;
      f.width = g.cols;
      f.height = g.rows;
      f.rgb.resize(3 * g.total());
      for (size_t i = 0; i < g.total(); ++i)
        f.rgb[3 * i] = f.rgb[3 * i + 1] = f.rgb[3 * i + 2] = g.data[i];
      e[k] = GradientEnergy(f);
    }
    changed = cv::countNonZero(images[0] != images[1]) / static_cast<double>(images[0].total());
    return e[1] / e[0];
  };
  // Hover: the sub-frame poses differ only by spline rounding (~1e-16), which moves a
  // few rays that graze an edge (28 of 19200 pixels here; with the default corner
  // pattern, whose rays with cx = 79.5 run exactly through the optical axis and pixel
  // grid lines, they move the gradient energy by 1.0 %).
  const double hover = blur_ratio("hover", {-2, -2, 1.2, 45, -2, -2, 1.2, 45});
  const double hover_changed = changed;
  const double yaw = blur_ratio("yaw", {-2, -2, 1.2, 45, -2, -2, 1.2, 135});
  std::printf(
      "Simulate blur/sharp gradient energy: hover %.4f (%.4f of pixels changed), fast "
      "yaw %.3f (%.3f changed)\n",
      hover, hover_changed, yaw, changed);
  EXPECT_NEAR(hover, 1.0, 0.02);
  EXPECT_LT(hover_changed, 0.005);
  EXPECT_LT(yaw, 0.8);
  EXPECT_GT(changed, 0.5);
  o.camera.exposure_time_s = 0.1;  // = the 10 Hz frame period
  EXPECT_THROW(o.Check(), InputError);
}

TEST(Texture, ImageFileTiledOnAQuad) {
  inspectmap::test::TempDir dir;
  // 32 x 16 image of 4 x 2 blocks of 8 x 8 pixels: top row red, green, blue, white;
  // bottom row grey levels 40, 90, 140, 190.
  cv::Mat img(16, 32, CV_8UC3);
  const cv::Vec3b top[4] = {{0, 0, 255}, {0, 255, 0}, {255, 0, 0}, {255, 255, 255}};
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 32; ++x)
      img.at<cv::Vec3b>(y, x) =
          y < 8 ? top[x / 8] : cv::Vec3b::all(static_cast<uint8_t>(40 + 50 * (x / 8)));
  std::filesystem::create_directories(dir / "textures");
  ASSERT_TRUE(cv::imwrite((dir / "textures/t.png").string(), img));
  // A 4 x 2 m wall at x = 2 facing the camera, tiles of 2 x 1 m (0.5 m blocks), 2 x 2 tiles.
  const World world = ParseWorld(
      "ambient: 1\nprimitives:\n"
      "  - {type: quad, origin: [2, 2, -1], u: [0, -4, 0], v: [0, 0, 2],\n"
      "     texture: {type: image, file: textures/t.png, scale: 2, detail: 0}}\n",
      (dir / "world.yaml").string());
  ASSERT_EQ(world.asset_files.size(), 1u);
  const Texture& t = world.primitives()[0].texture;
  const auto linear = [](int dn) { return static_cast<float>(std::pow(dn / 255.0, 2.2)); };
  // Block centres: u = 0.25 + 0.5 x, v (up) = 0.75 top row, 0.25 bottom row; tiled by 2 m.
  for (double tile_u : {0.0, 2.0, -2.0})
    for (double tile_v : {0.0, 1.0}) {
      EXPECT_LT((t.Evaluate(tile_u + 0.25, tile_v + 0.75) - Eigen::Vector3f(1, 0, 0)).norm(), 1e-6);
      EXPECT_LT((t.Evaluate(tile_u + 1.75, tile_v + 0.75) - Eigen::Vector3f(1, 1, 1)).norm(), 1e-6);
      EXPECT_NEAR(t.Evaluate(tile_u + 1.25, tile_v + 0.25).x(), linear(140), 1e-6);
    }
  // On a block edge (between image pixels 7 and 8): the bilinear mean.
  EXPECT_NEAR(t.Evaluate(0.5, 0.25).y(), 0.5 * (linear(40) + linear(90)), 1e-6);
  // Rendered (noise-free, no vignetting, gain 1, gamma 2.2): the image's own values.
  RenderOptions ro;
  ro.pattern = "grid";
  ro.supersampling = 1;
  ro.vignetting = 0;
  const auto camera = MakeCameraModel(CameraModelType::kPinhole, 80, 40, 40, 40, 39.5, 19.5);
  const CameraRays rays = MakeCameraRays(*camera, ro);
  Eigen::Matrix3d r;
  r.col(2) = Eigen::Vector3d(1, 0, 0);
  r.col(1) = Eigen::Vector3d(0, 0, -1);
  r.col(0) = r.col(1).cross(r.col(2));
  Frame f;
  RenderFrame(world, rays, SE3(SO3(r), Eigen::Vector3d(0, 0, 0)), 1.0, ro, false, 0, false, &f);
  // At 2 m and f = 40 px, 20 px a metre: pixel x sees u = (x + 0.5) / 20, pixel y sees
  // z = (19.5 - y) / 20 (v = z + 1). Pixel (4, 2): the red block of the upper tile;
  // pixel (24, 14): its bottom-row block 2 (grey 140).
  const uint8_t* p = &f.rgb[3 * (2 * 80 + 4)];
  EXPECT_NEAR(p[0], 255, 1);
  EXPECT_NEAR(p[1], 0, 1);
  EXPECT_NEAR(p[2], 0, 1);
  EXPECT_NEAR(f.Gray(24, 14), 140, 1);
  EXPECT_NEAR(f.Gray(24 + 40, 14 + 20), 140, 1);  // the same block one tile further
  // Bad input: missing image, 'file' on another type, image without a file.
  try {
    ParseWorld(
        "primitives:\n  - {type: box, center: [0, 0, 0], size: [1, 1, 1],\n"
        "     texture: {type: image, file: missing.png}}\n",
        (dir / "world.yaml").string());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), (dir / "missing.png").string());
    EXPECT_NE(std::string(e.what()).find("does not exist"), std::string::npos);
  }
  EXPECT_THROW(ParseWorld("primitives:\n  - {type: box, center: [0, 0, 0], size: [1, 1, 1],\n"
                          "     texture: {type: bricks, file: t.png}}\n",
                          "w.yaml"),
               InputError);
  EXPECT_THROW(ParseWorld("primitives:\n  - {type: box, center: [0, 0, 0], size: [1, 1, 1],\n"
                          "     texture: {type: image}}\n",
                          "w.yaml"),
               InputError);
}

// The motion's velocity, acceleration and body rate at t against central differences
// of its poses and velocities.
void ExpectExactDerivatives(const Motion& m, double t, double accel_tol = 1e-6) {
  const double h = 1e-5;
  const MotionState s = m.At(t), a = m.At(t - h), b = m.At(t + h);
  EXPECT_MATRIX_NEAR(s.velocity_world,
                     (b.world_from_body.translation() - a.world_from_body.translation()) / (2 * h), 1e-7);
  EXPECT_MATRIX_NEAR(s.accel_world, (b.velocity_world - a.velocity_world) / (2 * h), accel_tol);
  const Eigen::Vector3d omega =
      (a.world_from_body.rotation().inverse() * b.world_from_body.rotation()).Log() / (2 * h);
  EXPECT_MATRIX_NEAR(s.omega_body, omega, 1e-7);
}

TEST(Motion, SplineDerivativesAreExact) {
  TrajectoryOptions o;
  o.profile = "handheld";
  const auto m = MakeMotion(o, 0, 3);
  for (double t : {1.0, 2.3, 4.7, 7.9}) ExpectExactDerivatives(*m, t);
}

TEST(Motion, UnicycleIsPlanarAndConsistent) {
  TrajectoryOptions o;
  o.profile = "ground_robot";
  const auto m = MakeMotion(o, 0, 1);
  for (double t : {0.5, 3.0, 9.2, 11.0, 14.5, 20.0}) {
    ExpectExactDerivatives(*m, t);
    const MotionState s = m->At(t);
    EXPECT_DOUBLE_EQ(s.world_from_body.translation().z(), 0.3);
    // Non-holonomic: the velocity is along body x.
    const Eigen::Vector3d vb = s.world_from_body.rotation().inverse() * s.velocity_world;
    EXPECT_NEAR(vb.y(), 0, 1e-12);
  }
  // The default drive: 8 s at 0.6 m/s, a 180 deg turn in place, 8 s back.
  const MotionState end = m->At(m->duration());
  EXPECT_LT(end.world_from_body.translation().head<2>().norm(), 0.1);
}

// Floor bumps: the body rides on the surface with exact derivatives (the IMU stays
// exact), its z axis along the surface normal, its velocity along body x, and the wheels
// read the speed along the surface. An oblique strip exercises pitch and roll together.
TEST(Motion, FloorBumpsAreRiddenWithExactDerivatives) {
  TrajectoryOptions o;
  o.profile = "ground_robot";
  o.bumps = {1.5, 0, 0, 0.3, 0.02,    // across the default drive's path at x = 1.5 m
             3.0, 0.0, 30, 0.4, 0.03};  // an oblique one at x = 3 m
  const auto m = MakeMotion(o, 0, 1);
  TrajectoryOptions flat_floor;
  flat_floor.profile = o.profile;
  const auto flat = MakeMotion(flat_floor, 0, 1);
  double max_z = 0, max_roll = 0;
  for (double t = 0.5; t < 8.0; t += 0.0173) {
    ExpectExactDerivatives(*m, t, 2e-6);
    const MotionState s = m->At(t);
    const Eigen::Vector3d vb = s.world_from_body.rotation().inverse() * s.velocity_world;
    EXPECT_NEAR(vb.y(), 0, 1e-12);
    EXPECT_NEAR(vb.z(), 0, 1e-12);
    double v, w, v_flat, w_flat;
    m->Unicycle(t, &v, &w);
    flat->Unicycle(t, &v_flat, &w_flat);
    EXPECT_NEAR(v, s.velocity_world.norm(), 1e-12);
    EXPECT_EQ(w, w_flat);
    // The horizontal motion is the flat floor's.
    EXPECT_MATRIX_NEAR(s.world_from_body.translation().head<2>(), flat->At(t).world_from_body.translation().head<2>(),
                       1e-12);
    max_z = std::max(max_z, s.world_from_body.translation().z() - 0.3);
    max_roll = std::max(max_roll, std::abs(s.world_from_body.rotation().matrix()(1, 2)));
  }
  EXPECT_NEAR(max_z, 0.03, 1e-3);
  EXPECT_GT(max_roll, 0.01);
  // Bad bump lists: one line naming the key.
  o.bumps = {1, 0, 0, 0.3};
  EXPECT_THROW(MakeMotion(o, 0, 1), InputError);
  o.bumps = {1, 0, 0, 0.1, 0.2};  // a wall, not a bump
  EXPECT_THROW(MakeMotion(o, 0, 1), InputError);
  o.profile = "mav";
  o.bumps = {1, 0, 0, 0.3, 0.01};
  EXPECT_THROW(MakeMotion(o, 0, 1), InputError);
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

// A hand-held replay whose ground truth repeats stamps (TUM fr2/desk): accepted, the
// repeats averaged by the spline fit, and the motion within millimetres of the real one.
TEST(Motion, ReplayAcceptsRepeatedStampsAndFollowsTheRealCamera) {
  IM_REQUIRE_SHARED_DATA("tum/groundtruth/rgbd_dataset_freiburg2_desk.txt");
  TrajectoryOptions o;
  o.profile = "replay";
  o.replay_file = (inspectmap::test::SharedDataDir() / "tum/groundtruth/rgbd_dataset_freiburg2_desk.txt").string();
  o.replay_start_s = 0;
  const auto m = MakeMotion(o, 10, 1);
  TrajectoryReadOptions ro;
  ro.require_monotonic = false;
  const Trajectory gt = ReadTrajectory(o.replay_file, ro);
  double sum = 0;
  int n = 0;
  for (const TrajectoryPose& p : gt.poses) {
    const double t = static_cast<double>(p.t_ns - gt.start_ns()) * 1e-9;
    if (t > 10) break;
    sum += (m->At(t).world_from_body.translation() - p.world_from_body.translation()).squaredNorm();
    ++n;
  }
  ASSERT_GT(n, 500);
  EXPECT_LT(std::sqrt(sum / n), 0.005);
}

// A real ground robot's motion (TUM fr2/pioneer_360: the Kinect's ground truth, its
// optical axis the heading) driven through a differential drive: planar, non-holonomic,
// and within a few centimetres of the real path (the unicycle integral's drift).
TEST(Motion, GroundReplayFollowsTheRealPioneer) {
  IM_REQUIRE_SHARED_DATA("tum/groundtruth/rgbd_dataset_freiburg2_pioneer_360.txt");
  TrajectoryOptions o;
  o.profile = "ground_replay";
  o.replay_file =
      (inspectmap::test::SharedDataDir() / "tum/groundtruth/rgbd_dataset_freiburg2_pioneer_360.txt").string();
  o.replay_forward_axis = "z";
  o.replay_knot_s = 0.1;
  o.replay_smoothing = 0.01;
  o.drive_knot_s = 0.1;
  const auto m = MakeMotion(o, 0, 1);
  EXPECT_GT(m->duration(), 70);  // the file spans 72.7 s
  TrajectoryReadOptions ro;
  ro.require_monotonic = false;  // the file repeats three stamps
  const Trajectory gt = ReadTrajectory(o.replay_file, ro);
  double sum = 0, worst = 0;
  int n = 0;
  for (size_t i = 0; i < gt.poses.size(); i += 20) {
    const TrajectoryPose& p = gt.poses[i];
    const double t = static_cast<double>(p.t_ns - gt.start_ns()) * 1e-9;
    if (t > m->duration()) break;
    const MotionState s = m->At(t);
    EXPECT_DOUBLE_EQ(s.world_from_body.translation().z(), 0.3);
    const Eigen::Vector3d vb = s.world_from_body.rotation().inverse() * s.velocity_world;
    EXPECT_NEAR(vb.y(), 0, 1e-9);  // non-holonomic
    const double d = (s.world_from_body.translation() - p.world_from_body.translation()).head<2>().norm();
    sum += d * d;
    worst = std::max(worst, d);
    ++n;
  }
  std::printf("ground replay of pioneer_360: %d poses, path error rms %.3f m, max %.3f m\n", n, std::sqrt(sum / n),
              worst);
  EXPECT_LT(std::sqrt(sum / n), 0.07);  // measured 0.048 m
  EXPECT_LT(worst, 0.15);               // measured 0.089 m
  // A forward axis that points at the floor is one clear error.
  o.replay_forward_axis = "x";  // the Kinect's x axis is horizontal too: accepted
  EXPECT_NO_THROW(MakeMotion(o, 5, 1));
  o.replay_forward_axis = "y";
  EXPECT_THROW(MakeMotion(o, 5, 1), InputError);
}

}  // namespace
}  // namespace inspectmap::sim
