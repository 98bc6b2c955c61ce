#include "features/matching.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>

namespace inspectmap {

void MatchOptions::Check() const {
  CheckOption(ratio > 0.0 && ratio <= 1.0, "ratio", "must be in (0, 1]");
}

void HomographyRansacOptions::Check() const {
  CheckOption(method == "magsac" || method == "ransac", "method", "must be magsac or ransac");
  CheckOption(threshold_px > 0.0, "threshold_px", "must be > 0");
  CheckOption(confidence > 0.0 && confidence < 1.0, "confidence", "must be in (0, 1)");
  CheckOption(max_iterations > 0, "max_iterations", "must be > 0");
}

std::vector<cv::DMatch> MatchDescriptors(const cv::Mat& query, const cv::Mat& train,
                                         const MatchOptions& options) {
  options.Check();
  std::vector<cv::DMatch> out;
  if (query.empty() || train.empty()) return out;
  const int norm = query.depth() == CV_8U ? cv::NORM_HAMMING : cv::NORM_L2;
  cv::BFMatcher matcher(norm, false);
  std::vector<std::vector<cv::DMatch>> knn;
  matcher.knnMatch(query, train, knn, 2);
  std::vector<int> back;  // Nearest query row of each train row.
  if (options.mutual) {
    std::vector<cv::DMatch> reverse;
    matcher.match(train, query, reverse);
    back.assign(train.rows, -1);
    for (const cv::DMatch& m : reverse) back[m.queryIdx] = m.trainIdx;
  }
  for (const auto& candidates : knn) {
    if (candidates.empty()) continue;
    const cv::DMatch& best = candidates[0];
    if (candidates.size() > 1 && options.ratio < 1.0 &&
        !(best.distance < options.ratio * candidates[1].distance))
      continue;
    if (options.mutual && back[best.trainIdx] != best.queryIdx) continue;
    out.push_back(best);
  }
  return out;
}

std::vector<cv::DMatch> RejectByHomography(const std::vector<cv::KeyPoint>& query,
                                           const std::vector<cv::KeyPoint>& train,
                                           const std::vector<cv::DMatch>& matches,
                                           const HomographyRansacOptions& options,
                                           cv::Mat* homography) {
  options.Check();
  if (homography) homography->release();
  std::vector<cv::DMatch> out;
  if (matches.size() < 4) return out;
  std::vector<cv::Point2f> p1, p2;
  p1.reserve(matches.size());
  p2.reserve(matches.size());
  for (const cv::DMatch& m : matches) {
    p1.push_back(query[m.queryIdx].pt);
    p2.push_back(train[m.trainIdx].pt);
  }
  std::vector<uchar> mask;
  const int method = options.method == "magsac" ? cv::USAC_MAGSAC : cv::RANSAC;
  const cv::Mat h = cv::findHomography(p1, p2, method, options.threshold_px, mask,
                                       options.max_iterations, options.confidence);
  if (h.empty()) return out;
  for (size_t i = 0; i < matches.size(); ++i)
    if (mask[i]) out.push_back(matches[i]);
  if (homography) *homography = h;
  return out;
}

namespace {

bool Map(const cv::Matx33d& h, const cv::Point2f& p, cv::Point2d* q) {
  const cv::Vec3d v = h * cv::Vec3d(p.x, p.y, 1.0);
  if (std::abs(v[2]) < 1e-12) return false;
  *q = {v[0] / v[2], v[1] / v[2]};
  return true;
}

}  // namespace

double HomographyAccuracy(const std::vector<cv::KeyPoint>& query,
                          const std::vector<cv::KeyPoint>& train,
                          const std::vector<cv::DMatch>& matches,
                          const cv::Matx33d& train_from_query, double tolerance_px) {
  if (matches.empty()) return 0.0;
  int good = 0;
  for (const cv::DMatch& m : matches) {
    cv::Point2d q;
    if (!Map(train_from_query, query[m.queryIdx].pt, &q)) continue;
    const cv::Point2d d = q - cv::Point2d(train[m.trainIdx].pt);
    if (d.dot(d) <= tolerance_px * tolerance_px) ++good;
  }
  return static_cast<double>(good) / matches.size();
}

double HomographyRepeatability(const std::vector<cv::KeyPoint>& query,
                               const std::vector<cv::KeyPoint>& train, cv::Size train_size,
                               const cv::Matx33d& train_from_query, double tolerance_px) {
  int inside = 0, repeated = 0;
  const double tol2 = tolerance_px * tolerance_px;
  for (const cv::KeyPoint& kp : query) {
    cv::Point2d q;
    if (!Map(train_from_query, kp.pt, &q)) continue;
    if (q.x < 0 || q.y < 0 || q.x >= train_size.width || q.y >= train_size.height) continue;
    ++inside;
    for (const cv::KeyPoint& t : train) {
      const cv::Point2d d = q - cv::Point2d(t.pt);
      if (d.dot(d) <= tol2) {
        ++repeated;
        break;
      }
    }
  }
  return inside > 0 ? static_cast<double>(repeated) / inside : 0.0;
}

}  // namespace inspectmap
