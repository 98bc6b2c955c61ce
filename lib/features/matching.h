// Descriptor matching and mismatch rejection: brute force or FLANN (LSH for binary,
// KD-trees for float descriptors) with ratio test and mutual check; matching inside a
// search window around predicted positions (grid-indexed); RANSAC on a homography, a
// fundamental or an essential matrix (OpenCV USAC). GMS is in gms.h. Includes OpenCV
// core: include only from code that already uses OpenCV.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "util/options.h"

namespace inspectmap {

struct MatchOptions {
  double ratio = 0.8;  // Lowe ratio: best distance < ratio * second best [-], 1 = off.
  bool mutual = true;  // Keep only matches that are each other's nearest neighbour.
  // "brute_force" (cv::BFMatcher) or "flann" (cv::FlannBasedMatcher: LSH for CV_8U,
  // randomised KD-trees for CV_32F descriptors; approximate, faster on large sets).
  std::string matcher = "brute_force";
  int lsh_tables = 6;       // FLANN LSH: hash tables [-].
  int lsh_key_bits = 12;    // FLANN LSH: key size [bits].
  int lsh_probe_level = 1;  // FLANN LSH: multi-probe level [-].
  int flann_checks = 64;    // FLANN: leaves / buckets visited per query [-].
  void Visit(OptionVisitor& v) {
    v.Field("ratio", &ratio, "best < ratio * second-best descriptor distance (1 = off)");
    v.Field("mutual", &mutual, "keep only mutual nearest neighbours");
    v.Field("matcher", &matcher, "brute_force or flann (LSH for binary, KD-trees for float)");
    v.Field("lsh_tables", &lsh_tables, "FLANN LSH hash tables");
    v.Field("lsh_key_bits", &lsh_key_bits, "FLANN LSH key size [bits]");
    v.Field("lsh_probe_level", &lsh_probe_level, "FLANN LSH multi-probe level");
    v.Field("flann_checks", &flann_checks, "FLANN leaves or buckets visited per query");
  }
  void Check() const;
};

// Matching of rows of `query` against rows of `train`: Hamming for CV_8U descriptors,
// L2 for CV_32F. DMatch.queryIdx / trainIdx index the rows. With FLANN a query whose
// search finds a single neighbour keeps it (no ratio test possible).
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

struct EpipolarRansacOptions {
  std::string method = "magsac";  // "magsac" (cv::USAC_MAGSAC) or "ransac" (cv::RANSAC).
  double threshold_px = 1.5;      // Inlier distance to the epipolar line [px].
  double confidence = 0.999;      // RANSAC confidence [0, 1).
  int max_iterations = 10000;     // Iteration cap [-].
  void Visit(OptionVisitor& v) {
    v.Field("method", &method, "magsac or ransac");
    v.Field("threshold_px", &threshold_px, "inlier distance to the epipolar line [px]");
    v.Field("confidence", &confidence, "RANSAC confidence (0..1)");
    v.Field("max_iterations", &max_iterations, "iteration cap");
  }
  void Check() const;
};

// Keeps the matches consistent with a fundamental matrix (cv::findFundamentalMat; at
// least 8 matches). `fundamental` (optional) receives F (train^T F query = 0) or empty.
std::vector<cv::DMatch> RejectByFundamental(const std::vector<cv::KeyPoint>& query,
                                            const std::vector<cv::KeyPoint>& train,
                                            const std::vector<cv::DMatch>& matches,
                                            const EpipolarRansacOptions& options,
                                            cv::Mat* fundamental = nullptr);

// Keeps the matches consistent with an essential matrix for pinhole intrinsics
// `camera_matrix` (both images; undistorted pixels; cv::findEssentialMat, at least 5
// matches). `essential` (optional) receives E or empty.
std::vector<cv::DMatch> RejectByEssential(const std::vector<cv::KeyPoint>& query,
                                          const std::vector<cv::KeyPoint>& train,
                                          const std::vector<cv::DMatch>& matches,
                                          const cv::Matx33d& camera_matrix,
                                          const EpipolarRansacOptions& options,
                                          cv::Mat* essential = nullptr);

// Keypoint indices binned in square cells: the candidates within a radius of a point.
// Keeps a pointer to `keypoints`, which must outlive the grid.
class KeypointGrid {
 public:
  KeypointGrid(const std::vector<cv::KeyPoint>& keypoints, float cell_px);
  // Indices of the keypoints within `radius_px` of `center` (appended to `out`).
  void Query(const cv::Point2f& center, float radius_px, std::vector<int>* out) const;

 private:
  const std::vector<cv::KeyPoint>* keypoints_;
  float cell_ = 1, x0_ = 0, y0_ = 0;
  int cols_ = 0, rows_ = 0;
  std::vector<std::vector<int>> cells_;
};

struct WindowMatchOptions {
  double max_distance = 64;        // Largest descriptor distance (Hamming bits or L2) [-].
  double ratio = 0.9;              // Best < ratio * second best in the window (1 = off) [-].
  bool unique = true;              // Each train keypoint keeps only its best query.
  int max_octave_difference = -1;  // |query octave - train octave| at most (-1 = any) [-].
  void Visit(OptionVisitor& v) {
    v.Field("max_distance", &max_distance, "largest descriptor distance (Hamming bits or L2)");
    v.Field("ratio", &ratio, "best < ratio * second best inside the window (1 = off)");
    v.Field("unique", &unique, "each train keypoint keeps only its best query");
    v.Field("max_octave_difference", &max_octave_difference,
            "largest pyramid level difference (-1 = any)");
  }
  void Check() const;
};

// Matches each query descriptor against the train keypoints within `radius_px` of its
// predicted position `predicted[i]` (one per query row; a non-finite prediction skips
// the query), e.g. map points projected with a motion prior. `query_keypoints` may be
// empty unless max_octave_difference >= 0.
std::vector<cv::DMatch> MatchInWindow(const std::vector<cv::KeyPoint>& query_keypoints,
                                      const cv::Mat& query_descriptors,
                                      const std::vector<cv::Point2f>& predicted,
                                      const std::vector<cv::KeyPoint>& train_keypoints,
                                      const cv::Mat& train_descriptors, double radius_px,
                                      const WindowMatchOptions& options);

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
