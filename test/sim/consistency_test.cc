// Physical consistency of the simulated sensors: noise-free IMU and wheel readings
// integrate back to the ground truth, depth back-projects onto the world's surfaces.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core.hpp>

#include "geometry/so3.h"
#include "io/dataset.h"
#include "io/image_io.h"
#include "sim/simulator.h"
#include "sim_test_util.h"
#include "support/test_support.h"

namespace inspectmap::sim {
namespace {

using inspectmap::test::TempDir;
using inspectmap::test::WriteText;

const Eigen::Vector3d kGravity(0, 0, -9.81);

// Classical RK4 on (R, v, p) with the IMU sample triplets (k, k+1, k+2) as the start,
// middle and end of a step of 2 / rate.
// At 1000 Hz the error is < 1e-6 m over 10 s; at 200 Hz it is reported only.
class ImuConsistency : public ::testing::TestWithParam<double> {};

TEST_P(ImuConsistency, NoiseFreeImuIntegratesToGroundTruth) {
  TempDir dir;
  ScenarioOptions o = test::SmallScenario("euroc", 10.0);
  o.noise_free = true;
  o.camera.stereo = false;
  o.camera.rate_hz = 1;
  o.imu.rate_hz = GetParam();
  Simulate(o, dir.path());
  const auto ds = OpenDataset(dir.path());
  const auto& imu = ds->imu();
  const Trajectory& gt = *ds->ground_truth();
  ASSERT_EQ(imu.size(), static_cast<size_t>(std::lround(10 * GetParam())) + 1);
  Eigen::Matrix3d R = gt.poses.front().world_from_body.rotation().matrix();
  Eigen::Vector3d v = *gt.poses.front().velocity_in_world,
                  p = gt.poses.front().world_from_body.translation();
  auto f = [](const Eigen::Matrix3d& r, const Eigen::Vector3d& w, const Eigen::Vector3d& a,
              Eigen::Matrix3d* dr, Eigen::Vector3d* dv) {
    *dr = r * Hat(w);
    *dv = r * a + kGravity;
  };
  double max_err = 0, max_rot = 0;
  size_t g = 0;
  for (size_t k = 0; k + 2 < imu.size(); k += 2) {
    const double h = static_cast<double>(imu[k + 2].t_ns - imu[k].t_ns) * 1e-9;
    Eigen::Matrix3d dr1, dr2, dr3, dr4;
    Eigen::Vector3d dv1, dv2, dv3, dv4;
    f(R, imu[k].gyro_rad_s, imu[k].accel_m_s2, &dr1, &dv1);
    const Eigen::Vector3d dp1 = v;
    f(R + 0.5 * h * dr1, imu[k + 1].gyro_rad_s, imu[k + 1].accel_m_s2, &dr2, &dv2);
    const Eigen::Vector3d dp2 = v + 0.5 * h * dv1;
    f(R + 0.5 * h * dr2, imu[k + 1].gyro_rad_s, imu[k + 1].accel_m_s2, &dr3, &dv3);
    const Eigen::Vector3d dp3 = v + 0.5 * h * dv2;
    f(R + h * dr3, imu[k + 2].gyro_rad_s, imu[k + 2].accel_m_s2, &dr4, &dv4);
    const Eigen::Vector3d dp4 = v + h * dv3;
    R += h / 6 * (dr1 + 2 * dr2 + 2 * dr3 + dr4);
    v += h / 6 * (dv1 + 2 * dv2 + 2 * dv3 + dv4);
    p += h / 6 * (dp1 + 2 * dp2 + 2 * dp3 + dp4);
    R = Eigen::Quaterniond(R).normalized().toRotationMatrix();
    const TimeNs t = imu[k + 2].t_ns;
    while (g < gt.size() && gt.poses[g].t_ns < t) ++g;
    if (g < gt.size() && gt.poses[g].t_ns == t) {
      max_err = std::max(max_err, (p - gt.poses[g].world_from_body.translation()).norm());
      max_rot =
          std::max(max_rot, (SO3(R).inverse() * gt.poses[g].world_from_body.rotation()).angle());
    }
  }
  if (GetParam() >= 1000) {
    EXPECT_LT(max_err, 1e-6) << "position error over 10 s [m]";
    EXPECT_LT(max_rot, 1e-8) << "rotation error over 10 s [rad]";
  } else {
    EXPECT_LT(max_err, 1e-3);
  }
  std::printf(
      "IMU consistency at %.0f Hz over 10 s: max position error %.3g m, rotation %.3g rad\n",
      GetParam(), max_err, max_rot);
}

INSTANTIATE_TEST_SUITE_P(Rates, ImuConsistency, ::testing::Values(200.0, 1000.0));

TEST(Consistency, NoiseFreeWheelsIntegrateToPlanarPath) {
  TempDir dir;
  ScenarioOptions o = test::SmallScenario("inspection", 0);
  o.noise_free = true;
  o.camera.stereo = false;
  o.camera.rate_hz = 1;
  o.trajectory.profile = "ground_robot";
  o.trajectory.start = {-2.5, 0, 0.3, 0};
  o.wheel.enabled = true;
  o.wheel.rate_hz = 1000;
  o.wheel.speed_quantum_rad_s = 0;
  Simulate(o, dir.path());
  const auto ds = OpenDataset(dir.path());
  const auto& wh = ds->wheel();
  const WheelCalibration& cal = *ds->rig().wheel;
  const Trajectory& gt = *ds->ground_truth();
  ASSERT_GT(wh.size(), 20000u);
  auto vw = [&](const WheelSample& s) {
    return Eigen::Vector2d(
        0.5 * (cal.radius_left_m * s.left + cal.radius_right_m * s.right),
        (cal.radius_right_m * s.right - cal.radius_left_m * s.left) / cal.baseline_m);
  };
  auto f = [](const Eigen::Vector3d& x, const Eigen::Vector2d& c) {
    return Eigen::Vector3d(c[0] * std::cos(x[2]), c[0] * std::sin(x[2]), c[1]);
  };
  const SE3& p0 = gt.poses.front().world_from_body;
  Eigen::Vector3d x(p0.translation().x(), p0.translation().y(), p0.rotation().Log().z());
  double max_err = 0;
  size_t g = 0;
  for (size_t k = 0; k + 2 < wh.size(); k += 2) {
    const double h = static_cast<double>(wh[k + 2].t_ns - wh[k].t_ns) * 1e-9;
    const Eigen::Vector3d k1 = f(x, vw(wh[k])), k2 = f(x + 0.5 * h * k1, vw(wh[k + 1]));
    const Eigen::Vector3d k3 = f(x + 0.5 * h * k2, vw(wh[k + 1])),
                          k4 = f(x + h * k3, vw(wh[k + 2]));
    x += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    const TimeNs t = wh[k + 2].t_ns;
    while (g < gt.size() && gt.poses[g].t_ns < t) ++g;
    if (g < gt.size() && gt.poses[g].t_ns == t)
      max_err = std::max(
          max_err, (x.head<2>() - gt.poses[g].world_from_body.translation().head<2>()).norm());
  }
  EXPECT_LT(max_err, 1e-6) << "planar position error [m]";
  std::printf("wheel consistency over %.1f s: max planar error %.3g m\n", gt.duration_s(), max_err);
}

// A closed box room: every back-projected depth pixel lies on one of its six walls.
TEST(Consistency, DepthLiesOnSurfaces) {
  TempDir dir;
  WriteText(dir / "room.yaml",
            "primitives:\n  - {type: box, center: [0, 0, 1.5], size: [6, 4, 3], texture: {type: "
            "bricks}}\n");
  for (bool noise_free : {true, false}) {
    const auto out = dir / (noise_free ? "clean" : "noisy");
    ScenarioOptions o = test::SmallScenario("inspection", 2.0);
    o.world = (dir / "room.yaml").string();
    o.noise_free = noise_free;
    o.camera.stereo = false;
    o.depth.enabled = true;
    o.trajectory.waypoints = {-1, -1,  1.2, 30,  0,   -0.5, 1.4, 60,
                              1,  0.5, 1.6, 120, 1.5, 1,    1.5, 180};
    Simulate(o, out);
    const auto ds = OpenDataset(out);
    ASSERT_TRUE(ds->depth());
    const CameraCalibration& cam = ds->rig().cameras[0];
    double max_dist = 0, sum_ratio2 = 0;
    int64_t valid = 0, total = 0;
    for (const ImageRecord& r : ds->depth()->records) {
      const cv::Mat d = LoadDepthMetres(r.path, ds->rig().depth->depth_factor);
      const SE3 world_from_cam = *ds->ground_truth()->PoseAt(r.t_ns) * cam.body_from_camera;
      for (int y = 0; y < d.rows; ++y)
        for (int x = 0; x < d.cols; ++x) {
          ++total;
          const double z = d.at<float>(y, x);
          if (z <= 0) continue;
          ++valid;
          const Eigen::Vector3d pw =
              world_from_cam * (cam.camera->Unproject(Eigen::Vector2d(x, y)) * z);
          const double dist = std::min(
              {3 - std::abs(pw.x()), 2 - std::abs(pw.y()), std::abs(pw.z()), std::abs(3 - pw.z())});
          max_dist = std::max(max_dist, std::abs(dist));
          // Along the ray the error is the depth error scaled by |ray| / (n . ray).
          sum_ratio2 += std::pow(dist / (o.depth.noise_coefficient * z * z), 2);
        }
    }
    EXPECT_GT(valid, total * 8 / 10);
    if (noise_free) {
      EXPECT_LT(max_dist, 2e-4) << "quantisation is 1/5000 m";
      std::printf("depth consistency (noise-free): max distance to the walls %.3g m\n", max_dist);
    } else {
      const double rms_ratio = std::sqrt(sum_ratio2 / valid);
      EXPECT_GT(rms_ratio, 0.2);  // noise present, of the modelled size (<= 1 sigma
      EXPECT_LT(rms_ratio, 1.5);  // perpendicular to the wall)
      std::printf("depth consistency (noisy): rms distance / (k z^2) = %.3f\n", rms_ratio);
    }
  }
}

}  // namespace
}  // namespace inspectmap::sim
