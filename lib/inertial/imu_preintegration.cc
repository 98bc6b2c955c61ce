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

// SO3::RightJacobian without trigonometry for the small per-sample angles: the series
// Jr = I - c1 W + c2 W^2 with c1 = (1 - cos t) / t^2, c2 = (t - sin t) / t^3, truncated
// after t^6 (relative error < 1e-13 below t = 0.1 rad); larger angles use SO3.
Eigen::Matrix3d RightJacobianSmall(const Eigen::Vector3d& phi) {
  const double t2 = phi.squaredNorm();
  if (t2 > 1e-2) return SO3::RightJacobian(phi);
  const double c1 = 0.5 - t2 * (1.0 / 24.0 - t2 * (1.0 / 720.0 - t2 / 40320.0));
  const double c2 = 1.0 / 6.0 - t2 * (1.0 / 120.0 - t2 * (1.0 / 5040.0 - t2 / 362880.0));
  const Eigen::Matrix3d W = Hat(phi);
  return Eigen::Matrix3d::Identity() - c1 * W + c2 * (W * W);
}

// One integration step linearised: the error map x' = A x + B e for the error state
// x = [phi, v, p] and input error e = [bg, ba], with
//   A = [dR^T, 0, 0; dt M_phi, I, 0; h M_phi, dt I, I],  h = dt^2 / 2,
//   B = [-Jr dt, 0; dt M_g, dt M_a; h M_g, h M_a].
struct StepLinearisation {
  double dt = 0.0, h = 0.0;
  Eigen::Matrix3d dR_t, M_phi, M_g, M_a, Jr_dt;

  // A * X, using the block structure of A.
  template <int N>
  Eigen::Matrix<double, 9, N> ApplyA(const Eigen::Matrix<double, 9, N>& X) const {
    Eigen::Matrix<double, 9, N> Y;
    const Eigen::Matrix<double, 3, N> T = M_phi * X.template topRows<3>();
    Y.template topRows<3>().noalias() = dR_t * X.template topRows<3>();
    Y.template middleRows<3>(3) = X.template middleRows<3>(3) + dt * T;
    Y.template bottomRows<3>() = X.template bottomRows<3>() + dt * X.template middleRows<3>(3) + h * T;
    return Y;
  }
  // A P A^T for a symmetric P, by 3x3 blocks. With a = M_phi phi, T = M_phi P_rr,
  // U = M_phi P_rv, W = M_phi P_rp, Q = T M_phi^T:
  //   rr' = D P_rr D^T,  rv' = D (P_rv + dt T^T),  rp' = D (P_rp + dt P_rv + h T^T),
  //   vv' = P_vv + dt (U + U^T) + dt^2 Q,
  //   vp' = P_vp + dt P_vv + h U^T + dt W + dt^2 U + dt h Q,
  //   pp' = P_pp + dt (P_vp + P_vp^T) + dt^2 P_vv + h (W + W^T) + dt h (U + U^T) + h^2 Q.
  Matrix9d PropagateSymmetric(const Matrix9d& P) const {
    const Eigen::Matrix3d Prr = P.block<3, 3>(0, 0), Prv = P.block<3, 3>(0, 3),
                          Prp = P.block<3, 3>(0, 6), Pvv = P.block<3, 3>(3, 3),
                          Pvp = P.block<3, 3>(3, 6), Ppp = P.block<3, 3>(6, 6);
    const Eigen::Matrix3d T = M_phi * Prr, U = M_phi * Prv, W = M_phi * Prp;
    const Eigen::Matrix3d Q = T * M_phi.transpose();
    const Eigen::Matrix3d Ut = U.transpose(), Tt = T.transpose();
    Matrix9d out;
    out.block<3, 3>(0, 0) = dR_t * Prr * dR_t.transpose();
    out.block<3, 3>(0, 3) = dR_t * (Prv + dt * Tt);
    out.block<3, 3>(0, 6) = dR_t * (Prp + dt * Prv + h * Tt);
    out.block<3, 3>(3, 3) = Pvv + dt * (U + Ut) + (dt * dt) * Q;
    out.block<3, 3>(3, 6) = Pvp + dt * Pvv + h * Ut + dt * W + (dt * dt) * U + (dt * h) * Q;
    out.block<3, 3>(6, 6) = Ppp + dt * (Pvp + Pvp.transpose()) + (dt * dt) * Pvv +
                            h * (W + W.transpose()) + (dt * h) * (U + Ut) + (h * h) * Q;
    out.block<3, 3>(3, 0) = out.block<3, 3>(0, 3).transpose();
    out.block<3, 3>(6, 0) = out.block<3, 3>(0, 6).transpose();
    out.block<3, 3>(6, 3) = out.block<3, 3>(3, 6).transpose();
    return out;
  }
  Matrix96d B() const {
    Matrix96d b;
    b.block<3, 3>(0, 0) = -Jr_dt;
    b.block<3, 3>(0, 3).setZero();
    b.block<3, 3>(3, 0) = dt * M_g;
    b.block<3, 3>(3, 3) = dt * M_a;
    b.block<3, 3>(6, 0) = h * M_g;
    b.block<3, 3>(6, 3) = h * M_a;
    return b;
  }
};

}  // namespace

std::string ToString(ImuIntegration method) {
  return method == ImuIntegration::kEuler ? "euler" : "midpoint";
}

ImuIntegration ImuIntegrationFromString(const std::string& name) {
  if (name == "euler") return ImuIntegration::kEuler;
  if (name == "midpoint") return ImuIntegration::kMidpoint;
  throw InputError("unknown IMU integration '" + name + "' (expected euler or midpoint)");
}

void ImuPreintegratorOptions::Visit(OptionVisitor& v) {
  v.Field("integration", &integration, "euler | midpoint");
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
  CheckOption(integration == "euler" || integration == "midpoint", "integration",
              "must be euler or midpoint, not '" + integration + "'");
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
  samples_.push_back(samples[k0].t_ns == t0_ns ? samples[k0]
                                               : Lerp(samples[k0], samples[k0 + 1], t0_ns));
  for (size_t k = k0 + 1; k < k1; ++k) samples_.push_back(samples[k]);
  samples_.push_back(samples[k1].t_ns == t1_ns ? samples[k1]
                                               : Lerp(samples[k1 - 1], samples[k1], t1_ns));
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

  // delta_R so far as a matrix (re-orthonormalised through SO3 at the end; the drift
  // of 400 products is ~1e-14).
  Eigen::Matrix3d R0m = Eigen::Matrix3d::Identity();
  Eigen::Vector3d v = Eigen::Vector3d::Zero(), p = Eigen::Vector3d::Zero();
  Matrix9d P = Matrix9d::Zero();  // delta covariance
  // [J | C]: bias Jacobian and cross covariance deltas / bias change, both mapped by A.
  Eigen::Matrix<double, 9, 12> JC = Eigen::Matrix<double, 9, 12>::Zero();
  Vector6d S = Vector6d::Zero();  // bias change variance (diagonal)
  const bool walk = options_.propagate_bias_walk;
  StepLinearisation L;
  for (size_t k = 0; k + 1 < samples_.size(); ++k) {
    const ImuSample& s0 = samples_[k];
    const ImuSample& s1 = samples_[k + 1];
    const double dt = NsToSeconds(s1.t_ns - s0.t_ns);
    const Eigen::Vector3d w =
        (midpoint ? 0.5 * (s0.gyro_rad_s + s1.gyro_rad_s) : s0.gyro_rad_s) - bias.gyro;
    const Eigen::Vector3d a0 = s0.accel_m_s2 - bias.accel;
    const Eigen::Vector3d phi = w * dt;
    const Eigen::Matrix3d dRm = SO3::Exp(phi).matrix();
    const Eigen::Matrix3d R1m = R0m * dRm;
    L.dt = dt;
    L.h = 0.5 * dt * dt;
    L.dR_t = dRm.transpose();
    L.Jr_dt = RightJacobianSmall(phi) * dt;
    Eigen::Vector3d acc;
    if (midpoint) {
      const Eigen::Vector3d a1 = s1.accel_m_s2 - bias.accel;
      const Eigen::Matrix3d R1_ha1 = R1m * Hat(a1);
      acc = 0.5 * (R0m * a0 + R1m * a1);
      L.M_phi = -0.5 * (R0m * Hat(a0) + R1_ha1 * L.dR_t);
      L.M_g = 0.5 * R1_ha1 * L.Jr_dt;
      L.M_a = -0.5 * (R0m + R1m);
    } else {
      acc = R0m * a0;
      L.M_phi = -R0m * Hat(a0);
      L.M_g.setZero();
      L.M_a = -R0m;
    }
    p += v * dt + L.h * acc;
    v += acc * dt;
    R0m = R1m;

    // Covariance: P' = A P A^T + B (Qn + S) B^T + A C B^T + B C^T A^T = A P A^T + G + G^T
    // with G = F B^T, F = A C + B (Qn + S) / 2; C' = A C + B S; S' = S + Qw; J' = A J + B.
    const Matrix96d B = L.B();
    Vector6d q;
    q << Eigen::Vector3d::Constant(var_g / dt), Eigen::Vector3d::Constant(var_a / dt);
    const Eigen::Matrix<double, 9, 12> AJC = L.ApplyA<12>(JC);
    Matrix96d F = B * (0.5 * (walk ? q + S : q)).asDiagonal();
    if (walk) F += AJC.rightCols<6>();
    // G = F B^T by blocks: B = [-Jr dt, 0; dt M_g, dt M_a; h M_g, h M_a].
    Eigen::Matrix<double, 9, 3> K;
    K.noalias() = F.rightCols<3>() * L.M_a.transpose();
    if (midpoint) K.noalias() += F.leftCols<3>() * L.M_g.transpose();
    Matrix9d G;
    G.leftCols<3>().noalias() = -F.leftCols<3>() * L.Jr_dt.transpose();
    G.middleCols<3>(3) = dt * K;
    G.rightCols<3>() = L.h * K;
    P = L.PropagateSymmetric(P);
    P += G;
    P += G.transpose();
    JC.leftCols<6>() = AJC.leftCols<6>() + B;
    if (walk) JC.rightCols<6>() = AJC.rightCols<6>() + B * S.asDiagonal();
    S.head<3>().array() += var_bg * dt;
    S.tail<3>().array() += var_ba * dt;
  }
  const Matrix96d J = JC.leftCols<6>();
  const Matrix96d C = JC.rightCols<6>();
  r.delta_R = SO3(R0m);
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
