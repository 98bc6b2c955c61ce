// ORB features with ORB-SLAM-style quadtree homogenisation.
//
// Per pyramid level, FAST corners are detected over the level (initial threshold) and
// again with a lower one in grid cells left without corners; a quadtree splits the level
// image until it holds the level's target count of nodes, and each node keeps its
// strongest corner. Orientation is the intensity centroid of a circular patch;
// descriptors are OpenCV's rotated BRIEF (cv::ORB::compute) on the distributed
// keypoints. Includes OpenCV core: include only from code that already uses OpenCV.
#pragma once

#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "util/options.h"

namespace inspectmap {

struct OrbExtractorOptions {
  int num_features = 1000;          // Target keypoint count over all levels [-].
  int num_levels = 8;               // Pyramid levels [-].
  double scale_factor = 1.2;        // Scale between consecutive levels [-] (> 1).
  int initial_fast_threshold = 20;  // FAST threshold tried first in a cell [grey levels].
  int min_fast_threshold = 7;       // FAST threshold for cells without corners [grey levels].
  int cell_size_px = 35;            // Side of a FAST detection cell [px of the level].
  int edge_threshold_px = 19;       // Border without keypoints [px of the level].
  bool harris_score = false;        // Rank corners in a node by Harris (else FAST) score.
  // "quadtree" (ORB-SLAM) or "ssc": the strongest corners first, each at least r from
  // those kept, r found by bisection so that the level's target remains (suppression
  // via square covering, Bailo et al. 2018); "strongest": no homogenisation, plain
  // cv::ORB's selection (FAST at initial_fast_threshold on the whole level, the 2 N
  // strongest by FAST score, of those the N strongest by Harris score), the control
  // that isolates the distribution's effect in the Oxford benchmark.
  std::string distribution = "quadtree";
  int keypoints_per_node = 1;  // Quadtree: strongest corners kept per node [-].

  void Visit(OptionVisitor& v) {
    v.Field("num_features", &num_features, "target keypoint count over all levels");
    v.Field("num_levels", &num_levels, "pyramid levels");
    v.Field("scale_factor", &scale_factor, "scale between consecutive pyramid levels (> 1)");
    v.Field("initial_fast_threshold", &initial_fast_threshold,
            "FAST threshold tried first in a cell [grey levels]");
    v.Field("min_fast_threshold", &min_fast_threshold,
            "FAST threshold for cells without corners [grey levels]");
    v.Field("cell_size_px", &cell_size_px, "side of a FAST detection cell [px]");
    v.Field("edge_threshold_px", &edge_threshold_px, "border without keypoints [px]");
    v.Field("harris_score", &harris_score,
            "rank corners in a quadtree node by Harris score (else FAST score)");
    v.Field("distribution", &distribution,
            "quadtree, ssc (greedy minimum distance) or strongest (plain ORB's selection)");
    v.Field("keypoints_per_node", &keypoints_per_node,
            "quadtree: strongest corners kept per node (nodes = target / this)");
  }
  // Throws InputError naming the first bad option.
  void Check() const;
};

// Keypoints (level-0 pixel coordinates; octave = pyramid level, size = 31 px scaled
// by the level, angle in degrees) and their descriptors (one row each).
struct FeatureSet {
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;  // CV_8U, 32 bytes a row for ORB; CV_32F for SIFT.
};

// The first `rows` (all: -1) rows of a CV_8U 32-byte descriptor matrix as 256-bit ORB
// descriptors (the form maps and vocabularies store).
std::vector<std::array<uint8_t, 32>> OrbDescriptorRows(const cv::Mat& descriptors, int rows = -1);

class OrbExtractor {
 public:
  // Throws InputError if options.Check() fails.
  explicit OrbExtractor(const OrbExtractorOptions& options);

  // Detects and describes. `image` is 8-bit grey or BGR (converted); an empty or
  // featureless image gives an empty set.
  FeatureSet Extract(const cv::Mat& image) const;

  // ORB descriptors at given level-0 positions (e.g. another front end's FAST corners):
  // each keeps its position, gets the intensity-centroid angle and octave 0, and is
  // described as Extract describes its level-0 keypoints. Keypoints whose patch leaves
  // the image are dropped; class_id holds each kept one's index in `points`.
  FeatureSet Describe(const cv::Mat& image, const std::vector<cv::Point2f>& points) const;

  // Detection, distribution and orientation only (no descriptors).
  std::vector<cv::KeyPoint> Detect(const cv::Mat& image) const;

  // Target keypoint count of each level (sums to num_features): a geometric series
  // with ratio 1/scale_factor, as ORB-SLAM.
  std::vector<int> LevelTargets() const;

  const OrbExtractorOptions& options() const { return options_; }

 private:
  // Level-0 keypoints; `level_pixels` (optional) receives each one's detected level
  // pixel scaled by s^level (OpenCV ORB's convention, for cv::ORB::compute).
  std::vector<cv::KeyPoint> DetectOnPyramid(const std::vector<cv::Mat>& pyramid,
                                            std::vector<cv::Point2f>* level_pixels = nullptr) const;

  OrbExtractorOptions options_;
  std::vector<int> level_targets_;
  std::vector<int> umax_;  // Half-widths of the circular orientation patch per row.
};

// Quadtree distribution: splits the region [min, max) into four until there are at
// least ceil(budget / per_node) nodes or no node holds more than one keypoint, then
// keeps each node's per_node strongest responses (the weakest beyond `budget` go).
// Keypoint coordinates are in the region's frame.
std::vector<cv::KeyPoint> DistributeQuadtree(const std::vector<cv::KeyPoint>& keypoints,
                                             const cv::Point2f& min, const cv::Point2f& max,
                                             int budget, int per_node = 1);

// The strongest `target` keypoints under a common minimum distance: greedy in response
// order, the distance the largest (to 0.5 px) that still leaves `target` [SSC].
std::vector<cv::KeyPoint> DistributeGreedySpacing(std::vector<cv::KeyPoint> keypoints, int target);

}  // namespace inspectmap
