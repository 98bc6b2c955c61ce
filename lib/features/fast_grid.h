// FAST corners spread over the image: detection on a grid of cells (a fallback
// threshold in cells without corners), FAST non-maximum suppression, and a minimum
// distance between corners and from points already tracked. The corner source of
// PointTracker (point_tracker.h). Includes OpenCV core: include only from code that
// already uses OpenCV.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "util/options.h"

namespace inspectmap {

struct FastGridOptions {
  int threshold = 20;             // FAST threshold [grey levels].
  int min_threshold = 7;          // FAST threshold in cells without corners [grey levels].
  int cell_size_px = 32;          // Side of a grid cell [px].
  int max_per_cell = 4;           // Corners kept per cell at most [-].
  double min_distance_px = 15.0;  // Between corners, and from `existing` points [px].
  int border_px = 12;             // No corners closer than this to the image border [px].

  void Visit(OptionVisitor& v) {
    v.Field("threshold", &threshold, "FAST threshold [grey levels]");
    v.Field("min_threshold", &min_threshold,
            "FAST threshold in grid cells without corners [grey levels]");
    v.Field("cell_size_px", &cell_size_px, "side of a grid cell [px]");
    v.Field("max_per_cell", &max_per_cell, "corners kept per cell at most");
    v.Field("min_distance_px", &min_distance_px,
            "minimum distance between corners and from tracked points [px]");
    v.Field("border_px", &border_px, "no corners closer than this to the border [px]");
  }
  // Throws InputError naming the first bad option.
  void Check() const;
};

// Up to `max_corners` FAST corners of an 8-bit grey image (integer positions, response =
// FAST score), ordered by selection: the round-robin over the cells takes each cell's
// strongest corner first, then the second strongest, ..., so a budget smaller than the
// cell count still spreads out. Cells without a corner at `threshold` are searched at
// `min_threshold`; their corners rank after every cell's strongest one, so that search
// runs only when the first round leaves the budget unfilled. Every corner is at least
// min_distance_px from the others and from every point of `existing`. An empty image
// gives none.
std::vector<cv::KeyPoint> DetectFastGrid(const cv::Mat& gray, const FastGridOptions& options,
                                         int max_corners,
                                         const std::vector<cv::Point2f>& existing = {});

}  // namespace inspectmap
