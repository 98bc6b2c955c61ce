// Stereo matching of the VIO's tracks (issue 15, stereo + IMU): each track of the left
// image is found in the right image of the same instant by pyramidal Lucas-Kanade
// (cv::calcOpticalFlowPyrLK, after a global gain/offset that gives the right image the
// left one's mean and spread), started where the track's depth (the window's estimate, else
// the median of the known depths, else prior_depth_m) puts it, kept when tracking back
// lands within max_fb_error_px of the left position, the two rays agree with the rig's
// epipolar geometry within max_epipolar_px and they meet in front of both cameras
// between min_depth_m and max_depth_m. No rectification: both images stay in their own
// (distorted) models, observations are reported normalised as the left tracks are.
//
// Written for inspectmap, after VINS-Fusion's left-to-right optical flow (Qin et al.,
// 2019); no VINS code.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <opencv2/core.hpp>
#include <vector>

#include "frontend/feature_frontend.h"
#include "geometry/se3.h"
#include "sensors/calibration.h"
#include "util/options.h"

namespace inspectmap {

struct StereoMatcherOptions {
  int window_px = 21;             // Lucas-Kanade window side [px] (odd)
  // Pyramid levels above the image [-]. The start is good (a known or the median depth):
  // more levels let the search wander on weak texture (real EuRoC V1_01: 2 levels match
  // 51 % of the tracks, 3 levels 46 %).
  int pyramid_levels = 2;
  bool normalise_gain = true;     // give the right image the left one's mean and spread
  double max_fb_error_px = 1.0;   // right-to-left back-tracking error at most [px]
  double max_epipolar_px = 1.5;   // distance of the right ray to the left ray's epipolar line [px]
  double prior_depth_m = 5.0;     // start depth of tracks without one [m]
  double min_depth_m = 0.1;       // nearer matches are rejected [m]
  double max_depth_m = 80;        // farther (or behind) ones too [m]

  void Visit(OptionVisitor& v) {
    v.Field("window_px", &window_px, "Lucas-Kanade window side [px] (odd)");
    v.Field("pyramid_levels", &pyramid_levels, "Lucas-Kanade pyramid levels above the image");
    v.Field("normalise_gain", &normalise_gain, "give the right image the left one's mean and spread");
    v.Field("max_fb_error_px", &max_fb_error_px, "right-to-left back-tracking error at most [px]");
    v.Field("max_epipolar_px", &max_epipolar_px, "distance to the epipolar line at most [px]");
    v.Field("prior_depth_m", &prior_depth_m, "start depth of tracks without a depth [m]");
    v.Field("min_depth_m", &min_depth_m, "nearer matches are rejected [m]");
    v.Field("max_depth_m", &max_depth_m, "farther matches are rejected [m]");
  }
  // Throws InputError naming the first bad option.
  void Check() const;
};

struct StereoMatch {
  int64_t id = -1;
  Eigen::Vector2d normalised = Eigen::Vector2d::Zero();  // right camera, undistorted x/z, y/z
  double depth_m = 0;  // of the point in the left camera, from the two rays [m]
};

struct StereoMatchStats {
  int tried = 0, matched = 0;
  int lost_klt = 0, lost_fb = 0, lost_epipolar = 0, lost_depth = 0;
  double ms = 0;
  // Sums (a run's totals).
  StereoMatchStats& operator+=(const StereoMatchStats& o) {
    tried += o.tried, matched += o.matched, lost_klt += o.lost_klt, lost_fb += o.lost_fb;
    lost_epipolar += o.lost_epipolar, lost_depth += o.lost_depth, ms += o.ms;
    return *this;
  }
};

class StereoMatcher {
 public:
  // Throws InputError on bad options or cameras of different image sizes.
  StereoMatcher(const CameraCalibration& left, const CameraCalibration& right, const StereoMatcherOptions& options);

  // `depth_m`: known depths of tracks in the left camera (may be empty).
  std::vector<StereoMatch> Match(const cv::Mat& left_gray, const cv::Mat& right_gray,
                                 const std::vector<FeatureObservation>& tracks,
                                 const std::map<int64_t, double>& depth_m);
  const StereoMatchStats& stats() const { return stats_; }
  // right_from_left camera transform of the rig.
  const SE3& right_from_left() const { return right_from_left_; }

 private:
  CameraCalibration left_, right_;
  StereoMatcherOptions options_;
  SE3 right_from_left_;
  Eigen::Matrix3d essential_;  // x_right^T E x_left = 0 (normalised)
  double focal_px_ = 1;        // of the right camera (mean)
  StereoMatchStats stats_;
};

}  // namespace inspectmap
