#include "estimator/sliding_window.h"

#include <ceres/ceres.h>
#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>

#include "estimator/vio_init.h"
#include "inertial/static_init.h"
#include "optim/diagonal_prior.h"
#include "optim/imu_residual.h"
#include "optim/inverse_depth_residual.h"
#include "optim/line_residual.h"
#include "optim/pose_manifold.h"
#include "optim/relative_pose_residual.h"
#include "util/error.h"

namespace inspectmap {

struct SlidingWindowVio::Frame {
  int64_t index = 0;
  TimeNs t_ns = 0;
  double pose[7] = {0, 0, 0, 0, 0, 0, 1};
  double vel[3] = {0, 0, 0};
  double bias[6] = {0, 0, 0, 0, 0, 0};
  bool has_pim = false;  // pim integrates from the previous window frame
  PreintegratedImu pim;
  std::map<int64_t, Eigen::Vector2d> obs;  // track id -> normalised coordinates
  std::map<int64_t, Eigen::Vector2d> right_obs;  // stereo: the second camera's, normalised
  // Line track id -> the segment's endpoints, normalised (keyframes with lines only).
  std::map<int64_t, std::pair<Eigen::Vector2d, Eigen::Vector2d>> line_obs;
  bool keyframe = false;
  bool still = false;

  SE3 Pose() const { return PoseFromParams(pose); }
  ImuBias Bias() const { return ImuBias::FromVector(Eigen::Map<const Vector6d>(bias)); }
  Eigen::Vector3d Velocity() const { return Eigen::Map<const Eigen::Vector3d>(vel); }
  void SetState(const NavState& s, const ImuBias& b) {
    PoseToParams(s.world_from_imu, pose);
    Eigen::Map<Eigen::Vector3d> v(vel);
    v = s.velocity_in_world;
    Eigen::Map<Vector6d> bb(bias);
    bb = b.vector();
  }
  NavState Nav() const { return {Pose(), Velocity()}; }
};

struct SlidingWindowVio::Landmark {
  Frame* anchor = nullptr;
  double rho[1] = {0.2};
  bool initialised = false;
};

// A line landmark: Plücker coordinates in the world once triangulated; `first` is the
// earliest window frame that observes it (its marginalisation takes the line with it).
struct SlidingWindowVio::LineLandmark {
  const Frame* first = nullptr;
  double plk[6] = {0, 0, 0, 0, 0, 1};
  bool initialised = false;
  bool rejection_counted = false;
};

namespace {

// Tracks seen in both frames and the sum of their parallax in normalised coordinates
// after rotating the older observations by R_now_before (identity: the raw parallax).
std::pair<int, double> SharedParallax(const std::map<int64_t, Eigen::Vector2d>& now,
                                      const std::map<int64_t, Eigen::Vector2d>& before,
                                      const Eigen::Matrix3d& R_now_before) {
  double sum = 0;
  int n = 0;
  for (const auto& [id, x] : now) {
    auto it = before.find(id);
    if (it == before.end()) continue;
    const Eigen::Vector3d r = R_now_before * it->second.homogeneous();
    sum += (r.head<2>() / r.z() - x).norm();
    ++n;
  }
  return {n, sum};
}

double Ms(std::chrono::steady_clock::time_point a) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count();
}

}  // namespace

std::string ToString(VioStatus status) {
  switch (status) {
    case VioStatus::kInitialising: return "initialising";
    case VioStatus::kTracking: return "tracking";
    case VioStatus::kImuOnly: return "imu_only";
    case VioStatus::kReset: return "reset";
    case VioStatus::kSkipped: return "skipped";
  }
  return "?";
}

SlidingWindowVio::SlidingWindowVio(const CameraCalibration& camera, const SE3& body_from_imu,
                                   std::span<const ImuSample> imu, const VioOptions& options,
                                   const CameraCalibration* right)
    : camera_(camera),
      imu_from_body_(body_from_imu.inverse()),
      imu_from_camera_(body_from_imu.inverse() * camera.body_from_camera),
      imu_(imu),
      options_((options.Check(), options)),
      frontend_(camera.camera, options.frontend),
      preintegrator_([&] {
        ImuPreintegratorOptions p = options.preintegration;
        p.noise.gyro_noise_density *= options.imu_noise_scale;
        p.noise.accel_noise_density *= options.imu_noise_scale;
        p.noise.gyro_random_walk *= options.imu_walk_scale;
        p.noise.accel_random_walk *= options.imu_walk_scale;
        p.max_sample_gap_s = 0;  // gaps are checked here (LargestImuGap)
        return p;
      }()),
      gravity_(0, 0, -options.init.still.gravity_m_s2) {
  focal_px_ = 0.5 * (camera.camera->fx() + camera.camera->fy());
  sqrt_info_ = focal_px_ / options_.pixel_sigma_px;
  right_sqrt_info_ =
      focal_px_ / (options_.stereo_pixel_sigma_px > 0 ? options_.stereo_pixel_sigma_px : options_.pixel_sigma_px);
  line_sqrt_info_ = focal_px_ / options_.lines.pixel_sigma_px;
  if (options_.lines.enabled) line_tracker_ = std::make_unique<LineTracker>(options_.lines.tracker);
  if (options_.stereo) {
    if (!right) throw InputError(camera.name, 0, "vio.stereo needs a second camera (cam1) in the data set");
    stereo_ = std::make_unique<StereoMatcher>(camera, *right, options_.stereo_matching);
    imu_from_right_ = body_from_imu.inverse() * right->body_from_camera;
    right_from_camera_ = stereo_->right_from_left();
  }
}

SlidingWindowVio::~SlidingWindowVio() = default;

std::span<const ImuSample>::iterator SlidingWindowVio::FirstImuAt(TimeNs t) const {
  return std::lower_bound(imu_.begin(), imu_.end(), t, [](const ImuSample& s, TimeNs x) { return s.t_ns < x; });
}

bool SlidingWindowVio::ImuCovers(TimeNs t0, TimeNs t1) const {
  return !imu_.empty() && imu_.front().t_ns <= t0 && imu_.back().t_ns >= t1;
}

double SlidingWindowVio::LargestImuGap(TimeNs t0, TimeNs t1) const {
  auto lo = FirstImuAt(t0);
  if (lo != imu_.begin()) --lo;
  double gap = 0;
  for (auto it = lo; it + 1 != imu_.end() && it->t_ns < t1; ++it)
    gap = std::max(gap, NsToSeconds((it + 1)->t_ns - it->t_ns));
  return gap;
}

PreintegratedImu SlidingWindowVio::Integrate(TimeNs t0, TimeNs t1, const ImuBias& bias) {
  auto lo = FirstImuAt(t0);
  auto hi = FirstImuAt(t1);
  // One sample beyond each end (bracketing, and RK4's interpolation).
  for (int k = 0; k < 2 && lo != imu_.begin(); ++k) --lo;
  for (int k = 0; k < 2 && hi != imu_.end(); ++k) ++hi;
  preintegrator_.Integrate(std::span<const ImuSample>(&*lo, static_cast<size_t>(hi - lo)), t0, t1, bias);
  return preintegrator_.result();
}

SE3 SlidingWindowVio::CameraPose(const Frame& f) const { return f.Pose() * imu_from_camera_; }

Eigen::Vector3d SlidingWindowVio::PointInWorld(int64_t id, const Landmark& lm) const {
  return CameraPose(*lm.anchor) * (lm.anchor->obs.at(id).homogeneous() / lm.rho[0]);
}

void SlidingWindowVio::Reset(const std::string& why, TimeNs t_ns) {
  log_.push_back(fmt::format("{:.3f} s: reset: {}", NsToSeconds(t_ns), why));
  ++resets_;
  for (const auto& f : window_)
    if (f->keyframe) EmitKeyframe(*f);
  window_.clear();
  pending_.clear();
  landmarks_.clear();
  lines_.clear();
  if (line_tracker_) line_tracker_ = std::make_unique<LineTracker>(options_.lines.tracker);
  prior_.reset();
  initialised_ = false;
  lost_since_ns_ = -1;
  camera_still_frames_ = 0;
  frontend_.Reset();
}

bool SlidingWindowVio::TryStillInit(TimeNs t_ns, const FrameFeatures& features) {
  // The camera's view: consecutive frames whose tracks did not move.
  camera_still_frames_ = frames_ == 1 || (features.median_flow_px < options_.init.still_flow_px &&
                                          features.stats.tracked > options_.min_features)
                             ? camera_still_frames_ + 1
                             : 0;
  StaticInitOptions so = options_.init.still;
  if (camera_still_frames_ >= options_.init.still_frames) {
    so.max_gyro_std_rad_s *= options_.init.vibration_scale;
    so.max_accel_std_m_s2 *= options_.init.vibration_scale;
  }
  const TimeNs span = static_cast<TimeNs>(std::llround(so.min_still_s * 1e9));
  // The past min_still_s, or (at the start of a recording, offline) the next.
  std::optional<StaticInitResult> still;
  for (TimeNs from : {t_ns - span, t_ns}) {
    if (!ImuCovers(from, from + span)) continue;
    auto lo = FirstImuAt(from);
    still = DetectStaticStart(std::span<const ImuSample>(&*lo, static_cast<size_t>(imu_.end() - lo)), so);
    // The still span must hold this frame (its first sample may follow the image by one period).
    if (still && still->end_ns >= std::min(t_ns, from + span) &&
        still->start_ns <= t_ns + static_cast<TimeNs>(0.02e9))
      break;
    still.reset();
  }
  if (!still) return false;
  // The estimate over the still samples around this frame.
  auto f = std::make_unique<Frame>();
  f->index = frames_;
  f->t_ns = t_ns;
  f->keyframe = true;
  for (const FeatureObservation& o : features.features) f->obs[o.id] = o.normalised;
  f->right_obs = right_obs_;
  ImuBias b;
  b.gyro = still->gyro_bias;
  b.accel = so.AccelBiasPrior();
  const bool by_camera = camera_still_frames_ >= options_.init.still_frames;
  camera_still_frames_ = 0;
  f->SetState({SE3(still->world_from_imu, Eigen::Vector3d::Zero()), Eigen::Vector3d::Zero()}, b);
  // The initial prior: position and heading (gauge), roll/pitch within static_init's
  // uncertainty, zero velocity, the gyro bias and a loose accelerometer bias.
  SetInitialPrior(*f, std::max(still->gravity_direction_std_deg, 0.05), options_.init.velocity_std_m_s);
  for (const auto& [id, x] : f->obs) landmarks_[id].anchor = f.get();
  window_.push_back(std::move(f));
  initialised_ = true;
  init_report_.done = true;
  init_report_.method = "still";
  init_report_.t_ns = t_ns;
  init_report_.gravity_in_imu = still->world_from_imu.inverse() * gravity_;
  init_report_.gyro_bias = still->gyro_bias;
  init_report_.gravity_direction_std_deg = still->gravity_direction_std_deg;
  log_.push_back(fmt::format(
      "{:.3f} s: initialised from a still start{} ({:.2f} s of IMU, gyro bias [{:.5f} {:.5f} {:.5f}] rad/s, "
      "gravity direction 1-sigma {:.2f} deg)",
      NsToSeconds(t_ns), by_camera ? " (confirmed by the camera)" : "",
      NsToSeconds(still->end_ns - still->start_ns), b.gyro.x(), b.gyro.y(),
      b.gyro.z(), still->gravity_direction_std_deg));
  return true;
}

void SlidingWindowVio::SetInitialPrior(Frame& f, double roll_pitch_std_deg, double velocity_std_m_s) {
  const VioInitOptions& io = options_.init;
  auto prior = std::make_shared<MarginalizationPrior>();
  const double rp_std = roll_pitch_std_deg * M_PI / 180;
  const Eigen::Matrix3d R = f.Pose().rotation().matrix();
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(15, 15);
  // Position and rotation errors in the world frame: the right perturbations turned by R.
  J.block<3, 3>(0, 0) = R / io.position_std_m;
  J.block<3, 3>(3, 3) = Eigen::Vector3d(1 / rp_std, 1 / rp_std, 1 / (io.yaw_std_deg * M_PI / 180))
                            .asDiagonal() * R;
  J.block<3, 3>(6, 6) = Eigen::Matrix3d::Identity() / velocity_std_m_s;
  J.block<3, 3>(9, 9) = Eigen::Matrix3d::Identity() / io.gyro_bias_std_rad_s;
  J.block<3, 3>(12, 12) = Eigen::Matrix3d::Identity() / io.accel_bias_std_m_s2;
  prior->J = J;
  prior->r = Eigen::VectorXd::Zero(15);
  prior->blocks = {f.pose, f.vel, f.bias};
  prior->ambient_sizes = {7, 3, 6};
  prior->tangent_sizes = {6, 3, 6};
  prior->x0 = {std::vector<double>(f.pose, f.pose + 7), std::vector<double>(f.vel, f.vel + 3),
               std::vector<double>(f.bias, f.bias + 6)};
  prior_ = prior;
}

bool SlidingWindowVio::TryInMotionInit() {
  std::vector<InitFrame> frames;
  for (const auto& p : pending_) frames.push_back({p->t_ns, p->obs, p->pim});
  const InMotionInitResult r = InitialiseInMotion(
      frames, imu_from_camera_, -gravity_.z(), options_.init, [&](size_t k, const ImuBias& b) {
        return Integrate(pending_[k - 1]->t_ns, pending_[k]->t_ns, b);
      });
  if (!r.ok) {
    // One line per second at most.
    if (last_init_log_ns_ < 0 || pending_.back()->t_ns - last_init_log_ns_ >= SecondsToNs(1.0)) {
      log_.push_back(fmt::format("{:.3f} s: in-motion initialisation not yet: {}",
                                 NsToSeconds(pending_.back()->t_ns), r.why));
      last_init_log_ns_ = pending_.back()->t_ns;
    }
    return false;
  }
  ImuBias bias;
  bias.gyro = r.gyro_bias;
  bias.accel = r.accel_bias;
  for (size_t k = 0; k < pending_.size(); ++k) {
    Frame& f = *pending_[k];
    f.SetState(r.states[k], bias);
    f.keyframe = true;
    f.has_pim = k > 0;
    if (k > 0) f.pim = frames[k].pim;
  }
  for (auto& p : pending_) window_.push_back(std::move(p));
  pending_.clear();
  landmarks_.clear();
  for (const auto& f : window_)
    for (const auto& [id, x] : f->obs)
      if (Landmark& lm = landmarks_[id]; !lm.anchor) lm.anchor = f.get();
  SetInitialPrior(*window_.front(), options_.init.in_motion_roll_pitch_std_deg,
                  options_.init.in_motion_velocity_std_m_s);
  TriangulateNew();
  VioFrameResult scratch;
  const int iterations = options_.solver_iterations;
  options_.solver_iterations = 3 * iterations;
  Solve(&scratch, true);
  options_.solver_iterations = iterations;
  RemoveBadLandmarks();
  initialised_ = true;
  init_report_.done = true;
  init_report_.method = "in_motion";
  init_report_.t_ns = window_.back()->t_ns;
  init_report_.scale = r.scale;
  init_report_.scale_linear = r.scale_linear;
  init_report_.inertial_only_map = r.inertial_only_map;
  init_report_.accel_bias = r.accel_bias;
  // Gravity in the IMU frame at the initialisation (the newest frame, after the window BA).
  init_report_.gravity_in_imu = window_.back()->Pose().rotation().inverse() * gravity_;
  init_report_.gyro_bias = r.gyro_bias;
  log_.push_back(fmt::format("{:.3f} s: initialised in motion: {}", NsToSeconds(window_.back()->t_ns), r.why));
  int keyframes = static_cast<int>(window_.size());
  while (keyframes-- > options_.window_size) MarginalizeOldest();
  return true;
}

bool SlidingWindowVio::IsKeyframe(const Frame& f) const {
  const Frame* last = nullptr;
  for (auto it = window_.rbegin(); it != window_.rend(); ++it)
    if ((*it)->keyframe) {
      last = it->get();
      break;
    }
  if (!last) return true;
  if (NsToSeconds(f.t_ns - last->t_ns) >= options_.keyframe_max_interval_s) return true;
  // Rotation-compensated parallax of the shared tracks.
  const Eigen::Matrix3d R_f_last =
      (CameraPose(f).rotation().inverse() * CameraPose(*last).rotation()).matrix();
  const auto [n, sum] = SharedParallax(f.obs, last->obs, R_f_last);
  if (n < options_.keyframe_min_tracked) return true;
  return camera_.camera->fx() * sum / n >= options_.keyframe_parallax_px;
}

void SlidingWindowVio::TriangulateNew() {
  // world_from_camera, its inverse and that as 3x4 of every window frame, once per pass.
  std::vector<SE3> T_wc, T_cw;
  std::vector<Eigen::Matrix<double, 3, 4>> P_cw, P_rw;  // P_rw: the right cameras (stereo)
  std::vector<Eigen::Vector3d> right_centre;
  for (const auto& f : window_) {
    T_wc.push_back(CameraPose(*f));
    T_cw.push_back(T_wc.back().inverse());
    P_cw.push_back(T_cw.back().matrix3x4());
    if (stereo_) {
      P_rw.push_back((right_from_camera_ * T_cw.back()).matrix3x4());
      right_centre.push_back((f->Pose() * imu_from_right_).translation());
    }
  }
  auto index_of = [&](const Frame* f) {
    for (size_t k = 0; k < window_.size(); ++k)
      if (window_[k].get() == f) return k;
    return window_.size();
  };
  for (auto& [id, lm] : landmarks_) {
    if (lm.initialised) continue;
    // All observations in the window (DLT over every view).
    Eigen::MatrixXd A(0, 4);
    int views = 0;
    const size_t a = index_of(lm.anchor);
    if (a == window_.size()) continue;  // anchors are window frames (TransferAnchor)
    auto add_ray = [&](const Eigen::Vector2d& x, const Eigen::Matrix<double, 3, 4>& P) {
      A.conservativeResize(A.rows() + 2, 4);
      A.row(A.rows() - 2) = x.x() * P.row(2) - P.row(0);
      A.row(A.rows() - 1) = x.y() * P.row(2) - P.row(1);
      ++views;
    };
    // A stereo match counts as a view: a point seen by both cameras of one frame enters.
    for (size_t k = 0; k < window_.size(); ++k) {
      auto it = window_[k]->obs.find(id);
      if (it == window_[k]->obs.end()) continue;
      add_ray(it->second, P_cw[k]);
      if (auto r = window_[k]->right_obs.find(id); stereo_ && r != window_[k]->right_obs.end())
        add_ray(r->second, P_rw[k]);
    }
    if (views < options_.min_track_frames) continue;
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
    const Eigen::Vector4d X = svd.matrixV().col(3);
    if (std::abs(X[3]) < 1e-12) continue;
    const Eigen::Vector3d p_w = X.head<3>() / X[3];
    const double depth = (T_cw[a] * p_w).z();
    if (!(depth > options_.min_depth_m && depth < options_.max_depth_m)) continue;
    // Parallax: the widest angle between the rays of two views (cheap: against the anchor).
    const Eigen::Vector3d ray_a = (p_w - T_wc[a].translation()).normalized();
    double max_angle = 0;
    auto widen = [&](const Eigen::Vector3d& centre) {
      max_angle = std::max(max_angle, std::acos(std::clamp(ray_a.dot((p_w - centre).normalized()), -1.0, 1.0)));
    };
    for (size_t k = 0; k < window_.size(); ++k) {
      if (!window_[k]->obs.count(id)) continue;
      widen(T_wc[k].translation());
      if (stereo_ && window_[k]->right_obs.count(id)) widen(right_centre[k]);
    }
    if (max_angle * 180 / M_PI < options_.min_triangulation_angle_deg) continue;
    lm.rho[0] = 1.0 / depth;
    lm.initialised = true;
  }
}

int SlidingWindowVio::Solve(VioFrameResult* out, bool whole_window) {
  ceres::Problem::Options po;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  SE3Manifold manifold;
  ceres::CauchyLoss cauchy(options_.cauchy_px);
  // Newest-frame solve: only the newest state moves, against the IMU term from the
  // previous frame and the points of the window held fixed.
  const Frame* newest = window_.back().get();
  const Frame* previous = window_.size() >= 2 ? window_[window_.size() - 2].get() : nullptr;
  auto involved = [&](const Frame* f) { return whole_window || f == newest || f == previous; };
  for (const auto& f : window_) {
    if (!involved(f.get())) continue;
    problem.AddParameterBlock(f->pose, 7, &manifold);
    problem.AddParameterBlock(f->vel, 3);
    problem.AddParameterBlock(f->bias, 6);
  }
  if (prior_ && whole_window)
    problem.AddResidualBlock(new MarginalizationCost(prior_), nullptr, std::vector<double*>(prior_->blocks));
  for (size_t k = 1; k < window_.size(); ++k) {
    Frame& a = *window_[k - 1];
    Frame& b = *window_[k];
    if (!b.has_pim || !(whole_window || &b == newest)) continue;
    const ImuBias ba = a.Bias();
    if ((ba.gyro - b.pim.bias.gyro).norm() > preintegrator_.options().reintegrate_gyro_bias_rad_s ||
        (ba.accel - b.pim.bias.accel).norm() > preintegrator_.options().reintegrate_accel_bias_m_s2)
      b.pim = Integrate(b.pim.t0_ns, b.pim.t1_ns, ba);
    problem.AddResidualBlock(new ImuResidual(b.pim, gravity_), nullptr, a.pose, a.vel, a.bias, b.pose,
                             b.vel, b.bias);
  }
  for (size_t k = 0; k < window_.size(); ++k) {
    Frame& f = *window_[k];
    if (!f.still || !involved(&f)) continue;
    // Zero velocity: r = v / sigma.
    problem.AddResidualBlock(new DiagonalPrior(Eigen::Vector3d::Constant(options_.zupt_velocity_std_m_s)), nullptr,
                             f.vel);
    // Zero rotation between two still frames (the camera saw no motion in between).
    if (k > 0 && window_[k - 1]->still && involved(window_[k - 1].get())) {
      Eigen::Matrix<double, 6, 6> info = Eigen::Matrix<double, 6, 6>::Identity() * 1e-12;
      info.bottomRightCorner<3, 3>() = Eigen::Matrix3d::Identity() /
                                       (options_.zupt_rotation_std_rad * options_.zupt_rotation_std_rad);
      problem.AddResidualBlock(new RelativePoseResidual(SE3(), info), nullptr, window_[k - 1]->pose, f.pose);
    }
  }
  int points = 0;
  for (auto& [id, lm] : landmarks_) {
    if (!lm.initialised) continue;
    const Eigen::Vector2d& xi = lm.anchor->obs.at(id);
    int added = 0;
    for (const auto& f : window_) {
      if (!(whole_window || f.get() == newest)) continue;
      if (stereo_) {
        if (auto r = f->right_obs.find(id); r != f->right_obs.end()) {
          if (f.get() == lm.anchor) {
            if (whole_window) {  // on the inverse depth alone (constant in a newest-frame solve)
              problem.AddResidualBlock(
                  new StereoInverseDepthResidual(xi, r->second, right_from_camera_, right_sqrt_info_), &cauchy,
                  lm.rho);
              ++added;
            }
          } else {
            problem.AddResidualBlock(
                new InverseDepthResidual(xi, r->second, imu_from_camera_, imu_from_right_, right_sqrt_info_), &cauchy,
                lm.anchor->pose, f->pose, lm.rho);
            ++added;
          }
        }
      }
      if (f.get() == lm.anchor) continue;
      auto it = f->obs.find(id);
      if (it == f->obs.end()) continue;
      problem.AddResidualBlock(new InverseDepthResidual(xi, it->second, imu_from_camera_, sqrt_info_),
                               &cauchy, lm.anchor->pose, f->pose, lm.rho);
      ++added;
    }
    if (added == 0) continue;
    ++points;
    if (!whole_window) {
      problem.SetParameterBlockConstant(lm.rho);
      if (lm.anchor != newest) problem.SetParameterBlockConstant(lm.anchor->pose);
    }
  }
  int lines = 0;
  PluckerManifold plucker;
  ceres::CauchyLoss line_cauchy(options_.lines.cauchy);
  if (whole_window) {
    for (auto& [id, ll] : lines_) {
      if (!ll.initialised) continue;
      int added = 0;
      for (const auto& f : window_) {
        auto it = f->line_obs.find(id);
        if (it == f->line_obs.end()) continue;
        if (added == 0) problem.AddParameterBlock(ll.plk, kLineSize, &plucker);
        problem.AddResidualBlock(new LineReprojectionResidual(it->second.first, it->second.second,
                                                              imu_from_camera_, line_sqrt_info_),
                                 &line_cauchy, f->pose, ll.plk);
        ++added;
      }
      lines += added > 0 ? 1 : 0;
    }
  }
  out->lines = lines;
  if (!whole_window && previous) {
    problem.SetParameterBlockConstant(previous->pose);
    problem.SetParameterBlockConstant(previous->vel);
    problem.SetParameterBlockConstant(previous->bias);
  }
  out->landmarks = points;
  ceres::Solver::Options so;
  so.linear_solver_type = whole_window ? ceres::DENSE_SCHUR : ceres::DENSE_QR;
  so.trust_region_strategy_type = ceres::DOGLEG;
  so.max_num_iterations = options_.solver_iterations;
  if (options_.solver_max_time_s > 0) so.max_solver_time_in_seconds = options_.solver_max_time_s;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  if (whole_window && options_.covariance) {
    ceres::Covariance::Options co;
    co.algorithm_type = ceres::SPARSE_QR;
    co.num_threads = 1;
    ceres::Covariance covariance(co);
    Frame* f = window_.back().get();
    const std::vector<std::pair<const double*, const double*>> blocks = {{f->pose, f->pose}, {f->vel, f->vel}};
    if (covariance.Compute(blocks, &problem)) {
      Eigen::Matrix<double, 6, 6, Eigen::RowMajor> tangent;
      Eigen::Matrix<double, 3, 3, Eigen::RowMajor> vel;
      covariance.GetCovarianceBlockInTangentSpace(f->pose, f->pose, tangent.data());
      covariance.GetCovarianceBlock(f->vel, f->vel, vel.data());
      // Right perturbations [rho; phi] turned into the world: position R rho, rotation R phi.
      Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
      const Eigen::Matrix3d R = f->Pose().rotation().matrix();
      A.topLeftCorner<3, 3>() = R;
      A.bottomRightCorner<3, 3>() = R;
      out->covariance_world = A * tangent * A.transpose();
      out->velocity_covariance = vel;
      out->has_covariance = true;
    }
  }
  return static_cast<int>(summary.iterations.size());
}

void SlidingWindowVio::RemoveBadLandmarks() {
  const double rho_min = 1.0 / options_.max_depth_m, rho_max = 1.0 / options_.min_depth_m;
  for (auto it = landmarks_.begin(); it != landmarks_.end();) {
    const Landmark& lm = it->second;
    if (lm.initialised && !(lm.rho[0] > rho_min && lm.rho[0] < rho_max))
      it = landmarks_.erase(it);
    else
      ++it;
  }
}

// Moves a landmark's anchor off `removed` to its next observing frame, keeping its
// world position; erases it when no other frame observes it.
void SlidingWindowVio::TransferAnchor(int64_t id, Landmark& lm, const Frame* removed) {
  Frame* next = nullptr;
  for (const auto& f : window_)
    if (f.get() != removed && f->obs.count(id)) {
      next = f.get();
      break;
    }
  if (!next) {
    lm.anchor = nullptr;
    return;
  }
  if (lm.initialised) {
    const Eigen::Vector3d p_w = PointInWorld(id, lm);  // lm.anchor is `removed` until below
    const double z = (CameraPose(*next).inverse() * p_w).z();
    if (z > options_.min_depth_m && z < options_.max_depth_m)
      lm.rho[0] = 1.0 / z;
    else
      lm.initialised = false;
  }
  lm.anchor = next;
}

void SlidingWindowVio::DropSecondNewest() {
  if (window_.size() < 3) return;
  Frame* p = window_[window_.size() - 2].get();
  if (p->keyframe) return;
  Frame* before = window_[window_.size() - 3].get();
  Frame* newest = window_.back().get();
  for (auto it = landmarks_.begin(); it != landmarks_.end();) {
    if (it->second.anchor == p) TransferAnchor(it->first, it->second, p);
    it = it->second.anchor ? std::next(it) : landmarks_.erase(it);
  }
  // Merge the IMU intervals before -> p -> newest by re-integration.
  if (newest->has_pim && p->has_pim) newest->pim = Integrate(before->t_ns, newest->t_ns, before->Bias());
  else newest->has_pim = false;
  window_.erase(window_.end() - 2);
}

void SlidingWindowVio::EmitKeyframe(const Frame& f) {
  VioKeyframe k;
  k.index = f.index;
  k.t_ns = f.t_ns;
  k.world_from_camera = CameraPose(f);
  for (const auto& [id, lm] : landmarks_)
    if (lm.anchor == &f && lm.initialised)
      k.points.emplace_back(id, PointInWorld(id, lm));
  for (const auto& [id, x] : f.obs) {
    const auto it = landmarks_.find(id);
    if (it != landmarks_.end() && it->second.initialised) k.observations.emplace_back(id, x);
  }
  for (const auto& [id, ll] : lines_) {
    if (ll.first != &f || !ll.initialised) continue;
    const auto& o = f.line_obs.at(id);
    const auto [a, b] = LineEndpoints(LineFromParams(ll.plk), {k.world_from_camera, o.first, o.second});
    k.lines.push_back({id, a, b});
  }
  keyframes_out_.push_back(std::move(k));
}

void SlidingWindowVio::Finish() {
  for (const auto& f : window_)
    if (f->keyframe) EmitKeyframe(*f);
  window_.clear();
  landmarks_.clear();
  prior_.reset();
  initialised_ = false;
}

void SlidingWindowVio::TrackLines(const cv::Mat& gray, Frame* f, VioFrameResult* out) {
  const auto start = std::chrono::steady_clock::now();
  // The previous keyframe's lines are predicted with the rotation since then.
  const Frame* prev_kf = nullptr;
  for (auto it = window_.rbegin(); it != window_.rend() && !prev_kf; ++it)
    if ((*it)->keyframe) prev_kf = it->get();
  std::optional<cv::Matx33d> H;
  if (prev_kf) {
    const Eigen::Matrix3d K = camera_.camera->K();
    const Eigen::Matrix3d R_cur_prev =
        (CameraPose(*f).rotation().inverse() * CameraPose(*prev_kf).rotation()).matrix();
    const Eigen::Matrix3d h = K * R_cur_prev * K.inverse();
    H = cv::Matx33d(h(0, 0), h(0, 1), h(0, 2), h(1, 0), h(1, 1), h(1, 2), h(2, 0), h(2, 1), h(2, 2));
  }
  const std::vector<LineTrack>& tracks = line_tracker_->Track(gray, H ? &*H : nullptr);
  ++line_stats_.keyframes;
  line_stats_.detected += static_cast<int64_t>(tracks.size());
  line_stats_.matched += line_tracker_->last_matched();
  const double border = 1.0;
  for (const LineTrack& t : tracks) {
    const Eigen::Vector2d a(t.line.p0.x, t.line.p0.y), b(t.line.p1.x, t.line.p1.y);
    // A segment touching the border may be clipped: it is matched, not used.
    if (!camera_.camera->InImage(a, border) || !camera_.camera->InImage(b, border)) continue;
    const Eigen::Vector3d ra = camera_.camera->Unproject(a), rb = camera_.camera->Unproject(b);
    if (!(ra.z() > 0 && rb.z() > 0)) continue;
    f->line_obs[t.id] = {ra.head<2>() / ra.z(), rb.head<2>() / rb.z()};
  }
  out->ms_lines = Ms(start);
  line_stats_.ms += out->ms_lines;
}

void SlidingWindowVio::TriangulateNewLines() {
  const LineTriangulationOptions o{options_.lines.min_plane_angle_deg, options_.lines.max_distance_m,
                                   options_.lines.min_distance_m};
  for (auto& [id, ll] : lines_) {
    if (ll.initialised) continue;
    std::vector<LineObservationView> views;
    for (const auto& f : window_) {
      auto it = f->line_obs.find(id);
      if (it != f->line_obs.end()) views.push_back({CameraPose(*f), it->second.first, it->second.second});
    }
    if (views.size() < 2) continue;
    PluckerLine line;
    const LineTriangulationStatus st = TriangulateLine(views, o, &line);
    if (st == LineTriangulationStatus::kOk) {
      LineToParams(line, ll.plk);
      ll.initialised = true;
      ++line_stats_.triangulated;
    } else if (!ll.rejection_counted) {  // counted once per line
      ll.rejection_counted = true;
      if (st == LineTriangulationStatus::kDegenerate) ++line_stats_.degenerate;
      if (st == LineTriangulationStatus::kTooFar) ++line_stats_.too_far;
      if (st == LineTriangulationStatus::kTooNear) ++line_stats_.too_near;
    }
  }
}

void SlidingWindowVio::RemoveBadLines() {
  for (auto& [id, ll] : lines_) {
    if (!ll.initialised) continue;
    for (const auto& f : window_) {
      auto it = f->line_obs.find(id);
      if (it == f->line_obs.end()) continue;
      LineReprojectionResidual r(it->second.first, it->second.second, imu_from_camera_, focal_px_);  // in px
      const double* params[2] = {f->pose, ll.plk};
      double res[2];
      if (!r.Evaluate(params, res, nullptr) || std::max(std::abs(res[0]), std::abs(res[1])) > options_.lines.max_residual_px) {
        f->line_obs.erase(it);
        ++line_stats_.dropped_observations;
      }
    }
  }
  // Lines left with fewer than two observations start over.
  for (auto it = lines_.begin(); it != lines_.end();) {
    int n = 0;
    const Frame* first = nullptr;
    for (const auto& f : window_)
      if (f->line_obs.count(it->first)) first = first ? first : f.get(), ++n;
    if (n == 0) {
      it = lines_.erase(it);
      continue;
    }
    it->second.first = first;
    if (n < 2) it->second.initialised = false;
    ++it;
  }
}

void SlidingWindowVio::MarginalizeOldest() {
  const auto start = std::chrono::steady_clock::now();
  Frame* old = window_.front().get();
  Frame* next = window_[1].get();
  std::vector<std::unique_ptr<ceres::CostFunction>> costs;
  std::vector<MarginalizationTerm> terms;
  ceres::CauchyLoss cauchy(options_.cauchy_px);
  if (prior_) {
    costs.push_back(std::make_unique<MarginalizationCost>(prior_));
    MarginalizationTerm t{costs.back().get(), nullptr, prior_->blocks, {}};
    for (size_t k = 0; k < prior_->blocks.size(); ++k)
      if (prior_->blocks[k] == old->pose || prior_->blocks[k] == old->vel || prior_->blocks[k] == old->bias)
        t.drop.push_back(static_cast<int>(k));
    terms.push_back(t);
  }
  if (next->has_pim) {
    costs.push_back(std::make_unique<ImuResidual>(next->pim, gravity_));
    terms.push_back({costs.back().get(), nullptr,
                     {old->pose, old->vel, old->bias, next->pose, next->vel, next->bias}, {0, 1, 2}});
  }
  for (auto& [id, lm] : landmarks_) {
    if (lm.anchor != old || !lm.initialised) continue;
    const Eigen::Vector2d& xi = old->obs.at(id);
    for (const auto& f : window_) {
      if (auto r = f->right_obs.find(id); stereo_ && r != f->right_obs.end()) {
        if (f.get() == old) {
          costs.push_back(
              std::make_unique<StereoInverseDepthResidual>(xi, r->second, right_from_camera_, right_sqrt_info_));
          terms.push_back({costs.back().get(), &cauchy, {lm.rho}, {0}});
        } else {
          costs.push_back(
              std::make_unique<InverseDepthResidual>(xi, r->second, imu_from_camera_, imu_from_right_,
                                                     right_sqrt_info_));
          terms.push_back({costs.back().get(), &cauchy, {old->pose, f->pose, lm.rho}, {0, 2}});
        }
      }
      if (f.get() == old) continue;
      auto it = f->obs.find(id);
      if (it == f->obs.end()) continue;
      costs.push_back(std::make_unique<InverseDepthResidual>(xi, it->second, imu_from_camera_, sqrt_info_));
      terms.push_back({costs.back().get(), &cauchy, {old->pose, f->pose, lm.rho}, {0, 2}});
    }
  }
  // Lines first seen in the oldest frame leave with it: all their observations in.
  PluckerManifold plucker;
  ceres::CauchyLoss line_cauchy(options_.lines.cauchy);
  std::map<const double*, const ceres::Manifold*> line_blocks;
  for (auto& [id, ll] : lines_) {
    if (ll.first != old || !ll.initialised) continue;
    for (const auto& f : window_) {
      auto it = f->line_obs.find(id);
      if (it == f->line_obs.end()) continue;
      costs.push_back(std::make_unique<LineReprojectionResidual>(it->second.first, it->second.second,
                                                                 imu_from_camera_, line_sqrt_info_));
      MarginalizationTerm t{costs.back().get(), &line_cauchy, {f->pose, ll.plk}, {1}};
      if (f.get() == old) t.drop = {0, 1};
      terms.push_back(t);
      line_blocks[ll.plk] = &plucker;
    }
  }
  std::vector<const double*> poses;
  for (const auto& f : window_) poses.push_back(f->pose);
  std::shared_ptr<const MarginalizationPrior> prior = Marginalize(terms, poses, {}, line_blocks);
  prior_ = prior;
  EmitKeyframe(*old);
  for (auto it = landmarks_.begin(); it != landmarks_.end();) {
    if (it->second.anchor == old) TransferAnchor(it->first, it->second, old);
    it = it->second.anchor ? std::next(it) : landmarks_.erase(it);
  }
  // A line that left with the oldest frame starts again from its later observations (as
  // the points are re-anchored); one observed no more is erased.
  for (auto it = lines_.begin(); it != lines_.end();) {
    LineLandmark& ll = it->second;
    if (ll.first == old) {
      ll = LineLandmark{};
      for (size_t k = 1; k < window_.size() && !ll.first; ++k)
        if (window_[k]->line_obs.count(it->first)) ll.first = window_[k].get();
    }
    it = ll.first ? std::next(it) : lines_.erase(it);
  }
  next->has_pim = false;
  window_.pop_front();
  marg_ms_.push_back(Ms(start));
}

bool SlidingWindowVio::AddPending(TimeNs t_ns, const FrameFeatures& feats) {
  auto f = std::make_unique<Frame>();
  f->index = frames_ - 1;
  f->t_ns = t_ns;
  for (const FeatureObservation& o : feats.features) f->obs[o.id] = o.normalised;
  f->right_obs = right_obs_;
  if (!pending_.empty()) {
    const Frame& last = *pending_.back();
    if (LargestImuGap(last.t_ns, t_ns) > options_.max_imu_gap_s) {
      pending_.clear();
    } else {
      // Keyframe-like spacing by raw parallax (no states yet) or time.
      const auto [n, sum] = SharedParallax(f->obs, last.obs, Eigen::Matrix3d::Identity());
      const bool spaced = n < options_.keyframe_min_tracked ||
                          camera_.camera->fx() * sum / std::max(n, 1) >= options_.keyframe_parallax_px ||
                          NsToSeconds(t_ns - last.t_ns) >= options_.keyframe_max_interval_s;
      if (!spaced) return false;
      f->pim = Integrate(last.t_ns, t_ns, ImuBias{});
      f->has_pim = true;
    }
  }
  pending_.push_back(std::move(f));
  while (static_cast<int>(pending_.size()) > options_.window_size + 1) {
    pending_.pop_front();
    pending_.front()->has_pim = false;
  }
  return static_cast<int>(pending_.size()) >= std::min(options_.init.min_frames, options_.window_size + 1);
}

VioFrameResult SlidingWindowVio::Process(const cv::Mat& gray, TimeNs t_ns, const cv::Mat& right_gray) {
  const auto start = std::chrono::steady_clock::now();
  VioFrameResult out;
  out.index = frames_;
  out.t_ns = t_ns;
  const int64_t index = frames_++;
  if (!ImuCovers(t_ns, t_ns)) {
    out.status = VioStatus::kSkipped;
    out.note = "no IMU at this time";
    return out;
  }
  const Frame* last = window_.empty() ? nullptr : window_.back().get();
  if (initialised_ && LargestImuGap(last->t_ns, t_ns) > options_.max_imu_gap_s) {
    Reset(fmt::format("IMU gap of {:.3f} s (max_imu_gap_s {:.3f})", LargestImuGap(last->t_ns, t_ns),
                      options_.max_imu_gap_s),
          t_ns);
    last = nullptr;
  }
  // The gyro's rotation since the previous image, for the front end.
  std::optional<SO3> cam_rotation;
  PreintegratedImu pim;
  NavState predicted;
  if (initialised_) {
    pim = Integrate(last->t_ns, t_ns, last->Bias());
    predicted = PredictNavState(last->Nav(), pim, last->Bias(), gravity_);
    const SO3 R_last_now = last->Pose().rotation().inverse() * predicted.world_from_imu.rotation();
    cam_rotation = imu_from_camera_.rotation().inverse() * R_last_now * imu_from_camera_.rotation();
  } else if (prev_image_t_ns_ >= 0 && ImuCovers(prev_image_t_ns_, t_ns) &&
             LargestImuGap(prev_image_t_ns_, t_ns) <= options_.max_imu_gap_s) {
    const SO3 R_prev_now = Integrate(prev_image_t_ns_, t_ns, ImuBias{}).delta_R;
    cam_rotation = imu_from_camera_.rotation().inverse() * R_prev_now * imu_from_camera_.rotation();
  }
  // The semi-direct front end aligns the previous image to this one on the points the
  // window knows: their depths in the previous camera and the IMU's predicted motion.
  std::optional<SemiDirectPrior> motion;
  if (frontend_.semi_direct() && initialised_ && last->t_ns == prev_image_t_ns_) {
    motion.emplace();
    const SE3 last_from_world = CameraPose(*last).inverse();
    const SE3 world_from_cam_now = predicted.world_from_imu * imu_from_camera_;
    motion->cur_from_prev = world_from_cam_now.inverse() * CameraPose(*last);
    for (const auto& [id, lm] : landmarks_) {
      if (!lm.initialised || !lm.anchor || !last->obs.count(id)) continue;
      const Eigen::Vector3d p = last_from_world * PointInWorld(id, lm);
      if (p.z() > 0) motion->depth[id] = p.z();
    }
  }
  FrameFeatures feats = frontend_.Process(gray, t_ns, cam_rotation, motion ? &*motion : nullptr);
  prev_image_t_ns_ = t_ns;
  out.ms_frontend = feats.ms;
  right_obs_.clear();
  if (stereo_ && !right_gray.empty()) {
    // Depths the window knows, in the predicted camera, start the search in the right image.
    std::map<int64_t, double> depth;
    if (initialised_) {
      const SE3 cam_from_world = (predicted.world_from_imu * imu_from_camera_).inverse();
      for (const FeatureObservation& o : feats.features) {
        const auto it = landmarks_.find(o.id);
        if (it == landmarks_.end() || !it->second.initialised || !it->second.anchor) continue;
        const Eigen::Vector3d p = cam_from_world * PointInWorld(o.id, it->second);
        if (p.z() > 0) depth[o.id] = p.z();
      }
    }
    for (const StereoMatch& m : stereo_->Match(gray, right_gray, feats.features, depth))
      right_obs_[m.id] = m.normalised;
    out.stereo_matches = static_cast<int>(right_obs_.size());
    out.ms_stereo = stereo_->stats().ms;
    stereo_stats_ += stereo_->stats();
    out.ms_frontend += out.ms_stereo;
  }
  out.features = static_cast<int>(feats.features.size());
  if (frontend_.semi_direct()) out.semi_direct = feats.semi_direct;

  if (!initialised_) {
    bool done = TryStillInit(t_ns, feats);
    if (!done && options_.init.in_motion) done = AddPending(t_ns, feats) && TryInMotionInit();
    if (done) {
      const Frame& f = *window_.back();
      out.status = VioStatus::kTracking;
      out.has_pose = true;
      out.keyframe = true;
      out.world_from_body = f.Pose() * imu_from_body_;
      out.velocity = f.Velocity();
      out.bias = f.Bias();
      out.note = "initialised (" + init_report_.method + ")";
    } else {
      out.status = VioStatus::kInitialising;
    }
    out.ms_total = Ms(start);
    return out;
  }

  if (static_cast<int>(feats.features.size()) < options_.min_features) {
    // Visual loss: IMU-only propagation, no window update.
    if (lost_since_ns_ < 0) {
      lost_since_ns_ = t_ns;
      log_.push_back(fmt::format("{:.3f} s: visual loss ({} tracks), propagating with the IMU",
                                 NsToSeconds(t_ns), feats.features.size()));
    }
    if (NsToSeconds(t_ns - lost_since_ns_) > options_.max_imu_only_s) {
      Reset(fmt::format("visual loss longer than max_imu_only_s ({:.2f} s)", options_.max_imu_only_s), t_ns);
      out.status = VioStatus::kReset;
      out.ms_total = Ms(start);
      return out;
    }
    out.status = VioStatus::kImuOnly;
    out.has_pose = true;
    out.world_from_body = predicted.world_from_imu * imu_from_body_;
    out.velocity = predicted.velocity_in_world;
    out.bias = last->Bias();
    out.ms_total = Ms(start);
    return out;
  }
  if (lost_since_ns_ >= 0) {
    log_.push_back(fmt::format("{:.3f} s: visual tracking back after {:.2f} s", NsToSeconds(t_ns),
                               NsToSeconds(t_ns - lost_since_ns_)));
    lost_since_ns_ = -1;
  }

  auto f = std::make_unique<Frame>();
  f->index = index;
  f->t_ns = t_ns;
  f->SetState(predicted, last->Bias());
  f->has_pim = true;
  f->pim = pim;
  for (const FeatureObservation& o : feats.features) f->obs[o.id] = o.normalised;
  f->right_obs = right_obs_;
  // Still only with tracks that have a previous position (after a loss all are new).
  f->still = options_.zupt_flow_px > 0 && feats.stats.tracked - feats.ransac_outliers >= options_.min_features &&
             feats.median_unrotated_flow_px < options_.zupt_flow_px &&
             feats.median_flow_px < 2 * options_.zupt_flow_px;
  f->keyframe = IsKeyframe(*f);
  if (f->keyframe && line_tracker_) TrackLines(gray, f.get(), &out);
  Frame* fp = f.get();
  window_.push_back(std::move(f));
  for (const auto& [id, seg] : fp->line_obs) {
    auto [it, inserted] = lines_.try_emplace(id);
    if (inserted || !it->second.first) it->second.first = fp;
  }
  for (const auto& [id, x] : fp->obs) {
    auto [it, inserted] = landmarks_.try_emplace(id);
    if (inserted || !it->second.anchor) it->second = Landmark{fp, {0.2}, false};
  }
  TriangulateNew();
  if (line_tracker_) TriangulateNewLines();
  const auto solve_start = std::chrono::steady_clock::now();
  out.solver_iterations = Solve(&out, fp->keyframe || options_.solve_window_every_frame);
  out.ms_solve = Ms(solve_start);
  RemoveBadLandmarks();
  if (line_tracker_ && fp->keyframe) RemoveBadLines();

  const Eigen::Vector3d v = fp->Velocity();
  const ImuBias b = fp->Bias();
  out.status = VioStatus::kTracking;
  out.has_pose = true;
  out.keyframe = fp->keyframe;
  out.still = fp->still;
  out.world_from_body = fp->Pose() * imu_from_body_;
  out.velocity = v;
  out.bias = b;
  if (!v.allFinite() || v.norm() > options_.max_velocity_m_s || b.gyro.norm() > options_.max_gyro_bias_rad_s ||
      b.accel.norm() > options_.max_accel_bias_m_s2 || !fp->Pose().translation().allFinite()) {
    Reset(fmt::format("divergence: |v| {:.2f} m/s, |bg| {:.4f} rad/s, |ba| {:.3f} m/s^2", v.norm(),
                      b.gyro.norm(), b.accel.norm()),
          t_ns);
    out.status = VioStatus::kReset;
    out.has_pose = false;
    out.ms_total = Ms(start);
    return out;
  }
  const auto marg_start = std::chrono::steady_clock::now();
  DropSecondNewest();
  int keyframes = 0;
  for (const auto& w : window_) keyframes += w->keyframe ? 1 : 0;
  if (keyframes > options_.window_size) MarginalizeOldest();
  out.ms_marginalization = Ms(marg_start);
  out.ms_total = Ms(start);
  return out;
}

}  // namespace inspectmap
