// IMU preintegration (see imu_preintegration.h for the conventions).
#include "inertial/imu_preintegration.h"

#include <algorithm>
#include <cmath>

#include "util/error.h"

namespace inspectmap {

namespace {

bool AllFinite(const ImuSample& s) {
  return s.gyro_rad_s.allFinite() && s.accel_m_s2.allFinite();
}

ImuSample Lerp(const ImuSample& a, const ImuSample& b, TimeNs t_ns) {
  const double s = static_cast<double>(t_ns - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
  ImuSample out;
  out.t_ns = t_ns;
  out.gyro_rad_s = (1.0 - s) * a.gyro_rad_s + s * b.gyro_rad_s;
  out.accel_m_s2 = (1.0 - s) * a.accel_m_s2 + s * b.accel_m_s2;
  return out;
}

std::string Stamp(TimeNs t_ns) { return FormatSeconds(t_ns) + " s"; }

// Exp(phi) as a matrix and the right Jacobian Jr(phi), sharing W = [phi]x and W^2:
//   Exp = I + a W + b W^2,  Jr = I - b W + c W^2,
//   a = sin t / t, b = (1 - cos t) / t^2, c = (t - sin t) / t^3, t = |phi|.
// Below t = 0.1 rad (every per-sample angle of a 200 Hz IMU below 20 rad/s) the
// coefficients come from their Taylor series to t^8 (relative error < 1e-16), with no
// trigonometry; this replaces SO3::Exp (quaternion, sincos) in the inner loop.
struct ExpJr {
  Eigen::Matrix3d R, Jr;
};
ExpJr ExpAndRightJacobian(const Eigen::Vector3d& phi) {
  const double t2 = phi.squaredNorm();
  double a, b, c;
  if (t2 < 1e-2) {
    a = 1.0 - t2 / 6.0 * (1.0 - t2 / 20.0 * (1.0 - t2 / 42.0 * (1.0 - t2 / 72.0)));
    b = 0.5 - t2 / 24.0 * (1.0 - t2 / 30.0 * (1.0 - t2 / 56.0 * (1.0 - t2 / 90.0)));
    c = 1.0 / 6.0 - t2 / 120.0 * (1.0 - t2 / 42.0 * (1.0 - t2 / 72.0 * (1.0 - t2 / 110.0)));
  } else {
    const double t = std::sqrt(t2);
    const double st = std::sin(t), ct = std::cos(t);
    a = st / t;
    b = (1.0 - ct) / t2;
    c = (t - st) / (t2 * t);
  }
  const Eigen::Matrix3d W = Hat(phi);
  Eigen::Matrix3d W2 = phi * phi.transpose();  // [phi]x^2 = phi phi^T - |phi|^2 I
  W2.diagonal().array() -= t2;
  ExpJr out;
  out.R = a * W + b * W2;
  out.R.diagonal().array() += 1.0;
  out.Jr = c * W2 - b * W;
  out.Jr.diagonal().array() += 1.0;
  return out;
}

// Interval length [s] (NsToSeconds, inlined for the sub-second case).
inline double IntervalSeconds(TimeNs d) {
  return d < kNsPerSecond ? static_cast<double>(d) * 1e-9 : NsToSeconds(d);
}

// [x]x M for a 3xN M, by cross products (6N multiplications instead of 9N).
template <int N, typename Derived>
inline Eigen::Matrix<double, 3, N> SkewTimes(const Eigen::Vector3d& x,
                                             const Eigen::MatrixBase<Derived>& M) {
  Eigen::Matrix<double, 3, N> R;
  R.row(0) = x.y() * M.row(2) - x.z() * M.row(1);
  R.row(1) = x.z() * M.row(0) - x.x() * M.row(2);
  R.row(2) = x.x() * M.row(1) - x.y() * M.row(0);
  return R;
}

// One integration step linearised in the error state x = [phi_s, v, p], where the
// rotation error is expressed in the frame at t0 (phi_s = delta_R phi, a left
// perturbation of delta_R; converted to the right perturbation of the interface at the
// end of Run). In that frame the rotation block of the step map is the identity and the
// velocity/position blocks are skew matrices of rotated accelerations:
//   x' = A x + B e,  A = [I, 0, 0; Nv, I, 0; Np, dt I, I],
//   B = [Br, 0; Bvg, Bva; Bpg, Bpa]   for the input error e = [bg, ba].
// Euler and midpoint have Np = (h / dt) Nv, Bpg = (h / dt) Bvg, Bpa = (h / dt) Bva with
// h = dt^2 / 2 (`proportional`), which saves products.
struct Step {
  double dt = 0.0, h = 0.0;
  bool proportional = true;
  Eigen::Vector3d nv, np;  // Nv = [nv]x, Np = [np]x (skew, see above)
  Eigen::Matrix3d Br, Bvg, Bva, Bpg, Bpa;

  // P' = A P A^T + G + G^T for a symmetric P, by 3x3 blocks (N = Nv, M = Np):
  //   rr' = rr,  rv' = rr N^T + rv,  rp' = rr M^T + dt rv + rp,
  //   vv' = vv + N rv + (N rv)^T + N rr N^T,
  //   vp' = vp + dt vv + N rp + dt N rv + rv^T M^T + N rr M^T,
  //   pp' = pp + dt (vp + vp^T) + dt^2 vv + M rp + (M rp)^T + dt (M rv + (M rv)^T) + M rr M^T.
  // With G given, also adds G + G^T (the noise and cross terms) in the same pass.
  void PropagateSymmetric(Matrix9d& P, const Matrix9d& G) const {
    // In place: the products first (they read rr, rv, rp), then the blocks in the order
    // pp, vp, vv, rp, rv, rr, each before the blocks it reads are overwritten.
    const auto Prr = P.block<3, 3>(0, 0);
    const auto Prv = P.block<3, 3>(0, 3);
    const auto Prp = P.block<3, 3>(0, 6);
    // N X M^T with skew N, M: (M (N X)^T)^T.
    Eigen::Matrix3d Tp, Up, Wp, Qvp, Qpp;
    const Eigen::Matrix3d Tv = SkewTimes<3>(nv, Prr);
    const Eigen::Matrix3d Uv = SkewTimes<3>(nv, Prv);
    const Eigen::Matrix3d Wv = SkewTimes<3>(nv, Prp);
    const Eigen::Matrix3d Qvv = SkewTimes<3>(nv, Tv.transpose()).transpose();
    if (proportional) {
      const double k = h / dt;
      Tp = k * Tv;
      Up = k * Uv;
      Wp = k * Wv;
      Qvp = k * Qvv;
      Qpp = (k * k) * Qvv;
    } else {
      Tp = SkewTimes<3>(np, Prr);
      Up = SkewTimes<3>(np, Prv);
      Wp = SkewTimes<3>(np, Prp);
      Qvp = SkewTimes<3>(np, Tv.transpose()).transpose();
      Qpp = SkewTimes<3>(np, Tp.transpose()).transpose();
    }
    const auto g = [&G](int i, int j) { return G.block<3, 3>(3 * i, 3 * j); };
    auto Pvv = P.block<3, 3>(3, 3);
    auto Pvp = P.block<3, 3>(3, 6);
    auto Ppp = P.block<3, 3>(6, 6);
    Ppp += dt * (Pvp + Pvp.transpose()) + (dt * dt) * Pvv + Wp + Wp.transpose() +
           dt * (Up + Up.transpose()) + Qpp + g(2, 2) + g(2, 2).transpose();
    Pvp += dt * Pvv + Wv + dt * Uv + Up.transpose() + Qvp + g(1, 2) + g(2, 1).transpose();
    Pvv += Uv + Uv.transpose() + Qvv + g(1, 1) + g(1, 1).transpose();
    P.block<3, 3>(0, 6) += Tp.transpose() + dt * Prv + g(0, 2) + g(2, 0).transpose();
    P.block<3, 3>(0, 3) += Tv.transpose() + g(0, 1) + g(1, 0).transpose();
    P.block<3, 3>(0, 0) += g(0, 0) + g(0, 0).transpose();
    P.block<3, 3>(3, 0) = P.block<3, 3>(0, 3).transpose();
    P.block<3, 3>(6, 0) = P.block<3, 3>(0, 6).transpose();
    P.block<3, 3>(6, 3) = Pvp.transpose();
  }

  // X = A X in place, for a 9x6 X whose top-right 3x3 block is zero (bias Jacobians and
  // cross covariances: the rotation does not depend on the accel bias).
  void ApplyA(Matrix96d& X) const {
    const Eigen::Matrix3d NvXr = SkewTimes<3>(nv, X.block<3, 3>(0, 0));
    X.bottomRows<3>() += dt * X.middleRows<3>(3);  // before the velocity rows change
    if (proportional) {
      X.block<3, 3>(6, 0) += (h / dt) * NvXr;
    } else {
      X.block<3, 3>(6, 0) += SkewTimes<3>(np, X.block<3, 3>(0, 0));
    }
    X.block<3, 3>(3, 0) += NvXr;
  }
  // X += B.
  void AddB(Matrix96d& X) const {
    X.block<3, 3>(0, 0) += Br;
    X.block<3, 3>(3, 0) += Bvg;
    X.block<3, 3>(3, 3) += Bva;
    X.block<3, 3>(6, 0) += Bpg;
    X.block<3, 3>(6, 3) += Bpa;
  }
  // X += B diag(d).
  void AddB(Matrix96d& X, const Vector6d& d) const {
    const auto dg = d.head<3>().asDiagonal();
    const auto da = d.tail<3>().asDiagonal();
    X.block<3, 3>(0, 0) += Br * dg;
    X.block<3, 3>(3, 0) += Bvg * dg;
    X.block<3, 3>(3, 3) += Bva * da;
    X.block<3, 3>(6, 0) += Bpg * dg;
    X.block<3, 3>(6, 3) += Bpa * da;
  }

  // G = F B^T for a 9x6 F.
  Matrix9d TimesBTransposed(const Matrix96d& F) const {
    Matrix9d G;
    const auto Fg = F.leftCols<3>();
    const auto Fa = F.rightCols<3>();
    G.leftCols<3>().noalias() = Fg * Br.transpose();
    Eigen::Matrix<double, 9, 3> K;
    K.noalias() = Fg * Bvg.transpose();
    K.noalias() += Fa * Bva.transpose();
    G.middleCols<3>(3) = K;
    if (proportional) {
      G.rightCols<3>() = (h / dt) * K;
    } else {
      G.rightCols<3>().noalias() = Fg * Bpg.transpose();
      G.rightCols<3>().noalias() += Fa * Bpa.transpose();
    }
    return G;
  }
};

// Values of gyro and accel at time t by Lagrange interpolation over up to four raw
// samples around t (`raw` sorted, raw[j].t <= t <= raw[j + 1].t): the cubic through
// j-1..j+2 where both neighbours exist, else the quadratic or the line.
void InterpolateAt(const std::vector<ImuSample>& raw, size_t j, TimeNs t_ns,
                   Eigen::Vector3d* gyro, Eigen::Vector3d* accel) {
  size_t lo = j, hi = j + 1;
  if (lo > 0) --lo;
  if (hi + 1 < raw.size()) ++hi;
  const size_t n = hi - lo + 1;
  double x[4];
  for (size_t i = 0; i < n; ++i) x[i] = static_cast<double>(raw[lo + i].t_ns - t_ns) * 1e-9;
  gyro->setZero();
  accel->setZero();
  for (size_t i = 0; i < n; ++i) {
    double num = 1.0, den = 1.0;
    for (size_t m = 0; m < n; ++m) {
      if (m == i) continue;
      num *= -x[m];
      den *= x[i] - x[m];
    }
    const double w = num / den;
    *gyro += w * raw[lo + i].gyro_rad_s;
    *accel += w * raw[lo + i].accel_m_s2;
  }
}

}  // namespace

std::string ToString(ImuIntegration method) {
  switch (method) {
    case ImuIntegration::kEuler: return "euler";
    case ImuIntegration::kMidpoint: return "midpoint";
    case ImuIntegration::kRk4: return "rk4";
  }
  return "?";
}

ImuIntegration ImuIntegrationFromString(const std::string& name) {
  if (name == "euler") return ImuIntegration::kEuler;
  if (name == "midpoint") return ImuIntegration::kMidpoint;
  if (name == "rk4") return ImuIntegration::kRk4;
  throw InputError("unknown IMU integration '" + name + "' (expected euler, midpoint or rk4)");
}

void ImuPreintegratorOptions::Visit(OptionVisitor& v) {
  v.Field("integration", &integration, "euler | midpoint | rk4");
  v.Section("noise", &noise);
  v.Field("propagate_bias_walk", &propagate_bias_walk,
          "joint 15x15 covariance with the in-window bias random walk");
  v.Field("reintegrate_gyro_bias_rad_s", &reintegrate_gyro_bias_rad_s,
          "gyro bias change that triggers re-integration [rad/s]");
  v.Field("reintegrate_accel_bias_m_s2", &reintegrate_accel_bias_m_s2,
          "accel bias change that triggers re-integration [m/s^2]");
  v.Field("max_sample_gap_s", &max_sample_gap_s, "largest gap between IMU samples [s], 0 = any");
}

void ImuPreintegratorOptions::Check() const {
  CheckOption(integration == "euler" || integration == "midpoint" || integration == "rk4",
              "integration", "must be euler, midpoint or rk4, not '" + integration + "'");
  noise.Check();
  const auto non_negative = [](double x) { return std::isfinite(x) && x >= 0; };
  CheckOption(non_negative(reintegrate_gyro_bias_rad_s), "reintegrate_gyro_bias_rad_s",
              "must be finite and >= 0");
  CheckOption(non_negative(reintegrate_accel_bias_m_s2), "reintegrate_accel_bias_m_s2",
              "must be finite and >= 0");
  CheckOption(non_negative(max_sample_gap_s), "max_sample_gap_s", "must be finite and >= 0");
}

SO3 PreintegratedImu::CorrectedDeltaR(const ImuBias& b) const {
  return delta_R * SO3::Exp(dR_dbg() * (b.gyro - bias.gyro));
}

Eigen::Vector3d PreintegratedImu::CorrectedDeltaV(const ImuBias& b) const {
  return delta_v + dv_dbg() * (b.gyro - bias.gyro) + dv_dba() * (b.accel - bias.accel);
}

Eigen::Vector3d PreintegratedImu::CorrectedDeltaP(const ImuBias& b) const {
  return delta_p + dp_dbg() * (b.gyro - bias.gyro) + dp_dba() * (b.accel - bias.accel);
}

NavState PredictNavState(const NavState& start, const PreintegratedImu& pim, const ImuBias& bias,
                         const Eigen::Vector3d& gravity_in_world) {
  const SO3& R_i = start.world_from_imu.rotation();
  const Eigen::Vector3d& p_i = start.world_from_imu.translation();
  const Eigen::Vector3d& v_i = start.velocity_in_world;
  const double dt = pim.dt_s;
  NavState out;
  out.world_from_imu = SE3(R_i * pim.CorrectedDeltaR(bias),
                           p_i + v_i * dt + 0.5 * dt * dt * gravity_in_world +
                               R_i * pim.CorrectedDeltaP(bias));
  out.velocity_in_world = v_i + gravity_in_world * dt + R_i * pim.CorrectedDeltaV(bias);
  return out;
}

Vector9d NavStateError(const NavState& start, const NavState& predicted, const NavState& truth) {
  const SO3 R_i_inv = start.world_from_imu.rotation().inverse();
  Vector9d e;
  e.head<3>() =
      (predicted.world_from_imu.rotation().inverse() * truth.world_from_imu.rotation()).Log();
  e.segment<3>(3) = R_i_inv * (truth.velocity_in_world - predicted.velocity_in_world);
  e.tail<3>() =
      R_i_inv * (truth.world_from_imu.translation() - predicted.world_from_imu.translation());
  return e;
}

ImuPreintegrator::ImuPreintegrator(const ImuPreintegratorOptions& options) : options_(options) {
  options_.Check();
  method_ = ImuIntegrationFromString(options_.integration);
}

void ImuPreintegrator::Integrate(std::span<const ImuSample> samples, TimeNs t0_ns, TimeNs t1_ns,
                                 const ImuBias& bias) {
  if (t1_ns <= t0_ns)
    throw InputError("IMU window [" + Stamp(t0_ns) + ", " + Stamp(t1_ns) + "] is empty");
  if (samples.empty()) throw InputError("no IMU samples to integrate");
  if (!bias.vector().allFinite()) throw InputError("IMU bias is not finite");
  for (size_t k = 0; k < samples.size(); ++k) {
    if (!AllFinite(samples[k]))
      throw InputError("IMU sample " + std::to_string(k) + " at " + Stamp(samples[k].t_ns) +
                       " is not finite");
    if (k > 0 && samples[k].t_ns <= samples[k - 1].t_ns)
      throw InputError("IMU samples not strictly increasing in time: sample " + std::to_string(k) +
                       " at " + Stamp(samples[k].t_ns) + " follows " +
                       Stamp(samples[k - 1].t_ns));
  }
  if (samples.front().t_ns > t0_ns || samples.back().t_ns < t1_ns)
    throw InputError("IMU samples [" + Stamp(samples.front().t_ns) + ", " +
                     Stamp(samples.back().t_ns) + "] do not cover the window [" + Stamp(t0_ns) +
                     ", " + Stamp(t1_ns) + "]");

  // k0: last sample at or before t0; k1: first sample at or after t1.
  const auto by_time = [](const ImuSample& s, TimeNs t) { return s.t_ns < t; };
  size_t k0 = std::lower_bound(samples.begin(), samples.end(), t0_ns, by_time) - samples.begin();
  if (samples[k0].t_ns > t0_ns) --k0;
  const size_t k1 =
      std::lower_bound(samples.begin() + k0, samples.end(), t1_ns, by_time) - samples.begin();
  const TimeNs max_gap_ns = SecondsToNs(options_.max_sample_gap_s);
  if (max_gap_ns > 0) {
    for (size_t k = k0 + 1; k <= k1; ++k) {
      if (samples[k].t_ns - samples[k - 1].t_ns > max_gap_ns)
        throw InputError("gap of " +
                         std::to_string(NsToSeconds(samples[k].t_ns - samples[k - 1].t_ns)) +
                         " s in the IMU samples before " + Stamp(samples[k].t_ns) +
                         " (max_sample_gap_s " + std::to_string(options_.max_sample_gap_s) + ")");
    }
  }

  samples_.clear();
  samples_.reserve(k1 - k0 + 1);
  raw_.clear();
  if (method_ == ImuIntegration::kRk4) {
    // RK4 needs values between samples: keep the raw samples of the window plus one
    // neighbour on each side (unless it lies across a gap) for cubic interpolation,
    // and interpolate the boundary samples the same way.
    size_t lo = k0, hi = k1;
    if (lo > 0 && (max_gap_ns <= 0 || samples[lo].t_ns - samples[lo - 1].t_ns <= max_gap_ns)) --lo;
    if (hi + 1 < samples.size() &&
        (max_gap_ns <= 0 || samples[hi + 1].t_ns - samples[hi].t_ns <= max_gap_ns))
      ++hi;
    raw_.assign(samples.begin() + static_cast<std::ptrdiff_t>(lo),
                samples.begin() + static_cast<std::ptrdiff_t>(hi) + 1);
    const auto at = [&](size_t k, TimeNs t) {
      if (samples[k].t_ns == t) return samples[k];
      ImuSample out;
      out.t_ns = t;
      InterpolateAt(raw_, k - lo, t, &out.gyro_rad_s, &out.accel_m_s2);
      return out;
    };
    samples_.push_back(at(k0, t0_ns));
    for (size_t k = k0 + 1; k < k1; ++k) samples_.push_back(samples[k]);
    samples_.push_back(samples[k1].t_ns == t1_ns ? samples[k1] : at(k1 - 1, t1_ns));
  } else {
    samples_.push_back(samples[k0].t_ns == t0_ns ? samples[k0]
                                                 : Lerp(samples[k0], samples[k0 + 1], t0_ns));
    for (size_t k = k0 + 1; k < k1; ++k) samples_.push_back(samples[k]);
    samples_.push_back(samples[k1].t_ns == t1_ns ? samples[k1]
                                                 : Lerp(samples[k1 - 1], samples[k1], t1_ns));
  }
  Run(bias);
}

void ImuPreintegrator::Reintegrate(const ImuBias& new_bias) {
  IM_CHECK(samples_.size() >= 2);
  Run(new_bias);
}

bool ImuPreintegrator::NeedsReintegration(const ImuBias& b) const {
  return (b.gyro - result_.bias.gyro).norm() > options_.reintegrate_gyro_bias_rad_s ||
         (b.accel - result_.bias.accel).norm() > options_.reintegrate_accel_bias_m_s2;
}

bool ImuPreintegrator::UpdateBias(const ImuBias& new_bias) {
  if (!NeedsReintegration(new_bias)) return false;
  Reintegrate(new_bias);
  return true;
}

void ImuPreintegrator::Run(const ImuBias& bias) {
  PreintegratedImu r;
  r.t0_ns = samples_.front().t_ns;
  r.t1_ns = samples_.back().t_ns;
  r.dt_s = NsToSeconds(r.t1_ns - r.t0_ns);
  r.num_intervals = static_cast<int>(samples_.size()) - 1;
  r.bias = bias;

  const ImuNoise& n = options_.noise;
  const double var_g = n.gyro_noise_density * n.gyro_noise_density;  // [rad^2/s]
  const double var_a = n.accel_noise_density * n.accel_noise_density;
  const double var_bg = n.gyro_random_walk * n.gyro_random_walk;
  const double var_ba = n.accel_random_walk * n.accel_random_walk;
  const bool midpoint = method_ == ImuIntegration::kMidpoint;
  const bool rk4 = method_ == ImuIntegration::kRk4;
  const bool walk = options_.propagate_bias_walk;

  // delta_R so far as a matrix (re-orthonormalised through SO3 at the end; the drift
  // of 400 products is ~1e-14).
  Eigen::Matrix3d Rm = Eigen::Matrix3d::Identity();
  Eigen::Vector3d v = Eigen::Vector3d::Zero(), p = Eigen::Vector3d::Zero();
  // Delta covariance, bias Jacobian and cross covariance deltas / bias change, all with
  // the rotation error in the frame at t0 (see Step); converted at the end.
  Matrix9d P = Matrix9d::Zero();
  Matrix96d J = Matrix96d::Zero();
  Matrix96d C = Matrix96d::Zero();
  Vector6d S = Vector6d::Zero();  // bias change variance (diagonal)
  Step L;
  L.proportional = !rk4;
  size_t j = 0;  // raw_ sample at or before the current mid-interval time (RK4)
  for (size_t k = 0; k + 1 < samples_.size(); ++k) {
    const ImuSample& s0 = samples_[k];
    const ImuSample& s1 = samples_[k + 1];
    const double dt = IntervalSeconds(s1.t_ns - s0.t_ns);
    L.dt = dt;
    L.h = 0.5 * dt * dt;
    const Eigen::Vector3d a0 = s0.accel_m_s2 - bias.accel;
    const Eigen::Vector3d f0 = Rm * a0;  // rotated into the frame at t0
    Eigen::Matrix3d R1;
    if (rk4) {
      // Classic RK4 on dv = R a dt, dp = v dt with the rotation from a fourth-order
      // Magnus expansion of R' = R [w]x; gyro and accel at the half step are cubic
      // interpolations of the raw samples. For this system RK4 reduces to Simpson's
      // rule: v' = v + dt/6 (f0 + 4 fh + f1), p' = p + v dt + dt^2/6 (f0 + 2 fh).
      const TimeNs tm = s0.t_ns + (s1.t_ns - s0.t_ns) / 2;
      while (j + 2 < raw_.size() && raw_[j + 1].t_ns <= tm) ++j;
      Eigen::Vector3d gh, ah_raw;
      InterpolateAt(raw_, j, tm, &gh, &ah_raw);
      const Eigen::Vector3d w0 = s0.gyro_rad_s - bias.gyro, w1 = s1.gyro_rad_s - bias.gyro;
      const Eigen::Vector3d wh = gh - bias.gyro;
      const Eigen::Vector3d a1 = s1.accel_m_s2 - bias.accel, ah = ah_raw - bias.accel;
      const Eigen::Vector3d omega =
          dt / 6.0 * (w0 + 4.0 * wh + w1) + (dt * dt / 12.0) * w0.cross(w1);
      const Eigen::Vector3d omega_h =
          dt / 24.0 * (5.0 * w0 + 8.0 * wh - w1) + (dt * dt / 48.0) * w0.cross(wh);
      const ExpJr E = ExpAndRightJacobian(omega), Eh = ExpAndRightJacobian(omega_h);
      R1.noalias() = Rm * E.R;
      const Eigen::Matrix3d Rh = Rm * Eh.R;
      const Eigen::Vector3d fh = Rh * ah, f1 = R1 * a1;
      p += v * dt + (dt * dt / 6.0) * (f0 + 2.0 * fh);
      v += dt / 6.0 * (f0 + 4.0 * fh + f1);
      // Linearisation: d omega / d bg = -dt I + dt^2/12 [w1 - w0]x, d omega_h / d bg =
      // -dt/2 I + dt^2/48 [wh - w0]x; the rotation error at t1 (frame t0) gains
      // Gr = R1 Jr(omega) d omega/d bg, at the half step Gh; df = -[f]x phi - R dba.
      Eigen::Matrix3d dO = Hat((dt * dt / 12.0) * (w1 - w0));
      dO.diagonal().array() -= dt;
      Eigen::Matrix3d dOh = Hat((dt * dt / 48.0) * (wh - w0));
      dOh.diagonal().array() -= 0.5 * dt;
      const Eigen::Matrix3d Gr = R1 * (E.Jr * dO);
      const Eigen::Matrix3d Gh = Rh * (Eh.Jr * dOh);
      L.nv = (-dt / 6.0) * (f0 + 4.0 * fh + f1);
      L.np = (-dt * dt / 6.0) * (f0 + 2.0 * fh);
      L.Br = Gr;
      const Eigen::Matrix3d HhGh = SkewTimes<3>(fh, Gh);
      L.Bvg = (-dt / 6.0) * (4.0 * HhGh + SkewTimes<3>(f1, Gr));
      L.Bpg = (-dt * dt / 3.0) * HhGh;
      L.Bva = (-dt / 6.0) * (Rm + 4.0 * Rh + R1);
      L.Bpa = (-dt * dt / 6.0) * (Rm + 2.0 * Rh);
    } else {
      const Eigen::Vector3d w =
          (midpoint ? 0.5 * (s0.gyro_rad_s + s1.gyro_rad_s) : s0.gyro_rad_s) - bias.gyro;
      const ExpJr E = ExpAndRightJacobian(w * dt);
      R1.noalias() = Rm * E.R;
      // Rotation error at t1 in the frame at t0 from a gyro error: -R1 Jr dt.
      L.Br.noalias() = R1 * E.Jr;
      L.Br *= -dt;
      Eigen::Vector3d acc;
      if (midpoint) {
        const Eigen::Vector3d f1 = R1 * (s1.accel_m_s2 - bias.accel);
        acc = 0.5 * (f0 + f1);
        // dv/dphi = -dt/2 [f0 + f1]x; dv/dbg = dt/2 [f1]x R1 Jr dt; dv/dba = -dt/2 (R0 + R1).
        L.nv = -dt * acc;
        L.Bvg = SkewTimes<3>((-0.5 * dt) * f1, L.Br);
        L.Bva = (-0.5 * dt) * (Rm + R1);
      } else {
        acc = f0;
        L.nv = -dt * f0;
        L.Bvg.setZero();
        L.Bva = -dt * Rm;
      }
      const double k_pv = 0.5 * dt;  // h / dt
      L.np = k_pv * L.nv;
      L.Bpg = k_pv * L.Bvg;
      L.Bpa = k_pv * L.Bva;
      p += v * dt + L.h * acc;
      v += acc * dt;
    }
    Rm = R1;

    // Covariance: P' = A P A^T + B (Qn + S) B^T + A C B^T + B C^T A^T = A P A^T + G + G^T
    // with G = F B^T, F = A C + B (Qn + S) / 2; C' = A C + B S; S' = S + Qw; J' = A J + B.
    Vector6d q;
    q << Eigen::Vector3d::Constant(var_g / dt), Eigen::Vector3d::Constant(var_a / dt);
    Matrix96d F;
    if (walk) {
      L.ApplyA(C);  // C = A C here, + B S below
      F = C;
      L.AddB(F, 0.5 * (q + S));
    } else {
      F.setZero();
      L.AddB(F, 0.5 * q);
    }
    const Matrix9d G = L.TimesBTransposed(F);
    L.PropagateSymmetric(P, G);
    L.ApplyA(J);
    L.AddB(J);
    if (walk) L.AddB(C, S);
    S.head<3>().array() += var_bg * dt;
    S.tail<3>().array() += var_ba * dt;
  }
  // Rotation errors from the frame at t0 to the right perturbation at t1:
  // phi = delta_R^T phi_s.
  const Eigen::Matrix3d Rt = Rm.transpose();
  P.topRows<3>() = (Rt * P.topRows<3>()).eval();
  P.leftCols<3>() = (P.leftCols<3>() * Rm).eval();
  J.topRows<3>() = (Rt * J.topRows<3>()).eval();
  C.topRows<3>() = (Rt * C.topRows<3>()).eval();
  r.delta_R = SO3(Rm);
  r.delta_v = v;
  r.delta_p = p;
  r.bias_jacobian = J;
  r.covariance.topLeftCorner<9, 9>() = 0.5 * (P + P.transpose());
  r.covariance.topRightCorner<9, 6>() = C;
  r.covariance.bottomLeftCorner<6, 9>() = C.transpose();
  r.covariance.bottomRightCorner<6, 6>() = S.asDiagonal();
  result_ = r;
}

}  // namespace inspectmap
