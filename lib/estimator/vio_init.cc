#include "estimator/vio_init.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <fmt/format.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <optional>

#include "geometry/triangulation.h"
#include "optim/diagonal_prior.h"
#include "optim/imu_residual.h"
#include "optim/pose_manifold.h"

namespace inspectmap {
namespace {

// Reprojection in normalised coordinates for the SfM BA (cam_from_world quaternion +
// translation, world point).
struct SfmReprojection {
  SfmReprojection(const Eigen::Vector2d& obs, double focal) : obs(obs), focal(focal) {}
  template <typename T>
  bool operator()(const T* q, const T* t, const T* p, T* r) const {
    T pc[3];
    const T q_wxyz[4] = {q[3], q[0], q[1], q[2]};
    ceres::QuaternionRotatePoint(q_wxyz, p, pc);
    for (int i = 0; i < 3; ++i) pc[i] += t[i];
    r[0] = T(focal) * (pc[0] / pc[2] - T(obs.x()));
    r[1] = T(focal) * (pc[1] / pc[2] - T(obs.y()));
    return true;
  }
  Eigen::Vector2d obs;
  double focal;
};

struct Sfm {
  std::vector<std::optional<SE3>> cam_from_world;
  std::map<int64_t, Eigen::Vector3d> points;
};

void TriangulatePair(const std::vector<InitFrame>& frames, size_t a, size_t b, Sfm* sfm) {
  const SE3& Ta = *sfm->cam_from_world[a];
  const SE3& Tb = *sfm->cam_from_world[b];
  for (const auto& [id, xa] : frames[a].obs) {
    if (sfm->points.count(id)) continue;
    auto it = frames[b].obs.find(id);
    if (it == frames[b].obs.end()) continue;
    if (auto p = TriangulateDlt(Ta, Tb, xa, it->second, 1e-3)) sfm->points[id] = *p;
  }
}

bool SolvePnp(const InitFrame& f, const SE3& guess, const Sfm& sfm, SE3* out) {
  std::vector<cv::Point3f> obj;
  std::vector<cv::Point2f> img;
  for (const auto& [id, x] : f.obs) {
    auto it = sfm.points.find(id);
    if (it == sfm.points.end()) continue;
    obj.emplace_back(it->second.x(), it->second.y(), it->second.z());
    img.emplace_back(x.x(), x.y());
  }
  if (obj.size() < 15) return false;
  cv::Mat R, rvec, tvec;
  Eigen::Matrix3d Rg = guess.rotation().matrix();
  cv::eigen2cv(Rg, R);
  cv::Rodrigues(R, rvec);
  Eigen::Vector3d tg = guess.translation();
  cv::eigen2cv(tg, tvec);
  if (!cv::solvePnP(obj, img, cv::Mat::eye(3, 3, CV_64F), cv::Mat(), rvec, tvec, true)) return false;
  cv::Rodrigues(rvec, R);
  Eigen::Matrix3d Re;
  Eigen::Vector3d te;
  cv::cv2eigen(R, Re);
  cv::cv2eigen(tvec, te);
  *out = SE3(SO3(Re), te);
  return true;
}

// Visual SfM over all frames; returns false with `why` on failure.
bool RunSfm(const std::vector<InitFrame>& frames, const VioInitOptions& o, double focal, Sfm* sfm,
            std::string* why) {
  const size_t n = frames.size() - 1;
  const InitFrame& newest = frames[n];
  std::optional<size_t> seed;
  SE3 T_n_l;
  for (size_t l = 0; l < n && !seed; ++l) {
    std::vector<cv::Point2f> a, b;
    double parallax = 0;
    for (const auto& [id, x] : frames[l].obs) {
      auto it = newest.obs.find(id);
      if (it == newest.obs.end()) continue;
      a.emplace_back(x.x(), x.y());
      b.emplace_back(it->second.x(), it->second.y());
      parallax += (x - it->second).norm();
    }
    if (static_cast<int>(a.size()) < o.sfm_min_matches || focal * parallax / a.size() < o.sfm_min_parallax_px)
      continue;
    cv::Mat mask;
    cv::setRNGSeed(1);
    const cv::Mat E = cv::findEssentialMat(a, b, 1.0, cv::Point2d(0, 0), cv::RANSAC, 0.999, 0.3 / focal, mask);
    if (E.rows != 3 || E.cols != 3) continue;
    cv::Mat R, t;
    const int inliers = cv::recoverPose(E, a, b, R, t, 1.0, cv::Point2d(0, 0), mask);
    if (inliers < 12) continue;
    Eigen::Matrix3d Re;
    Eigen::Vector3d te;
    cv::cv2eigen(R, Re);
    cv::cv2eigen(t, te);
    T_n_l = SE3(SO3(Re), te);
    seed = l;
  }
  if (!seed) {
    *why = "no frame pair with enough parallax for the SfM";
    return false;
  }
  const size_t l = *seed;
  sfm->cam_from_world.assign(frames.size(), std::nullopt);
  sfm->cam_from_world[l] = SE3();
  sfm->cam_from_world[n] = T_n_l;
  TriangulatePair(frames, l, n, sfm);
  for (size_t k = l + 1; k < n; ++k) {
    SE3 T;
    if (!SolvePnp(frames[k], *sfm->cam_from_world[k - 1], *sfm, &T)) {
      *why = fmt::format("SfM: PnP failed on frame {} of {}", k, n + 1);
      return false;
    }
    sfm->cam_from_world[k] = T;
    TriangulatePair(frames, k, n, sfm);
  }
  for (size_t k = l; k-- > 0;) {
    SE3 T;
    if (!SolvePnp(frames[k], *sfm->cam_from_world[k + 1], *sfm, &T)) {
      *why = fmt::format("SfM: PnP failed on frame {} of {}", k, n + 1);
      return false;
    }
    sfm->cam_from_world[k] = T;
    TriangulatePair(frames, k, l, sfm);
  }
  // Every other track seen twice: its first and last views.
  std::map<int64_t, std::pair<size_t, size_t>> span;
  for (size_t k = 0; k <= n; ++k)
    for (const auto& [id, x] : frames[k].obs) {
      auto [it, inserted] = span.try_emplace(id, k, k);
      if (!inserted) it->second.second = k;
    }
  for (const auto& [id, s] : span) {
    if (sfm->points.count(id) || s.first == s.second) continue;
    if (auto p = TriangulateDlt(*sfm->cam_from_world[s.first], *sfm->cam_from_world[s.second],
                                frames[s.first].obs.at(id), frames[s.second].obs.at(id), 1e-3))
      sfm->points[id] = *p;
  }
  // Bundle adjustment.
  std::vector<std::array<double, 4>> q(frames.size());
  std::vector<std::array<double, 3>> t(frames.size());
  for (size_t k = 0; k <= n; ++k) {
    const Eigen::Quaterniond& qq = sfm->cam_from_world[k]->quaternion();
    q[k] = {qq.x(), qq.y(), qq.z(), qq.w()};
    const Eigen::Vector3d& tt = sfm->cam_from_world[k]->translation();
    t[k] = {tt.x(), tt.y(), tt.z()};
  }
  ceres::Problem::Options po;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  ceres::HuberLoss huber(1.0);
  for (auto& [id, p] : sfm->points)
    for (size_t k = 0; k <= n; ++k) {
      auto it = frames[k].obs.find(id);
      if (it == frames[k].obs.end()) continue;
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<SfmReprojection, 2, 4, 3, 3>(
                                   new SfmReprojection(it->second, focal)),
                               &huber, q[k].data(), t[k].data(), p.data());
    }
  for (size_t k = 0; k <= n; ++k) {
    if (!problem.HasParameterBlock(q[k].data())) {
      *why = "SfM: a frame observes no triangulated point";
      return false;
    }
    problem.SetManifold(q[k].data(), new ceres::EigenQuaternionManifold());
  }
  problem.SetParameterBlockConstant(q[l].data());
  problem.SetParameterBlockConstant(t[l].data());
  problem.SetParameterBlockConstant(t[n].data());
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::SPARSE_SCHUR;
  so.max_num_iterations = 30;
  so.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  if (summary.termination_type == ceres::FAILURE) {
    *why = "SfM: bundle adjustment failed";
    return false;
  }
  for (size_t k = 0; k <= n; ++k)
    sfm->cam_from_world[k] =
        SE3(SO3(Eigen::Quaterniond(q[k][3], q[k][0], q[k][1], q[k][2])), Eigen::Vector3d(t[k][0], t[k][1], t[k][2]));
  return true;
}

// One IMU term of the inertial-only MAP (ORB-SLAM3, Campos et al. 2021, sec. V-B): the
// frames' rotations and up-to-scale positions from the SfM are held; the scale s, a
// rotation of the world about its horizontal axes dg (the gravity direction; its z
// component is held, heading is a gauge), the two velocities and one bias shared by the
// whole window move. The states are world_from_imu = (G R_k, G (s c_k - o_k)) with
// G = Exp(dg), c_k the camera centre and o_k = R_k t_bc the lever arm, both in the
// gravity-aligned SfM frame.
struct InertialOnlyCost {
  InertialOnlyCost(const PreintegratedImu& pim, const Eigen::Vector3d& gravity, const Eigen::Matrix3d& Ri,
                   const Eigen::Vector3d& ci, const Eigen::Vector3d& oi, const Eigen::Matrix3d& Rj,
                   const Eigen::Vector3d& cj, const Eigen::Vector3d& oj)
      : imu(pim, gravity), Ri(Ri), Rj(Rj), ci(ci), cj(cj), oi(oi), oj(oj) {}
  bool operator()(const double* s, const double* dg, const double* vi, const double* vj, const double* bias,
                  double* r) const {
    const SO3 G = SO3::Exp(Eigen::Map<const Eigen::Vector3d>(dg));
    double pi[7], pj[7];
    PoseToParams(SE3(G * SO3(Ri), G * (s[0] * ci - oi)), pi);
    PoseToParams(SE3(G * SO3(Rj), G * (s[0] * cj - oj)), pj);
    const double* params[6] = {pi, vi, bias, pj, vj, bias};
    return imu.Evaluate(params, r, nullptr);
  }
  ImuResidual imu;
  Eigen::Matrix3d Ri, Rj;
  Eigen::Vector3d ci, cj, oi, oj;
};

Eigen::Matrix<double, 3, 2> TangentBasis(const Eigen::Vector3d& g) {
  const Eigen::Vector3d a = g.normalized();
  Eigen::Vector3d tmp = std::abs(a.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d b = (tmp - a * a.dot(tmp)).normalized();
  Eigen::Matrix<double, 3, 2> B;
  B.col(0) = b;
  B.col(1) = a.cross(b);
  return B;
}

}  // namespace

InMotionInitResult InitialiseInMotion(
    std::vector<InitFrame>& frames, const SE3& imu_from_camera, double gravity_m_s2,
    const VioInitOptions& o,
    const std::function<PreintegratedImu(size_t k, const ImuBias& bias)>& reintegrate) {
  InMotionInitResult res;
  const size_t n = frames.size() - 1;
  if (frames.size() < 4) {
    res.why = "fewer than 4 frames";
    return res;
  }
  // Excitation: the spread of the mean accelerations between frames.
  {
    std::vector<Eigen::Vector3d> acc;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (size_t k = 1; k <= n; ++k) acc.push_back(frames[k].pim.delta_v / frames[k].pim.dt_s), mean += acc.back();
    mean /= static_cast<double>(acc.size());
    double var = 0;
    for (const auto& a : acc) var += (a - mean).squaredNorm();
    const double std = std::sqrt(var / static_cast<double>(acc.size()));
    if (std < o.min_accel_excitation_m_s2) {
      res.why = fmt::format("too little excitation (accel spread {:.3f} m/s^2)", std);
      return res;
    }
  }
  constexpr double kFocal = 460.0;  // pixel scale of the normalised thresholds (as VINS)
  Sfm sfm;
  if (!RunSfm(frames, o, kFocal, &sfm, &res.why)) return res;

  // IMU orientations in the SfM frame (camera l): R_Wb = R_Wc R_bc^T.
  const Eigen::Matrix3d R_bc = imu_from_camera.rotation().matrix();
  const Eigen::Vector3d t_bc = imu_from_camera.translation();
  std::vector<Eigen::Matrix3d> R(frames.size());
  std::vector<Eigen::Vector3d> pc(frames.size());
  for (size_t k = 0; k <= n; ++k) {
    const SE3 W_c = sfm.cam_from_world[k]->inverse();
    R[k] = W_c.rotation().matrix() * R_bc.transpose();
    pc[k] = W_c.translation();
  }
  // Gyro bias.
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (size_t k = 1; k <= n; ++k) {
    const PreintegratedImu& p = frames[k].pim;
    const SO3 q_vis(Eigen::Matrix3d(R[k - 1].transpose() * R[k]));
    const Eigen::Vector3d e = (p.delta_R.inverse() * q_vis).Log();
    const Eigen::Matrix3d J = p.dR_dbg();
    A += J.transpose() * J;
    b += J.transpose() * e;
  }
  ImuBias bias = frames[1].pim.bias;
  bias.gyro += A.ldlt().solve(b);
  for (size_t k = 1; k <= n; ++k) frames[k].pim = reintegrate(k, bias);
  res.gyro_bias = bias.gyro;

  // Linear alignment: x = [v_0 .. v_n (SfM frame), g (SfM frame), s].
  const int nv = 3 * static_cast<int>(n + 1);
  auto build = [&](const Eigen::Matrix<double, 3, 2>* B, const Eigen::Vector3d& g0, Eigen::MatrixXd* H,
                   Eigen::VectorXd* rhs) {
    const int ng = B ? 2 : 3;
    const int cols = nv + ng + 1;
    H->setZero(6 * static_cast<int>(n), cols);
    rhs->setZero(6 * static_cast<int>(n));
    for (size_t k = 1; k <= n; ++k) {
      const PreintegratedImu& p = frames[k].pim;
      const double dt = p.dt_s;
      const Eigen::Matrix3d Rt = R[k - 1].transpose();
      const int row = 6 * static_cast<int>(k - 1);
      const int vi = 3 * static_cast<int>(k - 1), vj = 3 * static_cast<int>(k);
      Eigen::Matrix3d Cg_p = -0.5 * Rt * dt * dt, Cg_v = -Rt * dt;
      H->block<3, 3>(row, vi) = -Rt * dt;
      H->block<3, 1>(row, nv + ng) = Rt * (pc[k] - pc[k - 1]);
      Eigen::Vector3d rp = p.delta_p + Rt * (R[k] - R[k - 1]) * t_bc;
      H->block<3, 3>(row + 3, vi) = -Rt;
      H->block<3, 3>(row + 3, vj) = Rt;
      Eigen::Vector3d rv = p.delta_v;
      if (B) {
        H->block<3, 2>(row, nv) = Cg_p * *B;
        H->block<3, 2>(row + 3, nv) = Cg_v * *B;
        rp -= Cg_p * g0;
        rv -= Cg_v * g0;
      } else {
        H->block<3, 3>(row, nv) = Cg_p;
        H->block<3, 3>(row + 3, nv) = Cg_v;
      }
      rhs->segment<3>(row) = rp;
      rhs->segment<3>(row + 3) = rv;
    }
  };
  Eigen::MatrixXd H;
  Eigen::VectorXd rhs;
  build(nullptr, Eigen::Vector3d::Zero(), &H, &rhs);
  Eigen::VectorXd x = H.colPivHouseholderQr().solve(rhs);
  Eigen::Vector3d g = x.segment<3>(nv);
  double s = x[nv + 3];
  if (!(s > o.min_scale) || std::abs(g.norm() - gravity_m_s2) > o.max_gravity_error_m_s2) {
    res.why = fmt::format("alignment rejected: scale {:.4f}, |g| {:.3f} m/s^2", s, g.norm());
    return res;
  }
  for (int it = 0; it < 4; ++it) {
    const Eigen::Vector3d g0 = g.normalized() * gravity_m_s2;
    const Eigen::Matrix<double, 3, 2> B = TangentBasis(g0);
    build(&B, g0, &H, &rhs);
    x = H.colPivHouseholderQr().solve(rhs);
    g = (g0 + B * x.segment<2>(nv)).normalized() * gravity_m_s2;
    s = x[nv + 2];
  }
  if (!(s > o.min_scale)) {
    res.why = fmt::format("alignment rejected after gravity refinement: scale {:.4f}", s);
    return res;
  }
  // Rotate the SfM frame so that gravity is -z.
  const Eigen::Matrix3d R_wW = Eigen::Quaterniond::FromTwoVectors(g, Eigen::Vector3d(0, 0, -1)).toRotationMatrix();
  std::vector<Eigen::Matrix3d> Rw(n + 1);
  std::vector<Eigen::Vector3d> cw(n + 1), ow(n + 1), vel(n + 1);
  for (size_t k = 0; k <= n; ++k) {
    Rw[k] = R_wW * R[k];
    cw[k] = R_wW * pc[k];
    ow[k] = Rw[k] * t_bc;
    vel[k] = R_wW * x.segment<3>(3 * static_cast<int>(k));
  }
  res.scale_linear = s;
  Eigen::Vector3d dg = Eigen::Vector3d::Zero();
  if (o.inertial_only_map) {
    // The inertial-only MAP from the linear alignment: scale, gravity direction,
    // velocities and the bias (accelerometer included) on the IMU terms alone.
    ceres::Problem problem;
    const std::vector<Eigen::Vector3d> vel_linear = vel;  // restored if the MAP is not kept
    double scale[1] = {s};
    Vector6d b = bias.vector();
    const Eigen::Vector3d gravity(0, 0, -gravity_m_s2);
    // The SfM's poses are held but not exact: their noise (both ends of each interval)
    // is added to the IMU term's covariance, else the tight IMU position terms over the
    // short intervals trade the scale against the visual noise (on the 8 s V1_01 replay
    // of the tests the scale fell from 0.174, the true one, to 0.022).
    const double sv = o.inertial_only_position_std_m, sr = o.inertial_only_rotation_std_rad;
    for (size_t k = 1; k <= n; ++k) {
      PreintegratedImu pim = frames[k].pim;
      pim.covariance.block<3, 3>(0, 0) += Eigen::Matrix3d::Identity() * 2 * sr * sr;
      pim.covariance.block<3, 3>(6, 6) += Eigen::Matrix3d::Identity() * 2 * sv * sv;
      problem.AddResidualBlock(
          new ceres::NumericDiffCostFunction<InertialOnlyCost, ceres::CENTRAL, 15, 1, 3, 3, 3, 6>(
              new InertialOnlyCost(pim, gravity, Rw[k - 1], cw[k - 1], ow[k - 1], Rw[k], cw[k], ow[k])),
          nullptr, scale, dg.data(), vel[k - 1].data(), vel[k].data(), b.data());
    }
    Vector6d b0 = b, sigma;
    b0.tail<3>().setZero();
    sigma << Eigen::Vector3d::Constant(o.gyro_bias_std_rad_s),
        Eigen::Vector3d::Constant(o.inertial_only_accel_bias_std_m_s2);
    problem.AddResidualBlock(new DiagonalPrior(b0, sigma), nullptr, b.data());
    problem.SetManifold(dg.data(), new ceres::SubsetManifold(3, {2}));
    problem.SetParameterLowerBound(scale, 0, o.min_scale);
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::DENSE_QR;
    so.max_num_iterations = o.inertial_only_iterations;
    so.num_threads = 1;
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    if (summary.termination_type != ceres::FAILURE && std::isfinite(scale[0]) && scale[0] > o.min_scale &&
        b.allFinite() && dg.allFinite()) {
      s = scale[0];
      bias = ImuBias::FromVector(b);
      res.inertial_only_map = true;
    } else {
      dg.setZero();
      vel = vel_linear;
    }
  }
  const SO3 G = SO3::Exp(dg);
  const Eigen::Vector3d p0 = s * cw[0] - ow[0];
  for (size_t k = 0; k <= n; ++k) {
    NavState st;
    st.world_from_imu = SE3(G * SO3(Rw[k]), G * (s * cw[k] - ow[k] - p0));
    st.velocity_in_world = vel[k];
    res.states.push_back(st);
  }
  res.scale = s;
  res.gyro_bias = bias.gyro;
  res.accel_bias = bias.accel;
  // Gravity in the first IMU frame: world gravity through the (corrected) first rotation.
  res.gravity_in_first_imu = (G * SO3(Rw[0])).inverse() * Eigen::Vector3d(0, 0, -gravity_m_s2);
  res.ok = true;
  res.why = fmt::format(
      "SfM over {} frames, {} points; scale {:.4f} (linear alignment {:.4f}{}), gyro bias [{:.5f} {:.5f} {:.5f}] "
      "rad/s, accelerometer bias [{:.3f} {:.3f} {:.3f}] m/s^2",
      n + 1, sfm.points.size(), s, res.scale_linear, res.inertial_only_map ? ", inertial-only MAP" : "",
      bias.gyro.x(), bias.gyro.y(), bias.gyro.z(), bias.accel.x(), bias.accel.y(), bias.accel.z());
  return res;
}

}  // namespace inspectmap
