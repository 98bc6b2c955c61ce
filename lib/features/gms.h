// Grid-based Motion Statistics (GMS; Bian et al., "GMS: Grid-based Motion Statistics for
// Fast, Ultra-robust Feature Correspondence", CVPR 2017) for mismatch elimination.
// Written here: OpenCV's cv::xfeatures2d::matchGMS lives in xfeatures2d, which Debian's
// OpenCV 4.6 does not ship. Includes OpenCV core: include only from code that already
// uses OpenCV.
//
// A true match's neighbours in image 1 tend to match into the neighbourhood of its
// partner in image 2. Image 1 is cut into a grid; each cell is paired with the cell of
// image 2 that receives most of its matches, and the pair is kept if the matches
// between the two 3x3 neighbourhoods exceed alpha * sqrt(mean features per cell).
// Four grids shifted by half a cell vote (a match survives if any keeps it). Optional:
// the 8 rotations of the neighbourhood and 5 relative scales of the second grid; the
// variant with most survivors wins. GMS wants many putative matches (thousands:
// nearest neighbours of ~10 000 features without ratio test, as in the paper).
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "util/options.h"

namespace inspectmap {

struct GmsOptions {
  int grid_size = 20;             // Cells per side of image 1's grid [-].
  double threshold_factor = 6.0;  // alpha of the threshold [-].
  bool with_rotation = false;     // Also try the 8 rotations of the 3x3 neighbourhood.
  bool with_scale = false;        // Also try image-2 grids at 1/2, 1/sqrt 2, sqrt 2, 2.
  void Visit(OptionVisitor& v) {
    v.Field("grid_size", &grid_size, "cells per side of the first image's grid");
    v.Field("threshold_factor", &threshold_factor, "alpha in alpha * sqrt(mean features per cell)");
    v.Field("with_rotation", &with_rotation, "try the 8 rotations of the neighbourhood");
    v.Field("with_scale", &with_scale, "try 5 relative scales of the second grid");
  }
  // Throws InputError naming the first bad option.
  void Check() const;
};

// The subset of `matches` (queryIdx into keypoints1 of an image of size1, trainIdx into
// keypoints2 of size2) that GMS keeps, in their input order.
std::vector<cv::DMatch> MatchGms(cv::Size size1, const std::vector<cv::KeyPoint>& keypoints1,
                                 cv::Size size2, const std::vector<cv::KeyPoint>& keypoints2,
                                 const std::vector<cv::DMatch>& matches, const GmsOptions& options);

}  // namespace inspectmap
