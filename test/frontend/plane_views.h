// Test helpers of lib/frontend: a real EuRoC frame as the texture of a plane at kDepth
// in a first pinhole camera, and the exact view (a homography) of that plane from
// another camera pose.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "geometry/se3.h"
#include "io/image_io.h"
#include "sensors/camera.h"
#include "support/test_support.h"

namespace inspectmap {

constexpr double kDepth = 2.5;  // the plane z = kDepth in the first camera [m]

inline cv::Mat Base() {
  const auto p = test::SharedDataDir() / "euroc/V1_01_easy_first95/mav0/cam0/data/1403715273262142976.png";
  if (!std::filesystem::exists(p)) return {};
  return LoadImage(p, ImageLoadMode::kGray);
}

inline std::shared_ptr<const CameraModel> Pinhole() {
  return MakeCameraModel(CameraModelType::kPinhole, 752, 480, 458.0, 457.0, 367.0, 248.0);
}

// The image camera `cam_from_first` sees of the plane that the first camera sees as
// `base`: x_cam ~ K (R + t n^T / d) K^-1 x_first, n = (0, 0, 1).
inline cv::Mat View(const cv::Mat& base, const CameraModel& cam, const SE3& cam_from_first, double gain = 1,
             double offset = 0, double noise = 0, uint64_t seed = 0) {
  const Eigen::Matrix3d K = cam.K();
  const Eigen::Matrix3d H = K *
                            (cam_from_first.rotation().matrix() +
                             cam_from_first.translation() * Eigen::Vector3d(0, 0, 1).transpose() / kDepth) *
                            K.inverse();
  cv::Mat Hcv(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) Hcv.at<double>(r, c) = H(r, c);
  cv::Mat out;
  cv::warpPerspective(base, out, Hcv, base.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  if (gain != 1 || offset != 0) out.convertTo(out, CV_8U, gain, offset);
  if (noise > 0) {  // sensor noise as the simulator's renders have it
    cv::RNG rng(seed + 1);
    cv::Mat n(out.size(), CV_32F), f;
    rng.fill(n, cv::RNG::NORMAL, 0, noise);
    out.convertTo(f, CV_32F);
    f += n;
    f.convertTo(out, CV_8U);
  }
  return out;
}

// Pixel of `first_px` (first camera, on the plane) in camera cam_from_first.
inline Eigen::Vector2d Truth(const CameraModel& cam, const SE3& cam_from_first, const Eigen::Vector2d& first_px) {
  const Eigen::Vector3d ray = cam.Unproject(first_px);
  Eigen::Vector2d uv;
  cam.Project(cam_from_first * (ray / ray.z() * kDepth), &uv);
  return uv;
}

inline SE3 Motion(double yaw_deg, double pitch_deg, const Eigen::Vector3d& t) {
  const double d = M_PI / 180;
  return SE3(SO3::Exp(Eigen::Vector3d(pitch_deg * d, yaw_deg * d, 0)), t);
}

}  // namespace inspectmap
