#include "features/uniformity.h"

#include <algorithm>
#include <cmath>

namespace inspectmap {

Uniformity MeasureUniformity(const std::vector<cv::KeyPoint>& keypoints, int width, int height,
                             int cols, int rows) {
  Uniformity u;
  if (keypoints.empty() || width <= 0 || height <= 0 || cols <= 0 || rows <= 0) return u;
  std::vector<int> counts(static_cast<size_t>(cols) * rows, 0);
  int total = 0;
  for (const cv::KeyPoint& kp : keypoints) {
    if (kp.pt.x < 0 || kp.pt.y < 0 || kp.pt.x >= width || kp.pt.y >= height) continue;
    const int c = std::min(cols - 1, static_cast<int>(kp.pt.x * cols / width));
    const int r = std::min(rows - 1, static_cast<int>(kp.pt.y * rows / height));
    ++counts[static_cast<size_t>(r) * cols + c];
    ++total;
  }
  if (total == 0) return u;
  int occupied = 0;
  double entropy = 0.0;
  for (int n : counts) {
    if (n == 0) continue;
    ++occupied;
    const double p = static_cast<double>(n) / total;
    entropy -= p * std::log(p);
  }
  u.occupied_share = static_cast<double>(occupied) / counts.size();
  u.entropy = counts.size() > 1 ? entropy / std::log(static_cast<double>(counts.size())) : 1.0;
  return u;
}

}  // namespace inspectmap
