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
#include "util/options.h"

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
    s.t_ns = 1'000'000'000'000 + int64_t{k} * 5'000'000;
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
// first ~4.9 s of the IMU stream. Ground truth (TUM, body = IMU frame: both T_BS are the
// identity) starts ~1 s after the IMU. The ground-truth biases of V1_01 are not in the
// TUM file; they are the first row of the official state_groundtruth_estimate0/data.csv
// (too large for the shared data):
//   b_g = [-0.002229, 0.020700, 0.076350] rad/s, b_a = [-0.012492, 0.547666, 0.069073] m/s^2.
// docs/inertial.md explains what the real data allows (no static initialiser reaches
// 1 degree on V1_01 without a bias from the same run).
TEST(StaticInit, EurocV1_01GravityAndGyroBias) {
  IM_REQUIRE_SHARED_DATA("euroc/V1_01_easy_first95");
  IM_REQUIRE_SHARED_DATA("euroc/groundtruth/V1_01_easy.txt");
  IM_REQUIRE_SHARED_DATA("euroc/V1_02_medium_imu_gt_slice");
  DatasetOptions dataset_options;
  dataset_options.type = "euroc";
  const auto dataset =
      OpenDataset(test::SharedDataDir() / "euroc/V1_01_easy_first95", dataset_options);
  ASSERT_GT(dataset->imu().size(), 20000u);
  const Trajectory gt = ReadTrajectory(test::SharedDataDir() / "euroc/groundtruth/V1_01_easy.txt");
  const Eigen::Vector3d gt_gyro_bias(-0.002229, 0.020700, 0.076350);
  const std::vector<double> gt_accel_bias = {-0.012492, 0.547666, 0.069073};
  // "A previous run": the ground-truth accel bias of V1_02 (same IMU, recorded ~4 min
  // later), first state of the shared slice.
  const Trajectory v102 = ReadTrajectory(test::SharedDataDir() /
                                         "euroc/V1_02_medium_imu_gt_slice/mav0/gt0/data.csv");
  ASSERT_TRUE(v102.poses.front().accel_bias.has_value());
  const Eigen::Vector3d prev_b = *v102.poses.front().accel_bias;

  // Propeller vibration: per-window std up to ~1.4 m/s^2 and ~0.1 rad/s while still.
  StaticInitOptions options;
  options.max_accel_std_m_s2 = 1.6;
  options.max_gyro_std_rad_s = 0.12;
  StaticInitOptions with_gt = options, with_prev = options;
  with_gt.accel_bias_prior = gt_accel_bias;
  with_gt.accel_bias_prior_std_m_s2 = 0.02;
  with_prev.accel_bias_prior = {prev_b.x(), prev_b.y(), prev_b.z()};
  with_prev.accel_bias_prior_std_m_s2 = 0.02;
  const auto r = DetectStaticStart(dataset->imu(), options);
  const auto r_b = DetectStaticStart(dataset->imu(), with_gt);
  const auto r_p = DetectStaticStart(dataset->imu(), with_prev);
  ASSERT_TRUE(r.has_value() && r_b.has_value() && r_p.has_value());
  EXPECT_EQ(r_b->end_ns, r->end_ns);
  const double still_s = NsToSeconds(r->end_ns - r->start_ns);
  EXPECT_GT(still_s, 4.5);
  EXPECT_LT(still_s, 5.0);
  // The still window ends before the ground truth moves (1 cm from its first pose).
  TimeNs onset = 0;
  for (const TrajectoryPose& p : gt.poses) {
    if ((p.world_from_body.translation() - gt.poses.front().world_from_body.translation()).norm() >
        0.01) {
      onset = p.t_ns;
      break;
    }
  }
  ASSERT_GT(onset, 0);
  EXPECT_LT(r->end_ns, onset);
  EXPECT_GT(NsToSeconds(onset - r->end_ns), 0.05);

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
  const double err_prev = angle_deg(up_gt, r_p->up_in_imu);
  // What an accelerometer with exactly the ground-truth bias would read at rest.
  const Eigen::Vector3d b_gt(gt_accel_bias[0], gt_accel_bias[1], gt_accel_bias[2]);
  const double err_explained = angle_deg(9.81 * up_gt + b_gt, r->up_in_imu);
  std::printf("V1_01 still window %.2f s (%d samples): gravity error %.3f deg raw (reported "
              "1-sigma %.3f), %.3f deg with the ground-truth accel bias (1-sigma %.3f), %.3f deg "
              "with V1_02's bias [%.4f %.4f %.4f]; raw vs biased truth %.3f deg; gyro bias "
              "%.5f %.5f %.5f rad/s\n",
              still_s, r->num_samples, err_raw, r->gravity_direction_std_deg, err_corrected,
              r_b->gravity_direction_std_deg, err_prev, prev_b.x(), prev_b.y(), prev_b.z(),
              err_explained, r->gyro_bias.x(), r->gyro_bias.y(), r->gyro_bias.z());
  // The requirement (issue 8): within 1 degree of the ground-truth attitude, once the
  // unobservable accel bias of this run is known.
  EXPECT_LT(err_corrected, 1.0);
  EXPECT_LT((r_b->accel_bias_used - b_gt).norm(), 1e-15);
  // Without it the 0.55 m/s^2 bias across gravity tilts the estimate by ~2.8 degrees, and
  // the raw estimate agrees with the biased truth; the reported uncertainty covers it.
  EXPECT_GT(err_raw, 2.5);
  EXPECT_LT(err_raw, 3.2);
  EXPECT_LT(err_explained, 0.5);
  EXPECT_GT(r->gravity_direction_std_deg, 2.5);
  EXPECT_LT(err_raw, 1.5 * r->gravity_direction_std_deg);
  EXPECT_LT(r_b->gravity_direction_std_deg, 0.3);
  // The previous run's bias does not transfer: b_a,y differs by ~0.45 m/s^2.
  EXPECT_GT(err_prev, 2.0);
  EXPECT_GT(std::abs(prev_b.y() - b_gt.y()), 0.4);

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

TEST(StaticInit, BiasPriorOptions) {
  StaticInitOptions o;
  auto reader = YamlOptionReader::FromString(
      "accel_bias_prior: [0.1, -0.2, 0.3]\naccel_bias_prior_std_m_s2: 0.05\n", "test");
  o.Visit(*reader);
  reader->Finish();
  EXPECT_NO_THROW(o.Check());
  EXPECT_EQ(o.AccelBiasPrior(), Eigen::Vector3d(0.1, -0.2, 0.3));
  StaticInitOptions bad = o;
  bad.accel_bias_prior = {0.1, 0.2};
  EXPECT_THROW(bad.Check(), InputError);
  bad.accel_bias_prior = {0.1, std::numeric_limits<double>::quiet_NaN(), 0.0};
  EXPECT_THROW(bad.Check(), InputError);
  bad = o;
  bad.accel_bias_prior_std_m_s2 = 0.0;
  EXPECT_THROW(bad.Check(), InputError);
  // A prior equal to the simulated bias recovers the true up direction; the reported
  // uncertainty shrinks with the prior's std.
  const Eigen::Vector3d up(0.3, -0.2, 0.93);
  const Eigen::Vector3d b_a(0.2, -0.3, 0.1);
  auto imu = StillThenMoving(up, {0, 0, 0}, 3.0, 4.0);
  for (ImuSample& s : imu) s.accel_m_s2 += b_a;
  const auto raw = DetectStaticStart(imu);
  o.accel_bias_prior = {b_a.x(), b_a.y(), b_a.z()};
  o.accel_bias_prior_std_m_s2 = 0.01;
  const auto fixed = DetectStaticStart(imu, o);
  ASSERT_TRUE(raw && fixed);
  const auto angle_deg = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::acos(std::min(1.0, a.normalized().dot(b.normalized()))) * kRadToDeg;
  };
  EXPECT_GT(angle_deg(raw->up_in_imu, up), 1.0);
  EXPECT_LT(angle_deg(fixed->up_in_imu, up), 0.05);
  EXPECT_NEAR(raw->gravity_direction_std_deg,
              std::atan(0.5 / raw->mean_accel.norm()) * kRadToDeg, 1e-3);
  EXPECT_NEAR(fixed->gravity_direction_std_deg, std::atan(0.01 / 9.81) * kRadToDeg, 0.005);
}

}  // namespace
}  // namespace inspectmap
