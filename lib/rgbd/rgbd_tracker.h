// The RGB-D tracking and mapping system (issue 6; the localisation system of seed
// paper 001, built the ORB-SLAM way).
//
// Per frame: homogenised ORB; depth at each keypoint; a constant-velocity prediction;
// matching of the previous frame's landmarks, then of the local map's (the landmarks
// of the keyframes covisible with the reference keyframe), within search windows
// around their projections; motion-only Ceres optimisation with robust reprojection
// and inverse-depth residuals and outlier rounds. A frame that fails is matched
// against the landmarks of the recent keyframes and solved by PnP-RANSAC
// (relocalisation); a frame that still fails is LOST and gets no pose.
// Keyframes are taken by tracked-point ratio, close-point coverage and time; they
// create landmarks from depth, update the covisibility graph and run a local bundle
// adjustment (Ceres, Schur complement, Huber) over the covisible keyframes, then
// cull rarely found landmarks and outlying observations.
//
// Everything runs on the calling thread: a run is deterministic.
#pragma once

#include <opencv2/core.hpp>

#include <memory>
#include <string>
#include <vector>

#include "geometry/se3.h"
#include "map/map.h"
#include "rgbd/rgbd_options.h"
#include "sensors/camera.h"
#include "util/time.h"

namespace inspectmap {

struct RgbdFrameInput {
  int64_t index = 0;         // frame number in the sequence
  TimeNs t_ns = 0;
  cv::Mat image;             // 8-bit BGR or grey
  cv::Mat depth_m;           // CV_32F metres, 0 = invalid; may be empty (no depth)
  TimeNs depth_t_ns = 0;     // stamp of the depth image (0: taken with the colour image)
  std::string image_path;    // recorded in keyframes
  std::string depth_path;
  double depth_scale = 5000; // depth PNG units per metre (recorded in the map)
};

enum class RgbdTrackState { kNotInitialised, kTracking, kLost };

struct RgbdFrameResult {
  int64_t index = 0;
  TimeNs t_ns = 0;
  bool tracked = false;       // has a pose
  bool keyframe = false;      // became a keyframe
  bool initialised = false;   // started the map
  bool relocalised = false;   // recovered by relocalisation
  SE3 T_wc;                   // valid if tracked
  int features = 0;           // keypoints
  int features_with_depth = 0;
  int matches = 0;            // landmark matches before the last outlier rejection
  int inliers = 0;
  int dense_points = 0;       // depth samples associated in the dense refinement (0: not used)
  double ms_features = 0, ms_tracking = 0, ms_mapping = 0;
  std::string note;           // why a frame was not tracked
};

struct StampedPose {
  TimeNs t_ns = 0;
  int64_t index = 0;
  SE3 T_wc;  // world_from_camera (tracker); world_from_body in an RgbdRunResult
};

class RgbdTracker {
 public:
  // `camera` must outlive the tracker. Throws InputError if options.Check() fails.
  RgbdTracker(const CameraModel& camera, const RgbdOptions& options);
  ~RgbdTracker();
  RgbdTracker(const RgbdTracker&) = delete;
  RgbdTracker& operator=(const RgbdTracker&) = delete;

  // Throws InputError (naming frame.depth_path) if the depth image's size is not the
  // camera's; the tracker's state is then unchanged.
  RgbdFrameResult Process(const RgbdFrameInput& frame);
  RgbdTrackState state() const;

  // Every tracked frame, with its pose refined by mapping (stored relative to its
  // reference keyframe, as ORB-SLAM). Lost frames are absent.
  std::vector<StampedPose> FrameTrajectory() const;
  std::vector<StampedPose> KeyframeTrajectory() const;
  // The map in the exchange format (map/map.h).
  Map ToMap() const;
  size_t num_keyframes() const;
  size_t num_landmarks() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace inspectmap
