// Sliding-window visual-inertial odometry (seed SDPL-VIO part 1; the estimator of
// VINS-Mono, Qin et al. T-RO 2018, written for inspectmap from the paper, no VINS code).
//
// States per frame in the window: world_from_imu (SE3Manifold block), velocity in the
// world, [gyro; accel] bias. The world is z-up with gravity (0, 0, -g); its heading is
// the first frame's (a gauge freedom, held by the initial prior). Residuals:
//   - IMU preintegration between consecutive window frames (optim/imu_residual.h),
//     re-integrated when the linearisation bias moved too far;
//   - point reprojection with the inverse depth anchored in the first observing frame
//     (optim/inverse_depth_residual.h), Cauchy kernel;
//   - a zero-velocity prior on frames whose rotation-compensated image flow says the
//     platform is still;
//   - the marginalisation prior (optim/marginalization.h), which starts as the initial
//     state prior.
// Window policy (the "two-way" marginalisation of VINS): the newest frame is solved
// with the window; if it is not a keyframe it is dropped when the next frame has been
// solved (its visual measurements are discarded, its IMU interval merged by
// re-integration), and when the window holds more than window_size keyframes the
// oldest keyframe, its anchored points and its IMU term are Schur-complemented into the
// prior at the current estimate.
// Initialisation: a still start (inertial/static_init: roll, pitch, gyro bias, zero
// velocity), else in motion (estimator/vio_init.h: visual SfM, gyro bias, velocity,
// gravity and scale by the visual-inertial alignment).
// Failure handling: fewer than min_features tracks is a visual loss, bridged by IMU
// propagation for max_imu_only_s, then a logged reset; a velocity or bias beyond the
// divergence bounds, or an IMU gap longer than max_imu_gap_s, resets with a log line.
#pragma once

#include <Eigen/Core>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <opencv2/core.hpp>
#include <span>
#include <string>
#include <vector>

#include "estimator/vio_options.h"
#include "frontend/feature_frontend.h"
#include "frontend/stereo_matcher.h"
#include "inertial/imu_preintegration.h"
#include "io/dataset.h"
#include "optim/marginalization.h"
#include "sensors/calibration.h"

namespace inspectmap {

enum class VioStatus { kInitialising, kTracking, kImuOnly, kReset, kSkipped };
std::string ToString(VioStatus status);

struct VioFrameResult {
  int64_t index = 0;
  TimeNs t_ns = 0;
  VioStatus status = VioStatus::kInitialising;
  bool has_pose = false;
  SE3 world_from_body;
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // of the IMU in the world [m/s]
  ImuBias bias;
  bool keyframe = false;
  bool still = false;     // the zero-velocity update was applied
  int features = 0;       // tracks in this frame
  int landmarks = 0;      // points in the window's problem
  int stereo_matches = -1;  // tracks matched into the right image (stereo; -1: no right image)
  double ms_stereo = 0;     // stereo matching (part of ms_frontend)
  int lines = 0;          // lines in the window's problem
  double ms_lines = 0;    // line detection and matching (keyframes only)
  int solver_iterations = 0;
  double ms_frontend = 0, ms_solve = 0, ms_marginalization = 0, ms_total = 0;
  std::optional<SemiDirectStats> semi_direct;  // frontend.tracking = semi_direct
  // vio.covariance, keyframes: the covariance of (position, rotation) of world_from_imu
  // in the world frame (a rotation error theta is R_true = Exp(theta) R_est) [m^2, rad^2],
  // and of the velocity [m^2/s^2].
  bool has_covariance = false;
  Eigen::Matrix<double, 6, 6> covariance_world = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix3d velocity_covariance = Eigen::Matrix3d::Zero();
  std::string note;
};

// Extra results of the initialisation, reported once.
struct VioInitReport {
  bool done = false;
  std::string method;  // "still" or "in_motion"
  TimeNs t_ns = 0;
  double scale = 1;  // in motion: metric / SfM scale
  double scale_linear = 1;         // in motion: of the linear alignment, before the inertial-only MAP
  bool inertial_only_map = false;  // in motion: the inertial-only MAP ran and was kept
  Eigen::Vector3d accel_bias = Eigen::Vector3d::Zero();  // in motion: the MAP's [m/s^2]
  Eigen::Vector3d gravity_in_imu = Eigen::Vector3d::Zero();  // at the init frame t_ns [m/s^2]
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();
  double gravity_direction_std_deg = 0;  // still start: static_init's uncertainty
};

// A keyframe as it leaves the window (marginalised, or at Finish), with the points
// anchored in it.
struct VioKeyframe {
  int64_t index = 0;
  TimeNs t_ns = 0;
  SE3 world_from_camera;
  std::vector<std::pair<int64_t, Eigen::Vector3d>> points;  // track id, world position [m]
  // Every initialised point this keyframe observes: track id, normalised image coordinates.
  std::vector<std::pair<int64_t, Eigen::Vector2d>> observations;
  // Line landmarks first seen here: id and the 3-D endpoints of this keyframe's segment.
  struct Line {
    int64_t id = -1;
    Eigen::Vector3d start, end;
  };
  std::vector<Line> lines;
};

// What the line landmarks did over the run (vio.lines.enabled).
struct VioLineStats {
  int64_t keyframes = 0;         // keyframes with line detection
  int64_t detected = 0;          // segments detected, summed over them
  int64_t matched = 0;           // of which continued a line track
  int64_t triangulated = 0;      // lines that entered the window
  int64_t degenerate = 0, too_far = 0, too_near = 0;  // rejected triangulations
  int64_t dropped_observations = 0;  // observations beyond max_residual_px after a solve
  double ms = 0;                 // detection + matching, summed [ms]
};

class SlidingWindowVio {
 public:
  // `imu` must outlive the estimator (sorted, as the readers deliver it). The IMU is the
  // body frame if body_from_imu is identity (EuRoC). `right`: the second camera, needed
  // when options.stereo. Throws InputError on bad options or stereo without `right`.
  SlidingWindowVio(const CameraCalibration& camera, const SE3& body_from_imu,
                   std::span<const ImuSample> imu, const VioOptions& options,
                   const CameraCalibration* right = nullptr);
  ~SlidingWindowVio();

  // One image (8-bit grey) at t_ns; frames must come in increasing time. `right_gray`:
  // the second camera's image of the same instant (stereo; empty: this frame is mono).
  VioFrameResult Process(const cv::Mat& gray, TimeNs t_ns, const cv::Mat& right_gray = cv::Mat());

  // Moves the keyframes still in the window to keyframes() (end of the run).
  void Finish();
  // Keyframes that left the window, in time order.
  const std::vector<VioKeyframe>& keyframes() const { return keyframes_out_; }
  const std::vector<std::string>& log() const { return log_; }
  const VioInitReport& init_report() const { return init_report_; }
  const VioLineStats& line_stats() const { return line_stats_; }
  // Stereo matching summed over the run (vio.stereo).
  const StereoMatchStats& stereo_stats() const { return stereo_stats_; }
  int resets() const { return resets_; }
  // Marginalisation wall times [ms], one per marginalised keyframe.
  const std::vector<double>& marginalization_ms() const { return marg_ms_; }

  struct Frame;
  struct Landmark;
  struct LineLandmark;

 private:
  // The first IMU sample at or after t.
  std::span<const ImuSample>::iterator FirstImuAt(TimeNs t) const;
  bool ImuCovers(TimeNs t0, TimeNs t1) const;
  double LargestImuGap(TimeNs t0, TimeNs t1) const;
  PreintegratedImu Integrate(TimeNs t0, TimeNs t1, const ImuBias& bias);
  bool TryStillInit(TimeNs t_ns, const FrameFeatures& features);
  bool TryInMotionInit();
  bool AddPending(TimeNs t_ns, const FrameFeatures& features);  // true: enough frames to try
  void SetInitialPrior(Frame& f, double roll_pitch_std_deg, double velocity_std_m_s);
  void Reset(const std::string& why, TimeNs t_ns);
  bool IsKeyframe(const Frame& f) const;
  void TriangulateNew();
  // Solves the window (or only the newest frame's state); returns Ceres' iterations.
  int Solve(VioFrameResult* out, bool whole_window);
  void RemoveBadLandmarks();
  void TrackLines(const cv::Mat& gray, Frame* f, VioFrameResult* out);
  void TriangulateNewLines();
  void RemoveBadLines();
  void DropSecondNewest();
  void MarginalizeOldest();
  void EmitKeyframe(const Frame& f);
  void TransferAnchor(int64_t id, Landmark& lm, const Frame* removed);
  SE3 CameraPose(const Frame& f) const;  // world_from_camera
  // An initialised landmark's world position, from its anchor's ray and inverse depth.
  Eigen::Vector3d PointInWorld(int64_t id, const Landmark& lm) const;

  const CameraCalibration camera_;
  SE3 imu_from_body_, imu_from_camera_;
  SE3 imu_from_right_, right_from_camera_;  // stereo: the second camera
  std::span<const ImuSample> imu_;
  VioOptions options_;
  FeatureFrontend frontend_;
  std::unique_ptr<StereoMatcher> stereo_;  // options.stereo
  ImuPreintegrator preintegrator_;
  Eigen::Vector3d gravity_;
  double focal_px_ = 1;        // mean focal length [px]
  double sqrt_info_ = 1;       // point reprojection whitening [1/normalised unit]
  double right_sqrt_info_ = 1; // the same for the right camera's observations (stereo)
  double line_sqrt_info_ = 1;  // line endpoint-to-line whitening

  std::deque<std::unique_ptr<Frame>> window_;
  std::map<int64_t, Landmark> landmarks_;
  std::unique_ptr<LineTracker> line_tracker_;  // vio.lines.enabled
  std::map<int64_t, LineLandmark> lines_;
  VioLineStats line_stats_;
  StereoMatchStats stereo_stats_;
  std::shared_ptr<const MarginalizationPrior> prior_;
  bool initialised_ = false;
  TimeNs lost_since_ns_ = -1;
  int64_t frames_ = 0;
  int resets_ = 0;
  std::vector<std::string> log_;
  std::vector<double> marg_ms_;
  std::vector<VioKeyframe> keyframes_out_;
  VioInitReport init_report_;
  // Frames waiting for the in-motion initialisation (observations only).
  std::deque<std::unique_ptr<Frame>> pending_;
  TimeNs last_init_log_ns_ = -1;
  TimeNs prev_image_t_ns_ = -1;
  int camera_still_frames_ = 0;
  std::map<int64_t, Eigen::Vector2d> right_obs_;  // stereo matches of the frame being processed
};

}  // namespace inspectmap
