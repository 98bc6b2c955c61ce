// Wheel-odometry preintegration on simulated planar motion: accuracy, NEES,
// calibration Jacobians, ticks input and bad input.
#include "inertial/wheel_preintegration.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

#include "inertial/simulation.h"
#include "support/test_support.h"
#include "util/error.h"

namespace inspectmap {
namespace {

using test::SimWheelMotion;
constexpr TimeNs kSec = kNsPerSecond;

WheelCalibration Calib() {
  WheelCalibration c;
  c.radius_left_m = 0.101;
  c.radius_right_m = 0.099;
  c.baseline_m = 0.52;
  c.speed_noise_density = 0.01;
  return c;
}

// Error [phi, p] of a delta with respect to the truth (preintegration convention).
Eigen::Matrix<double, 6, 1> DeltaError(const SO3& R, const Eigen::Vector3d& p, const SE3& truth) {
  Eigen::Matrix<double, 6, 1> e;
  e.head<3>() = (R.inverse() * truth.rotation()).Log();
  e.tail<3>() = truth.translation() - p;
  return e;
}

TEST(WheelPreintegration, NoiselessMatchesPlanarMotion) {
  const SimWheelMotion motion;
  const auto samples = test::SimulateWheel(motion, Calib(), 6.0, 100.0, 1, false);
  WheelPreintegrator pre(Calib());
  pre.Integrate(samples, kSec, 4 * kSec + 3'000'000);
  const PreintegratedWheel& r = pre.result();
  const SE3 truth = motion.Delta(1.0, 4.003);
  const auto e = DeltaError(r.delta_R, r.delta_p, truth);
  std::printf("noiseless 3 s: rot %.2e rad, pos %.2e m over %.2f m\n", e.head<3>().norm(),
              e.tail<3>().norm(), r.distance_m);
  EXPECT_LT(e.head<3>().norm(), 1e-4);
  EXPECT_LT(e.tail<3>().norm(), 1e-4);
  EXPECT_NEAR(r.delta_p.z(), 0.0, 1e-15);
  EXPECT_GT(r.distance_m, 2.5);
}

TEST(WheelPreintegration, NeesIsConsistentOnSimulatedNoise) {
  const SimWheelMotion motion;
  WheelCalibration calib = Calib();
  WheelPreintegratorOptions options;
  options.lateral_slip_noise = 1e-7;  // the simulation has no side slip
  const int kWindows = 300;
  const auto samples = test::SimulateWheel(motion, calib, kWindows + 1.0, 100.0, 17);
  WheelPreintegrator pre(calib, options);
  double nees = 0.0;
  for (int w = 0; w < kWindows; ++w) {
    pre.Integrate(samples, w * kSec, (w + 1) * kSec);
    const PreintegratedWheel& r = pre.result();
    const auto e6 = DeltaError(r.delta_R, r.delta_p, motion.Delta(w, w + 1.0));
    // Planar part [yaw, x, y] (the off-plane errors are zero in the simulation).
    const Eigen::Vector3d e(e6(2), e6(3), e6(4));
    const std::array<int, 3> idx = {2, 3, 4};
    Eigen::Matrix3d P;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) P(a, b) = r.covariance(idx[a], idx[b]);
    nees += e.dot(P.ldlt().solve(e));
  }
  nees /= kWindows;
  std::printf("wheel: mean NEES %.2f (planar 3-dim) over %d windows of 1 s\n", nees, kWindows);
  // Mean of 300 chi-square(3): std sqrt(6 / 300) = 0.14; allow ~4 sigma.
  EXPECT_GT(nees, 3.0 - 0.6);
  EXPECT_LT(nees, 3.0 + 0.6);
}

TEST(WheelPreintegration, CalibrationJacobiansMatchReintegrationToFirstOrder) {
  const SimWheelMotion motion;
  const auto samples = test::SimulateWheel(motion, Calib(), 5.0, 100.0, 2, false);
  WheelPreintegrator pre(Calib());
  pre.Integrate(samples, 500'000'000, 4 * kSec);
  const PreintegratedWheel base = pre.result();
  const Eigen::Vector3d dir(0.0008, -0.0006, 0.004);
  double prev[2] = {0, 0};
  for (int level = 0; level < 4; ++level) {
    const Eigen::Vector3d c = std::pow(0.5, level) * dir;
    pre.Reintegrate(c);
    const PreintegratedWheel& re = pre.result();
    const double e[2] = {(base.CorrectedDeltaR(c).inverse() * re.delta_R).Log().norm(),
                         (base.CorrectedDeltaP(c) - re.delta_p).norm()};
    if (level == 0) {
      std::printf("calibration step 1: first-order change %.2e m, remaining error %.2e m\n",
                  (base.dp_dc() * c).norm(), e[1]);
      EXPECT_LT(e[1], 0.1 * (base.dp_dc() * c).norm());
    }
    for (int k = 0; k < 2; ++k) {
      if (level > 0) {
        EXPECT_GT(prev[k] / e[k], 3.5) << "component " << k << " level " << level;
        EXPECT_LT(prev[k] / e[k], 4.5) << "component " << k << " level " << level;
      }
      prev[k] = e[k];
    }
  }
}

TEST(WheelPreintegration, TicksInputMatchesSpeedInput) {
  const SimWheelMotion motion;
  WheelCalibration calib = Calib();
  const auto speeds = test::SimulateWheel(motion, calib, 4.0, 100.0, 3, false);
  // Cumulative ticks of the exactly integrated wheel angles (fine quadrature).
  calib.ticks_per_revolution = 4096;
  const double ticks_per_rad = calib.ticks_per_revolution / (2.0 * std::numbers::pi);
  std::vector<WheelSample> ticks;
  double angle_l = 0.0, angle_r = 0.0;
  for (size_t k = 0; k < speeds.size(); ++k) {
    if (k > 0) {
      const double t0 = NsToSeconds(speeds[k - 1].t_ns), t1 = NsToSeconds(speeds[k].t_ns);
      const int n = 100;
      for (int m = 0; m < n; ++m) {
        const double t = t0 + (m + 0.5) * (t1 - t0) / n;
        const double h = (t1 - t0) / n;
        angle_l += (motion.V(t) - 0.5 * calib.baseline_m * motion.W(t)) / calib.radius_left_m * h;
        angle_r += (motion.V(t) + 0.5 * calib.baseline_m * motion.W(t)) / calib.radius_right_m * h;
      }
    }
    ticks.push_back({speeds[k].t_ns, std::floor(angle_l * ticks_per_rad),
                     std::floor(angle_r * ticks_per_rad)});
  }
  WheelPreintegrator from_ticks(calib);
  from_ticks.Integrate(ticks, kSec, 3 * kSec);
  const SE3 truth = motion.Delta(1.0, 3.0);
  const auto e = DeltaError(from_ticks.result().delta_R, from_ticks.result().delta_p, truth);
  // Quantisation: 1 tick = 0.15 mm of rim travel.
  EXPECT_LT(e.head<3>().norm(), 2e-3);
  EXPECT_LT(e.tail<3>().norm(), 2e-3);
}

TEST(WheelPreintegration, CovarianceIsInvertibleAndPlanar) {
  const SimWheelMotion motion;
  const auto samples = test::SimulateWheel(motion, Calib(), 3.0, 100.0, 4);
  WheelPreintegrator pre(Calib());
  pre.Integrate(samples, 0, 2 * kSec);
  const Matrix6d& P = pre.result().covariance;
  EXPECT_EQ(Eigen::LLT<Matrix6d>(P).info(), Eigen::Success);
  const WheelPreintegratorOptions o;
  EXPECT_NEAR(P(0, 0), o.off_plane_rotation_noise * o.off_plane_rotation_noise * 2.0, 1e-12);
  // z also picks up the roll/pitch random walk through the forward motion.
  EXPECT_GT(P(5, 5), o.off_plane_position_noise * o.off_plane_position_noise * 2.0);
  // Standing still: yaw and forward variance still grow, the covariance stays invertible.
  std::vector<WheelSample> still = {{0, 0, 0}, {kSec / 10, 0, 0}, {kSec / 5, 0, 0}};
  pre.Integrate(still, 0, kSec / 5);
  EXPECT_EQ(Eigen::LLT<Matrix6d>(pre.result().covariance).info(), Eigen::Success);
  EXPECT_TRUE(pre.result().delta_p.isZero());
}

TEST(WheelPreintegration, BadInputThrowsInputError) {
  const SimWheelMotion motion;
  const auto s = test::SimulateWheel(motion, Calib(), 1.0, 100.0, 5, false);
  WheelPreintegrator pre(Calib());
  EXPECT_THROW(pre.Integrate(s, kSec / 2, kSec / 2), InputError);
  EXPECT_THROW(pre.Integrate({}, 0, kSec / 2), InputError);
  EXPECT_THROW(pre.Integrate(s, 0, 2 * kSec), InputError);
  auto unsorted = s;
  std::swap(unsorted[3], unsorted[4]);
  EXPECT_THROW(pre.Integrate(unsorted, 0, kSec / 2), InputError);
  auto nan = s;
  nan[5].left = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(pre.Integrate(nan, 0, kSec / 2), InputError);
  auto gap = s;
  gap.erase(gap.begin() + 10, gap.begin() + 40);
  EXPECT_THROW(pre.Integrate(gap, 0, kSec / 2), InputError);
  pre.Integrate(s, 0, kSec / 2);
  EXPECT_THROW(pre.Reintegrate(Eigen::Vector3d(-1.0, 0, 0)), InputError);  // radius < 0
  WheelCalibration bad = Calib();
  bad.baseline_m = 0;
  EXPECT_THROW(WheelPreintegrator{bad}, InputError);
  WheelPreintegratorOptions bad_options;
  bad_options.lateral_slip_noise = -1;
  EXPECT_THROW(bad_options.Check(), InputError);
  EXPECT_THROW(WheelPreintegrator(Calib(), bad_options), InputError);
}

// A ticks stream of both wheels turning at 10 rad/s (1024 ticks per turn), 100 Hz.
std::vector<WheelSample> TickStream(int n, double start = 0) {
  std::vector<WheelSample> s;
  const double per_sample = 10.0 * 0.01 * 1024 / (2 * std::numbers::pi);
  for (int k = 0; k < n; ++k) s.push_back({k * kSec / 100, start + k * per_sample, start + k * per_sample});
  return s;
}

TEST(WheelStreamCleaning, CleanStreamIsUnchanged) {
  WheelCalibration c = Calib();
  c.ticks_per_revolution = 1024;
  const auto s = TickStream(50);
  const CleanedWheelStream out = CleanWheelSamples(s, c, 200);
  ASSERT_EQ(out.samples.size(), s.size());
  EXPECT_EQ(out.dropped + out.unwrapped + out.rebased, 0);
  for (size_t k = 0; k < s.size(); ++k) EXPECT_EQ(out.samples[k].left, s[k].left);
}

TEST(WheelStreamCleaning, SixteenBitWrapAroundIsUnwrapped) {
  WheelCalibration c = Calib();
  c.ticks_per_revolution = 1024;
  auto s = TickStream(50, 65000);
  for (auto& x : s)
    if (x.left >= 65536) x.left -= 65536;  // the left counter wraps at 2^16
  const CleanedWheelStream out = CleanWheelSamples(s, c, 200);
  ASSERT_EQ(out.samples.size(), s.size());
  EXPECT_EQ(out.unwrapped, 1);
  EXPECT_EQ(out.dropped, 0);
  const auto truth = TickStream(50, 65000);
  for (size_t k = 0; k < s.size(); ++k) EXPECT_NEAR(out.samples[k].left, truth[k].left, 1e-9);
}

TEST(WheelStreamCleaning, OneSampleGlitchIsDroppedAndResetIsRebased) {
  WheelCalibration c = Calib();
  c.ticks_per_revolution = 1024;
  auto glitch = TickStream(50);
  glitch[20].right += 5000;  // one corrupt reading
  CleanedWheelStream out = CleanWheelSamples(glitch, c, 200);
  EXPECT_EQ(out.dropped, 1);
  EXPECT_EQ(out.samples.size(), 49u);
  ASSERT_FALSE(out.events.empty());
  EXPECT_NE(out.events[0].find("dropped"), std::string::npos);

  auto reset = TickStream(50);
  const double base = reset[30].left;
  for (size_t k = 30; k < reset.size(); ++k) reset[k].left -= base;  // counter reset to 0
  out = CleanWheelSamples(reset, c, 200);
  EXPECT_EQ(out.rebased, 1);
  ASSERT_EQ(out.samples.size(), 50u);
  // The distance over the stream is what the wheel turned (the reset interval at the
  // previous rate).
  const auto truth = TickStream(50);
  EXPECT_NEAR(out.samples.back().left - out.samples.front().left, truth.back().left - truth.front().left, 1e-6);
}

TEST(WheelStreamCleaning, ImplausibleSpeedsAreDropped) {
  const WheelCalibration c = Calib();  // speeds input
  std::vector<WheelSample> s;
  for (int k = 0; k < 10; ++k) s.push_back({k * kSec / 100, 5.0, 5.0});
  s[4].left = 1e6;
  s[6].right = std::numeric_limits<double>::quiet_NaN();
  const CleanedWheelStream out = CleanWheelSamples(s, c, 200);
  EXPECT_EQ(out.dropped, 2);
  EXPECT_EQ(out.samples.size(), 8u);
}

}  // namespace
}  // namespace inspectmap
