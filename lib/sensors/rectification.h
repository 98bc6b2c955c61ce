// Undistortion and stereo rectification maps (OpenCV). Include only from .cc files
// that already use OpenCV; the rest of the code base sees camera.h / calibration.h.
//
// Maps are for cv::remap(src, dst, map1, map2, cv::INTER_LINEAR): map1 holds the
// source x and map2 the source y (both CV_32FC1) of every target pixel.
#pragma once

#include <memory>
#include <opencv2/core.hpp>

#include "geometry/se3.h"
#include "sensors/calibration.h"
#include "sensors/camera.h"

namespace inspectmap {

struct UndistortionMaps {
  std::shared_ptr<const CameraModel> target;  // the pinhole camera of the output
  cv::Mat map_x;  // CV_32FC1, target size: source x [px] per target pixel
  cv::Mat map_y;  // CV_32FC1, target size: source y [px] per target pixel
};

// Maps that undistort images of `source` (any model) into the pinhole camera
// `target` (same orientation). Uses cv::initUndistortRectifyMap for pinhole /
// radtan and cv::fisheye::initUndistortRectifyMap for equidistant. Throws
// InputError if target is not a pinhole model.
UndistortionMaps MakeUndistortionMaps(const CameraModel& source, const CameraModel& target);
// Same, with a pinhole target of the source's size and intrinsics (fx, fy, cx, cy
// kept; for wide fisheye lenses consider a smaller focal length).
UndistortionMaps MakeUndistortionMaps(const CameraModel& source);

struct StereoRectification {
  // The shared rectified pinhole camera (both images; no distortion).
  std::shared_ptr<const CameraModel> rectified;
  double baseline_m = 0;  // distance between the two optical centres [m]
  // Rectified-from-original rotations: p_rect_left = R_left * p_left_cam, etc.
  Eigen::Matrix3d rect_left_from_left = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d rect_right_from_right = Eigen::Matrix3d::Identity();
  // The rectified right camera sits at (+baseline_m, 0, 0) in the rectified left
  // frame: p_rect_left = p_rect_right + (baseline_m, 0, 0). A point at depth Z [m]
  // has disparity u_left - u_right = rectified->fx() * baseline_m / Z [px].
  cv::Mat left_map_x, left_map_y;    // CV_32FC1, rectified size
  cv::Mat right_map_x, right_map_y;  // CV_32FC1, rectified size
  // The same maps in cv::convertMaps' fixed-point form (CV_16SC2 + CV_16UC1), which
  // cv::remap otherwise computes from the float maps on every call (the same values, so
  // the same images); RectifyLeft / RectifyRight use them where present.
  cv::Mat left_fixed_xy, left_fixed_a, right_fixed_xy, right_fixed_a;

  // The left / right image rectified (bilinear, black outside the source).
  cv::Mat RectifyLeft(const cv::Mat& image) const;
  cv::Mat RectifyRight(const cv::Mat& image) const;
  // The rectified left camera in the original left camera's frame (a rotation): a rig's
  // body_from_rectified_left = body_from_left * LeftFromRectifiedLeft().
  SE3 LeftFromRectifiedLeft() const {
    return SE3(Eigen::Quaterniond(rect_left_from_left.transpose()), Eigen::Vector3d::Zero());
  }
};

// Rectifies the stereo pair (left, right) given their body_from_camera extrinsics
// with cv::stereoRectify (pinhole / radtan) or cv::fisheye::stereoRectify
// (equidistant). Both cameras must use the same model family and image size
// (InputError otherwise). `alpha` in [0, 1] as in cv::stereoRectify (0 = only
// valid pixels, 1 = keep all source pixels; -1 = OpenCV default); ignored for
// fisheye (balance 0 is used). The rectified image has the left image's size.
StereoRectification RectifyStereo(const CameraCalibration& left, const CameraCalibration& right,
                                  double alpha = 0.0);

}  // namespace inspectmap
