// The keyframe SLAM core (issues 6 and 14): one ORB keyframe tracker and local mapper
// for three depth sources, ORB-SLAM's way (Mur-Artal et al. 2015, 2017):
//   - depth image (RGB-D, seed paper 001): depth at each keypoint from the registered
//     depth image, plus the dense depth alignment of rgbd/dense_depth.h;
//   - rectified stereo: depth from ORB matching along the rows of the right image with
//     sub-pixel SAD refinement (features/stereo_matching.h); close points are created
//     from one frame, far ones only by triangulation; observations with a right
//     coordinate use the (u_left, v, u_right) residual (optim/stereo_residual.h);
//   - monocular: the map starts from two frames (homography or fundamental matrix by
//     score, features/two_view_init.h) with the scale fixed by the median depth of the
//     first keyframe (= 1); new points are triangulated between covisible keyframes.
//
// Per frame: homogenised ORB; depth at each keypoint (by source); a constant-velocity
// prediction; matching of the previous frame's landmarks, then of the local map's (the
// landmarks of the keyframes covisible with the reference keyframe), within search
// windows around their projections; motion-only Ceres optimisation with robust
// residuals and outlier rounds. A frame that fails is matched against the landmarks of
// the recent keyframes and solved by PnP-RANSAC (relocalisation); a frame that still
// fails is LOST and gets no pose. Keyframes are taken by tracked-point ratio,
// close-point coverage and time; they create landmarks (depth, stereo, triangulation),
// update the covisibility graph and run a local bundle adjustment (Ceres, Schur
// complement, Huber) over the covisible keyframes, then cull rarely found landmarks and
// outlying observations.
//
// Everything that depends on the tracker's state runs on the calling thread: a run is
// deterministic. A frame's features (ExtractFeatures) depend on its images alone and may
// be computed ahead, on another thread (slam_run prefetches them, issue 23).
#pragma once

#include <opencv2/core.hpp>

#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "features/orb_extractor.h"
#include "geometry/se3.h"
#include "io/dataset.h"
#include "sensors/calibration.h"
#include "map/map.h"
#include "sensors/camera.h"
#include "slam/slam_options.h"
#include "util/time.h"

namespace inspectmap {

// A frame's ORB features (homogenised, sub-pixel refined at the finest level) of the
// image and, for stereo, of the right image: KeyframeTracker::ExtractFeatures.
struct OrbFrameFeatures {
  FeatureSet left;
  FeatureSet right;     // empty without a right image
  double ms = 0;        // time the extraction took, wherever it ran [ms]
};

struct TrackerInput {
  int64_t index = 0;         // frame number in the sequence
  TimeNs t_ns = 0;
  cv::Mat image;             // 8-bit BGR or grey (stereo: the rectified left image)
  cv::Mat right_image;       // stereo: the rectified right image (8-bit), else empty
  cv::Mat depth_m;           // CV_32F metres, 0 = invalid; may be empty (no depth)
  TimeNs depth_t_ns = 0;     // stamp of the depth image (0: taken with the colour image)
  std::string image_path;    // recorded in keyframes
  std::string depth_path;
  double depth_scale = 5000; // depth PNG units per metre (recorded in the map)
  // The images' features, if computed ahead (ExtractFeatures on these images); else
  // Process computes them. The result is the same either way.
  std::optional<OrbFrameFeatures> features;
};

enum class TrackState { kNotInitialised, kTracking, kLost };

struct FrameResult {
  int64_t index = 0;
  TimeNs t_ns = 0;
  bool tracked = false;       // has a pose
  bool keyframe = false;      // became a keyframe
  bool initialised = false;   // started the map
  bool relocalised = false;   // recovered by relocalisation
  bool wheel_only = false;    // posed by the wheel odometry alone (visual tracking failed)
  bool loop_closed = false;   // this keyframe closed a loop (note says with which)
  SE3 T_wc;                   // valid if tracked
  int features = 0;           // keypoints
  int features_with_depth = 0;  // with a depth (depth image or stereo match)
  int matches = 0;            // landmark matches before the last outlier rejection
  int inliers = 0;
  int dense_points = 0;       // depth samples associated in the dense refinement (0: not used)
  int new_points = 0;         // landmarks created at this keyframe (depth, stereo, triangulation)
  double ms_features = 0, ms_tracking = 0, ms_mapping = 0;
  // Parts of ms_mapping: new points by triangulation, landmark fusion, local BA.
  double ms_triangulation = 0, ms_fusion = 0, ms_local_ba = 0;
  std::string note;           // why a frame was not tracked
};

struct StampedPose {
  TimeNs t_ns = 0;
  int64_t index = 0;
  SE3 T_wc;  // world_from_camera (tracker); world_from_body in a SlamRunResult
};

// What the camera gives besides the image. `camera` is the tracked image's model (for
// stereo the rectified pinhole camera, with the right camera at +baseline_m along x).
struct TrackerSetup {
  DepthSource source = DepthSource::kDepthImage;
  double baseline_m = 0;  // stereo only: distance of the rectified optical centres [m]
  // Visual-wheel systems (options.wheel.enabled): the wheel stream (strictly increasing,
  // finite; it must outlive the tracker), its calibration, and the tracked camera's pose
  // in the body frame (the wheel frame is body_from_wheel in it). Without samples or a
  // calibration the tracker runs visual-only.
  std::span<const WheelSample> wheel;
  std::optional<WheelCalibration> wheel_calibration;
  SE3 body_from_camera;
};

// What the visual-wheel system learnt about the wheels (KeyframeTracker::wheel_report).
struct WheelReport {
  bool used = false;
  // Calibration correction [d r_l, d r_r, d b] [m] to the nominal calibration, and its
  // covariance [m^2] from the final BA (NaN when not computed).
  Eigen::Vector3d correction = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Constant(std::numeric_limits<double>::quiet_NaN());
  int wheel_factors = 0;       // keyframes with a wheel factor to their predecessor
  int slips = 0;               // wheel factors found slipping
  int wheel_only_frames = 0;   // frames posed by the wheels alone (vision failed)
  int uncovered_frames = 0;    // frames the wheel stream did not cover (visual only)
};

class KeyframeTracker {
 public:
  // `camera` must outlive the tracker. Throws InputError if options.Check() fails or
  // the set-up is inconsistent (stereo without a baseline).
  KeyframeTracker(const CameraModel& camera, const SlamOptions& options, const TrackerSetup& setup);
  ~KeyframeTracker();
  KeyframeTracker(const KeyframeTracker&) = delete;
  KeyframeTracker& operator=(const KeyframeTracker&) = delete;

  // Throws InputError (naming frame.depth_path / image_path) if the depth or right
  // image's size is not the camera's; the tracker's state is then unchanged.
  FrameResult Process(const TrackerInput& frame);
  // The features Process would compute for `frame`'s images. Uses no state the tracker
  // changes, so it may run on another thread while Process handles an earlier frame.
  // The right image's ORB runs on the calling thread (prefetch workers are parallel
  // already; 5 % less wall time on a stereo run than a thread of its own).
  OrbFrameFeatures ExtractFeatures(const TrackerInput& frame) const;
  TrackState state() const;
  // Ends the run: the final bundle adjustment (mapping.final_ba_iterations). Call once
  // after the last frame, before reading trajectories and the map.
  void Finish();

  // Every tracked frame, with its pose refined by mapping (stored relative to its
  // reference keyframe, as ORB-SLAM). Lost frames are absent.
  std::vector<StampedPose> FrameTrajectory() const;
  std::vector<StampedPose> KeyframeTrajectory() const;
  // Visual-wheel mono: the frames before the map started that have the wheels' pose in
  // FrameTrajectory() (frame indices, increasing).
  std::vector<int64_t> WheelPosedBeforeInitialisation() const;
  // The map in the exchange format (map/map.h).
  Map ToMap() const;
  size_t num_keyframes() const;
  int num_loops() const;
  // The wheels' part (visual-wheel systems): calibration estimate, slips, wheel-only frames.
  WheelReport wheel_report() const;
  size_t num_landmarks() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace inspectmap
