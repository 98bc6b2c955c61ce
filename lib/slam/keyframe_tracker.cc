// The keyframe SLAM core: tracking, keyframes and local mapping (see keyframe_tracker.h).
#include "slam/keyframe_tracker.h"
#include "util/stopwatch.h"

#include <ceres/ceres.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <functional>
#include <future>
#include <limits>
#include <optional>
#include <set>
#include <unordered_set>

#include "features/matching.h"
#include "features/stereo_matching.h"
#include "features/two_view_init.h"
#include "geometry/triangulation.h"
#include "optim/pose_manifold.h"
#include "optim/wheel_residual.h"
#include "rgbd/dense_depth.h"
#include "slam/epipolar_grid.h"
#include "slam/local_ba.h"
#include "slam/loop_closure.h"
#include "slam/observation.h"
#include "slam/working_map.h"
#include "util/dense_id_set.h"
#include "util/error.h"

namespace inspectmap {

using slam::Hamming;
using slam::Keyframe;
using slam::Landmark;
using slam::ObservationModel;
using slam::EpipolarGrid;
using slam::ObservationResidual;

namespace {

using slam::kChi2Depth;
using slam::kChi2Mono;


// True if the 3x3 neighbourhood of (u, v) holds no depth farther than
// `max_relative_spread` x z from z: corners sit on depth edges, where the registered
// depth of a pixel may belong to either side. Spread <= 0 disables the check.
bool DepthConsistent(const cv::Mat& depth, int u, int v, float z, double max_relative_spread) {
  if (max_relative_spread <= 0) return true;
  const float tol = static_cast<float>(max_relative_spread) * z;
  for (int dv = -1; dv <= 1; ++dv)
    for (int du = -1; du <= 1; ++du) {
      const int x = u + du, y = v + dv;
      if (x < 0 || y < 0 || x >= depth.cols || y >= depth.rows) continue;
      const float n = depth.at<float>(y, x);
      if (n > 0 && std::abs(n - z) > tol) return false;
    }
  return true;
}

struct Frame {
  int64_t index = 0;
  TimeNs t_ns = 0;
  std::vector<cv::KeyPoint> kps;
  cv::Mat desc;
  std::vector<float> depth;    // per keypoint [m], 0 if none (depth image or stereo)
  std::vector<float> u_right;  // stereo: right-image u [px] per keypoint, -1 if none
  std::vector<std::array<uint8_t, 3>> rgb;
  std::vector<int64_t> point_ids;  // matched landmark per keypoint, -1 if none
  std::vector<char> outlier;
  std::unordered_set<int64_t> matched;  // landmarks matched in this frame (count and size only)
  slam::KeypointCells grid;
  SE3 T_wc;
  std::string image_path, depth_path;
  cv::Mat depth_m;  // the frame's depth image (shared, not copied)
  SE3 T_c_d;        // colour camera (colour stamp) from depth camera (depth stamp)
  int64_t dense_reference = -1;  // keyframe the dense refinement aligned to (-1: none)
  Eigen::Matrix<double, 6, 6> dense_information = Eigen::Matrix<double, 6, 6>::Zero();
  bool wheel_only = false;  // posed by the wheels alone

  void ClearMatches() {
    std::fill(point_ids.begin(), point_ids.end(), -1);
    std::fill(outlier.begin(), outlier.end(), 0);
    matched.clear();
  }
  void SetMatch(int kp, int64_t lm) {
    if (point_ids[kp] >= 0) matched.erase(point_ids[kp]);
    point_ids[kp] = lm;
    outlier[kp] = 0;
    matched.insert(lm);
  }
  void Unmatch(int kp) {
    if (point_ids[kp] >= 0) matched.erase(point_ids[kp]);
    point_ids[kp] = -1;
    outlier[kp] = 0;
  }
  int Inliers() const {
    int n = 0;
    for (size_t i = 0; i < point_ids.size(); ++i) n += point_ids[i] >= 0 && !outlier[i];
    return n;
  }
};

// An observation of a fixed world point as a function of the pose alone: the motion-only
// solves then hold one parameter block instead of one per point (the same residual and
// pose Jacobian; Ceres passes no point Jacobian for a constant block either).
class PoseOnlyResidual final : public ceres::SizedCostFunction<3, 7> {
 public:
  PoseOnlyResidual(const ObservationResidual* full, const double* p_w) : full_(full), p_w_(p_w) {}
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const double* both[] = {parameters[0], p_w_};
    double* jac[] = {jacobians ? jacobians[0] : nullptr, nullptr};
    return full_->Evaluate(both, residuals, jacobians ? jac : nullptr);
  }

 private:
  const ObservationResidual* full_;
  const double* p_w_;
};

struct PoseObservation {
  Eigen::Vector2d uv;
  float depth = 0;
  float u_right = -1;
  int octave = 0;
  Eigen::Vector3d p_w;
};

// The wheel odometry since the previous frame as a prior of the motion-only solve.
struct WheelPrior {
  SE3 T_wc_previous;
  PreintegratedWheel pim;
};

// A tracked frame's inlier match, kept for the final pose refinement.
struct FrameMatch {
  float u, v, depth, u_right;
  int octave;
  int64_t landmark;
};

struct FrameRecord {
  TimeNs t_ns;
  int64_t index;
  int64_t reference_keyframe;
  SE3 T_kf_c;
  bool keyframe = false;
  std::vector<FrameMatch> matches;
};

}  // namespace

struct KeyframeTracker::Impl {
  const CameraModel& camera;
  SlamOptions options;
  TrackerSetup setup;
  OrbExtractor orb;
  ObservationModel model;
  const std::vector<double>& level_scale = model.level_scale();
  slam::WorkingMap map;
  TrackState state = TrackState::kNotInitialised;
  Frame last;
  bool has_velocity = false;
  SE3 velocity;  // T_wc_{k-1}^-1 T_wc_k
  TimeNs velocity_dt_ns = 0;  // t_k - t_{k-1} of that velocity
  int64_t reference_kf = -1;
  int64_t last_kf_frame = 0;
  int64_t last_reloc_frame = -1000;
  std::vector<FrameRecord> records;
  std::vector<int64_t> recent_landmarks;
  mutable SE3Manifold manifold;
  std::unique_ptr<rgbd::RayTable> rays;                 // built at the first depth image
  std::map<int64_t, rgbd::DepthReference> depth_refs;  // newest keyframes' depth maps
  // Monocular initialisation: the reference frame and where its keypoints were last
  // matched (the next search's centres).
  std::optional<Frame> init_reference;
  std::vector<cv::Point2f> init_predicted;
  std::vector<Frame> init_pending;  // frames after the reference, localised once the map exists
  // Visual-wheel mono: every frame seen before the map started (index, stamp), posed by
  // the wheels once it has; those so posed.
  std::vector<std::pair<int64_t, TimeNs>> pre_init_frames;
  std::vector<int64_t> wheel_posed_before_init;
  // Visual-wheel state.
  SE3 camera_from_wheel;
  Eigen::Vector3d wheel_calib = Eigen::Vector3d::Zero();  // [d r_l, d r_r, d b] [m]
  WheelReport wheel_stats;
  std::optional<WheelPrior> motion_prior;  // of the frame being tracked
  TimeNs wheel_only_since = -1;            // start of the current wheel-only span
  int64_t last_loop_kf = -1000000;         // keyframe that closed the last loop
  int loops = 0;

  Impl(const CameraModel& cam, const SlamOptions& o, const TrackerSetup& su)
      : camera(cam),
        options(o),
        setup(su),
        orb(o.orb),
        model(cam, o, su.source == DepthSource::kStereo ? cam.fx() * su.baseline_m : 0.0) {
    if (su.wheel_calibration) camera_from_wheel = su.body_from_camera.inverse() * su.wheel_calibration->body_from_wheel;
    wheel_stats.used = wheels();
  }

  bool wheels() const { return options.wheel.enabled && setup.wheel_calibration && setup.wheel.size() >= 2; }

  // The preintegrated wheel odometry over [t0, t1], or nothing where the stream does not
  // cover it (or has a gap beyond wheel.preintegration.max_sample_gap_s).
  std::optional<PreintegratedWheel> IntegrateWheel(TimeNs t0, TimeNs t1) const {
    if (!wheels()) return std::nullopt;
    return IntegrateWheelSpan(setup.wheel, *setup.wheel_calibration, options.wheel.preintegration, t0, t1, wheel_calib);
  }

  // The camera's motion camera_t0_from_camera_t1 by the wheels.
  SE3 CameraMotion(const PreintegratedWheel& pim) const {
    return camera_from_wheel * pim.CorrectedDelta(wheel_calib) * camera_from_wheel.inverse();
  }

  // A bundle adjustment of the whole map, with the wheel terms in the wheel systems
  // (`covariance`: where the calibration's covariance goes, if wanted).
  slam::LocalBaStats GlobalBa(int iterations, Eigen::Matrix3d* covariance = nullptr) {
    slam::WheelBaTerms terms;
    if (wheels()) terms = WheelTerms(true, covariance);
    return slam::GlobalBundleAdjust(model, options, iterations, &map, wheels() ? &terms : nullptr);
  }

  slam::WheelBaTerms WheelTerms(bool estimate, Eigen::Matrix3d* covariance) {
    slam::WheelBaTerms t;
    t.options = &options.wheel;
    t.camera_from_wheel = camera_from_wheel;
    t.nominal = *setup.wheel_calibration;
    t.calibration = &wheel_calib;
    t.estimate_calibration = estimate && options.wheel.online_calibration;
    t.hold_mean_radius = mono();
    t.calibration_covariance = covariance;
    return t;
  }

  bool mono() const { return setup.source == DepthSource::kMono; }
  bool stereo() const { return setup.source == DepthSource::kStereo; }
  // Points closer than this to a camera are not projected or matched [m].
  double MinZ() const { return mono() ? 1e-6 : options.depth.min_depth_m; }
  // Stereo: the depth up to which one frame's points are "close" [m].
  double CloseDepth() const {
    return stereo() ? options.stereo.close_depth_baselines * setup.baseline_m
                    : options.depth.max_point_depth_m;
  }

  ObservationResidual* NewResidual(const Frame& f, size_t i) const {
    return model.New(Eigen::Vector2d(f.kps[i].pt.x, f.kps[i].pt.y), f.depth[i], f.u_right[i],
                     f.kps[i].octave);
  }

  int Octave(const cv::KeyPoint& kp) const { return model.Octave(kp.octave); }
  int Octave(int octave) const { return model.Octave(octave); }

  // Camera motion from the colour stamp to the depth stamp, from the constant-velocity
  // model: unsynchronised sensors (TUM fr1: depth +-15 ms from colour) otherwise put
  // every depth point where the camera was, not where it is.
  std::optional<SE3> ColourFromDepthMotion(const TrackerInput& in) const {
    if (!options.depth.compensate_time_offset || !has_velocity || in.depth_t_ns == 0 ||
        in.depth_t_ns == in.t_ns || velocity_dt_ns <= 0)
      return std::nullopt;
    const double s = static_cast<double>(in.depth_t_ns - in.t_ns) / static_cast<double>(velocity_dt_ns);
    if (std::abs(s) > 1.0) return std::nullopt;
    return SE3::Exp(s * velocity.Log());
  }

  // Sub-pixel corner positions (cv::cornerSubPix) for the finest-level keypoints;
  // a refinement that moves a corner by more than 1 px is discarded.
  static void RefineSubpixel(const cv::Mat& image, std::vector<cv::KeyPoint>* kps) {
    cv::Mat grey;
    if (image.channels() == 3) cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
    else grey = image;
    std::vector<cv::Point2f> pts;
    std::vector<size_t> idx;
    for (size_t i = 0; i < kps->size(); ++i)
      if ((*kps)[i].octave == 0) {
        pts.push_back((*kps)[i].pt);
        idx.push_back(i);
      }
    if (pts.empty()) return;
    const std::vector<cv::Point2f> before = pts;
    cv::cornerSubPix(grey, pts, cv::Size(3, 3), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 10, 0.01));
    for (size_t k = 0; k < pts.size(); ++k) {
      const cv::Point2f d = pts[k] - before[k];
      if (d.x * d.x + d.y * d.y <= 1.0f && std::isfinite(pts[k].x) && std::isfinite(pts[k].y))
        (*kps)[idx[k]].pt = pts[k];
    }
  }

  // Stereo depth: ORB of the right image, matched along the rows (sub-pixel SAD).
  void StereoDepth(const TrackerInput& in, const FeatureSet& right, Frame* f) const {
    if (right.keypoints.empty() || f->kps.empty()) return;
    cv::Mat left_grey, right_grey;
    if (in.image.channels() == 3) cv::cvtColor(in.image, left_grey, cv::COLOR_BGR2GRAY);
    else left_grey = in.image;
    if (in.right_image.channels() == 3) cv::cvtColor(in.right_image, right_grey, cv::COLOR_BGR2GRAY);
    else right_grey = in.right_image;
    const double bf = model.bf();
    StereoMatchOptions so = options.stereo.match;
    so.scale_factor = options.orb.scale_factor;
    if (so.min_disparity_px == 0) so.min_disparity_px = bf / options.depth.max_depth_m;
    if (so.max_disparity_px == 0) so.max_disparity_px = bf / std::max(options.depth.min_depth_m, 1e-3);
    const StereoMatches m = MatchStereo(f->kps, f->desc, right.keypoints, right.descriptors, left_grey,
                                        right_grey, so);
    for (size_t i = 0; i < f->kps.size() && i < m.u_right.size(); ++i) {
      if (m.u_right[i] < 0) continue;
      const double disparity = f->kps[i].pt.x - m.u_right[i];
      if (disparity <= 0) continue;
      const double z = bf / disparity;
      if (!options.depth.InRange(static_cast<float>(z))) continue;
      f->u_right[i] = m.u_right[i];
      f->depth[i] = static_cast<float>(z);
    }
  }

  // The frame's features from its images alone (no tracker state): see ExtractFeatures.
  // `own_thread_for_right`: the right image's ORB on a thread of its own (when the
  // option allows); prefetch workers, already parallel, extract it on theirs.
  OrbFrameFeatures Extract(const TrackerInput& in, bool own_thread_for_right) const {
    const auto t0 = std::chrono::steady_clock::now();
    OrbFrameFeatures out;
    // Stereo: the right image's ORB on a second thread (the two extractions share
    // nothing; the result is the same whichever finishes first).
    std::future<FeatureSet> right;
    const bool with_right = stereo() && !in.right_image.empty();
    if (with_right)
      right = std::async(options.stereo.parallel_extraction && own_thread_for_right ? std::launch::async
                                                                                     : std::launch::deferred,
                         [this, &in] { return orb.Extract(in.right_image); });
    out.left = orb.Extract(in.image);
    if (options.tracking.subpixel_refinement && !out.left.keypoints.empty())
      RefineSubpixel(in.image, &out.left.keypoints);
    if (with_right) out.right = right.get();
    out.ms = MsSince(t0);
    return out;
  }

  Frame Prepare(const TrackerInput& in) const {
    Frame f;
    f.index = in.index;
    f.t_ns = in.t_ns;
    f.image_path = in.image_path;
    f.depth_path = in.depth_path;
    OrbFrameFeatures features = in.features ? *in.features : Extract(in, true);
    const bool with_right = stereo() && !in.right_image.empty();
    f.kps = std::move(features.left.keypoints);
    f.desc = features.left.descriptors;
    const size_t n = f.kps.size();
    f.depth.assign(n, 0.f);
    f.u_right.assign(n, -1.f);
    f.rgb.assign(n, {128, 128, 128});
    f.point_ids.assign(n, -1);
    f.outlier.assign(n, 0);
    const RgbdDepthOptions& d = options.depth;
    const std::optional<SE3> c_from_d = ColourFromDepthMotion(in);
    const SE3 d_from_c = c_from_d ? c_from_d->inverse() : SE3();  // used only with c_from_d
    f.depth_m = in.depth_m;
    if (c_from_d) f.T_c_d = *c_from_d;
    auto depth_at = [&](double uf, double vf) -> float {
      const int u = static_cast<int>(std::lround(uf));
      const int v = static_cast<int>(std::lround(vf));
      if (in.depth_m.empty() || u < 0 || v < 0 || u >= in.depth_m.cols || v >= in.depth_m.rows) return 0.f;
      const float z = in.depth_m.at<float>(v, u);
      if (!d.InRange(z)) return 0.f;
      if (!DepthConsistent(in.depth_m, u, v, z, d.max_relative_spread)) return 0.f;
      return z;
    };
    if (with_right) StereoDepth(in, features.right, &f);
    for (size_t i = 0; i < n; ++i) {
      const Eigen::Vector2d uv(f.kps[i].pt.x, f.kps[i].pt.y);
      float z = setup.source == DepthSource::kDepthImage ? depth_at(uv.x(), uv.y()) : f.depth[i];
      if (z > 0 && c_from_d) {
        // Where the keypoint's point was in the depth image, and its depth now.
        const Eigen::Vector3d ray = camera.Unproject(uv);
        Eigen::Vector2d uv_d;
        if (camera.Project(d_from_c * (ray * z), &uv_d)) {
          const float zd = depth_at(uv_d.x(), uv_d.y());
          if (zd > 0) {
            const Eigen::Vector3d p_c = *c_from_d * (camera.Unproject(uv_d) * zd);
            z = p_c.z() > d.min_depth_m ? static_cast<float>(p_c.z()) : 0.f;
          } else {
            z = 0.f;
          }
        } else {
          z = 0.f;
        }
      }
      f.depth[i] = z;
      const int u = static_cast<int>(std::lround(f.kps[i].pt.x));
      const int v = static_cast<int>(std::lround(f.kps[i].pt.y));
      if (u >= 0 && v >= 0 && u < in.image.cols && v < in.image.rows) {
        if (in.image.channels() == 3) {
          const cv::Vec3b bgr = in.image.at<cv::Vec3b>(v, u);
          f.rgb[i] = {bgr[2], bgr[1], bgr[0]};
        } else if (in.image.channels() == 1) {
          const uint8_t g = in.image.at<uint8_t>(v, u);
          f.rgb[i] = {g, g, g};
        }
      }
    }
    f.grid.Build(f.kps, camera.width(), camera.height());
    return f;
  }

  Eigen::Vector3d BackProject(const Frame& f, int i) const {
    return camera.Unproject(Eigen::Vector2d(f.kps[i].pt.x, f.kps[i].pt.y)) * f.depth[i];
  }

  // Motion-only optimisation of T_wc over observations of fixed world points, with
  // outlier rounds (robust Huber, then chi-square classification; the last round
  // without the robust kernel, as ORB-SLAM). `outlier` is in/out (one per observation).
  SE3 SolvePose(const SE3& initial, const std::vector<PoseObservation>& obs,
                std::vector<char>* outlier, int rounds, const WheelPrior* prior = nullptr) const {
    const TrackingOptions& t = options.tracking;
    std::array<double, 7> pose;
    PoseToParams(initial, pose.data());
    std::vector<Eigen::Vector3d> pts(obs.size());
    for (size_t k = 0; k < obs.size(); ++k) pts[k] = obs[k].p_w;
    std::vector<std::unique_ptr<ObservationResidual>> residuals;
    residuals.reserve(obs.size());
    for (const PoseObservation& o : obs) residuals.emplace_back(model.New(o.uv, o.depth, o.u_right, o.octave));
    // Observations that cannot be evaluated at the start (behind the camera) wait for the
    // first classification: Ceres stops at a failed evaluation.
    {
      std::array<double, 3> r0;
      for (size_t k = 0; k < obs.size(); ++k) {
        const double* params[] = {pose.data(), pts[k].data()};
        if (!(*outlier)[k] && !residuals[k]->Evaluate(params, r0.data(), nullptr)) (*outlier)[k] = 1;
      }
    }
    std::vector<std::unique_ptr<PoseOnlyResidual>> pose_only;
    pose_only.reserve(obs.size());
    for (size_t k = 0; k < obs.size(); ++k)
      pose_only.push_back(std::make_unique<PoseOnlyResidual>(residuals[k].get(), pts[k].data()));
    ceres::HuberLoss huber_depth(std::sqrt(kChi2Depth)), huber_mono(std::sqrt(kChi2Mono)),
        huber_wheel(std::sqrt(options.wheel.slip_chi2));
    for (int round = 0; round < rounds; ++round) {
      ceres::Problem::Options po;
      po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
      po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
      po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
      po.enable_fast_removal = false;
      po.disable_all_safety_checks = true;
      ceres::Problem problem(po);
      problem.AddParameterBlock(pose.data(), 7, &manifold);
      int used = 0;
      for (size_t k = 0; k < obs.size(); ++k) {
        if ((*outlier)[k]) continue;
        ceres::LossFunction* loss =
            round + 1 < rounds ? (obs[k].depth > 0 ? &huber_depth : &huber_mono) : nullptr;
        problem.AddResidualBlock(pose_only[k].get(), loss, pose.data());
        ++used;
      }
      if (used < 3) break;
      // The wheel odometry since the previous frame (robust: a slipping wheel).
      std::array<double, 7> previous;
      std::array<double, 3> calib = {wheel_calib[0], wheel_calib[1], wheel_calib[2]};
      std::unique_ptr<WheelResidual> wheel_cost;
      if (prior) {
        PoseToParams(prior->T_wc_previous, previous.data());
        wheel_cost = std::make_unique<WheelResidual>(prior->pim, camera_from_wheel);
        problem.AddParameterBlock(previous.data(), 7, &manifold);
        problem.SetParameterBlockConstant(previous.data());
        problem.AddParameterBlock(calib.data(), 3);
        problem.SetParameterBlockConstant(calib.data());
        problem.AddResidualBlock(wheel_cost.get(), &huber_wheel,
                                 previous.data(), pose.data(), calib.data());
      }
      ceres::Solver::Options so;
      so.linear_solver_type = ceres::DENSE_QR;
      so.max_num_iterations = t.iterations_per_round;
      so.num_threads = 1;
      so.logging_type = ceres::SILENT;
      ceres::Solver::Summary summary;
      ceres::Solve(so, &problem, &summary);
      std::array<double, 3> r;
      for (size_t k = 0; k < obs.size(); ++k) {
        const double* params[] = {pose.data(), pts[k].data()};
        const bool ok = residuals[k]->Evaluate(params, r.data(), nullptr);
        const double chi2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
        (*outlier)[k] = !ok || chi2 > (obs[k].depth > 0 ? kChi2Depth : kChi2Mono);
      }
    }
    return PoseFromParams(pose.data());
  }

  // Motion-only optimisation of f.T_wc over its matches. Returns the inlier count.
  int OptimizePose(Frame& f) {
    std::vector<int> idx;
    std::vector<PoseObservation> obs;
    for (size_t i = 0; i < f.point_ids.size(); ++i) {
      if (f.point_ids[i] < 0) continue;
      auto lm = map.landmarks.find(f.point_ids[i]);
      if (lm == map.landmarks.end()) {
        f.Unmatch(static_cast<int>(i));
        continue;
      }
      idx.push_back(static_cast<int>(i));
      obs.push_back({Eigen::Vector2d(f.kps[i].pt.x, f.kps[i].pt.y), f.depth[i], f.u_right[i],
                     Octave(f.kps[i]), lm->second.p_w});
      f.outlier[i] = 0;
    }
    if (idx.size() < 3) return 0;
    std::vector<char> outlier(obs.size(), 0);
    f.T_wc = SolvePose(f.T_wc, obs, &outlier, options.tracking.optimisation_rounds,
                       motion_prior ? &*motion_prior : nullptr);
    int inliers = 0;
    for (size_t k = 0; k < idx.size(); ++k) {
      f.outlier[idx[k]] = outlier[k];
      inliers += !outlier[k];
    }
    return inliers;
  }

  // Matches landmarks `ids` (not yet matched in f) around their projection with f.T_wc.
  int SearchByProjection(Frame& f, const std::vector<int64_t>& ids, double radius_px,
                         bool count_visible) {
    const TrackingOptions& t = options.tracking;
    const SE3 T_cw = f.T_wc.inverse();
    std::vector<int> best_dist(f.kps.size(), 1 << 30);
    for (size_t k = 0; k < f.kps.size(); ++k)
      if (f.point_ids[k] >= 0) best_dist[k] = -1;  // keep earlier matches
    int found = 0;
    for (int64_t id : ids) {
      if (f.matched.count(id)) continue;
      auto it = map.landmarks.find(id);
      if (it == map.landmarks.end()) continue;
      Landmark& lm = it->second;
      const Eigen::Vector3d p_c = T_cw * lm.p_w;
      if (p_c.z() < MinZ()) continue;
      Eigen::Vector2d uv;
      if (!camera.Project(p_c, &uv) || !camera.InImage(uv)) continue;
      const double dist = p_c.norm();
      if (count_visible) ++lm.visible;
      const int level = PredictLevel(lm, dist);
      const double r = radius_px * level_scale[static_cast<size_t>(level)];
      int best = 1 << 30, second = 1 << 30, best_i = -1;
      f.grid.Query(uv.x(), uv.y(), r, [&](int i) {
        const cv::KeyPoint& kp = f.kps[i];
        if (kp.octave < level - 1 || kp.octave > level + 1) return;
        const double du = kp.pt.x - uv.x(), dv = kp.pt.y - uv.y();
        if (du * du + dv * dv > r * r) return;
        if (best_dist[i] < 0) return;  // already matched before this search
        const int d = Hamming(lm.descriptor.data(), f.desc.ptr<uint8_t>(i));
        if (d < best) {
          second = best;
          best = d;
          best_i = i;
        } else if (d < second) {
          second = d;
        }
      });
      if (best_i < 0 || best > t.max_hamming) continue;
      if (second < (1 << 30) && best > t.ratio * second) continue;
      if (best >= best_dist[best_i]) continue;
      if (f.point_ids[best_i] < 0) ++found;
      best_dist[best_i] = best;
      f.SetMatch(best_i, id);
    }
    return found;
  }

  std::vector<int64_t> LastFrameLandmarks() const {
    std::vector<int64_t> ids;
    for (size_t i = 0; i < last.point_ids.size(); ++i)
      if (last.point_ids[i] >= 0 && !last.outlier[i]) ids.push_back(last.point_ids[i]);
    return ids;
  }

  // Keyframes observing f's inlier landmarks, by count, plus the reference's neighbours.
  std::vector<int64_t> LocalKeyframes(const Frame& f, int64_t* reference) const {
    // Counted by keyframe id (the sort below is a total order: the result does not
    // depend on the order they are listed in).
    DenseIdCounts counts(map.next_keyframe_id);
    for (size_t i = 0; i < f.point_ids.size(); ++i) {
      if (f.point_ids[i] < 0 || f.outlier[i]) continue;
      auto lm = map.landmarks.find(f.point_ids[i]);
      if (lm == map.landmarks.end()) continue;
      for (const auto& [kf, kp] : lm->second.observations) counts.Add(kf);
    }
    std::vector<std::pair<int, int64_t>> order;
    for (const auto& [kf, n] : counts.ById()) order.emplace_back(n, kf);
    std::sort(order.begin(), order.end(), [](const auto& a, const auto& b) {
      return a.first != b.first ? a.first > b.first : a.second > b.second;
    });
    std::vector<int64_t> local;
    std::set<int64_t> seen;
    for (const auto& [n, kf] : order) {
      if (static_cast<int>(local.size()) >= options.tracking.local_keyframes) break;
      local.push_back(kf);
      seen.insert(kf);
    }
    *reference = local.empty() ? reference_kf : local.front();
    if (*reference >= 0) {
      for (int64_t kf : map.BestCovisible(*reference, 5))
        if (seen.insert(kf).second) local.push_back(kf);
    }
    if (local.empty() && !map.keyframes.empty()) local.push_back(map.keyframes.rbegin()->first);
    return local;
  }

  // Projects the local map into f (pose f.T_wc) and re-optimises. Returns inliers.
  int TrackLocalMap(Frame& f) {
    int64_t reference = -1;
    const std::vector<int64_t> local = LocalKeyframes(f, &reference);
    if (reference >= 0) reference_kf = reference;
    std::vector<int64_t> ids;
    DenseIdSet seen(map.next_landmark_id);
    for (int64_t kf_id : local) {
      auto kf = map.keyframes.find(kf_id);
      if (kf == map.keyframes.end()) continue;
      for (int64_t lm : kf->second.point_ids)
        if (lm >= 0 && seen.insert(lm)) ids.push_back(lm);
    }
    // Drop the outliers of the first solve, then search the whole local map.
    for (size_t i = 0; i < f.point_ids.size(); ++i)
      if (f.point_ids[i] >= 0 && f.outlier[i]) f.Unmatch(static_cast<int>(i));
    const bool just_relocalised = f.index - last_reloc_frame < 2;
    SearchByProjection(f, ids, options.tracking.local_map_radius_px * (just_relocalised ? 2 : 1),
                       true);
    const int inliers = OptimizePose(f);
    for (size_t i = 0; i < f.point_ids.size(); ++i) {
      if (f.point_ids[i] < 0 || f.outlier[i]) continue;
      auto lm = map.landmarks.find(f.point_ids[i]);
      if (lm != map.landmarks.end()) ++lm->second.found;
    }
    return inliers;
  }

  // Matches f's descriptors to landmarks `ids` (ratio 0.8, mutual) and solves its pose by
  // PnP-RANSAC (EPnP, 4 px): f.T_wc and f's matches become the PnP result and its
  // inliers. False with fewer than `min_matches` matches or `min_inliers` inliers (f
  // unchanged then).
  bool MatchAndSolvePnp(Frame& f, const std::vector<int64_t>& ids, int min_matches, int min_inliers) const {
    cv::Mat train(static_cast<int>(ids.size()), 32, CV_8U);
    for (size_t k = 0; k < ids.size(); ++k)
      std::memcpy(train.ptr<uint8_t>(static_cast<int>(k)), map.landmarks.at(ids[k]).descriptor.data(), 32);
    MatchOptions mo;
    mo.ratio = 0.8;
    mo.mutual = true;
    const std::vector<cv::DMatch> matches = MatchDescriptors(f.desc, train, mo);
    if (static_cast<int>(matches.size()) < min_matches) return false;
    std::vector<cv::Point3f> obj;
    std::vector<cv::Point2f> img;
    for (const cv::DMatch& m : matches) {
      const Eigen::Vector3d& p = map.landmarks.at(ids[m.trainIdx]).p_w;
      obj.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
      const Eigen::Vector3d ray =
          camera.Unproject(Eigen::Vector2d(f.kps[m.queryIdx].pt.x, f.kps[m.queryIdx].pt.y));
      img.emplace_back(static_cast<float>(ray.x() / ray.z()), static_cast<float>(ray.y() / ray.z()));
    }
    cv::Mat rvec, tvec, inliers;
    const double thr = 4.0 / camera.fx();
    const bool ok = cv::solvePnPRansac(obj, img, cv::Mat::eye(3, 3, CV_64F), cv::Mat(), rvec, tvec,
                                       false, 300, static_cast<float>(thr), 0.99, inliers,
                                       cv::SOLVEPNP_EPNP);
    if (!ok || inliers.rows < min_inliers) return false;
    cv::Mat R;
    cv::Rodrigues(rvec, R);
    Eigen::Matrix3d R_cw;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) R_cw(r, c) = R.at<double>(r, c);
    const Eigen::Vector3d t_cw(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2));
    Eigen::Quaterniond q(R_cw);
    f.T_wc = SE3(q.normalized(), t_cw).inverse();
    f.ClearMatches();
    for (int r = 0; r < inliers.rows; ++r) {
      const cv::DMatch& m = matches[static_cast<size_t>(inliers.at<int>(r))];
      f.SetMatch(m.queryIdx, ids[m.trainIdx]);
    }
    return true;
  }

  // Pose from landmarks of the recent keyframes: descriptor matching + PnP-RANSAC.
  bool Relocalise(Frame& f) {
    std::vector<int64_t> ids;
    DenseIdSet seen(map.next_landmark_id);
    int taken = 0;
    for (auto it = map.keyframes.rbegin();
         it != map.keyframes.rend() && taken < options.tracking.relocalisation_keyframes;
         ++it, ++taken)
      for (int64_t lm : it->second.point_ids)
        if (lm >= 0 && map.landmarks.count(lm) && seen.insert(lm)) ids.push_back(lm);
    if (ids.size() < 10 || f.kps.size() < 10) return false;
    if (!MatchAndSolvePnp(f, ids, 15, 15)) return false;
    const int n = OptimizePose(f);
    if (n < 15) return false;
    last_reloc_frame = f.index;
    return true;
  }

  // Motion-model tracking: the last frame's landmarks around the prediction.
  bool TrackWithMotionModel(Frame& f, const SE3& prediction) {
    const std::vector<int64_t> ids = LastFrameLandmarks();
    for (double factor : {1.0, 2.0}) {
      f.ClearMatches();
      f.T_wc = prediction;
      const int n = SearchByProjection(f, ids, options.tracking.last_frame_radius_px * factor, false);
      if (n < options.tracking.min_matches) continue;
      if (OptimizePose(f) >= options.tracking.min_matches) return true;
    }
    return false;
  }

  // The landmarks of keyframe `kf_id` and its `n` best covisible keyframes.
  std::vector<int64_t> LocalLandmarks(int64_t kf_id, int n) const {
    std::vector<int64_t> kfs = map.BestCovisible(kf_id, n);
    kfs.insert(kfs.begin(), kf_id);
    std::vector<int64_t> ids;
    DenseIdSet seen(map.next_landmark_id);
    for (int64_t k : kfs)
      for (int64_t lm : map.keyframes.at(k).point_ids)
        if (lm >= 0 && map.landmarks.count(lm) && seen.insert(lm)) ids.push_back(lm);
    return ids;
  }

  // Loop closure at the new keyframe `kf_id` (frame `f`; see LoopOptions and
  // slam/loop_closure.h): verify the candidates by descriptor matching against their
  // local maps, PnP-RANSAC and a pose solve, then by projecting the old local map; the
  // first that holds corrects the map, fuses the re-observed landmarks and runs a
  // global BA. Returns true if a loop was closed (res->note says which).
  bool CloseLoop(const Frame& f, int64_t kf_id, FrameResult* res) {
    const LoopOptions& lo = options.loop;
    if (!lo.enabled || (mono() && !wheels())) return false;
    if (kf_id - last_loop_kf < lo.cooldown_keyframes) return false;
    const std::vector<int64_t> candidates = slam::LoopCandidates(map, kf_id, lo);
    if (candidates.empty()) return false;
    const std::optional<WheelPrior> saved_prior = motion_prior;
    motion_prior.reset();  // the loop pose must not lean on the drifted odometry
    struct Restore {
      std::optional<WheelPrior>& target;
      const std::optional<WheelPrior> value;
      ~Restore() { target = value; }
    } restore{motion_prior, saved_prior};
    for (int64_t cand : candidates) {
      const std::vector<int64_t> ids = LocalLandmarks(cand, 5);
      if (static_cast<int>(ids.size()) < lo.min_matches) continue;
      Frame g = f;  // the keyframe's frame, matched to the old map
      if (!MatchAndSolvePnp(g, ids, lo.min_matches, lo.min_inliers)) continue;
      if (OptimizePose(g) < lo.min_inliers) continue;
      // The old local map projected at the loop pose.
      for (size_t i = 0; i < g.point_ids.size(); ++i)
        if (g.point_ids[i] >= 0 && g.outlier[i]) g.Unmatch(static_cast<int>(i));
      const std::vector<int64_t> wide = LocalLandmarks(cand, 10);
      SearchByProjection(g, wide, options.tracking.local_map_radius_px * 2, false);
      const int projected = OptimizePose(g);
      if (projected < lo.min_projected) continue;

      // Accepted: correct, fuse, adjust.
      const slam::LoopCorrection c = slam::CorrectLoop(kf_id, cand, g.T_wc, lo, &map);
      Keyframe& kf = map.keyframes.at(kf_id);
      int fused = 0;
      for (size_t i = 0; i < g.point_ids.size(); ++i) {
        const int64_t old_lm = g.point_ids[i];
        if (old_lm < 0 || g.outlier[i] || !map.landmarks.count(old_lm)) continue;
        const int64_t mine = kf.point_ids[i];
        if (mine == old_lm) continue;
        if (map.landmarks.at(old_lm).observations.count(kf_id)) continue;
        if (mine >= 0 && map.landmarks.count(mine)) map.ReplaceLandmark(mine, old_lm);
        else map.AddObservation(old_lm, kf_id, static_cast<int>(i));
        ++fused;
      }
      const std::vector<int64_t> old_ids = LocalLandmarks(cand, 10);
      std::vector<int64_t> targets = map.BestCovisible(kf_id, 10);
      targets.insert(targets.begin(), kf_id);
      for (int64_t t : targets)
        if (t > cand + lo.min_keyframe_gap / 2) fused += FuseInto(t, old_ids);
      for (int64_t t : targets) map.UpdateCovisibility(t);
      map.UpdateCovisibility(cand);
      if (lo.global_ba_iterations > 0) GlobalBa(lo.global_ba_iterations);
      last_loop_kf = kf_id;
      ++loops;
      if (!res->note.empty()) res->note += "; ";
      res->note += "loop closed with keyframe " + std::to_string(cand) + " (" + std::to_string(projected) +
                   " inliers, correction " + std::to_string(c.translation_m).substr(0, 5) + " m " +
                   std::to_string(c.rotation_deg).substr(0, 4) + " deg, " + std::to_string(fused) +
                   " landmarks fused)";
      return true;
    }
    return false;
  }

  // Visual-wheel: the reference keyframe's local map projected at the wheel-predicted
  // pose (after the motion model failed, e.g. when features return after a wheel-only span).
  bool TrackLocalMapFrom(Frame& f, const SE3& prediction) {
    if (reference_kf < 0 || !map.keyframes.count(reference_kf)) return false;
    const std::vector<int64_t> ids = LocalLandmarks(reference_kf, options.tracking.local_keyframes);
    f.ClearMatches();
    f.T_wc = prediction;
    if (SearchByProjection(f, ids, options.tracking.last_frame_radius_px * 2, false) < options.tracking.min_matches)
      return false;
    return OptimizePose(f) >= options.tracking.min_matches;
  }

  // A wheel-posed frame becomes a keyframe (so vision re-attaches there) when it has
  // enough keypoints with depth (RGB-D, stereo) or keypoints to triangulate (mono), at
  // most every third frame (mono: fifth).
  bool NeedWheelKeyframe(const Frame& f, int with_depth) const {
    if (mono())
      return static_cast<int>(f.kps.size()) >= options.mono.init_min_matches && f.index - last_kf_frame >= 5;
    return with_depth >= options.wheel.reattach_min_depth_points && f.index - last_kf_frame >= 3;
  }

  void Initialise(Frame& f) {
    f.T_wc = SE3();
    CreateKeyframe(f);
    state = TrackState::kTracking;
  }

  bool NeedKeyframe(const Frame& f, int inliers) const {
    const KeyframeOptions& k = options.keyframes;
    auto ref = map.keyframes.find(reference_kf);
    int ref_tracked = 0;
    if (ref != map.keyframes.end()) {
      const size_t min_obs = map.keyframes.size() > 2 ? static_cast<size_t>(k.reference_min_observations)
                                                      : static_cast<size_t>(k.reference_min_observations - 1);
      for (int64_t lm : ref->second.point_ids) {
        auto it = map.landmarks.find(lm);
        if (lm >= 0 && it != map.landmarks.end() && it->second.observations.size() >= min_obs)
          ++ref_tracked;
      }
    }
    int close_tracked = 0, close_untracked = 0;
    for (size_t i = 0; i < f.kps.size(); ++i) {
      if (f.depth[i] <= 0 || f.depth[i] > CloseDepth()) continue;
      if (f.point_ids[i] >= 0 && !f.outlier[i]) ++close_tracked;
      else ++close_untracked;
    }
    const bool need_close = close_tracked < k.min_close_tracked && close_untracked > k.min_close_untracked;
    const bool weak = inliers < k.min_tracked_ratio * ref_tracked || need_close;
    const bool old = f.index - last_kf_frame >= k.max_frames;
    const bool recent = f.index - last_kf_frame <= k.min_frames && inliers >= 2 * options.tracking.min_inliers;
    return (weak || old) && !recent && inliers > 15;
  }

  // Creates a keyframe from f (its inlier matches become observations) and landmarks
  // from its depths: RGB-D every unmatched keypoint with a depth up to
  // depth.max_point_depth_m; stereo the close ones, then farther ones by depth until
  // stereo.min_new_points; monocular none. Returns the landmarks created.
  int CreateKeyframe(Frame& f) {
    Keyframe kf;
    kf.id = map.next_keyframe_id++;
    kf.frame_index = f.index;
    kf.t_ns = f.t_ns;
    kf.T_wc = f.T_wc;
    kf.keypoints = f.kps;
    kf.descriptors = f.desc.clone();
    kf.depth = f.depth;
    kf.u_right = f.u_right;
    kf.rgb = f.rgb;
    kf.normalised.resize(f.kps.size());
    for (size_t i = 0; i < f.kps.size(); ++i) {
      const Eigen::Vector3d ray = camera.Unproject(Eigen::Vector2d(f.kps[i].pt.x, f.kps[i].pt.y));
      kf.normalised[i] = ray.head<2>() / ray.z();
    }
    kf.point_ids.assign(f.kps.size(), -1);
    kf.image_path = f.image_path;
    kf.depth_path = f.depth_path;
    if (f.dense_reference >= 0 && map.keyframes.count(f.dense_reference)) {
      kf.dense_reference = f.dense_reference;
      kf.T_ref_kf = map.keyframes.at(f.dense_reference).T_wc.inverse() * f.T_wc;
      kf.dense_information = f.dense_information;
    }
    if (wheels() && !map.keyframes.empty()) {
      const Keyframe& previous = map.keyframes.rbegin()->second;
      kf.wheel = IntegrateWheel(previous.t_ns, kf.t_ns);
      if (kf.wheel) {
        kf.wheel_previous = previous.id;
        ++wheel_stats.wheel_factors;
      }
    }
    const int64_t kf_id = kf.id;
    map.keyframes.emplace(kf_id, std::move(kf));
    for (size_t i = 0; i < f.kps.size(); ++i) {
      if (f.point_ids[i] < 0 || f.outlier[i]) continue;
      if (!map.landmarks.count(f.point_ids[i])) continue;
      map.AddObservation(f.point_ids[i], kf_id, static_cast<int>(i));
      map.UpdateDescriptor(f.point_ids[i]);
    }
    // New landmarks from depth.
    std::vector<size_t> candidates;
    for (size_t i = 0; i < f.kps.size(); ++i)
      if (map.keyframes.at(kf_id).point_ids[i] < 0 && f.depth[i] > 0) candidates.push_back(i);
    if (stereo())
      std::stable_sort(candidates.begin(), candidates.end(),
                       [&](size_t a, size_t b) { return f.depth[a] < f.depth[b]; });
    int created = 0;
    for (size_t i : candidates) {
      if (f.depth[i] > CloseDepth() && !(stereo() && created < options.stereo.min_new_points)) {
        if (stereo()) break;
        continue;
      }
      ++created;
      const Eigen::Vector3d p_c = BackProject(f, static_cast<int>(i));
      const int64_t lm_id = NewLandmark(map.keyframes.at(kf_id), static_cast<int>(i), f.T_wc * p_c, p_c.norm());
      map.AddObservation(lm_id, kf_id, static_cast<int>(i));
      f.SetMatch(static_cast<int>(i), lm_id);
    }
    map.UpdateCovisibility(kf_id);
    reference_kf = kf_id;
    last_kf_frame = f.index;
    if (options.dense.enabled && !f.depth_m.empty()) {
      if (!rays) rays = std::make_unique<rgbd::RayTable>(camera);
      depth_refs[kf_id] =
          rgbd::BuildDepthReference(camera, *rays, f.depth_m, f.T_c_d, options.depth, options.dense);
      while (static_cast<int>(depth_refs.size()) > options.dense.reference_keyframes)
        depth_refs.erase(depth_refs.begin());
    }
    return created;
  }

  // Joint Gauss-Newton over the frame's inlier feature residuals and the dense
  // point-to-plane residuals against the reference keyframe's depth (re-associated at
  // every iteration). The refined pose replaces f.T_wc only if enough samples
  // associate and the correction stays small. Returns the associated samples (0: not used).
  int DenseRefine(Frame& f) {
    const RgbdDenseOptions& o = options.dense;
    if (!o.enabled || f.depth_m.empty() || depth_refs.empty() || !rays) return 0;
    auto ref_it = depth_refs.find(reference_kf);
    if (ref_it == depth_refs.end()) ref_it = std::prev(depth_refs.end());
    const rgbd::DepthReference& ref = ref_it->second;
    const SE3 T_kw = map.keyframes.at(ref_it->first).T_wc.inverse();
    const std::vector<Eigen::Vector3d> samples = rgbd::SampleDepth(*rays, f.depth_m, f.T_c_d, options.depth, o);
    if (samples.empty()) return 0;
    std::vector<std::unique_ptr<ObservationResidual>> residuals;
    std::vector<Eigen::Vector3d> pts;
    for (size_t i = 0; i < f.point_ids.size(); ++i) {
      if (f.point_ids[i] < 0 || f.outlier[i]) continue;
      auto lm = map.landmarks.find(f.point_ids[i]);
      if (lm == map.landmarks.end()) continue;
      residuals.emplace_back(NewResidual(f, i));
      pts.push_back(lm->second.p_w);
    }
    SE3 T = f.T_wc;
    int associated = 0;
    Eigen::Matrix<double, 6, 6> dense_h;
    std::array<double, 7> pose;
    std::array<double, 3> r;
    Eigen::Matrix<double, 3, 7, Eigen::RowMajor> J;
    for (int it = 0; it < o.iterations; ++it) {
      rgbd::DenseSystem sys;
      rgbd::AccumulateDense(camera, ref, samples, T_kw * T, o, &sys);
      associated = sys.associated;
      if (associated < o.min_association_ratio * static_cast<double>(samples.size())) return 0;
      dense_h = sys.H;
      PoseToParams(T, pose.data());
      for (size_t k = 0; k < residuals.size(); ++k) {
        const double* params[] = {pose.data(), pts[k].data()};
        double* jac[] = {J.data(), nullptr};
        if (!residuals[k]->Evaluate(params, r.data(), jac)) continue;
        const Eigen::Matrix<double, 3, 6> Jp = J.leftCols<6>();
        const Eigen::Vector3d rv(r[0], r[1], r[2]);
        sys.H.noalias() += Jp.transpose() * Jp;
        sys.g.noalias() += Jp.transpose() * rv;
      }
      const Eigen::Matrix<double, 6, 1> delta = -sys.H.ldlt().solve(sys.g);
      if (!delta.allFinite()) return 0;
      T = T * SE3::Exp(delta);
      if (delta.norm() < 1e-6) break;  // 1 um, 1 urad
    }
    const SE3::Tangent c = (f.T_wc.inverse() * T).Log();
    if (c.head<3>().norm() > o.max_correction_m || c.tail<3>().norm() * 180.0 / M_PI > o.max_correction_deg)
      return 0;
    f.T_wc = T;
    f.dense_reference = ref_it->first;
    f.dense_information = dense_h;
    return associated;
  }

  void CullRecentLandmarks(int64_t current_kf) {
    std::vector<int64_t> keep;
    for (int64_t id : recent_landmarks) {
      auto it = map.landmarks.find(id);
      if (it == map.landmarks.end()) continue;
      const Landmark& lm = it->second;
      const int64_t age = current_kf - lm.first_keyframe;
      if (static_cast<double>(lm.found) < options.mapping.min_found_ratio * lm.visible && age >= 1) {
        map.RemoveLandmark(id);
      } else if (age >= 2 && lm.observations.size() <= (mono() ? 2u : 1u)) {
        map.RemoveLandmark(id);
      } else if (age < 3) {
        keep.push_back(id);
      }
    }
    recent_landmarks = std::move(keep);
  }

  // A landmark's scale-invariance range and predicted pyramid level seen from distance
  // `dist` (ORB-SLAM's PredictScale).
  int PredictLevel(const Landmark& lm, double dist) const {
    const int levels = static_cast<int>(level_scale.size());
    const int level = lm.reference_octave +
                      static_cast<int>(std::lround(std::log(lm.reference_distance / dist) /
                                                   std::log(options.orb.scale_factor)));
    return std::clamp(level, 0, levels - 1);
  }

  // The median depth of a keyframe's landmarks in its camera (0 if none).
  double MedianDepth(const Keyframe& kf) const {
    const SE3 T_cw = kf.T_wc.inverse();
    std::vector<double> z;
    for (int64_t id : kf.point_ids) {
      auto lm = map.landmarks.find(id);
      if (id >= 0 && lm != map.landmarks.end()) z.push_back((T_cw * lm->second.p_w).z());
    }
    if (z.empty()) return 0;
    std::nth_element(z.begin(), z.begin() + z.size() / 2, z.end());
    return z[z.size() / 2];
  }

  // A landmark at p_w first seen at keypoint `kp` of `kf`, `distance` [m] from its camera
  // (observations are the caller's). Returns its id.
  int64_t NewLandmark(const Keyframe& kf, int kp, const Eigen::Vector3d& p_w, double distance) {
    Landmark lm;
    lm.id = map.next_landmark_id++;
    lm.p_w = p_w;
    std::memcpy(lm.descriptor.data(), kf.descriptors.ptr<uint8_t>(kp), 32);
    lm.rgb = kf.rgb.empty() ? std::array<uint8_t, 3>{128, 128, 128} : kf.rgb[static_cast<size_t>(kp)];
    lm.first_keyframe = kf.id;
    lm.reference_keyframe = kf.id;
    lm.reference_distance = static_cast<float>(distance);
    lm.reference_octave = Octave(kf.keypoints[static_cast<size_t>(kp)]);
    const int64_t id = lm.id;
    map.landmarks.emplace(id, std::move(lm));
    recent_landmarks.push_back(id);
    return id;
  }

  // Reprojection chi-square of p_w in a keyframe's keypoint (2 rows, at its level).
  double ReprojectionChi2(const Keyframe& kf, int kp, const Eigen::Vector3d& p_w) const {
    const Eigen::Vector3d p_c = kf.T_wc.inverse() * p_w;
    Eigen::Vector2d uv;
    if (p_c.z() <= 0 || !camera.Project(p_c, &uv)) return 1e30;
    const cv::KeyPoint& k = kf.keypoints[static_cast<size_t>(kp)];
    const double s = model.SigmaPx(k.octave);
    return (uv - Eigen::Vector2d(k.pt.x, k.pt.y)).squaredNorm() / (s * s);
  }

  // New points from the unmatched keypoints of keyframe `kf_id` and of its covisible
  // keyframes (ORB-SLAM's CreateNewMapPoints, with an exhaustive epipolar-band search in
  // place of the vocabulary): pairs on each other's epipolar line (chi2 3.84 at the
  // keypoint's level) with the least descriptor distance (ratio test), triangulated
  // (DLT), kept in front of both cameras with enough parallax, a reprojection error
  // within the chi2 bound in both and consistent pyramid levels. Returns the count.
  int TriangulateNewPoints(int64_t kf_id) {
    const MappingOptions& mo = options.mapping;
    std::vector<int64_t> neighbours = map.BestCovisible(kf_id, mo.triangulation_keyframes);
    if (wheels()) {
      // The previous keyframes in time too: after a wheel-only span a new keyframe shares
      // no landmarks yet, and its wheel-posed predecessors give the baseline (monocular:
      // wheel.mono_temporal_triangulation of them, since a slow robot's last two are too
      // close for the 1.5 deg parallax).
      auto it = map.keyframes.find(kf_id);
      const int temporal = mono() ? options.wheel.mono_temporal_triangulation : 2;
      for (int k = 0; k < temporal && it != map.keyframes.begin(); ++k) {
        --it;
        if (std::find(neighbours.begin(), neighbours.end(), it->first) == neighbours.end())
          neighbours.push_back(it->first);
      }
    }
    const double cos_min_parallax = std::cos(mo.min_parallax_deg * M_PI / 180.0);
    const double fx = camera.fx();
    int created = 0;
    for (int64_t n_id : neighbours) {
      Keyframe& k1 = map.keyframes.at(kf_id);
      Keyframe& k2 = map.keyframes.at(n_id);
      const Eigen::Vector3d c1 = k1.T_wc.translation(), c2 = k2.T_wc.translation();
      const double baseline = (c2 - c1).norm();
      if (stereo()) {
        if (baseline < setup.baseline_m) continue;
      } else {
        const double median = MedianDepth(k2);
        if (median <= 0 || baseline / median < 0.01) continue;
      }
      const SE3 T1_cw = k1.T_wc.inverse(), T2_cw = k2.T_wc.inverse();
      const SE3 T21 = T2_cw * k1.T_wc;
      const Eigen::Matrix3d E = Hat(T21.translation()) * T21.rotation().matrix();
      // The free keypoints of k2 as arrays: normalised x, y and the squared epipolar
      // bound 3.84 sigma^2 in normalised units.
      std::vector<int> free2;
      std::vector<double> x2, y2, bound2;
      for (size_t j = 0; j < k2.point_ids.size(); ++j)
        if (k2.point_ids[j] < 0 || !map.landmarks.count(k2.point_ids[j])) {
          free2.push_back(static_cast<int>(j));
          x2.push_back(k2.normalised[j].x());
          y2.push_back(k2.normalised[j].y());
          const double sigma = model.SigmaPx(k2.keypoints[j].octave) / fx;
          bound2.push_back(3.84 * sigma * sigma);
        }
      const EpipolarGrid grid(x2, y2, bound2);
      std::vector<int> near;
      // Best match in k2 for each free keypoint of k1; each k2 keypoint keeps its best.
      std::vector<int> match1(k1.keypoints.size(), -1);
      // k2 keypoint -> (distance, k1 keypoint) of its best match so far; k1 keypoint -1: none.
      std::vector<std::pair<int, int>> taken2(k2.keypoints.size(), {0, -1});
      for (size_t i = 0; i < k1.keypoints.size(); ++i) {
        if (k1.point_ids[i] >= 0 && map.landmarks.count(k1.point_ids[i])) continue;
        const Eigen::Vector3d l = E * k1.normalised[i].homogeneous();
        const uint8_t* d1 = k1.descriptors.ptr<uint8_t>(static_cast<int>(i));
        int best = 1 << 30, second = 1 << 30, best_j = -1;
        grid.Near(l.x(), l.y(), l.z(), &near);  // within 3.84 sigma^2 of the epipolar line
        for (int q : near) {
          const int j = free2[static_cast<size_t>(q)];
          const int d = Hamming(d1, k2.descriptors.ptr<uint8_t>(j));
          // In any order: the least distance (ties: the lowest index) and the second least.
          if (d < best) {
            second = best;
            best = d;
            best_j = j;
          } else if (d == best) {
            second = d;
            best_j = std::min(best_j, j);
          } else if (d < second) {
            second = d;
          }
        }
        if (best_j < 0 || best > mo.triangulation_max_hamming) continue;
        if (second < (1 << 30) && best > mo.triangulation_ratio * second) continue;
        std::pair<int, int>& t = taken2[static_cast<size_t>(best_j)];
        if (t.second >= 0) {
          if (t.first <= best) continue;
          match1[static_cast<size_t>(t.second)] = -1;
        }
        t = {best, static_cast<int>(i)};
        match1[i] = best_j;
      }
      for (size_t i = 0; i < match1.size(); ++i) {
        const int j = match1[i];
        if (j < 0) continue;
        const auto p = TriangulateDlt(T1_cw, T2_cw, k1.normalised[i], k2.normalised[static_cast<size_t>(j)]);
        if (!p) continue;
        const Eigen::Vector3d r1 = *p - c1, r2 = *p - c2;
        const double cos_parallax = r1.dot(r2) / (r1.norm() * r2.norm());
        if (!(cos_parallax < cos_min_parallax)) continue;
        if (ReprojectionChi2(k1, static_cast<int>(i), *p) > kChi2Mono ||
            ReprojectionChi2(k2, j, *p) > kChi2Mono)
          continue;
        const double ratio_dist = r1.norm() / r2.norm();
        const double ratio_octave = level_scale[static_cast<size_t>(Octave(k1.keypoints[i]))] /
                                    level_scale[static_cast<size_t>(Octave(k2.keypoints[static_cast<size_t>(j)]))];
        if (ratio_dist * 1.5 < ratio_octave || ratio_dist > ratio_octave * 1.5) continue;
        const int64_t id = NewLandmark(k1, static_cast<int>(i), *p, r1.norm());
        map.AddObservation(id, kf_id, static_cast<int>(i));
        map.AddObservation(id, n_id, j);
        map.UpdateDescriptor(id);
        ++created;
      }
    }
    if (created > 0) map.UpdateCovisibility(kf_id);
    return created;
  }

  // Projects `ids` into keyframe `target` and fuses: a matching keypoint without a
  // landmark gains the observation, one with another landmark merges the two (the one
  // with more observations stays). ORB-SLAM's Fuse. Returns the fused count.
  int FuseInto(int64_t target, const std::vector<int64_t>& ids) {
    Keyframe& kf = map.keyframes.at(target);
    if (kf.grid_index.empty()) {
      kf.grid_index.Build(kf.keypoints, camera.width(), camera.height());
    }
    const SE3 T_cw = kf.T_wc.inverse();
    int fused = 0;
    for (int64_t id : ids) {
      auto it = map.landmarks.find(id);
      if (it == map.landmarks.end() || it->second.observations.count(target)) continue;
      const Landmark& lm = it->second;
      const Eigen::Vector3d p_c = T_cw * lm.p_w;
      if (p_c.z() < MinZ() || p_c.z() <= 0) continue;
      Eigen::Vector2d uv;
      if (!camera.Project(p_c, &uv) || !camera.InImage(uv)) continue;
      const double dist = p_c.norm();
      // ORB-SLAM's scale-invariance distances of the landmark.
      const double max_d = lm.reference_distance * level_scale[static_cast<size_t>(Octave(lm.reference_octave))];
      const double min_d = max_d / level_scale.back();
      if (dist > 1.2 * max_d || dist < 0.8 * min_d) continue;
      const int level = PredictLevel(lm, dist);
      const double r = options.mapping.fuse_radius_px * level_scale[static_cast<size_t>(level)];
      int best = 1 << 30, best_i = -1;
      kf.grid_index.Query(uv.x(), uv.y(), r, [&](int i) {
        const cv::KeyPoint& k = kf.keypoints[static_cast<size_t>(i)];
        if (k.octave < level - 1 || k.octave > level) return;
        const double s = model.SigmaPx(k.octave);
        const double e2 = (Eigen::Vector2d(k.pt.x, k.pt.y) - uv).squaredNorm() / (s * s);
        if (e2 > kChi2Mono) return;
        const int d = Hamming(lm.descriptor.data(), kf.descriptors.ptr<uint8_t>(i));
        if (d < best) {
          best = d;
          best_i = i;
        }
      });
      if (best_i < 0 || best > options.mapping.triangulation_max_hamming) continue;
      const int64_t other = kf.point_ids[static_cast<size_t>(best_i)];
      auto o = map.landmarks.find(other);
      if (other >= 0 && o != map.landmarks.end()) {
        if (o->second.observations.size() > lm.observations.size()) map.ReplaceLandmark(id, other);
        else map.ReplaceLandmark(other, id);
      } else {
        map.AddObservation(id, target, best_i);
      }
      ++fused;
    }
    return fused;
  }

  // Fusion between keyframe `kf_id` and its neighbours (and theirs), both ways.
  void FuseWithNeighbours(int64_t kf_id) {
    const int n = mono() ? 20 : 10;
    std::vector<int64_t> targets;
    std::set<int64_t> seen{kf_id};
    for (int64_t k : map.BestCovisible(kf_id, n))
      if (seen.insert(k).second) targets.push_back(k);
    const size_t first_ring = targets.size();
    for (size_t t = 0; t < first_ring; ++t)
      for (int64_t k : map.BestCovisible(targets[t], 5))
        if (seen.insert(k).second) targets.push_back(k);
    auto landmarks_of = [&](int64_t k) {
      std::vector<int64_t> ids;
      for (int64_t id : map.keyframes.at(k).point_ids)
        if (id >= 0 && map.landmarks.count(id)) ids.push_back(id);
      return ids;
    };
    for (int64_t t : targets) FuseInto(t, landmarks_of(kf_id));
    std::vector<int64_t> theirs;
    DenseIdSet s(map.next_landmark_id);
    for (int64_t t : targets)
      for (int64_t id : landmarks_of(t))
        if (s.insert(id)) theirs.push_back(id);
    FuseInto(kf_id, theirs);
    for (int64_t id : landmarks_of(kf_id)) map.UpdateDescriptor(id);
    map.UpdateCovisibility(kf_id);
    for (int64_t t : targets) map.UpdateCovisibility(t);
  }

  int Map(int64_t kf_id, FrameResult* res) {
    CullRecentLandmarks(kf_id);
    int created = 0;
    auto t0 = std::chrono::steady_clock::now();
    if (options.mapping.triangulate) created = TriangulateNewPoints(kf_id);
    res->ms_triangulation = MsSince(t0);
    t0 = std::chrono::steady_clock::now();
    if (options.mapping.fuse) FuseWithNeighbours(kf_id);
    res->ms_fusion = MsSince(t0);
    t0 = std::chrono::steady_clock::now();
    if (options.mapping.local_ba && map.keyframes.size() >= 2) {
      slam::WheelBaTerms terms;
      if (wheels()) terms = WheelTerms(true, nullptr);
      const slam::WheelBaTerms* w = wheels() ? &terms : nullptr;
      const slam::LocalBaStats st =
          static_cast<int>(map.keyframes.size()) <= options.mapping.early_global_ba_keyframes
              ? slam::GlobalBundleAdjust(model, options, 20, &map, w)
              : slam::LocalBundleAdjust(model, options, kf_id, &map, w);
      for (int64_t id : st.new_slips) {
        ++wheel_stats.slips;
        if (!res->note.empty()) res->note += "; ";
        res->note += "wheel slip before keyframe " + std::to_string(id) + " (factor down-weighted)";
      }
    }
    res->ms_local_ba = MsSince(t0);
    return created;
  }

  // The frames between the monocular reference frame and the one that started the map
  // (matched then, without a map): each is solved against the new map from the pose
  // interpolated between the two keyframes, and kept if it has min_inliers inliers
  // (appended to `records`: the caller sorts them).
  void LocalisePending(int64_t kf0, const Frame& f0, const Frame& f1) {
    std::vector<int64_t> ids;
    for (const auto& [id, lm] : map.landmarks) ids.push_back(id);
    const SE3::Tangent xi = (f0.T_wc.inverse() * f1.T_wc).Log();
    const double span = static_cast<double>(std::max<int64_t>(1, f1.index - f0.index));
    for (Frame& p : init_pending) {
      if (p.index <= f0.index || p.index >= f1.index) continue;
      p.ClearMatches();
      p.T_wc = f0.T_wc * SE3::Exp(xi * (static_cast<double>(p.index - f0.index) / span));
      SearchByProjection(p, ids, options.tracking.last_frame_radius_px * 2, false);
      if (OptimizePose(p) < options.tracking.min_inliers) continue;
      records.push_back({p.t_ns, p.index, kf0, p.T_wc, false, {}});
    }
    init_pending.clear();
  }

  // Visual-wheel mono: the frames before the map started that vision could not pose (a
  // robot standing or turning in place gives no parallax) get the wheels' pose relative
  // to the reference keyframe kf0 (metric: the map's scale is the wheels'), so that a
  // wheel-mono run has a pose for every frame with wheel data (appended to `records`:
  // the caller sorts them).
  void PoseByWheelsBeforeInitialisation(int64_t kf0, const Frame& f0, const Frame& f1) {
    std::set<int64_t> posed;
    for (const FrameRecord& r : records) posed.insert(r.index);
    for (const auto& [index, t_ns] : pre_init_frames) {
      if (index >= f1.index || posed.count(index)) continue;
      std::optional<PreintegratedWheel> w =
          t_ns < f0.t_ns ? IntegrateWheel(t_ns, f0.t_ns) : IntegrateWheel(f0.t_ns, t_ns);
      if (!w) continue;
      // CameraMotion(t0 -> t1) is camera_t0_from_camera_t1; kf0 is the world here.
      const SE3 T_kf0_c = t_ns < f0.t_ns ? CameraMotion(*w).inverse() : CameraMotion(*w);
      records.push_back({t_ns, index, kf0, T_kf0_c, false, {}});
      wheel_posed_before_init.push_back(index);
      ++wheel_stats.wheel_only_frames;
    }
    pre_init_frames.clear();
  }

  // Monocular map initialisation (ORB-SLAM's Initializer): keep a reference frame,
  // match each new frame's finest-level keypoints to it in a window around where they
  // were last matched, and start the map once the two views give a pose (homography or
  // fundamental matrix by score, features/two_view_init.h) with enough parallax. The
  // two keyframes and the triangulated points are bundle adjusted (first keyframe
  // fixed) and scaled to a median depth of 1 in the first keyframe. Returns true when
  // the map started; res->note says why not.
  bool TryInitialiseMono(Frame& f, FrameResult* res) {
    const MonoOptions& mo = options.mono;
    auto new_reference = [&](const std::string& why) {
      res->note = "not initialised: " + why;
      if (static_cast<int>(f.kps.size()) < mo.init_min_matches) {
        init_reference.reset();
        return false;
      }
      init_reference = f;
      init_pending.clear();
      init_predicted.clear();
      for (const cv::KeyPoint& k : f.kps) init_predicted.push_back(k.pt);
      return false;
    };
    if (static_cast<int>(f.kps.size()) < mo.init_min_matches)
      return new_reference(std::to_string(f.kps.size()) + " keypoints");
    if (!init_reference) return new_reference("reference frame");
    if (f.index - init_reference->index > mo.max_reference_age)
      return new_reference("no parallax within " + std::to_string(mo.max_reference_age) +
                           " frames, new reference frame");
    Frame& ref = *init_reference;
    std::vector<cv::Point2f> predicted = init_predicted;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (size_t i = 0; i < ref.kps.size(); ++i)
      if (ref.kps[i].octave > mo.init_max_octave) predicted[i] = cv::Point2f(nan, nan);
    WindowMatchOptions wo;
    wo.max_distance = mo.init_max_hamming;
    wo.ratio = mo.init_ratio;
    wo.unique = true;
    wo.max_octave_difference = 0;
    const std::vector<cv::DMatch> matches =
        MatchInWindow(ref.kps, ref.desc, predicted, f.kps, f.desc, mo.init_window_px, wo);
    if (static_cast<int>(matches.size()) < mo.init_min_matches)
      return new_reference(std::to_string(matches.size()) + " matches with the reference frame");
    std::vector<Eigen::Vector2d> p1, p2;
    for (const cv::DMatch& m : matches) {
      init_predicted[static_cast<size_t>(m.queryIdx)] = f.kps[static_cast<size_t>(m.trainIdx)].pt;
      p1.emplace_back(ref.kps[static_cast<size_t>(m.queryIdx)].pt.x, ref.kps[static_cast<size_t>(m.queryIdx)].pt.y);
      p2.emplace_back(f.kps[static_cast<size_t>(m.trainIdx)].pt.x, f.kps[static_cast<size_t>(m.trainIdx)].pt.y);
    }
    // A camera that has hardly moved cannot give parallax_rank points of min_parallax_deg
    // (a point's parallax is at most its displacement plus the rotation, and a rotation
    // moves every point): skip the two model fits (~5 ms) while still, as a MAV on the
    // ground before take-off.
    if (mo.init_min_motion_deg > 0 && mo.init.parallax_rank > 0 &&
        static_cast<int>(p1.size()) >= mo.init.parallax_rank) {
      std::vector<double> moved(p1.size());
      for (size_t k = 0; k < p1.size(); ++k) moved[k] = (p2[k] - p1[k]).norm();
      const auto rank = moved.begin() + (mo.init.parallax_rank - 1);
      std::nth_element(moved.begin(), rank, moved.end(), std::greater<double>());
      const double moved_deg = std::atan(*rank / camera.fx()) * 180.0 / M_PI;
      if (moved_deg < mo.init_min_motion_deg) {
        res->note = "not initialised: too little motion (" + std::to_string(mo.init.parallax_rank) +
                    "th largest displacement " + std::to_string(moved_deg).substr(0, 5) + " deg)";
        init_pending.push_back(f);
        return false;
      }
    }
    const TwoViewInitResult tv = InitializeTwoView(camera, p1, p2, mo.init);
    if (!tv.ok) {
      res->note = "not initialised: " + tv.failure;
      init_pending.push_back(f);
      return false;
    }
    // The map: the reference frame is the world.
    Frame f0 = ref;
    f0.ClearMatches();
    f0.T_wc = SE3();
    f.ClearMatches();
    f.T_wc = tv.cam2_from_cam1.inverse();
    CreateKeyframe(f0);
    const int64_t kf0 = reference_kf;
    CreateKeyframe(f);
    const int64_t kf1 = reference_kf;
    for (size_t k = 0; k < matches.size(); ++k) {
      if (!tv.triangulated[k]) continue;
      const int i0 = matches[k].queryIdx, i1 = matches[k].trainIdx;
      const int64_t id = NewLandmark(map.keyframes.at(kf0), i0, tv.points_cam1[k], tv.points_cam1[k].norm());
      map.AddObservation(id, kf0, i0);
      map.AddObservation(id, kf1, i1);
      map.UpdateDescriptor(id);
    }
    map.UpdateCovisibility(kf0);
    map.UpdateCovisibility(kf1);
    if (options.mapping.local_ba) slam::LocalBundleAdjust(model, options, kf1, &map);
    const double median = MedianDepth(map.keyframes.at(kf0));
    int tracked = 0;
    for (int64_t id : map.keyframes.at(kf1).point_ids) tracked += id >= 0 && map.landmarks.count(id);
    if (median <= 0 || tracked < mo.min_tracked_after_ba) {
      map = slam::WorkingMap{};
      recent_landmarks.clear();
      reference_kf = -1;
      return new_reference("only " + std::to_string(tracked) + " points after the initial BA");
    }
    double scale = 1.0 / median;
    bool wheel_scale = false;
    Keyframe& k1 = map.keyframes.at(kf1);
    // Visual-wheel: metric scale from the wheels' distance between the two frames.
    if (const std::optional<PreintegratedWheel> w = IntegrateWheel(f0.t_ns, f.t_ns)) {
      const double metric = CameraMotion(*w).translation().norm();
      const double visual = k1.T_wc.translation().norm();
      if (metric > 0.02 && visual > 0) {
        scale = metric / visual;
        wheel_scale = true;
        res->note = "metric scale from the wheels (" + std::to_string(metric).substr(0, 5) + " m); ";
      }
    }
    k1.T_wc = SE3(k1.T_wc.quaternion(), k1.T_wc.translation() * scale);
    for (auto& [id, lm] : map.landmarks) {
      lm.p_w *= scale;
      lm.reference_distance = static_cast<float>(lm.reference_distance * scale);
    }
    f.T_wc = k1.T_wc;
    for (size_t i = 0; i < k1.point_ids.size(); ++i)
      if (k1.point_ids[i] >= 0) f.SetMatch(static_cast<int>(i), k1.point_ids[i]);
    records.push_back({f0.t_ns, f0.index, kf0, SE3(), true, {}});
    records.push_back({f.t_ns, f.index, kf1, SE3(), true, {}});
    // Constant velocity per frame from the two views.
    const double steps = static_cast<double>(std::max<int64_t>(1, f.index - f0.index));
    velocity = SE3::Exp(f.T_wc.Log() / steps);
    velocity_dt_ns = static_cast<TimeNs>(static_cast<double>(f.t_ns - f0.t_ns) / steps);
    has_velocity = true;
    state = TrackState::kTracking;
    LocalisePending(kf0, f0, f);
    if (wheel_scale) PoseByWheelsBeforeInitialisation(kf0, f0, f);
    // The records of both, added after the two keyframes', in frame order.
    std::stable_sort(records.begin(), records.end(),
                     [](const FrameRecord& a, const FrameRecord& b) { return a.index < b.index; });
    init_reference.reset();
    res->features_with_depth = tracked;
    res->new_points = static_cast<int>(map.landmarks.size());
    res->note += "initialised (" + tv.model + ", parallax " + std::to_string(tv.parallax_deg).substr(0, 4) +
                " deg) from frame " + std::to_string(f0.index);
    return true;
  }

  FrameResult Process(const TrackerInput& in) {
    FrameResult res;
    res.index = in.index;
    res.t_ns = in.t_ns;
    auto t0 = std::chrono::steady_clock::now();
    if (in.image.empty()) {
      res.note = "empty image";
      if (state == TrackState::kTracking) state = TrackState::kLost;
      has_velocity = false;
      return res;
    }
    if (in.image.cols != camera.width() || in.image.rows != camera.height())
      throw InputError(in.image_path, 0,
                       "image is " + std::to_string(in.image.cols) + "x" + std::to_string(in.image.rows) +
                           ", the camera " + std::to_string(camera.width()) + "x" + std::to_string(camera.height()));
    if (!in.right_image.empty() &&
        (in.right_image.cols != camera.width() || in.right_image.rows != camera.height()))
      throw InputError(in.image_path, 0,
                       "right image is " + std::to_string(in.right_image.cols) + "x" +
                           std::to_string(in.right_image.rows) + ", the rectified camera " +
                           std::to_string(camera.width()) + "x" + std::to_string(camera.height()));
    if (!in.depth_m.empty() && (in.depth_m.cols != camera.width() || in.depth_m.rows != camera.height()))
      throw InputError(in.depth_path, 0,
                       "depth image is " + std::to_string(in.depth_m.cols) + "x" +
                           std::to_string(in.depth_m.rows) + ", the camera " +
                           std::to_string(camera.width()) + "x" + std::to_string(camera.height()));
    Frame f = Prepare(in);
    res.ms_features = MsSince(t0) + (in.features ? in.features->ms : 0.0);  // wherever they ran
    res.features = static_cast<int>(f.kps.size());
    for (float z : f.depth) res.features_with_depth += z > 0;
    t0 = std::chrono::steady_clock::now();

    if (state == TrackState::kNotInitialised && mono()) {
      if (wheels()) pre_init_frames.emplace_back(f.index, f.t_ns);
      const bool started = TryInitialiseMono(f, &res);
      res.ms_tracking = MsSince(t0);
      if (!started) return res;
      res.tracked = res.keyframe = res.initialised = true;
      res.T_wc = f.T_wc;
      res.inliers = f.Inliers();
      last = std::move(f);
      return res;
    }
    if (state == TrackState::kNotInitialised) {
      if (res.features_with_depth < std::max(50, options.tracking.min_inliers)) {
        res.note = "not initialised: " + std::to_string(res.features_with_depth) +
                   " keypoints with depth";
        res.ms_tracking = MsSince(t0);
        return res;
      }
      Initialise(f);
      res.ms_tracking = MsSince(t0);
      res.tracked = res.keyframe = res.initialised = true;
      res.T_wc = f.T_wc;
      res.inliers = f.Inliers();
      records.push_back({f.t_ns, f.index, reference_kf, SE3(), true, {}});
      last = std::move(f);
      has_velocity = false;
      return res;
    }

    bool ok = false;
    // Visual-wheel: the wheel odometry since the last posed frame is the prediction (in
    // place of constant velocity, and across lost frames) and the motion-only prior.
    std::optional<SE3> wheel_prediction;
    motion_prior.reset();
    if (wheels() && last.index >= 0) {
      if (const std::optional<PreintegratedWheel> delta = IntegrateWheel(last.t_ns, f.t_ns)) {
        wheel_prediction = last.T_wc * CameraMotion(*delta);
        if (options.wheel.motion_prior) motion_prior = WheelPrior{last.T_wc, *delta};
      } else {
        ++wheel_stats.uncovered_frames;
      }
    }
    if (state == TrackState::kTracking || wheel_prediction) {
      const SE3 prediction = wheel_prediction ? *wheel_prediction : has_velocity ? last.T_wc * velocity : last.T_wc;
      ok = TrackWithMotionModel(f, prediction);
    }
    if (!ok && wheel_prediction) ok = TrackLocalMapFrom(f, *wheel_prediction);
    if (!ok) {
      ok = Relocalise(f);
      res.relocalised = ok;
    }
    int inliers = 0;
    if (ok) {
      res.matches = static_cast<int>(f.matched.size());
      inliers = TrackLocalMap(f);
      ok = inliers >= options.tracking.min_inliers;
      if (ok) res.dense_points = DenseRefine(f);
    }
    res.inliers = inliers;
    res.ms_tracking = MsSince(t0);
    if (!ok) {
      const std::string why = f.kps.size() < 10 ? "no features (" + std::to_string(f.kps.size()) + ")"
                                                : std::to_string(inliers) + " inliers";
      const bool bridge = wheel_prediction && options.wheel.max_wheel_only_s > 0 &&
                          (wheel_only_since < 0 ||
                           NsToSeconds(f.t_ns - wheel_only_since) <= options.wheel.max_wheel_only_s);
      res.relocalised = false;
      if (!bridge) {
        res.note = "lost: " + why;
        state = TrackState::kLost;
        has_velocity = false;
        return res;
      }
      // The wheels carry the pose until vision re-attaches.
      if (wheel_only_since < 0) wheel_only_since = f.t_ns;
      f.ClearMatches();
      f.T_wc = *wheel_prediction;
      f.wheel_only = true;
      res.wheel_only = true;
      res.note = "wheel only: " + why;
      ++wheel_stats.wheel_only_frames;
    } else {
      wheel_only_since = -1;
    }
    if (state == TrackState::kTracking && last.index >= 0) {
      velocity = last.T_wc.inverse() * f.T_wc;
      velocity_dt_ns = f.t_ns - last.t_ns;
    }
    has_velocity = state == TrackState::kTracking;
    state = TrackState::kTracking;
    res.tracked = true;

    t0 = std::chrono::steady_clock::now();
    if (f.wheel_only ? NeedWheelKeyframe(f, res.features_with_depth) : NeedKeyframe(f, inliers)) {
      res.new_points = CreateKeyframe(f);
      const int64_t kf_id = reference_kf;
      res.new_points += Map(kf_id, &res);
      res.loop_closed = CloseLoop(f, kf_id, &res);
      f.T_wc = map.keyframes.at(kf_id).T_wc;  // refined by the local BA (and the loop correction)
      // The keyframe's current landmarks are the next frame's candidates.
      const Keyframe& kf = map.keyframes.at(kf_id);
      f.ClearMatches();
      for (size_t i = 0; i < kf.point_ids.size(); ++i)
        if (kf.point_ids[i] >= 0) f.SetMatch(static_cast<int>(i), kf.point_ids[i]);
      res.keyframe = true;
    }
    res.ms_mapping = MsSince(t0);
    res.T_wc = f.T_wc;
    // A densely aligned frame is stored relative to the keyframe it was aligned to.
    auto ref = map.keyframes.find(f.dense_reference >= 0 && !res.keyframe ? f.dense_reference : reference_kf);
    if (ref == map.keyframes.end()) ref = std::prev(map.keyframes.end());
    FrameRecord rec{f.t_ns, f.index, ref->first, ref->second.T_wc.inverse() * f.T_wc, res.keyframe, {}};
    if (!res.keyframe && options.mapping.final_pose_refinement) {
      for (size_t i = 0; i < f.point_ids.size(); ++i)
        if (f.point_ids[i] >= 0 && !f.outlier[i])
          rec.matches.push_back({f.kps[i].pt.x, f.kps[i].pt.y, f.depth[i], f.u_right[i], Octave(f.kps[i]),
                                 f.point_ids[i]});
    }
    records.push_back(std::move(rec));
    last = std::move(f);
    return res;
  }
};

KeyframeTracker::KeyframeTracker(const CameraModel& camera, const SlamOptions& options,
                                 const TrackerSetup& setup) {
  options.Check();
  if (setup.source == DepthSource::kStereo && !(setup.baseline_m > 0 && std::isfinite(setup.baseline_m)))
    throw InputError("stereo", 0, "stereo tracking needs a positive baseline (got " +
                                      std::to_string(setup.baseline_m) + " m)");
  impl_ = std::make_unique<Impl>(camera, options, setup);
  impl_->last.index = -1;
}

KeyframeTracker::~KeyframeTracker() = default;

FrameResult KeyframeTracker::Process(const TrackerInput& frame) { return impl_->Process(frame); }
OrbFrameFeatures KeyframeTracker::ExtractFeatures(const TrackerInput& frame) const {
  return impl_->Extract(frame, false);
}
TrackState KeyframeTracker::state() const { return impl_->state; }
void KeyframeTracker::Finish() {
  Impl& m = *impl_;
  if (m.options.mapping.final_ba_iterations <= 0) return;
  const slam::LocalBaStats st =
      m.GlobalBa(m.options.mapping.final_ba_iterations, m.wheels() ? &m.wheel_stats.covariance : nullptr);
  m.wheel_stats.slips += static_cast<int>(st.new_slips.size());
}

WheelReport KeyframeTracker::wheel_report() const {
  WheelReport r = impl_->wheel_stats;
  r.correction = impl_->wheel_calib;
  return r;
}
size_t KeyframeTracker::num_keyframes() const { return impl_->map.keyframes.size(); }
int KeyframeTracker::num_loops() const { return impl_->loops; }
size_t KeyframeTracker::num_landmarks() const { return impl_->map.landmarks.size(); }

std::vector<StampedPose> KeyframeTracker::FrameTrajectory() const {
  std::vector<StampedPose> out;
  for (const FrameRecord& r : impl_->records) {
    auto kf = impl_->map.keyframes.find(r.reference_keyframe);
    if (kf == impl_->map.keyframes.end()) continue;  // (keyframes are never deleted)
    SE3 T_wc = kf->second.T_wc * r.T_kf_c;
    if (!r.keyframe && impl_->options.mapping.final_pose_refinement) {
      // Re-solve the frame against the final landmark positions (the map has been
      // refined by every later local BA since the frame was tracked).
      std::vector<PoseObservation> obs;
      for (const FrameMatch& m : r.matches) {
        auto lm = impl_->map.landmarks.find(m.landmark);
        if (lm == impl_->map.landmarks.end()) continue;
        obs.push_back({Eigen::Vector2d(m.u, m.v), m.depth, m.u_right, m.octave, lm->second.p_w});
      }
      if (static_cast<int>(obs.size()) >= impl_->options.tracking.min_inliers) {
        std::vector<char> outlier(obs.size(), 0);
        const SE3 refined = impl_->SolvePose(T_wc, obs, &outlier, 2);
        int inliers = 0;
        for (char o : outlier) inliers += !o;
        if (inliers >= impl_->options.tracking.min_inliers) T_wc = refined;
      }
    }
    out.push_back({r.t_ns, r.index, T_wc});
  }
  return out;
}

std::vector<int64_t> KeyframeTracker::WheelPosedBeforeInitialisation() const {
  return impl_->wheel_posed_before_init;
}

std::vector<StampedPose> KeyframeTracker::KeyframeTrajectory() const {
  std::vector<StampedPose> out;
  for (const auto& [id, kf] : impl_->map.keyframes) out.push_back({kf.t_ns, kf.frame_index, kf.T_wc});
  return out;
}

Map KeyframeTracker::ToMap() const {
  const CameraModel& cam = impl_->camera;
  Map m;
  MapCamera mc;
  mc.id = 0;
  mc.model = ToString(cam.type());
  mc.width = cam.width();
  mc.height = cam.height();
  mc.fx = cam.fx();
  mc.fy = cam.fy();
  mc.cx = cam.cx();
  mc.cy = cam.cy();
  mc.distortion = cam.distortion();
  m.cameras.push_back(mc);
  for (const auto& [id, kf] : impl_->map.keyframes) {
    MapKeyframe mk;
    mk.id = id;
    mk.t_ns = kf.t_ns;
    mk.camera_id = 0;
    mk.T_world_cam = kf.T_wc;
    mk.image_path = kf.image_path;
    mk.depth_path = kf.depth_path;
    slam::ExportKeypoints(kf, &mk);
    if (kf.dense_reference >= 0 && impl_->map.keyframes.count(kf.dense_reference)) {
      mk.constraint_reference = kf.dense_reference;
      mk.reference_from_this = kf.T_ref_kf;
      mk.constraint_information = kf.dense_information;
    }
    m.keyframes.push_back(std::move(mk));
  }
  for (const auto& [id, lm] : impl_->map.landmarks) m.points.push_back(slam::ExportLandmark(id, lm));
  return m;
}

}  // namespace inspectmap
