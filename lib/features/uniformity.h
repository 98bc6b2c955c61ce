// Spatial uniformity of keypoints over an image.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

namespace inspectmap {

struct Uniformity {
  double occupied_share = 0.0;  // Cells holding at least one keypoint / all cells [0, 1].
  double entropy = 0.0;         // Entropy of the per-cell counts / log(cells) [0, 1].
};

// Divides the image (width x height px) into cols x rows equal cells. No keypoints
// gives zeros.
Uniformity MeasureUniformity(const std::vector<cv::KeyPoint>& keypoints, int width, int height,
                             int cols = 16, int rows = 12);

}  // namespace inspectmap
