// The visual front end of the sliding-window VIO (seed SDPL-VIO, sec. 3.2.2): FAST
// corners on a grid tracked frame to frame with pyramidal KLT (features/point_tracker.h),
// each search started where the gyro's rotation since the previous frame moves the point
// (the rotation-only homography K R K^-1), outliers removed by a fundamental-matrix
// RANSAC on undistorted points, and each surviving track reported with its
// normalised (undistorted) coordinates for the estimator.
//
// Written for inspectmap. Lines and the semi-direct alignment of issue 16 plug in here:
// they add observations to FrameFeatures, the estimator does not care how they were found.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "features/point_tracker.h"
#include "frontend/semi_direct_tracker.h"
#include "geometry/se3.h"
#include "geometry/so3.h"
#include "sensors/camera.h"
#include "util/options.h"
#include "util/time.h"

namespace inspectmap {

struct FeatureFrontendOptions {
  // "semi_direct" (sparse image alignment + feature alignment against reference patches,
  // semi_direct_tracker.h; the default: on the 18 EuRoC replays of docs/vio.md it halves
  // the front end's time and lowers the ATE) or "klt" (pyramidal Lucas-Kanade frame to
  // frame).
  std::string tracking = "semi_direct";
  PointTrackerOptions tracker{.max_tracks = 150,
                              .detection = {.min_threshold = 10, .min_distance_px = 30}};
  SemiDirectOptions semi_direct;  // used when tracking = semi_direct
  bool gyro_prediction = true;     // start KLT at the gyro-rotated positions
  bool ransac = true;              // fundamental-matrix RANSAC on the tracks
  double ransac_threshold_px = 1.0;  // epipolar distance in undistorted pixels [px]
  double ransac_confidence = 0.99;   // [-]

  void Visit(OptionVisitor& v) {
    v.Field("tracking", &tracking, "klt or semi_direct");
    v.Section("tracker", &tracker);
    v.Section("semi_direct", &semi_direct);
    v.Field("gyro_prediction", &gyro_prediction, "start KLT at the gyro-rotated positions");
    v.Field("ransac", &ransac, "fundamental-matrix RANSAC on the tracks");
    v.Field("ransac_threshold_px", &ransac_threshold_px,
            "RANSAC epipolar distance in undistorted pixels [px]");
    v.Field("ransac_confidence", &ransac_confidence, "RANSAC confidence (0, 1)");
  }
  // Throws InputError naming the first bad option.
  void Check() const;
};

// One tracked point in one frame.
struct FeatureObservation {
  int64_t id = -1;                                       // track id (stable across frames)
  Eigen::Vector2d normalised = Eigen::Vector2d::Zero();  // undistorted x/z, y/z
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();       // distorted image position [px]
  int length = 1;                                        // frames observed so far
};

struct FrameFeatures {
  TimeNs t_ns = 0;
  std::vector<FeatureObservation> features;
  PointTrackerStats stats;
  SemiDirectStats semi_direct;  // tracking = semi_direct only
  int ransac_outliers = 0;
  // Median displacement of the tracks from the previous frame, with and without the
  // gyro rotation removed [px] (still-scene detection).
  double median_flow_px = 0;
  double median_unrotated_flow_px = 0;
  double ms = 0;  // wall time of Process [ms]
};

class FeatureFrontend {
 public:
  // Throws InputError if the options fail Check().
  FeatureFrontend(std::shared_ptr<const CameraModel> camera, const FeatureFrontendOptions& options);

  // Tracks into `gray` (8-bit). `camera_rotation` is R_prev_cur (camera at the previous
  // frame from camera now), e.g. from the gyro; without it KLT starts at the old position.
  // The semi-direct tracker also uses `motion` when given: the predicted camera motion
  // cur_from_prev and the depths of tracks in the previous camera (KLT ignores it).
  FrameFeatures Process(const cv::Mat& gray, TimeNs t_ns, const std::optional<SO3>& camera_rotation,
                        const SemiDirectPrior* motion = nullptr);
  // Forgets all tracks (after a long visual loss).
  void Reset() {
    tracker_.Reset();
    if (semi_direct_) semi_direct_->Reset();
  }
  bool semi_direct() const { return semi_direct_ != nullptr; }
  const CameraModel& camera() const { return *camera_; }

 private:
  Eigen::Vector2d Normalised(const cv::Point2f& p) const;

  std::shared_ptr<const CameraModel> camera_;
  FeatureFrontendOptions options_;
  PointTracker tracker_;
  std::unique_ptr<SemiDirectTracker> semi_direct_;  // tracking = semi_direct
};

}  // namespace inspectmap
