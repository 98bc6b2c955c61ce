#include "features/fast_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/features2d.hpp>

namespace inspectmap {

namespace {

constexpr int kFastMargin = 3;  // FAST reads a circle of radius 3 around a pixel.

// Points binned in square buckets of side `d`: "is any point closer than d?".
class DistanceGrid {
 public:
  DistanceGrid(int width, int height, double d)
      : d_(d),
        d2_(d * d),
        cols_(std::max(1, static_cast<int>(std::ceil(width / d)) + 1)),
        rows_(std::max(1, static_cast<int>(std::ceil(height / d)) + 1)),
        cells_(static_cast<size_t>(cols_) * rows_) {}

  bool Free(const cv::Point2f& p) const {
    const int cx = Col(p.x), cy = Row(p.y);
    for (int y = std::max(0, cy - 1); y <= std::min(rows_ - 1, cy + 1); ++y)
      for (int x = std::max(0, cx - 1); x <= std::min(cols_ - 1, cx + 1); ++x)
        for (const cv::Point2f& q : cells_[static_cast<size_t>(y) * cols_ + x]) {
          const cv::Point2f e = p - q;
          if (e.dot(e) < d2_) return false;
        }
    return true;
  }

  void Add(const cv::Point2f& p) {
    cells_[static_cast<size_t>(Row(p.y)) * cols_ + Col(p.x)].push_back(p);
  }

 private:
  int Col(float x) const { return std::clamp(static_cast<int>(x / d_), 0, cols_ - 1); }
  int Row(float y) const { return std::clamp(static_cast<int>(y / d_), 0, rows_ - 1); }

  double d_, d2_;
  int cols_, rows_;
  std::vector<std::vector<cv::Point2f>> cells_;
};

}  // namespace

void FastGridOptions::Check() const {
  CheckOption(threshold >= 1 && threshold <= 254, "threshold", "must be in 1..254");
  CheckOption(min_threshold >= 1 && min_threshold <= threshold, "min_threshold",
              "must be in 1..threshold");
  CheckOption(cell_size_px >= 4 && cell_size_px <= 2000, "cell_size_px", "must be in 4..2000");
  CheckOption(max_per_cell >= 1, "max_per_cell", "must be >= 1");
  CheckOption(min_distance_px >= 0.0 && min_distance_px <= 1000.0, "min_distance_px",
              "must be in 0..1000");
  CheckOption(border_px >= kFastMargin && border_px <= 1000, "border_px", "must be in 3..1000");
}

std::vector<cv::KeyPoint> DetectFastGrid(const cv::Mat& gray, const FastGridOptions& options,
                                         int max_corners,
                                         const std::vector<cv::Point2f>& existing) {
  options.Check();
  std::vector<cv::KeyPoint> out;
  if (gray.empty() || max_corners <= 0) return out;
  CV_Assert(gray.type() == CV_8UC1);
  const int b = options.border_px;
  const int width = gray.cols - 2 * b, height = gray.rows - 2 * b;
  if (width <= 0 || height <= 0) return out;

  // Cells tile the region [b, cols - b) x [b, rows - b).
  const int cs = options.cell_size_px;
  const int n_cols = std::max(1, (width + cs - 1) / cs),
            n_rows = std::max(1, (height + cs - 1) / cs);
  std::vector<std::vector<cv::KeyPoint>> cells(static_cast<size_t>(n_cols) * n_rows);
  auto cell_of = [&](const cv::Point2f& p) {
    const int cx = std::min(n_cols - 1, static_cast<int>((p.x - b) / cs));
    const int cy = std::min(n_rows - 1, static_cast<int>((p.y - b) / cs));
    return static_cast<size_t>(cy) * n_cols + cx;
  };
  auto inside = [&](const cv::Point2f& p) {
    return p.x >= b && p.y >= b && p.x < gray.cols - b && p.y < gray.rows - b;
  };

  // FAST with non-maximum suppression on the region (plus FAST's own margin).
  const cv::Rect region(b - kFastMargin, b - kFastMargin, width + 2 * kFastMargin,
                        height + 2 * kFastMargin);
  std::vector<cv::KeyPoint> found;
  cv::FAST(gray(region), found, options.threshold, true);
  for (cv::KeyPoint& kp : found) {
    kp.pt += cv::Point2f(region.x, region.y);
    if (inside(kp.pt)) cells[cell_of(kp.pt)].push_back(kp);
  }
  // Selection: candidates ordered by (rank inside their cell, response), a round-robin
  // over the cells, greedy under the distance and per-cell limits.
  struct Candidate {
    int rank;
    size_t cell;
    cv::KeyPoint kp;
  };
  auto ranked = [&](std::vector<std::vector<cv::KeyPoint>>& lists,
                    std::vector<Candidate>* out_list) {
    for (size_t c = 0; c < lists.size(); ++c) {
      auto& cell = lists[c];
      std::sort(cell.begin(), cell.end(), [](const cv::KeyPoint& a, const cv::KeyPoint& b) {
        return a.response > b.response;
      });
      for (size_t r = 0; r < cell.size(); ++r)
        out_list->push_back({static_cast<int>(r), c, cell[r]});
    }
    std::sort(out_list->begin(), out_list->end(), [](const Candidate& a, const Candidate& b) {
      if (a.rank != b.rank) return a.rank < b.rank;
      return a.kp.response > b.kp.response;
    });
  };
  const bool spacing = options.min_distance_px > 0.0;
  DistanceGrid grid(gray.cols, gray.rows, spacing ? options.min_distance_px : 1.0);
  if (spacing)
    for (const cv::Point2f& p : existing) grid.Add(p);
  std::vector<int> taken(cells.size(), 0);
  auto select = [&](const std::vector<Candidate>& list, int max_rank) {
    for (const Candidate& c : list) {
      if (c.rank > max_rank || static_cast<int>(out.size()) >= max_corners) break;
      if (taken[c.cell] >= options.max_per_cell) continue;
      if (spacing && !grid.Free(c.kp.pt)) continue;
      if (spacing) grid.Add(c.kp.pt);
      ++taken[c.cell];
      out.push_back(c.kp);
    }
  };
  std::vector<Candidate> strong;
  ranked(cells, &strong);
  out.reserve(std::min<size_t>(strong.size(), max_corners));
  // Round 0 over the cells with corners at the main threshold.
  select(strong, 0);
  if (static_cast<int>(out.size()) >= max_corners) return out;

  // Round 0 is not enough: the fallback threshold in the cells without corners (their
  // corners score below the main threshold, so they come after the strong round 0, as if
  // all cells had been searched up front). Runs of empty cells share one FAST call.
  std::vector<std::vector<cv::KeyPoint>> weak_cells(cells.size());
  if (options.min_threshold < options.threshold) {
    for (int cy = 0; cy < n_rows; ++cy) {
      for (int cx = 0; cx < n_cols;) {
        if (!cells[static_cast<size_t>(cy) * n_cols + cx].empty()) {
          ++cx;
          continue;
        }
        int end = cx;
        while (end < n_cols && cells[static_cast<size_t>(cy) * n_cols + end].empty()) ++end;
        const int x0 = b + cx * cs - kFastMargin, y0 = b + cy * cs - kFastMargin;
        const int x1 = std::min(gray.cols - b, b + end * cs) + kFastMargin;
        const int y1 = std::min(gray.rows - b, b + (cy + 1) * cs) + kFastMargin;
        found.clear();
        cv::FAST(gray(cv::Rect(x0, y0, x1 - x0, y1 - y0)), found, options.min_threshold, true);
        for (cv::KeyPoint& kp : found) {
          kp.pt += cv::Point2f(x0, y0);
          if (!inside(kp.pt)) continue;
          const size_t c = cell_of(kp.pt);
          if (c / n_cols == static_cast<size_t>(cy) && cells[c].empty())
            weak_cells[c].push_back(kp);
        }
        cx = end;
      }
    }
  }
  std::vector<Candidate> rest;
  ranked(weak_cells, &rest);
  for (const Candidate& c : strong)
    if (c.rank > 0) rest.push_back(c);
  std::stable_sort(rest.begin(), rest.end(), [](const Candidate& a, const Candidate& b) {
    if (a.rank != b.rank) return a.rank < b.rank;
    return a.kp.response > b.kp.response;
  });
  select(rest, std::numeric_limits<int>::max());
  return out;
}

}  // namespace inspectmap
