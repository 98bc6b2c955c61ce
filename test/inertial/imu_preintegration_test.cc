// IMU preintegration on simulated data: accuracy, NEES consistency, bias Jacobians,
// boundary interpolation, re-integration and bad input.
#include "inertial/imu_preintegration.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "inertial/simulation.h"
#include "support/test_support.h"
#include "util/error.h"
#include "util/options.h"

namespace inspectmap {
namespace {

using test::SimImuData;
using test::SimImuMotion;

const Eigen::Vector3d kGravity(0.0, 0.0, -9.81);
constexpr TimeNs kSec = kNsPerSecond;

ImuBias SomeBias() {
  return {Eigen::Vector3d(0.01, -0.02, 0.015), Eigen::Vector3d(0.1, -0.05, 0.08)};
}

ImuPreintegratorOptions Options(const std::string& integration) {
  ImuPreintegratorOptions o;
  o.integration = integration;
  return o;
}

TEST(ImuPreintegration, NoiselessPredictionMatchesAnalyticMotion) {
  const SimImuMotion motion;
  const SimImuData data =
      test::SimulateImu(motion, 5.0, 200.0, ImuNoise{}, SomeBias(), kGravity, 1, false);
  double err_p[2], err_v[2], err_r[2];
  int m = 0;
  for (const char* method : {"euler", "midpoint"}) {
    ImuPreintegrator pre(Options(method));
    const TimeNs t0 = 1 * kSec, t1 = 3 * kSec;
    pre.Integrate(data.samples, t0, t1, SomeBias());
    const NavState start = motion.State(1.0);
    const NavState pred = PredictNavState(start, pre.result(), SomeBias(), kGravity);
    const Vector9d e = NavStateError(start, pred, motion.State(3.0));
    err_r[m] = e.head<3>().norm();
    err_v[m] = e.segment<3>(3).norm();
    err_p[m] = e.tail<3>().norm();
    std::printf("%-8s 2 s noiseless: rot %.2e rad, vel %.2e m/s, pos %.2e m\n", method, err_r[m],
                err_v[m], err_p[m]);
    ++m;
  }
  // Midpoint is second order: far below the first-order Euler error.
  EXPECT_LT(err_r[1], 1e-5);
  EXPECT_LT(err_v[1], 2e-4);
  EXPECT_LT(err_p[1], 2e-4);
  EXPECT_LT(err_v[1], 0.1 * err_v[0]);
  EXPECT_LT(err_p[1], 0.1 * err_p[0]);
  EXPECT_LT(err_v[0], 0.05);
}

// Mean NEES over many independent windows with white noise and bias random walk.
TEST(ImuPreintegration, NeesIsConsistentOnSimulatedNoise) {
  const SimImuMotion motion;
  const ImuNoise noise;  // EuRoC ADIS16448 densities
  const int kWindows = 240;
  const SimImuData data =
      test::SimulateImu(motion, kWindows + 1.0, 200.0, noise, SomeBias(), kGravity, 7);
  for (int variant = 0; variant < 3; ++variant) {
    const bool walk = variant != 1;
    ImuPreintegratorOptions options;
    options.propagate_bias_walk = walk;
    if (variant == 2) options.integration = "rk4";
    ImuPreintegrator pre(options);
    double nees = 0.0, nees_rot = 0.0;
    for (int w = 0; w < kWindows; ++w) {
      const size_t i0 = static_cast<size_t>(w) * 200;
      const TimeNs t0 = data.samples[i0].t_ns, t1 = t0 + kSec;
      pre.Integrate(data.samples, t0, t1, data.bias[i0]);
      const NavState start = motion.State(NsToSeconds(t0));
      const NavState pred = PredictNavState(start, pre.result(), data.bias[i0], kGravity);
      const Vector9d e = NavStateError(start, pred, motion.State(NsToSeconds(t1)));
      const Matrix9d P = pre.result().DeltaCovariance();
      nees += e.dot(P.ldlt().solve(e));
      nees_rot += e.head<3>().dot(P.topLeftCorner<3, 3>().ldlt().solve(e.head<3>()));
    }
    nees /= kWindows;
    nees_rot /= kWindows;
    std::printf("%s propagate_bias_walk=%d: mean NEES %.2f (9-dim), %.2f (rotation, 3-dim) over %d\n",
                options.integration.c_str(), walk, nees, nees_rot, kWindows);
    if (walk) {
      // Mean of 240 chi-square(9) draws: std sqrt(18 / 240) = 0.27; allow ~4 sigma.
      EXPECT_GT(nees, 9.0 - 1.1);
      EXPECT_LT(nees, 9.0 + 1.1);
      EXPECT_GT(nees_rot, 3.0 - 0.65);
      EXPECT_LT(nees_rot, 3.0 + 0.65);
    } else {
      // Ignoring the in-window accel bias drift makes the 9x9 overconfident.
      EXPECT_GT(nees, 9.0);
    }
  }
}

// First-order bias correction versus re-integration: the error must shrink
// quadratically with the bias step (exact Jacobians of the discrete scheme).
TEST(ImuPreintegration, BiasJacobiansMatchReintegrationToFirstOrder) {
  const SimImuMotion motion;
  const SimImuData data =
      test::SimulateImu(motion, 4.0, 200.0, ImuNoise{}, SomeBias(), kGravity, 3);
  Vector6d dir;
  dir << 0.02, -0.03, 0.025, 0.2, 0.15, -0.25;
  for (const char* method : {"euler", "midpoint", "rk4"}) {
    ImuPreintegrator pre(Options(method));
    pre.Integrate(data.samples, 500'000'000, 3'200'000'000, SomeBias());
    const PreintegratedImu base = pre.result();
    double prev[3] = {0, 0, 0};
    for (int level = 0; level < 4; ++level) {
      const double s = std::pow(0.5, level);
      const ImuBias b = ImuBias::FromVector(SomeBias().vector() + s * dir);
      pre.Reintegrate(b);
      const PreintegratedImu& re = pre.result();
      const double e[3] = {(base.CorrectedDeltaR(b).inverse() * re.delta_R).Log().norm(),
                           (base.CorrectedDeltaV(b) - re.delta_v).norm(),
                           (base.CorrectedDeltaP(b) - re.delta_p).norm()};
      // The first-order change itself is much larger than the remaining error.
      if (level == 0) {
        EXPECT_LT(e[0], 0.05 * (base.dR_dbg() * s * dir.head<3>()).norm());
        EXPECT_LT(e[2], 0.05 * (base.dp_dbg() * s * dir.head<3>() + base.dp_dba() * s * dir.tail<3>()).norm());
      }
      for (int c = 0; c < 3; ++c) {
        if (level > 0) {
          const double ratio = prev[c] / e[c];
          EXPECT_GT(ratio, 3.5) << method << " component " << c << " level " << level;
          EXPECT_LT(ratio, 4.5) << method << " component " << c << " level " << level;
        }
        prev[c] = e[c];
      }
    }
  }
}

// Noiseless errors of one window [t0, t1] predicted from the analytic start state:
// rotation [rad], velocity [m/s], position [m].
struct WindowErrors {
  double rot, vel, pos;
};
WindowErrors NoiselessErrors(const std::string& method, double rate_hz, double t0, double t1,
                             PreintegratedImu* out = nullptr) {
  const SimImuMotion motion;
  const SimImuData data =
      test::SimulateImu(motion, t1 + 1.0, rate_hz, ImuNoise{}, SomeBias(), kGravity, 1, false);
  ImuPreintegrator pre(Options(method));
  pre.Integrate(data.samples, SecondsToNs(t0), SecondsToNs(t1), SomeBias());
  if (out) *out = pre.result();
  const NavState start = motion.State(t0);
  const NavState pred = PredictNavState(start, pre.result(), SomeBias(), kGravity);
  const Vector9d e = NavStateError(start, pred, motion.State(t1));
  return {e.head<3>().norm(), e.segment<3>(3).norm(), e.tail<3>().norm()};
}

// RK4 against midpoint: the two agree to the midpoint scheme's own (second-order) error
// — their difference shrinks ~4x per halving of the sample interval — and RK4 is far
// closer to the truth, converging at fourth order.
TEST(ImuPreintegration, Rk4AgreesWithMidpointToFirstOrderAndIsMoreAccurate) {
  double diff[3][3], err_mid[3][3], err_rk4[3][3];
  const double rates[3] = {100.0, 200.0, 400.0};
  for (int i = 0; i < 3; ++i) {
    PreintegratedImu mid, rk4;
    const WindowErrors em = NoiselessErrors("midpoint", rates[i], 1.0, 3.0, &mid);
    const WindowErrors er = NoiselessErrors("rk4", rates[i], 1.0, 3.0, &rk4);
    diff[i][0] = (mid.delta_R.inverse() * rk4.delta_R).Log().norm();
    diff[i][1] = (mid.delta_v - rk4.delta_v).norm();
    diff[i][2] = (mid.delta_p - rk4.delta_p).norm();
    err_mid[i][0] = em.rot;
    err_mid[i][1] = em.vel;
    err_mid[i][2] = em.pos;
    err_rk4[i][0] = er.rot;
    err_rk4[i][1] = er.vel;
    err_rk4[i][2] = er.pos;
    std::printf("%3.0f Hz, 2 s noiseless: midpoint rot %.2e rad vel %.2e m/s pos %.2e m | rk4 rot "
                "%.2e vel %.2e pos %.2e | rk4-midpoint rot %.2e vel %.2e pos %.2e\n",
                rates[i], em.rot, em.vel, em.pos, er.rot, er.vel, er.pos, diff[i][0], diff[i][1],
                diff[i][2]);
    // The first-order parts agree: the deltas are within the midpoint error of each other.
    for (int c = 0; c < 3; ++c) EXPECT_LT(diff[i][c], 1.5 * err_mid[i][c] + 1e-12);
  }
  for (int c = 0; c < 3; ++c) {
    for (int i = 1; i < 3; ++i) {
      const double ratio = diff[i - 1][c] / diff[i][c];
      EXPECT_GT(ratio, 3.5) << "component " << c << " at " << rates[i] << " Hz";
      EXPECT_LT(ratio, 4.5) << "component " << c << " at " << rates[i] << " Hz";
      // RK4: fourth order (16x per halving; allow for rounding at the finest rate).
      EXPECT_GT(err_rk4[i - 1][c] / err_rk4[i][c], 10.0) << "component " << c;
    }
    // At 200 Hz RK4 is at least 100x closer to the truth than midpoint.
    EXPECT_LT(err_rk4[1][c], 0.01 * err_mid[1][c]) << "component " << c;
  }
}

// Windows whose ends fall between samples: RK4 interpolates the boundary samples with a
// cubic, so a window split anywhere composes to the whole window's delta to the
// integration error, unlike linear interpolation.
TEST(ImuPreintegration, Rk4BoundaryInterpolationComposes) {
  const SimImuMotion motion;
  const SimImuData data =
      test::SimulateImu(motion, 3.0, 200.0, ImuNoise{}, SomeBias(), kGravity, 5, false);
  const TimeNs t0 = 401'234'567, tm = 1'302'500'001, t1 = 2'207'000'000;
  ImuPreintegrator pre(Options("rk4"));
  pre.Integrate(data.samples, t0, t1, SomeBias());
  const PreintegratedImu all = pre.result();
  EXPECT_EQ(pre.samples().front().t_ns, t0);
  EXPECT_EQ(pre.samples().back().t_ns, t1);
  pre.Integrate(data.samples, t0, tm, SomeBias());
  const PreintegratedImu a = pre.result();
  pre.Integrate(data.samples, tm, t1, SomeBias());
  const PreintegratedImu b = pre.result();
  const SO3 R = a.delta_R * b.delta_R;
  const Eigen::Vector3d v = a.delta_v + a.delta_R * b.delta_v;
  const Eigen::Vector3d p = a.delta_p + a.delta_v * b.dt_s + a.delta_R * b.delta_p;
  std::printf("rk4 split window: rot %.2e rad, vel %.2e m/s, pos %.2e m\n",
              (R.inverse() * all.delta_R).Log().norm(), (v - all.delta_v).norm(),
              (p - all.delta_p).norm());
  // Measured 3.9e-13 rad, 7.2e-12 m/s, 5.2e-12 m (Euler with linear interpolation:
  // 1e-4 rad, 2e-3 m/s, 2e-5 m, see the next test).
  EXPECT_LT((R.inverse() * all.delta_R).Log().norm(), 1e-10);
  EXPECT_LT((v - all.delta_v).norm(), 1e-9);
  EXPECT_LT((p - all.delta_p).norm(), 1e-9);
  // Against the truth, with the boundaries between samples.
  const NavState start = motion.State(NsToSeconds(t0));
  const Vector9d e = NavStateError(start, PredictNavState(start, all, SomeBias(), kGravity),
                                   motion.State(NsToSeconds(t1)));
  std::printf("rk4 window between samples vs truth: rot %.2e rad, vel %.2e m/s, pos %.2e m\n",
              e.head<3>().norm(), e.segment<3>(3).norm(), e.tail<3>().norm());
  EXPECT_LT(e.head<3>().norm(), 1e-9);
  EXPECT_LT(e.segment<3>(3).norm(), 1e-8);
  EXPECT_LT(e.tail<3>().norm(), 1e-8);
}

// Splitting a window at a stamp between samples and composing the two deltas gives
// the delta of the whole window (boundary interpolation is consistent).
TEST(ImuPreintegration, BoundaryInterpolationComposes) {
  const SimImuMotion motion;
  const SimImuData data =
      test::SimulateImu(motion, 3.0, 200.0, ImuNoise{}, SomeBias(), kGravity, 5, false);
  const TimeNs t0 = 401'234'567, tm = 1'302'500'001, t1 = 2'207'000'000;
  ImuPreintegrator pre(Options("euler"));
  pre.Integrate(data.samples, t0, t1, SomeBias());
  const PreintegratedImu all = pre.result();
  EXPECT_EQ(all.t0_ns, t0);
  EXPECT_EQ(all.t1_ns, t1);
  EXPECT_EQ(pre.samples().front().t_ns, t0);
  EXPECT_EQ(pre.samples().back().t_ns, t1);
  pre.Integrate(data.samples, t0, tm, SomeBias());
  const PreintegratedImu a = pre.result();
  pre.Integrate(data.samples, tm, t1, SomeBias());
  const PreintegratedImu b = pre.result();
  const SO3 R = a.delta_R * b.delta_R;
  const Eigen::Vector3d v = a.delta_v + a.delta_R * b.delta_v;
  const Eigen::Vector3d p = a.delta_p + a.delta_v * b.dt_s + a.delta_R * b.delta_p;
  // Euler with linear interpolation differs only inside the split interval (O(dt^2)).
  EXPECT_LT((R.inverse() * all.delta_R).Log().norm(), 1e-4);
  EXPECT_LT((v - all.delta_v).norm(), 2e-3);
  EXPECT_LT((p - all.delta_p).norm(), 2e-5);
  EXPECT_NEAR(a.dt_s + b.dt_s, all.dt_s, 1e-12);
}

TEST(ImuPreintegration, CovarianceIsSymmetricPositiveAndGrows) {
  const SimImuMotion motion;
  const SimImuData data = test::SimulateImu(motion, 3.0, 200.0, ImuNoise{}, {}, kGravity, 9);
  ImuPreintegrator pre;
  pre.Integrate(data.samples, 0, kSec / 2);
  const Matrix15d c_short = pre.result().covariance;
  pre.Integrate(data.samples, 0, 2 * kSec);
  const Matrix15d c_long = pre.result().covariance;
  EXPECT_LT((c_long - c_long.transpose()).cwiseAbs().maxCoeff(), 1e-18);
  EXPECT_EQ(Eigen::LLT<Matrix15d>(c_long).info(), Eigen::Success);
  for (int k = 0; k < 15; ++k) EXPECT_GT(c_long(k, k), c_short(k, k));
  // Bias block is the random walk: sigma^2 * dt.
  const ImuNoise n;
  EXPECT_NEAR(c_long(9, 9), n.gyro_random_walk * n.gyro_random_walk * 2.0, 1e-15);
  EXPECT_NEAR(c_long(12, 12), n.accel_random_walk * n.accel_random_walk * 2.0, 1e-12);
}

TEST(ImuPreintegration, UpdateBiasReintegratesOnlyForLargeChanges) {
  const SimImuMotion motion;
  const SimImuData data = test::SimulateImu(motion, 2.0, 200.0, ImuNoise{}, {}, kGravity, 11);
  ImuPreintegrator pre;
  pre.Integrate(data.samples, 0, kSec);
  ImuBias small;
  small.gyro = Eigen::Vector3d(0.001, 0, 0);
  EXPECT_FALSE(pre.UpdateBias(small));
  EXPECT_TRUE(pre.result().bias.gyro.isZero());
  ImuBias large;
  large.accel = Eigen::Vector3d(0, 0.2, 0);
  EXPECT_TRUE(pre.UpdateBias(large));
  ImuPreintegrator fresh;
  fresh.Integrate(data.samples, 0, kSec, large);
  EXPECT_LT((pre.result().delta_p - fresh.result().delta_p).norm(), 1e-15);
  EXPECT_EQ(pre.result().bias.accel, large.accel);
}

TEST(ImuPreintegration, BadInputThrowsInputError) {
  const SimImuMotion motion;
  SimImuData data = test::SimulateImu(motion, 1.0, 200.0, ImuNoise{}, {}, kGravity, 13, false);
  ImuPreintegrator pre;
  std::vector<ImuSample> s = data.samples;
  EXPECT_THROW(pre.Integrate(s, kSec / 2, kSec / 2), InputError);          // empty window
  EXPECT_THROW(pre.Integrate(s, kSec / 2, kSec / 4), InputError);          // reversed
  EXPECT_THROW(pre.Integrate({}, 0, kSec / 2), InputError);                // no samples
  EXPECT_THROW(pre.Integrate(s, kSec / 2, 2 * kSec), InputError);          // not covered
  EXPECT_THROW(pre.Integrate(s, -1, kSec / 2), InputError);                // not covered
  std::vector<ImuSample> unsorted = s;
  std::swap(unsorted[10], unsorted[11]);
  EXPECT_THROW(pre.Integrate(unsorted, 0, kSec / 2), InputError);
  std::vector<ImuSample> duplicate = s;
  duplicate[11].t_ns = duplicate[10].t_ns;
  EXPECT_THROW(pre.Integrate(duplicate, 0, kSec / 2), InputError);
  std::vector<ImuSample> nan = s;
  nan[20].accel_m_s2.y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(pre.Integrate(nan, 0, kSec / 2), InputError);
  std::vector<ImuSample> gap = s;
  gap.erase(gap.begin() + 20, gap.begin() + 60);  // 0.2 s hole
  EXPECT_THROW(pre.Integrate(gap, 0, kSec / 2), InputError);
  ImuBias nan_bias;
  nan_bias.gyro.x() = std::numeric_limits<double>::infinity();
  EXPECT_THROW(pre.Integrate(s, 0, kSec / 2, nan_bias), InputError);
  // A window between two samples (no sample strictly inside) is fine.
  EXPECT_NO_THROW(pre.Integrate(s, 1'000'000, 2'000'000));
  EXPECT_EQ(pre.result().num_intervals, 1);
}

TEST(ImuPreintegration, OptionsVisitAndCheck) {
  ImuPreintegratorOptions o;
  EXPECT_NO_THROW(o.Check());
  auto reader = YamlOptionReader::FromString(
      "integration: euler\nnoise:\n  gyro_noise_density: 1.0e-3\nmax_sample_gap_s: 0.02\n",
      "test");
  o.Visit(*reader);
  reader->Finish();
  EXPECT_EQ(o.integration, "euler");
  EXPECT_DOUBLE_EQ(o.noise.gyro_noise_density, 1e-3);
  EXPECT_DOUBLE_EQ(o.max_sample_gap_s, 0.02);
  ImuPreintegratorOptions bad;
  bad.integration = "rk5";
  EXPECT_THROW(bad.Check(), InputError);
  EXPECT_THROW(ImuPreintegrator{bad}, InputError);
  bad = {};
  bad.noise.accel_noise_density = -1;
  EXPECT_THROW(bad.Check(), InputError);
  bad = {};
  bad.reintegrate_gyro_bias_rad_s = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(bad.Check(), InputError);
  EXPECT_NE(OptionsToYaml(o).find("integration"), std::string::npos);
}

}  // namespace
}  // namespace inspectmap
