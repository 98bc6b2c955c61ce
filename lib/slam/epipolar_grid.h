// Candidates near an epipolar line: the points of one image (normalised coordinates)
// in bands, each sorted along its length, so that the triangulation's search tests the
// points of the stretch of each band the line crosses instead of every point (3x
// faster on a KITTI keyframe pair, bench_slam_epipolar_grid). Exact: Near() returns
// every point whose distance to the line is within its own bound and no other, as the
// brute-force test over all points would (in the bands' order, not by index: callers
// that break ties by index get the brute force's result).
#pragma once

#include <cstddef>
#include <vector>

namespace inspectmap::slam {

class EpipolarGrid {
 public:
  // x, y: the points; bound2: each one's squared distance bound (same units). All three
  // the same length.
  EpipolarGrid(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& bound2);

  // Indices q with (a x_q + b y_q + c)^2 <= bound2_q max(1e-24, a^2 + b^2), each once.
  void Near(double a, double b, double c, std::vector<int>* out) const;

  size_t size() const { return n_; }

 private:
  // The points in bands across one axis (w), each band sorted along the other (s).
  // Each band is cut into `bins` equal stretches of s (s0 + b bin_len, the same for all
  // bands) so that a stretch of s is found by arithmetic, not a binary search.
  struct Bands {
    double w0 = 0, height = 1;
    int count = 0;
    double s0 = 0, bin_len = 1;
    int bins = 1;
    std::vector<double> s, x, y, bound2;
    std::vector<int> index;  // each point's index in the input
    std::vector<int> start;  // band k holds points start[k] .. start[k + 1] - 1
    // Band k's bin b holds points bin_start[k (bins + 1) + b] .. bin_start[k (bins + 1) + b + 1] - 1.
    std::vector<int> bin_start;
  };
  void Fill(const std::vector<double>& w, const std::vector<double>& s, const std::vector<double>& x,
            const std::vector<double>& y, const std::vector<double>& bound2, Bands* bands) const;

  Bands rows_, cols_;  // rows_: bands of y (for steep lines), cols_: bands of x
  size_t n_ = 0;
  double max_bound_ = 0;
};

}  // namespace inspectmap::slam
