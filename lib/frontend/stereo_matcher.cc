#include "frontend/stereo_matcher.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <opencv2/video/tracking.hpp>

#include "geometry/so3.h"
#include "util/error.h"

namespace inspectmap {

void StereoMatcherOptions::Check() const {
  CheckOption(window_px >= 5 && window_px % 2 == 1, "vio.stereo_matching.window_px", "must be odd and >= 5");
  CheckOption(pyramid_levels >= 0 && pyramid_levels <= 6, "vio.stereo_matching.pyramid_levels",
              "must be in [0, 6]");
  CheckOption(max_fb_error_px > 0 && max_epipolar_px > 0, "vio.stereo_matching.max_fb_error_px",
              "must be > 0 (max_epipolar_px too)");
  CheckOption(prior_depth_m > 0 && min_depth_m > 0 && max_depth_m > min_depth_m, "vio.stereo_matching.min_depth_m",
              "must satisfy 0 < min_depth_m < max_depth_m (prior_depth_m > 0)");
}

StereoMatcher::StereoMatcher(const CameraCalibration& left, const CameraCalibration& right,
                             const StereoMatcherOptions& options)
    : left_(left), right_(right), options_((options.Check(), options)) {
  if (left.camera->width() != right.camera->width() || left.camera->height() != right.camera->height())
    throw InputError(right.name, 0,
                     "the stereo cameras differ in image size (" + std::to_string(left.camera->width()) + "x" +
                         std::to_string(left.camera->height()) + " vs " + std::to_string(right.camera->width()) +
                         "x" + std::to_string(right.camera->height()) + ")");
  right_from_left_ = right.body_from_camera.inverse() * left.body_from_camera;
  const Eigen::Vector3d t = right_from_left_.translation();
  if (t.norm() < 1e-6) throw InputError(right.name, 0, "the stereo cameras share their optical centre (no baseline)");
  essential_ = Hat(t) * right_from_left_.rotation().matrix();
  focal_px_ = 0.5 * (right.camera->fx() + right.camera->fy());
}

std::vector<StereoMatch> StereoMatcher::Match(const cv::Mat& left_gray, const cv::Mat& right_gray,
                                              const std::vector<FeatureObservation>& tracks,
                                              const std::map<int64_t, double>& depth_m) {
  const auto start = std::chrono::steady_clock::now();
  stats_ = StereoMatchStats{};
  std::vector<StereoMatch> out;
  if (tracks.empty() || left_gray.empty() || right_gray.empty()) return out;
  std::vector<double> known;
  for (const auto& [id, d] : depth_m) known.push_back(d);
  double fallback = options_.prior_depth_m;
  if (!known.empty()) {
    std::nth_element(known.begin(), known.begin() + static_cast<long>(known.size() / 2), known.end());
    fallback = known[known.size() / 2];
  }
  const Eigen::Matrix3d R = right_from_left_.rotation().matrix();
  const Eigen::Vector3d t = right_from_left_.translation();
  std::vector<cv::Point2f> pl, pr;
  std::vector<size_t> which;
  for (size_t k = 0; k < tracks.size(); ++k) {
    const FeatureObservation& o = tracks[k];
    const auto it = depth_m.find(o.id);
    const double d = it != depth_m.end() ? it->second : fallback;
    Eigen::Vector2d uv;
    const Eigen::Vector3d p_right = R * (Eigen::Vector3d(o.normalised.homogeneous()) * d) + t;
    if (!right_.camera->Project(p_right, &uv) || !right_.camera->InImage(uv)) uv = o.pixel;
    pl.emplace_back(static_cast<float>(o.pixel.x()), static_cast<float>(o.pixel.y()));
    pr.emplace_back(static_cast<float>(uv.x()), static_cast<float>(uv.y()));
    which.push_back(k);
  }
  stats_.tried = static_cast<int>(pl.size());
  const cv::Size win(options_.window_px, options_.window_px);
  const cv::TermCriteria term(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.01);
  std::vector<uchar> status, back_status;
  std::vector<float> err;
  // The two cameras' exposures differ (EuRoC: cam1 ~10 % darker); Lucas-Kanade assumes
  // equal brightness, so the right image takes the left one's mean and spread.
  cv::Mat right = right_gray;
  if (options_.normalise_gain) {
    cv::Scalar ml, sl, mr, sr;
    cv::meanStdDev(left_gray, ml, sl);
    cv::meanStdDev(right_gray, mr, sr);
    const double a = sr[0] > 1e-6 ? sl[0] / sr[0] : 1.0;
    right_gray.convertTo(right, CV_8U, a, ml[0] - a * mr[0]);
  }
  cv::calcOpticalFlowPyrLK(left_gray, right, pl, pr, status, err, win, options_.pyramid_levels, term,
                           cv::OPTFLOW_USE_INITIAL_FLOW);
  // Back from the right position to the left image, started at the left position.
  std::vector<cv::Point2f> back = pl;
  cv::calcOpticalFlowPyrLK(right, left_gray, pr, back, back_status, err, win, 1, term,
                           cv::OPTFLOW_USE_INITIAL_FLOW);
  for (size_t k = 0; k < pl.size(); ++k) {
    const Eigen::Vector2d uv(pr[k].x, pr[k].y);
    if (!status[k] || !right_.camera->InImage(uv, 1.0)) {
      ++stats_.lost_klt;
      continue;
    }
    if (!back_status[k] || std::hypot(back[k].x - pl[k].x, back[k].y - pl[k].y) > options_.max_fb_error_px) {
      ++stats_.lost_fb;
      continue;
    }
    const Eigen::Vector3d ray_r = right_.camera->Unproject(uv);
    if (!(ray_r.z() > 0)) {
      ++stats_.lost_epipolar;
      continue;
    }
    const Eigen::Vector3d m1 = ray_r / ray_r.z();
    const Eigen::Vector3d m0 = tracks[which[k]].normalised.homogeneous();
    const Eigen::Vector3d line = essential_ * m0;
    const double dist = std::abs(m1.dot(line)) / std::max(line.head<2>().norm(), 1e-12);
    if (dist * focal_px_ > options_.max_epipolar_px) {
      ++stats_.lost_epipolar;
      continue;
    }
    // Depth d along m0 with (R m0 d + t) parallel to m1: least squares on the cross product.
    const Eigen::Vector3d a = m1.cross(R * m0), b = -m1.cross(t);
    const double d = a.dot(b) / std::max(a.squaredNorm(), 1e-18);
    if (!(d > options_.min_depth_m && d < options_.max_depth_m)) {
      ++stats_.lost_depth;
      continue;
    }
    out.push_back({tracks[which[k]].id, m1.head<2>(), d});
  }
  stats_.matched = static_cast<int>(out.size());
  stats_.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace inspectmap
