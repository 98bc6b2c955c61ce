// Stereo matching of ORB keypoints between the two images of a rectified pair, after
// the idea of ORB-SLAM2's Frame::ComputeStereoMatches, written for inspectmap.
//
// For each left keypoint the candidates are the right keypoints
//  - on its row band: |v_l - v_r| <= row_tolerance_px * s^octave_r (s = scale_factor,
//    octave_r the right keypoint's level, as ORB-SLAM),
//  - at a nearby level: |octave_l - octave_r| <= max_octave_difference,
//  - at a disparity d = u_l - u_r in [min_disparity_px, max_disparity_px];
// the one with the smallest Hamming distance (the first in u order on ties) is kept
// if that distance is <= max_hamming. Right keypoints are bucketed once into lists per
// (row, octave) sorted by u (one compact array), so a left keypoint scans only the
// right keypoints of its row and nearby octaves inside its disparity range.
//
// Sub-pixel refinement (subpixel = true) runs at level 0 with a window scaled to the
// left keypoint's octave l (no pyramid is built; the two 8-level pyramids would cost
// more than the whole matching): (2 patch_half_px + 1)^2 samples spaced
// t = max(1, round(s^l)) px around the left keypoint (rounded to the pixel) are
// compared with the same samples in the right image at every whole-pixel shift within
// +- round(search_half_px * s^l) px of the right keypoint's column, by the zero-mean
// SAD (each patch minus its own mean; ORB-SLAM subtracts the centre pixel and searches
// +- 5 px on the level image instead). The minimum is refined on its two neighbours,
// by default with the "equiangular" fit (two lines of opposite slope: the shape of a
// SAD curve, V-shaped near its minimum) or with a "parabola" (ORB-SLAM; biased towards
// whole pixels). A match is dropped when the window leaves an image, when the minimum
// lies on the search border, when the curve is flat, or when the correction exceeds
// 1 px; u_right = u_left - disparity, the disparity being measured between the two
// window centres. Finally a match whose SAD (mean absolute difference per sample)
// exceeds sad_outlier_factor x the median over all matches is dropped (ORB-SLAM: 1.5 *
// 1.4). Without sub-pixel refinement the disparity is u_l - u_r of the keypoints and
// neither the SAD nor the outlier rule is applied.
//
// A disparity below 0.01 px (possible only with min_disparity_px < 0.01) is stored as
// 0.01 px, as ORB-SLAM, so that the depth bf / d stays finite. A right keypoint may be
// matched by several left keypoints. The result is deterministic (integer SAD, fixed
// tie-breaking). Includes OpenCV core: include only from code that already uses OpenCV.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "util/options.h"

namespace inspectmap {

struct StereoMatchOptions {
  int max_hamming = 75;           // Largest descriptor distance [bits] (ORB-SLAM: (100+50)/2).
  double row_tolerance_px = 2.0;  // Row band half-width at level 0, times s^octave_r [px].
  int max_octave_difference = 1;  // |octave_l - octave_r| at most [levels].
  double min_disparity_px = 0.0;  // Smallest disparity u_l - u_r [px] (>= 0).
  // Largest disparity [px]; 0 = no limit (the image width). For a nearest depth z_min
  // [m] and bf = fx * baseline [px m] this is bf / z_min (ORB-SLAM: z_min = baseline).
  double max_disparity_px = 0.0;
  double scale_factor = 1.2;  // Pyramid scale between levels (the extractor's) [-].
  bool subpixel = true;       // Refine u_right by SAD patch correlation.
  int patch_half_px = 5;      // SAD window half-side [samples, s^octave px apart].
  int search_half_px = 5;     // Search half-range along the row, times s^octave [px].
  std::string subpixel_fit = "equiangular";  // "equiangular" or "parabola" (ORB-SLAM).
  double sad_outlier_factor = 2.1;  // Drop SAD > this x median (ORB-SLAM 1.5 * 1.4); 0 = off.

  void Visit(OptionVisitor& v) {
    v.Field("max_hamming", &max_hamming, "largest Hamming distance of a stereo match [bits]");
    v.Field("row_tolerance_px", &row_tolerance_px,
            "row band half-width at level 0, times scale_factor^octave of the right keypoint [px]");
    v.Field("max_octave_difference", &max_octave_difference,
            "largest pyramid level difference between left and right keypoint");
    v.Field("min_disparity_px", &min_disparity_px, "smallest disparity u_left - u_right [px]");
    v.Field("max_disparity_px", &max_disparity_px,
            "largest disparity [px] (0 = no limit; bf / nearest depth)");
    v.Field("scale_factor", &scale_factor, "pyramid scale between levels (the extractor's)");
    v.Field("subpixel", &subpixel, "refine u_right by SAD patch correlation");
    v.Field("patch_half_px", &patch_half_px,
            "SAD window half-side [samples, round(scale_factor^octave) px apart]");
    v.Field("search_half_px", &search_half_px,
            "SAD search half-range along the row, times scale_factor^octave [px]");
    v.Field("subpixel_fit", &subpixel_fit, "equiangular (V fit) or parabola (ORB-SLAM)");
    v.Field("sad_outlier_factor", &sad_outlier_factor,
            "drop matches with SAD above this times the median (0 = off)");
  }
  // Throws InputError naming the first bad option.
  void Check() const;
};

// One entry per left keypoint; -1 where it has no match.
struct StereoMatches {
  std::vector<float> u_right;    // Right-image column at level 0 [px].
  std::vector<float> disparity;  // u_left - u_right [px] (>= 0.01).
  std::vector<int> right_index;  // The matched right keypoint.
  std::vector<float> sad;        // Zero-mean SAD per sample [grey levels]; -1 without subpixel.
  int matched = 0;               // Left keypoints with a match.
};

// Keypoints are level-0 pixel coordinates with octave = pyramid level (OrbExtractor);
// descriptors are CV_8U, one row per keypoint, the same width on both sides. The grey
// images are CV_8UC1 of equal size (only needed with subpixel; may be empty without).
// Empty left keypoints give an empty result; empty right keypoints, no matches. Throws
// InputError for inconsistent input or options.
StereoMatches MatchStereo(const std::vector<cv::KeyPoint>& left, const cv::Mat& left_descriptors,
                          const std::vector<cv::KeyPoint>& right, const cv::Mat& right_descriptors,
                          const cv::Mat& left_grey, const cv::Mat& right_grey,
                          const StereoMatchOptions& options);

}  // namespace inspectmap
