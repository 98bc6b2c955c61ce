// Descriptor matching and mismatch rejection. Includes OpenCV core: include only from
// code that already uses OpenCV.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "util/options.h"

namespace inspectmap {

struct MatchOptions {
  double ratio = 0.8;  // Lowe ratio: best distance < ratio * second best [-], 1 = off.
  bool mutual = true;  // Keep only matches that are each other's nearest neighbour.
  void Visit(OptionVisitor& v) {
    v.Field("ratio", &ratio, "best < ratio * second-best descriptor distance (1 = off)");
    v.Field("mutual", &mutual, "keep only mutual nearest neighbours");
  }
  void Check() const;
};

// Brute-force matching of rows of `query` against rows of `train`: Hamming for CV_8U
// descriptors, L2 for CV_32F. DMatch.queryIdx / trainIdx index the rows.
std::vector<cv::DMatch> MatchDescriptors(const cv::Mat& query, const cv::Mat& train,
                                         const MatchOptions& options);

struct HomographyRansacOptions {
  std::string method = "magsac";  // "magsac" (cv::USAC_MAGSAC) or "ransac" (cv::RANSAC).
  double threshold_px = 3.0;      // Inlier reprojection threshold [px].
  double confidence = 0.999;      // RANSAC confidence [0, 1).
  int max_iterations = 10000;     // Iteration cap [-].
  void Visit(OptionVisitor& v) {
    v.Field("method", &method, "magsac or ransac");
    v.Field("threshold_px", &threshold_px, "inlier reprojection threshold [px]");
    v.Field("confidence", &confidence, "RANSAC confidence (0..1)");
    v.Field("max_iterations", &max_iterations, "iteration cap");
  }
  void Check() const;
};

// Keeps the matches consistent with a homography fitted robustly to them. Fewer
// than 4 matches or no model gives an empty result; `homography` (optional) receives
// the model (CV_64F 3x3) or an empty matrix.
std::vector<cv::DMatch> RejectByHomography(const std::vector<cv::KeyPoint>& query,
                                           const std::vector<cv::KeyPoint>& train,
                                           const std::vector<cv::DMatch>& matches,
                                           const HomographyRansacOptions& options,
                                           cv::Mat* homography = nullptr);

// Share of matches whose query point, mapped by `train_from_query` (3x3), lies within
// `tolerance_px` of its train point [0, 1]; 0 for no matches.
double HomographyAccuracy(const std::vector<cv::KeyPoint>& query,
                          const std::vector<cv::KeyPoint>& train,
                          const std::vector<cv::DMatch>& matches,
                          const cv::Matx33d& train_from_query, double tolerance_px = 3.0);

// Repeatability: of the query keypoints that map (by `train_from_query`) into the
// train image (train_size), the share with a train keypoint within `tolerance_px`.
double HomographyRepeatability(const std::vector<cv::KeyPoint>& query,
                               const std::vector<cv::KeyPoint>& train, cv::Size train_size,
                               const cv::Matx33d& train_from_query, double tolerance_px = 3.0);

}  // namespace inspectmap
