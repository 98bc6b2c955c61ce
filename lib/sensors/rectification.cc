#include "sensors/rectification.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "util/error.h"

namespace inspectmap {
namespace {

cv::Mat ToCvK(const CameraModel& c) {
  return (cv::Mat_<double>(3, 3) << c.fx(), 0, c.cx(), 0, c.fy(), c.cy(), 0, 0, 1);
}
cv::Mat ToCvD(const CameraModel& c) {
  const auto& d = c.distortion();
  if (c.type() == CameraModelType::kPinhole) return cv::Mat::zeros(1, 4, CV_64F);
  cv::Mat out(1, static_cast<int>(d.size()), CV_64F);
  for (size_t i = 0; i < d.size(); ++i) out.at<double>(0, static_cast<int>(i)) = d[i];
  return out;
}
bool IsFisheye(const CameraModel& c) { return c.type() == CameraModelType::kEquidistant; }

}  // namespace

UndistortionMaps MakeUndistortionMaps(const CameraModel& source, const CameraModel& target) {
  if (target.type() != CameraModelType::kPinhole)
    throw InputError("undistortion target must be a pinhole camera, got " + target.Summary());
  UndistortionMaps out;
  out.target = MakeCameraModel(CameraModelType::kPinhole, target.width(), target.height(),
                               target.fx(), target.fy(), target.cx(), target.cy());
  const cv::Size size(target.width(), target.height());
  const cv::Mat R = cv::Mat::eye(3, 3, CV_64F);
  if (IsFisheye(source)) {
    cv::fisheye::initUndistortRectifyMap(ToCvK(source), ToCvD(source), R, ToCvK(target), size,
                                         CV_32FC1, out.map_x, out.map_y);
  } else {
    cv::initUndistortRectifyMap(ToCvK(source), ToCvD(source), R, ToCvK(target), size, CV_32FC1,
                                out.map_x, out.map_y);
  }
  return out;
}

UndistortionMaps MakeUndistortionMaps(const CameraModel& source) {
  const auto target = MakeCameraModel(CameraModelType::kPinhole, source.width(), source.height(),
                                      source.fx(), source.fy(), source.cx(), source.cy());
  return MakeUndistortionMaps(source, *target);
}

StereoRectification RectifyStereo(const CameraCalibration& left, const CameraCalibration& right,
                                  double alpha) {
  if (!left.camera || !right.camera) throw InputError("stereo rectification: missing camera");
  const CameraModel& l = *left.camera;
  const CameraModel& r = *right.camera;
  if (IsFisheye(l) != IsFisheye(r))
    throw InputError("stereo rectification: cameras '" + left.name + "' and '" + right.name +
                     "' mix fisheye and pinhole/radtan models");
  if (l.width() != r.width() || l.height() != r.height())
    throw InputError("stereo rectification: cameras '" + left.name + "' and '" + right.name +
                     "' have different image sizes");
  // OpenCV wants p_right = R * p_left + T.
  const SE3 right_from_left = right.body_from_camera.inverse() * left.body_from_camera;
  const Eigen::Matrix3d Re = right_from_left.rotation().matrix();
  const Eigen::Vector3d te = right_from_left.translation();
  if (te.norm() < 1e-6) throw InputError("stereo rectification: zero baseline");
  cv::Mat R(3, 3, CV_64F), T(3, 1, CV_64F);
  for (int i = 0; i < 3; ++i) {
    T.at<double>(i) = te[i];
    for (int j = 0; j < 3; ++j) R.at<double>(i, j) = Re(i, j);
  }
  const cv::Size size(l.width(), l.height());
  cv::Mat R1, R2, P1, P2, Q;
  StereoRectification out;
  if (IsFisheye(l)) {
    cv::fisheye::stereoRectify(ToCvK(l), ToCvD(l), ToCvK(r), ToCvD(r), size, R, T, R1, R2, P1, P2,
                               Q, cv::CALIB_ZERO_DISPARITY, size, 0.0, 1.0);
    cv::fisheye::initUndistortRectifyMap(ToCvK(l), ToCvD(l), R1, P1, size, CV_32FC1,
                                         out.left_map_x, out.left_map_y);
    cv::fisheye::initUndistortRectifyMap(ToCvK(r), ToCvD(r), R2, P2, size, CV_32FC1,
                                         out.right_map_x, out.right_map_y);
  } else {
    cv::stereoRectify(ToCvK(l), ToCvD(l), ToCvK(r), ToCvD(r), size, R, T, R1, R2, P1, P2, Q,
                      cv::CALIB_ZERO_DISPARITY, alpha, size);
    cv::initUndistortRectifyMap(ToCvK(l), ToCvD(l), R1, P1, size, CV_32FC1, out.left_map_x,
                                out.left_map_y);
    cv::initUndistortRectifyMap(ToCvK(r), ToCvD(r), R2, P2, size, CV_32FC1, out.right_map_x,
                                out.right_map_y);
  }
  cv::convertMaps(out.left_map_x, out.left_map_y, out.left_fixed_xy, out.left_fixed_a, CV_16SC2);
  cv::convertMaps(out.right_map_x, out.right_map_y, out.right_fixed_xy, out.right_fixed_a, CV_16SC2);
  P1.convertTo(P1, CV_64F);
  P2.convertTo(P2, CV_64F);
  if (std::abs(P2.at<double>(1, 3)) > std::abs(P2.at<double>(0, 3)))
    throw InputError("stereo rectification: vertical stereo pairs are not supported");
  out.baseline_m = -P2.at<double>(0, 3) / P2.at<double>(0, 0);
  if (out.baseline_m <= 0)
    throw InputError("stereo rectification: camera '" + right.name +
                     "' is not to the right of camera '" + left.name + "'");
  out.rectified = MakeCameraModel(CameraModelType::kPinhole, size.width, size.height,
                                  P1.at<double>(0, 0), P1.at<double>(1, 1), P1.at<double>(0, 2),
                                  P1.at<double>(1, 2));
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      out.rect_left_from_left(i, j) = R1.at<double>(i, j);
      out.rect_right_from_right(i, j) = R2.at<double>(i, j);
    }
  }
  return out;
}

namespace {
cv::Mat Remap(const cv::Mat& image, const cv::Mat& map_x, const cv::Mat& map_y) {
  cv::Mat out;
  cv::remap(image, out, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  return out;
}
}  // namespace

cv::Mat StereoRectification::RectifyLeft(const cv::Mat& image) const {
  return left_fixed_xy.empty() ? Remap(image, left_map_x, left_map_y) : Remap(image, left_fixed_xy, left_fixed_a);
}
cv::Mat StereoRectification::RectifyRight(const cv::Mat& image) const {
  return right_fixed_xy.empty() ? Remap(image, right_map_x, right_map_y) : Remap(image, right_fixed_xy, right_fixed_a);
}

}  // namespace inspectmap
