// IMU preintegration validated on real EuRoC V1_02_medium IMU with its ground-truth
// states (pose, velocity, biases): predict the state at the end of 0.5, 1 and 2 s
// windows from the ground-truth start state and compare with the ground truth.
// The figures printed here are the ones in docs/inertial.md.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "inertial/imu_preintegration.h"
#include "io/dataset.h"
#include "io/trajectory.h"
#include "support/test_support.h"

namespace inspectmap {
namespace {

constexpr char kSlice[] = "euroc/V1_02_medium_imu_gt_slice";

double Quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double pos = q * (v.size() - 1);
  const size_t k = static_cast<size_t>(pos);
  const double f = pos - k;
  return k + 1 < v.size() ? (1 - f) * v[k] + f * v[k + 1] : v[k];
}

struct WindowStats {
  double length_s = 0;
  int windows = 0;
  double pos_median = 0, pos_p95 = 0, vel_median = 0, vel_p95 = 0, rot_median_deg = 0,
         rot_p95_deg = 0, nees_mean = 0, nees_median = 0;
};

// `noise_scale` multiplies every noise density of the data set's IMU calibration.
WindowStats Evaluate(const Dataset& dataset, double length_s, const std::string& integration,
                     double noise_scale = 1.0) {
  const Trajectory& gt = *dataset.ground_truth();
  const auto& imu = dataset.imu();
  ImuPreintegratorOptions options;
  options.integration = integration;
  options.noise = dataset.rig().imu ? dataset.rig().imu->noise : ImuNoise{};
  options.noise.gyro_noise_density *= noise_scale;
  options.noise.accel_noise_density *= noise_scale;
  options.noise.gyro_random_walk *= noise_scale;
  options.noise.accel_random_walk *= noise_scale;
  ImuPreintegrator pre(options);
  const Eigen::Vector3d gravity(0, 0, -9.81);
  const TimeNs length_ns = SecondsToNs(length_s);
  std::vector<double> pos, vel, rot, nees;
  for (size_t i = 0; i < gt.poses.size(); ++i) {
    const TrajectoryPose& a = gt.poses[i];
    if (a.t_ns < imu.front().t_ns) continue;
    const auto it = std::lower_bound(
        gt.poses.begin() + i, gt.poses.end(), a.t_ns + length_ns,
        [](const TrajectoryPose& p, TimeNs t) { return p.t_ns < t; });
    if (it == gt.poses.end() || it->t_ns > imu.back().t_ns) break;
    if (std::llabs(it->t_ns - (a.t_ns + length_ns)) > 1'000'000) continue;
    const TrajectoryPose& b = *it;
    const ImuBias bias{*a.gyro_bias, *a.accel_bias};
    pre.Integrate(imu, a.t_ns, b.t_ns, bias);
    const NavState start{a.world_from_body, *a.velocity_in_world};
    const NavState truth{b.world_from_body, *b.velocity_in_world};
    const NavState pred = PredictNavState(start, pre.result(), bias, gravity);
    const Vector9d e = NavStateError(start, pred, truth);
    rot.push_back(e.head<3>().norm() * 180.0 / std::numbers::pi);
    vel.push_back(e.segment<3>(3).norm());
    pos.push_back(e.tail<3>().norm());
    nees.push_back(e.dot(pre.result().DeltaCovariance().ldlt().solve(e)));
  }
  WindowStats s;
  s.length_s = length_s;
  s.windows = static_cast<int>(pos.size());
  if (pos.empty()) return s;
  s.pos_median = Quantile(pos, 0.5);
  s.pos_p95 = Quantile(pos, 0.95);
  s.vel_median = Quantile(vel, 0.5);
  s.vel_p95 = Quantile(vel, 0.95);
  s.rot_median_deg = Quantile(rot, 0.5);
  s.rot_p95_deg = Quantile(rot, 0.95);
  double sum = 0;
  for (double x : nees) sum += x;
  s.nees_mean = sum / nees.size();
  s.nees_median = Quantile(nees, 0.5);
  return s;
}

TEST(ImuEuroc, OpenDatasetReadsTheImuAndGroundTruthSlice) {
  IM_REQUIRE_SHARED_DATA(kSlice);
  DatasetOptions options;
  options.type = "euroc";
  const auto dataset = OpenDataset(test::SharedDataDir() / kSlice, options);
  EXPECT_TRUE(dataset->cameras().empty());
  EXPECT_EQ(dataset->imu().size(), 7999u);
  ASSERT_TRUE(dataset->ground_truth().has_value());
  EXPECT_EQ(dataset->ground_truth()->size(), 3340u);
  const TrajectoryPose& p = dataset->ground_truth()->poses.front();
  ASSERT_TRUE(p.velocity_in_world && p.gyro_bias && p.accel_bias);
  EXPECT_NEAR(p.gyro_bias->z(), 0.075806, 1e-12);
}

// Tolerances: ~1.6x the figures measured on this slice (docs/inertial.md), so a
// regression of the integration or of the covariance is caught. The errors are far
// above the white-noise model of the ADIS16448 datasheet densities (in-flight
// vibration, scale factor and axis misalignment, the ground truth's own bias and
// velocity errors): the NEES with those densities is ~600-800, and ~6-8 with every
// density inflated 10x (the usual practice for EuRoC, cf. VINS-Mono's configuration).
TEST(ImuEuroc, PredictionErrorsAndNeesOverWindows) {
  IM_REQUIRE_SHARED_DATA(kSlice);
  DatasetOptions options;
  options.type = "euroc";
  const auto dataset = OpenDataset(test::SharedDataDir() / kSlice, options);
  struct Limits {
    double pos_median, pos_p95, vel_median, vel_p95, rot_median, rot_p95;
  };
  const Limits limits[3] = {
      {0.013, 0.025, 0.045, 0.085, 0.085, 0.20},  // 0.5 s
      {0.045, 0.085, 0.080, 0.150, 0.120, 0.32},  // 1 s
      {0.160, 0.300, 0.140, 0.280, 0.200, 0.50},  // 2 s
  };
  const double lengths[3] = {0.5, 1.0, 2.0};
  std::printf("| integration, window | windows | pos median / p95 [m] | vel median / p95 [m/s] | "
              "rot median / p95 [deg] | NEES mean / median (9-dim) | NEES, densities x10 |\n");
  double rk4_pos_median[3] = {0, 0, 0}, mid_pos_median[3] = {0, 0, 0};
  for (const char* integration : {"midpoint", "euler", "rk4"}) {
    for (int k = 0; k < 3; ++k) {
      const WindowStats s = Evaluate(*dataset, lengths[k], integration);
      const WindowStats x10 = Evaluate(*dataset, lengths[k], integration, 10.0);
      std::printf("| %s, %.1f s | %d | %.4f / %.4f | %.4f / %.4f | %.3f / %.3f | %.0f / %.0f | "
                  "%.1f / %.1f |\n",
                  integration, s.length_s, s.windows, s.pos_median, s.pos_p95, s.vel_median,
                  s.vel_p95, s.rot_median_deg, s.rot_p95_deg, s.nees_mean, s.nees_median,
                  x10.nees_mean, x10.nees_median);
      ASSERT_GT(s.windows, 1000);
      if (std::string(integration) == "rk4") rk4_pos_median[k] = s.pos_median;
      if (std::string(integration) != "midpoint") continue;
      mid_pos_median[k] = s.pos_median;
      const Limits& l = limits[k];
      EXPECT_LT(s.pos_median, l.pos_median);
      EXPECT_LT(s.pos_p95, l.pos_p95);
      EXPECT_LT(s.vel_median, l.vel_median);
      EXPECT_LT(s.vel_p95, l.vel_p95);
      EXPECT_LT(s.rot_median_deg, l.rot_median);
      EXPECT_LT(s.rot_p95_deg, l.rot_p95);
      // Datasheet densities: overconfident by ~2 orders of magnitude (see above).
      EXPECT_GT(s.nees_mean, 250.0);
      EXPECT_LT(s.nees_mean, 2000.0);
      // Densities x10: the NEES scales by 1/100 and lands near the 9 of a consistent filter.
      EXPECT_GT(x10.nees_mean, 3.0);
      EXPECT_LT(x10.nees_mean, 20.0);
    }
  }
  // On real data the sensor error dominates: RK4 changes the errors by a few percent at
  // most (its integration error is ~1e-10 m against ~1e-2 m of real error).
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(rk4_pos_median[k], mid_pos_median[k], 0.1 * mid_pos_median[k]) << lengths[k];
}

}  // namespace
}  // namespace inspectmap
