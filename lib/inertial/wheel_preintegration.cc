// Wheel-odometry preintegration (see wheel_preintegration.h).
#include "inertial/wheel_preintegration.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <string>

#include "util/error.h"

namespace inspectmap {

namespace {

std::string Stamp(TimeNs t_ns) { return FormatSeconds(t_ns) + " s"; }

WheelSample Lerp(const WheelSample& a, const WheelSample& b, TimeNs t_ns) {
  const double s = static_cast<double>(t_ns - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
  return {t_ns, (1.0 - s) * a.left + s * b.left, (1.0 - s) * a.right + s * b.right};
}

}  // namespace

void WheelPreintegratorOptions::Visit(OptionVisitor& v) {
  v.Field("off_plane_rotation_noise", &off_plane_rotation_noise,
          "roll/pitch random walk [rad/sqrt(s)]");
  v.Field("off_plane_position_noise", &off_plane_position_noise,
          "vertical position random walk [m/sqrt(s)]");
  v.Field("lateral_slip_noise", &lateral_slip_noise, "lateral slip random walk [m/sqrt(s)]");
  v.Field("max_sample_gap_s", &max_sample_gap_s, "largest gap between wheel samples [s], 0 = any");
}

void WheelPreintegratorOptions::Check() const {
  const auto positive = [](double x) { return std::isfinite(x) && x > 0; };
  CheckOption(positive(off_plane_rotation_noise), "off_plane_rotation_noise",
              "must be finite and > 0");
  CheckOption(positive(off_plane_position_noise), "off_plane_position_noise",
              "must be finite and > 0");
  CheckOption(positive(lateral_slip_noise), "lateral_slip_noise", "must be finite and > 0");
  CheckOption(std::isfinite(max_sample_gap_s) && max_sample_gap_s >= 0, "max_sample_gap_s",
              "must be finite and >= 0");
}

CleanedWheelStream CleanWheelSamples(std::span<const WheelSample> samples, const WheelCalibration& calibration,
                                     double max_speed_rad_s) {
  CleanedWheelStream out;
  out.samples.reserve(samples.size());
  auto event = [&](const std::string& line) {
    if (out.events.size() < 20) out.events.push_back(line);
  };
  const bool ticks = calibration.ticks_per_revolution > 0;
  const double rad_per_tick = ticks ? 2.0 * std::numbers::pi / calibration.ticks_per_revolution : 0.0;
  // Ticks: speed of one wheel between two (offset-corrected) counts [rad/s].
  auto speed = [&](double c0, double c1, TimeNs t0, TimeNs t1) {
    return rad_per_tick * (c1 - c0) / NsToSeconds(t1 - t0);
  };
  std::array<double, 2> offset = {0, 0};  // added to the raw counts
  for (size_t k = 0; k < samples.size(); ++k) {
    WheelSample s = samples[k];
    if (!std::isfinite(s.left) || !std::isfinite(s.right)) {
      ++out.dropped;
      event("wheel sample at " + Stamp(s.t_ns) + " is not finite: dropped");
      continue;
    }
    if (!ticks) {
      if (std::abs(s.left) > max_speed_rad_s || std::abs(s.right) > max_speed_rad_s) {
        ++out.dropped;
        event("wheel sample at " + Stamp(s.t_ns) + " reads an implausible speed: dropped");
        continue;
      }
      out.samples.push_back(s);
      continue;
    }
    if (out.samples.empty()) {
      out.samples.push_back(s);
      continue;
    }
    const WheelSample& p = out.samples.back();
    std::array<double, 2> raw = {s.left, s.right};
    const std::array<double, 2> prev = {p.left, p.right};
    bool bad = false;
    for (int w = 0; w < 2; ++w) {
      double c = raw[w] + offset[w];
      if (std::abs(speed(prev[w], c, p.t_ns, s.t_ns)) <= max_speed_rad_s) continue;
      // A wrap-around of a 16- or 32-bit counter (signed or unsigned).
      bool fixed = false;
      for (double range : {65536.0, 4294967296.0}) {
        for (double sign : {1.0, -1.0}) {
          if (std::abs(speed(prev[w], c + sign * range, p.t_ns, s.t_ns)) <= max_speed_rad_s) {
            offset[w] += sign * range;
            ++out.unwrapped;
            event("wheel counter wrap-around at " + Stamp(s.t_ns) + ": unwrapped");
            fixed = true;
            break;
          }
        }
        if (fixed) break;
      }
      if (fixed) continue;
      // A jump: a reset if the next sample continues from the jumped count, else a
      // one-sample glitch.
      const bool persistent =
          k + 1 < samples.size() &&
          std::abs(speed(c, (w == 0 ? samples[k + 1].left : samples[k + 1].right) + offset[w], s.t_ns,
                         samples[k + 1].t_ns)) <= max_speed_rad_s;
      if (!persistent) {
        bad = true;
      } else {
        // Re-base: this interval continues at the previous interval's tick rate.
        double rate = 0;
        if (out.samples.size() >= 2) {
          const WheelSample& q = out.samples[out.samples.size() - 2];
          rate = ((w == 0 ? p.left : p.right) - (w == 0 ? q.left : q.right)) / NsToSeconds(p.t_ns - q.t_ns);
        }
        offset[w] += prev[w] + rate * NsToSeconds(s.t_ns - p.t_ns) - c;
        ++out.rebased;
        event("wheel counter jump at " + Stamp(s.t_ns) + ": re-based");
      }
    }
    if (bad) {
      ++out.dropped;
      event("wheel sample at " + Stamp(s.t_ns) + " jumps: dropped");
      continue;
    }
    s.left = raw[0] + offset[0];
    s.right = raw[1] + offset[1];
    out.samples.push_back(s);
  }
  return out;
}

SO3 PreintegratedWheel::CorrectedDeltaR(const Eigen::Vector3d& c) const {
  return delta_R * SO3::Exp(dR_dc() * (c - calibration_correction));
}

Eigen::Vector3d PreintegratedWheel::CorrectedDeltaP(const Eigen::Vector3d& c) const {
  return delta_p + dp_dc() * (c - calibration_correction);
}

WheelPreintegrator::WheelPreintegrator(const WheelCalibration& calibration,
                                       const WheelPreintegratorOptions& options)
    : calibration_(calibration), options_(options) {
  calibration_.Check();
  options_.Check();
}

void WheelPreintegrator::Integrate(std::span<const WheelSample> samples, TimeNs t0_ns,
                                   TimeNs t1_ns, const Eigen::Vector3d& correction) {
  if (t1_ns <= t0_ns)
    throw InputError("wheel window [" + Stamp(t0_ns) + ", " + Stamp(t1_ns) + "] is empty");
  if (samples.empty()) throw InputError("no wheel samples to integrate");
  for (size_t k = 0; k < samples.size(); ++k) {
    if (!std::isfinite(samples[k].left) || !std::isfinite(samples[k].right))
      throw InputError("wheel sample " + std::to_string(k) + " at " + Stamp(samples[k].t_ns) +
                       " is not finite");
    if (k > 0 && samples[k].t_ns <= samples[k - 1].t_ns)
      throw InputError("wheel samples not strictly increasing in time: sample " +
                       std::to_string(k) + " at " + Stamp(samples[k].t_ns));
  }
  if (samples.front().t_ns > t0_ns || samples.back().t_ns < t1_ns)
    throw InputError("wheel samples [" + Stamp(samples.front().t_ns) + ", " +
                     Stamp(samples.back().t_ns) + "] do not cover the window [" + Stamp(t0_ns) +
                     ", " + Stamp(t1_ns) + "]");
  const auto by_time = [](const WheelSample& s, TimeNs t) { return s.t_ns < t; };
  size_t k0 = std::lower_bound(samples.begin(), samples.end(), t0_ns, by_time) - samples.begin();
  if (samples[k0].t_ns > t0_ns) --k0;
  const size_t k1 =
      std::lower_bound(samples.begin() + k0, samples.end(), t1_ns, by_time) - samples.begin();
  const TimeNs max_gap_ns = SecondsToNs(options_.max_sample_gap_s);

  std::vector<WheelSample> s;
  s.reserve(k1 - k0 + 1);
  s.push_back(samples[k0].t_ns == t0_ns ? samples[k0] : Lerp(samples[k0], samples[k0 + 1], t0_ns));
  for (size_t k = k0 + 1; k < k1; ++k) s.push_back(samples[k]);
  s.push_back(samples[k1].t_ns == t1_ns ? samples[k1] : Lerp(samples[k1 - 1], samples[k1], t1_ns));
  for (size_t k = k0 + 1; k <= k1 && max_gap_ns > 0; ++k) {
    if (samples[k].t_ns - samples[k - 1].t_ns > max_gap_ns)
      throw InputError("gap of " + std::to_string(NsToSeconds(samples[k].t_ns - samples[k - 1].t_ns)) +
                       " s in the wheel samples before " + Stamp(samples[k].t_ns));
  }

  const bool ticks = calibration_.ticks_per_revolution > 0;
  const double rad_per_tick =
      ticks ? 2.0 * std::numbers::pi / calibration_.ticks_per_revolution : 0.0;
  intervals_.clear();
  intervals_.reserve(s.size() - 1);
  for (size_t k = 0; k + 1 < s.size(); ++k) {
    Interval in;
    in.dt = NsToSeconds(s[k + 1].t_ns - s[k].t_ns);
    if (ticks) {
      in.w_left = rad_per_tick * (s[k + 1].left - s[k].left) / in.dt;
      in.w_right = rad_per_tick * (s[k + 1].right - s[k].right) / in.dt;
    } else {
      in.w_left = 0.5 * (s[k].left + s[k + 1].left);
      in.w_right = 0.5 * (s[k].right + s[k + 1].right);
    }
    intervals_.push_back(in);
  }
  t0_ns_ = t0_ns;
  t1_ns_ = t1_ns;
  Run(correction);
}

void WheelPreintegrator::Reintegrate(const Eigen::Vector3d& correction) {
  IM_CHECK(!intervals_.empty());
  Run(correction);
}

void WheelPreintegrator::Run(const Eigen::Vector3d& correction) {
  PreintegratedWheel r;
  r.t0_ns = t0_ns_;
  r.t1_ns = t1_ns_;
  r.dt_s = NsToSeconds(t1_ns_ - t0_ns_);
  r.num_intervals = static_cast<int>(intervals_.size());
  r.calibration_correction = correction;
  const double r_l = calibration_.radius_left_m + correction.x();
  const double r_r = calibration_.radius_right_m + correction.y();
  const double b = calibration_.baseline_m + correction.z();
  if (!(r_l > 0 && r_r > 0 && b > 0))
    throw InputError("wheel calibration correction makes a radius or the baseline <= 0");
  const double var_s = calibration_.speed_noise_density * calibration_.speed_noise_density;
  const double var_rot = options_.off_plane_rotation_noise * options_.off_plane_rotation_noise;
  const double var_z = options_.off_plane_position_noise * options_.off_plane_position_noise;
  const double var_lat = options_.lateral_slip_noise * options_.lateral_slip_noise;
  const Eigen::Vector3d e_x = Eigen::Vector3d::UnitX(), e_z = Eigen::Vector3d::UnitZ();

  SO3 R;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Matrix6d P = Matrix6d::Zero();
  Matrix63d J = Matrix63d::Zero();
  for (const Interval& in : intervals_) {
    const double dt = in.dt;
    const double s_l = r_l * in.w_left, s_r = r_r * in.w_right;
    const double v = 0.5 * (s_l + s_r), w = (s_r - s_l) / b;
    const Eigen::Vector3d phi = (w * dt) * e_z;
    const SO3 dR = SO3::Exp(phi), Rh = SO3::Exp(0.5 * phi);
    const Eigen::Vector3d lin = (v * dt) * e_x;
    const Eigen::Matrix3d R0 = R.matrix();
    const Eigen::Matrix3d Rh_m = Rh.matrix();

    // Linearisation x' = A x + B e, x = [phi, p], e = [d s_l, d s_r, d b].
    Matrix6d A = Matrix6d::Identity();
    A.topLeftCorner<3, 3>() = dR.matrix().transpose();
    A.bottomLeftCorner<3, 3>() = -R0 * Hat(Rh * lin);
    const Eigen::RowVector3d dphi_de = (dt / b) * Eigen::RowVector3d(-1.0, 1.0, -w);
    Eigen::Matrix<double, 6, 3> B;
    B.topRows<3>() = SO3::RightJacobian(phi) * e_z * dphi_de;
    B.bottomRows<3>() =
        R0 * (-0.5 * Rh_m * Hat(lin) * SO3::RightJacobian(0.5 * phi) * e_z * dphi_de +
              Rh_m * e_x * Eigen::RowVector3d(0.5 * dt, 0.5 * dt, 0.0));

    const Eigen::Matrix<double, 6, 2> Bs = B.leftCols<2>();
    P = A * P * A.transpose() + (var_s / dt) * Bs * Bs.transpose();
    P(0, 0) += var_rot * dt;
    P(1, 1) += var_rot * dt;
    const Eigen::Vector3d side = R0 * Eigen::Vector3d::UnitY();
    P.bottomRightCorner<3, 3>() += (var_lat * dt) * side * side.transpose();
    P(5, 5) += var_z * dt;
    J = A * J + B * Eigen::Vector3d(in.w_left, in.w_right, 1.0).asDiagonal();

    p += R0 * (Rh * lin);
    R = R * dR;
    r.distance_m += std::abs(v) * dt;
  }
  r.delta_R = R;
  r.delta_p = p;
  r.covariance = 0.5 * (P + P.transpose());
  r.calibration_jacobian = J;
  result_ = r;
}

}  // namespace inspectmap

namespace inspectmap {

std::optional<PreintegratedWheel> IntegrateWheelSpan(std::span<const WheelSample> w,
                                                     const WheelCalibration& calibration,
                                                     const WheelPreintegratorOptions& options, TimeNs t0, TimeNs t1,
                                                     const Eigen::Vector3d& correction) {
  if (w.size() < 2 || t1 <= t0 || w.front().t_ns > t0 || w.back().t_ns < t1) return std::nullopt;
  const auto by_time = [](const WheelSample& a, TimeNs t) { return a.t_ns < t; };
  size_t k0 = static_cast<size_t>(std::lower_bound(w.begin(), w.end(), t0, by_time) - w.begin());
  if (k0 > 0) --k0;
  size_t k1 = static_cast<size_t>(std::lower_bound(w.begin() + static_cast<std::ptrdiff_t>(k0), w.end(), t1,
                                                   by_time) - w.begin());
  k1 = std::min(k1 + 1, w.size());
  try {
    WheelPreintegrator pre(calibration, options);
    pre.Integrate(w.subspan(k0, k1 - k0), t0, t1, correction);
    return pre.result();
  } catch (const InputError&) {
    return std::nullopt;  // a gap in the stream
  }
}

}  // namespace inspectmap
