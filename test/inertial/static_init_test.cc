// Static initialisation: synthetic still/moving streams and the real EuRoC V1_01 start.
#include "inertial/static_init.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>

#include "io/dataset.h"
#include "io/trajectory.h"
#include "support/test_support.h"
#include "util/error.h"

namespace inspectmap {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

// Still for `still_s`, then rotating about x at 1 rad/s; gravity along `up_in_imu`.
std::vector<ImuSample> StillThenMoving(const Eigen::Vector3d& up_in_imu,
                                       const Eigen::Vector3d& gyro_bias, double still_s,
                                       double total_s) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<ImuSample> out;
  for (int k = 0; k * 0.005 <= total_s; ++k) {
    const double t = k * 0.005;
    ImuSample s;
    s.t_ns = 1'000'000'000'000 + k * 5'000'000;
    s.gyro_rad_s = gyro_bias + 0.002 * Eigen::Vector3d(n(rng), n(rng), n(rng));
    s.accel_m_s2 = 9.81 * up_in_imu.normalized() + 0.02 * Eigen::Vector3d(n(rng), n(rng), n(rng));
    if (t > still_s) {
      s.gyro_rad_s.x() += 1.0;
      s.accel_m_s2 += Eigen::Vector3d(0.0, 2.0 * std::sin(10 * t), 1.5 * std::cos(7 * t));
    }
    out.push_back(s);
  }
  return out;
}

TEST(StaticInit, DetectsStillStartAndGravity) {
  const Eigen::Vector3d up(0.3, -0.2, 0.93);
  const Eigen::Vector3d bias(0.003, -0.01, 0.02);
  const auto imu = StillThenMoving(up, bias, 3.0, 6.0);
  const auto r = DetectStaticStart(imu);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->start_ns, imu.front().t_ns);
  EXPECT_NEAR(NsToSeconds(r->end_ns - r->start_ns), 3.0, 0.1);
  EXPECT_LT(std::acos(std::min(1.0, r->up_in_imu.dot(up.normalized()))) * kRadToDeg, 0.05);
  EXPECT_LT((r->gyro_bias - bias).norm(), 5e-4);
  // world_from_imu maps the measured up direction onto +z.
  EXPECT_LT((r->world_from_imu * r->up_in_imu - Eigen::Vector3d::UnitZ()).norm(), 1e-12);
}

TEST(StaticInit, RejectsMovingOrShortStart) {
  const auto moving = StillThenMoving({0, 0, 1}, {0, 0, 0}, -1.0, 3.0);
  EXPECT_FALSE(DetectStaticStart(moving).has_value());
  const auto short_still = StillThenMoving({0, 0, 1}, {0, 0, 0}, 0.7, 3.0);
  EXPECT_FALSE(DetectStaticStart(short_still).has_value());
  EXPECT_FALSE(DetectStaticStart({}).has_value());
}

TEST(StaticInit, BadInputThrowsInputError) {
  auto imu = StillThenMoving({0, 0, 1}, {0, 0, 0}, 2.0, 3.0);
  auto nan = imu;
  nan[3].gyro_rad_s.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(DetectStaticStart(nan), InputError);
  auto unsorted = imu;
  std::swap(unsorted[3], unsorted[4]);
  EXPECT_THROW(DetectStaticStart(unsorted), InputError);
  EXPECT_THROW(EstimateStatic(imu, 0, 1), InputError);  // no samples in the window
  StaticInitOptions bad;
  bad.hop_s = 2.0;  // > window_s
  EXPECT_THROW(bad.Check(), InputError);
  EXPECT_THROW(DetectStaticStart(imu, bad), InputError);
  bad = {};
  bad.max_accel_std_m_s2 = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(bad.Check(), InputError);
}

// Real EuRoC V1_01_easy: the MAV sits on the ground with spinning propellers for the
// first ~4.9 s of the IMU stream. Ground truth (TUM) starts ~1 s after the IMU. The
// ground-truth biases of V1_01 are not in the TUM file; they are the first row of the
// official state_groundtruth_estimate0/data.csv (too large for the shared data):
//   b_g = [-0.002229, 0.020700, 0.076350] rad/s, b_a = [-0.012492, 0.547666, 0.069073] m/s^2.
TEST(StaticInit, EurocV1_01GravityAndGyroBias) {
  IM_REQUIRE_SHARED_DATA("euroc/V1_01_easy_first95");
  IM_REQUIRE_SHARED_DATA("euroc/groundtruth/V1_01_easy.txt");
  DatasetOptions dataset_options;
  dataset_options.type = "euroc";
  const auto dataset =
      OpenDataset(test::SharedDataDir() / "euroc/V1_01_easy_first95", dataset_options);
  ASSERT_GT(dataset->imu().size(), 20000u);
  const Trajectory gt = ReadTrajectory(test::SharedDataDir() / "euroc/groundtruth/V1_01_easy.txt");
  const Eigen::Vector3d gt_gyro_bias(-0.002229, 0.020700, 0.076350);
  const Eigen::Vector3d gt_accel_bias(-0.012492, 0.547666, 0.069073);

  // Propeller vibration: per-window std up to ~1.4 m/s^2 and ~0.1 rad/s while still.
  StaticInitOptions options;
  options.max_accel_std_m_s2 = 1.6;
  options.max_gyro_std_rad_s = 0.12;
  const auto r = DetectStaticStart(dataset->imu(), options);
  const auto r_b = DetectStaticStart(dataset->imu(), options, gt_accel_bias);
  ASSERT_TRUE(r.has_value() && r_b.has_value());
  const double still_s = NsToSeconds(r->end_ns - r->start_ns);
  // The ground truth moves ~5.5 s after the IMU starts; thrust builds up from ~4.75 s.
  EXPECT_GT(still_s, 3.5);
  EXPECT_LT(still_s, 5.5);

  // Ground-truth up direction in the IMU frame over the overlap of GT and still window.
  Eigen::Vector3d up_gt = Eigen::Vector3d::Zero();
  int n = 0;
  for (const TrajectoryPose& p : gt.poses) {
    if (p.t_ns < r->start_ns || p.t_ns > r->end_ns) continue;
    up_gt += p.world_from_body.rotation().inverse() * Eigen::Vector3d::UnitZ();
    ++n;
  }
  ASSERT_GT(n, 100);
  up_gt.normalize();
  const auto angle_deg = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::acos(std::min(1.0, a.normalized().dot(b.normalized()))) * kRadToDeg;
  };
  const double err_raw = angle_deg(up_gt, r->up_in_imu);
  const double err_corrected = angle_deg(up_gt, r_b->up_in_imu);
  // What an accelerometer with exactly the ground-truth bias would read at rest.
  const double err_explained = angle_deg(9.81 * up_gt + gt_accel_bias, r->up_in_imu);
  std::printf("V1_01 still window %.2f s (%d samples): gravity error %.3f deg raw, %.3f deg "
              "with the ground-truth accel bias removed (raw vs biased truth %.3f deg); "
              "gyro bias %.5f %.5f %.5f rad/s\n",
              still_s, r->num_samples, err_raw, err_corrected, err_explained, r->gyro_bias.x(),
              r->gyro_bias.y(), r->gyro_bias.z());
  // The requirement (issue 8): within 1 degree of the ground-truth attitude, once the
  // unobservable accel bias is known.
  EXPECT_LT(err_corrected, 1.0);
  // Without it the 0.55 m/s^2 bias across gravity tilts the estimate by ~2.8 degrees, and
  // the raw estimate agrees with the biased truth.
  EXPECT_LT(err_raw, 3.5);
  EXPECT_LT(err_explained, 0.5);

  // Gyro bias: the mean gyro over the still window, close to the ground truth's.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  int m = 0;
  for (const ImuSample& s : dataset->imu()) {
    if (s.t_ns < r->start_ns || s.t_ns > r->end_ns) continue;
    mean += s.gyro_rad_s;
    ++m;
  }
  mean /= m;
  EXPECT_LT((r->gyro_bias - mean).norm(), 1e-12);
  EXPECT_LT((r->gyro_bias - gt_gyro_bias).cwiseAbs().maxCoeff(), 0.003);
}

}  // namespace
}  // namespace inspectmap
