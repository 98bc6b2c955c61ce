// Static initialisation (see static_init.h).
#include "inertial/static_init.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "util/error.h"

namespace inspectmap {

namespace {

void CheckSamples(std::span<const ImuSample> imu) {
  for (size_t k = 0; k < imu.size(); ++k) {
    if (!imu[k].gyro_rad_s.allFinite() || !imu[k].accel_m_s2.allFinite())
      throw InputError("IMU sample " + std::to_string(k) + " at " + FormatSeconds(imu[k].t_ns) +
                       " s is not finite");
    if (k > 0 && imu[k].t_ns <= imu[k - 1].t_ns)
      throw InputError("IMU samples not strictly increasing in time at sample " +
                       std::to_string(k) + " (" + FormatSeconds(imu[k].t_ns) + " s)");
  }
}

// Means and per-axis standard deviations of samples [begin, end).
struct WindowStats {
  Eigen::Vector3d gyro_mean, accel_mean, gyro_std, accel_std;
};

WindowStats Stats(std::span<const ImuSample> imu, size_t begin, size_t end) {
  Eigen::Vector3d sg = Eigen::Vector3d::Zero(), sa = Eigen::Vector3d::Zero();
  Eigen::Vector3d qg = Eigen::Vector3d::Zero(), qa = Eigen::Vector3d::Zero();
  for (size_t k = begin; k < end; ++k) {
    sg += imu[k].gyro_rad_s;
    sa += imu[k].accel_m_s2;
  }
  const double n = static_cast<double>(end - begin);
  WindowStats s;
  s.gyro_mean = sg / n;
  s.accel_mean = sa / n;
  for (size_t k = begin; k < end; ++k) {
    qg += (imu[k].gyro_rad_s - s.gyro_mean).cwiseAbs2();
    qa += (imu[k].accel_m_s2 - s.accel_mean).cwiseAbs2();
  }
  s.gyro_std = (qg / n).cwiseSqrt();
  s.accel_std = (qa / n).cwiseSqrt();
  return s;
}

size_t FirstAtOrAfter(std::span<const ImuSample> imu, TimeNs t_ns) {
  return std::lower_bound(imu.begin(), imu.end(), t_ns,
                          [](const ImuSample& s, TimeNs t) { return s.t_ns < t; }) -
         imu.begin();
}

}  // namespace

void StaticInitOptions::Visit(OptionVisitor& v) {
  v.Field("window_s", &window_s, "length of the still test window [s]");
  v.Field("hop_s", &hop_s, "step between test windows [s]");
  v.Field("max_gyro_std_rad_s", &max_gyro_std_rad_s, "norm of the per-axis gyro std [rad/s]");
  v.Field("max_accel_std_m_s2", &max_accel_std_m_s2, "norm of the per-axis accel std [m/s^2]");
  v.Field("max_gravity_error_m_s2", &max_gravity_error_m_s2,
          "largest | |mean accel| - gravity | [m/s^2]");
  v.Field("min_still_s", &min_still_s, "shortest still start accepted [s]");
  v.Field("gravity_m_s2", &gravity_m_s2, "local gravity magnitude [m/s^2]");
  v.Field("accel_bias_prior", &accel_bias_prior,
          "accelerometer bias prior x y z in the IMU frame [m/s^2] (empty = zero)");
  v.Field("accel_bias_prior_std_m_s2", &accel_bias_prior_std_m_s2,
          "1-sigma uncertainty of the bias prior per axis [m/s^2]");
}

void StaticInitOptions::Check() const {
  const auto positive = [](double x) { return std::isfinite(x) && x > 0; };
  CheckOption(positive(window_s), "window_s", "must be finite and > 0");
  CheckOption(positive(hop_s) && hop_s <= window_s, "hop_s", "must be > 0 and <= window_s");
  CheckOption(positive(max_gyro_std_rad_s), "max_gyro_std_rad_s", "must be finite and > 0");
  CheckOption(positive(max_accel_std_m_s2), "max_accel_std_m_s2", "must be finite and > 0");
  CheckOption(positive(max_gravity_error_m_s2), "max_gravity_error_m_s2",
              "must be finite and > 0");
  CheckOption(positive(min_still_s) && min_still_s >= window_s, "min_still_s",
              "must be finite and >= window_s");
  CheckOption(positive(gravity_m_s2), "gravity_m_s2", "must be finite and > 0");
  CheckOption(accel_bias_prior.empty() || accel_bias_prior.size() == 3, "accel_bias_prior",
              "must be empty or have 3 entries (x y z)");
  for (double b : accel_bias_prior)
    CheckOption(std::isfinite(b), "accel_bias_prior", "entries must be finite");
  CheckOption(positive(accel_bias_prior_std_m_s2), "accel_bias_prior_std_m_s2",
              "must be finite and > 0");
}

Eigen::Vector3d StaticInitOptions::AccelBiasPrior() const {
  if (accel_bias_prior.size() != 3) return Eigen::Vector3d::Zero();
  return {accel_bias_prior[0], accel_bias_prior[1], accel_bias_prior[2]};
}

StaticInitResult EstimateStatic(std::span<const ImuSample> imu, TimeNs t0_ns, TimeNs t1_ns,
                                const StaticInitOptions& options) {
  options.Check();
  const Eigen::Vector3d accel_bias = options.AccelBiasPrior();
  CheckSamples(imu);
  const size_t begin = FirstAtOrAfter(imu, t0_ns);
  const size_t end = FirstAtOrAfter(imu, t1_ns + 1);  // one past the last sample <= t1
  if (end < begin + 2)
    throw InputError("fewer than 2 IMU samples in the still window [" + FormatSeconds(t0_ns) +
                     ", " + FormatSeconds(t1_ns) + "] s");
  const WindowStats s = Stats(imu, begin, end);
  const Eigen::Vector3d f = s.accel_mean - accel_bias;
  if (f.norm() < 1e-6)
    throw InputError("mean acceleration over the still window is zero: no gravity direction");
  StaticInitResult r;
  r.start_ns = imu[begin].t_ns;
  r.end_ns = imu[end - 1].t_ns;
  r.num_samples = static_cast<int>(end - begin);
  r.up_in_imu = f.normalized();
  r.world_from_imu = SO3(Eigen::Quaterniond::FromTwoVectors(r.up_in_imu, Eigen::Vector3d::UnitZ()));
  r.gyro_bias = s.gyro_mean;
  r.mean_accel = s.accel_mean;
  r.gyro_std = s.gyro_std;
  r.accel_std = s.accel_std;
  r.accel_bias_used = accel_bias;
  // Across gravity: the accel std projected on the plane normal to up, per axis, over
  // sqrt(N) (standard error of the mean), combined with the prior's std.
  const Eigen::Matrix3d perp = Eigen::Matrix3d::Identity() - r.up_in_imu * r.up_in_imu.transpose();
  const double noise_var_perp =
      (perp * s.accel_std.cwiseAbs2().asDiagonal() * perp).trace() / 2.0 / r.num_samples;
  const double sigma_perp = std::sqrt(options.accel_bias_prior_std_m_s2 *
                                          options.accel_bias_prior_std_m_s2 +
                                      noise_var_perp);
  r.gravity_direction_std_deg = std::atan2(sigma_perp, f.norm()) * 180.0 / std::numbers::pi;
  return r;
}

std::optional<StaticInitResult> DetectStaticStart(std::span<const ImuSample> imu,
                                                  const StaticInitOptions& options) {
  options.Check();
  CheckSamples(imu);
  if (imu.size() < 2) return std::nullopt;
  const TimeNs window_ns = SecondsToNs(options.window_s);
  const TimeNs hop_ns = SecondsToNs(options.hop_s);
  const TimeNs t_start = imu.front().t_ns;
  TimeNs still_end = t_start;  // end of the last still window
  bool any = false;
  for (TimeNs ws = t_start; ws + window_ns <= imu.back().t_ns; ws += hop_ns) {
    const size_t b = FirstAtOrAfter(imu, ws);
    const size_t e = FirstAtOrAfter(imu, ws + window_ns + 1);
    if (e < b + 2) break;  // a hole in the stream ends the still start
    const WindowStats s = Stats(imu, b, e);
    const bool still = s.gyro_std.norm() <= options.max_gyro_std_rad_s &&
                       s.accel_std.norm() <= options.max_accel_std_m_s2 &&
                       std::abs(s.accel_mean.norm() - options.gravity_m_s2) <=
                           options.max_gravity_error_m_s2;
    if (!still) break;
    any = true;
    still_end = imu[e - 1].t_ns;
  }
  if (!any || NsToSeconds(still_end - t_start) < options.min_still_s) return std::nullopt;
  return EstimateStatic(imu, t_start, still_end, options);
}

}  // namespace inspectmap
