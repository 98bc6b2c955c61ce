// Test helpers: analytic C2 motions with exact derivatives and simulated IMU / wheel
// readings with seeded noise (std::mt19937). Written for inspectmap's tests.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <random>
#include <vector>

#include "geometry/se3.h"
#include "geometry/so3.h"
#include "inertial/imu_preintegration.h"
#include "io/dataset.h"
#include "sensors/calibration.h"
#include "util/time.h"

namespace inspectmap::test {

// world_from_imu(t) = (Exp(theta(t)), p(t)) with sinusoidal theta and p (C-infinity).
// The body angular rate is Jr(theta) theta_dot, exactly.
struct SimImuMotion {
  Eigen::Vector3d Position(double t) const {
    return {2.0 * std::sin(0.7 * t), 1.5 * std::cos(0.5 * t), 0.5 * std::sin(1.1 * t)};
  }
  Eigen::Vector3d Velocity(double t) const {
    return {1.4 * std::cos(0.7 * t), -0.75 * std::sin(0.5 * t), 0.55 * std::cos(1.1 * t)};
  }
  Eigen::Vector3d Acceleration(double t) const {
    return {-0.98 * std::sin(0.7 * t), -0.375 * std::cos(0.5 * t), -0.605 * std::sin(1.1 * t)};
  }
  Eigen::Vector3d Theta(double t) const {
    return {0.3 * std::sin(0.9 * t), 0.2 * std::cos(1.3 * t), 1.0 * std::sin(0.4 * t)};
  }
  Eigen::Vector3d ThetaDot(double t) const {
    return {0.27 * std::cos(0.9 * t), -0.26 * std::sin(1.3 * t), 0.4 * std::cos(0.4 * t)};
  }
  NavState State(double t) const {
    return {SE3(SO3::Exp(Theta(t)), Position(t)), Velocity(t)};
  }
  Eigen::Vector3d Gyro(double t) const { return SO3::RightJacobian(Theta(t)) * ThetaDot(t); }
  Eigen::Vector3d SpecificForce(double t, const Eigen::Vector3d& gravity) const {
    return SO3::Exp(Theta(t)).inverse() * (Acceleration(t) - gravity);
  }
};

struct SimImuData {
  std::vector<ImuSample> samples;
  std::vector<ImuBias> bias;  // true bias at each sample
};

// Samples at `rate_hz` over [0, duration_s] (t_ns = k * period), with white noise
// sigma / sqrt(dt) and bias random walks sigma_walk * sqrt(dt) per sample; noise off
// when `noisy` is false (constant bias `bias0`).
inline SimImuData SimulateImu(const SimImuMotion& motion, double duration_s, double rate_hz,
                              const ImuNoise& noise, const ImuBias& bias0,
                              const Eigen::Vector3d& gravity, unsigned seed, bool noisy = true) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  const auto randn3 = [&] { return Eigen::Vector3d(n01(rng), n01(rng), n01(rng)); };
  const TimeNs period_ns = static_cast<TimeNs>(std::llround(1e9 / rate_hz));
  const double dt = NsToSeconds(period_ns);
  SimImuData out;
  ImuBias b = bias0;
  for (TimeNs t_ns = 0; NsToSeconds(t_ns) <= duration_s + 1e-12; t_ns += period_ns) {
    const double t = NsToSeconds(t_ns);
    ImuSample s;
    s.t_ns = t_ns;
    s.gyro_rad_s = motion.Gyro(t) + b.gyro;
    s.accel_m_s2 = motion.SpecificForce(t, gravity) + b.accel;
    if (noisy) {
      s.gyro_rad_s += noise.gyro_noise_density / std::sqrt(dt) * randn3();
      s.accel_m_s2 += noise.accel_noise_density / std::sqrt(dt) * randn3();
    }
    out.samples.push_back(s);
    out.bias.push_back(b);
    if (noisy) {
      b.gyro += noise.gyro_random_walk * std::sqrt(dt) * randn3();
      b.accel += noise.accel_random_walk * std::sqrt(dt) * randn3();
    }
  }
  return out;
}

// Planar differential-drive motion of the wheel frame: forward speed v(t) and yaw rate
// w(t); the true relative pose integrates them finely (heading exact, position to ~1e-9).
struct SimWheelMotion {
  double V(double t) const { return 1.0 + 0.5 * std::sin(0.8 * t); }     // [m/s]
  double W(double t) const { return 0.2 + 0.6 * std::sin(0.5 * t); }     // [rad/s]
  // Heading: the exact integral of W from 0 [rad].
  double Heading(double t) const { return 0.2 * t + 1.2 * (1.0 - std::cos(0.5 * t)); }
  // wheel_t0_from_wheel_t1 by fine midpoint quadrature of the position (heading exact).
  SE3 Delta(double t0, double t1, double step = 1e-4) const {
    const int n = static_cast<int>(std::ceil((t1 - t0) / step));
    const double h = (t1 - t0) / n;
    double x = 0.0, y = 0.0;
    for (int k = 0; k < n; ++k) {
      const double tm = t0 + (k + 0.5) * h;
      const double th = Heading(tm) - Heading(t0);
      x += V(tm) * std::cos(th) * h;
      y += V(tm) * std::sin(th) * h;
    }
    return SE3(SO3::Exp(Eigen::Vector3d(0, 0, Heading(t1) - Heading(t0))), Eigen::Vector3d(x, y, 0));
  }
};

// Wheel angular speeds [rad/s] at `rate_hz` over [0, duration_s] for `calib`, with rim
// speed noise speed_noise_density / sqrt(dt).
inline std::vector<WheelSample> SimulateWheel(const SimWheelMotion& motion,
                                              const WheelCalibration& calib, double duration_s,
                                              double rate_hz, unsigned seed, bool noisy = true) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  const TimeNs period_ns = static_cast<TimeNs>(std::llround(1e9 / rate_hz));
  const double sigma = calib.speed_noise_density / std::sqrt(NsToSeconds(period_ns));
  std::vector<WheelSample> out;
  for (TimeNs t_ns = 0; NsToSeconds(t_ns) <= duration_s + 1e-12; t_ns += period_ns) {
    const double t = NsToSeconds(t_ns);
    double s_l = motion.V(t) - 0.5 * calib.baseline_m * motion.W(t);
    double s_r = motion.V(t) + 0.5 * calib.baseline_m * motion.W(t);
    if (noisy) {
      s_l += sigma * n01(rng);
      s_r += sigma * n01(rng);
    }
    out.push_back({t_ns, s_l / calib.radius_left_m, s_r / calib.radius_right_m});
  }
  return out;
}

}  // namespace inspectmap::test
