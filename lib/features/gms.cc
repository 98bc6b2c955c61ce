#include "features/gms.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace inspectmap {

namespace {

// Rotations of the 3x3 neighbourhood (row-major positions, centre 4): rotation r moves
// every position of the outer ring r steps of 45 degrees.
std::array<std::array<int, 9>, 8> RotationPatterns() {
  constexpr int kRing[8] = {0, 1, 2, 5, 8, 7, 6, 3};  // Clockwise from the top left.
  std::array<std::array<int, 9>, 8> p{};
  for (int r = 0; r < 8; ++r) {
    p[r][4] = 4;
    for (int i = 0; i < 8; ++i) p[r][kRing[i]] = kRing[(i - r + 8) % 8];
  }
  return p;
}

// The 9 cells around each cell of a cols x rows grid (row-major), -1 outside.
std::vector<std::array<int, 9>> Neighbourhoods(int cols, int rows) {
  std::vector<std::array<int, 9>> out(static_cast<size_t>(cols) * rows);
  for (int cy = 0; cy < rows; ++cy)
    for (int cx = 0; cx < cols; ++cx) {
      auto& nb = out[static_cast<size_t>(cy) * cols + cx];
      int k = 0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int x = cx + dx, y = cy + dy;
          nb[k++] = x >= 0 && y >= 0 && x < cols && y < rows ? y * cols + x : -1;
        }
    }
  return out;
}

}  // namespace

void GmsOptions::Check() const {
  CheckOption(grid_size >= 2 && grid_size <= 200, "grid_size", "must be in 2..200");
  CheckOption(threshold_factor > 0.0, "threshold_factor", "must be > 0");
}

std::vector<cv::DMatch> MatchGms(cv::Size size1, const std::vector<cv::KeyPoint>& keypoints1,
                                 cv::Size size2, const std::vector<cv::KeyPoint>& keypoints2,
                                 const std::vector<cv::DMatch>& matches,
                                 const GmsOptions& options) {
  options.Check();
  const size_t n = matches.size();
  if (n == 0 || size1.area() <= 0 || size2.area() <= 0) return {};
  // Normalised positions in [0, 1).
  std::vector<cv::Point2f> left(n), right(n);
  for (size_t i = 0; i < n; ++i) {
    const cv::Point2f a = keypoints1[matches[i].queryIdx].pt,
                      b = keypoints2[matches[i].trainIdx].pt;
    left[i] = {a.x / size1.width, a.y / size1.height};
    right[i] = {b.x / size2.width, b.y / size2.height};
  }
  static const auto patterns = RotationPatterns();
  const int g = options.grid_size;
  const int left_cells = g * g;
  const auto left_nb = Neighbourhoods(g, g);
  std::vector<double> scales = {1.0};
  if (options.with_scale) scales = {1.0, 0.5, std::sqrt(0.5), std::sqrt(2.0), 2.0};
  const int rotations = options.with_rotation ? 8 : 1;

  std::vector<char> best_mask;
  long best_count = -1;
  std::vector<int> left_cell(n), right_cell(n), points_in(left_cells), pair(left_cells);
  std::vector<int> best_right(left_cells), best_votes(left_cells);
  std::vector<int> motion;  // left cell x right cell -> matches
  for (double s : scales) {
    const int rc = std::max(1, static_cast<int>(std::lround(g * s)));
    const int right_cells = rc * rc;
    const auto right_nb = Neighbourhoods(rc, rc);
    for (size_t i = 0; i < n; ++i) {
      const int x = std::clamp(static_cast<int>(right[i].x * rc), 0, rc - 1);
      const int y = std::clamp(static_cast<int>(right[i].y * rc), 0, rc - 1);
      right_cell[i] = y * rc + x;
    }
    for (int rot = 0; rot < rotations; ++rot) {
      std::vector<char> mask(n, 0);
      for (int shift = 0; shift < 4; ++shift) {
        const float sx = shift & 1 ? 0.5f : 0.f, sy = shift & 2 ? 0.5f : 0.f;
        motion.assign(static_cast<size_t>(left_cells) * right_cells, 0);
        std::fill(points_in.begin(), points_in.end(), 0);
        std::fill(best_votes.begin(), best_votes.end(), 0);
        std::fill(best_right.begin(), best_right.end(), -1);
        for (size_t i = 0; i < n; ++i) {
          // A grid shifted by half a cell: the last half cell falls off.
          const int x = static_cast<int>(std::floor(left[i].x * g + sx));
          const int y = static_cast<int>(std::floor(left[i].y * g + sy));
          if (x < 0 || y < 0 || x >= g || y >= g) {
            left_cell[i] = -1;
            continue;
          }
          const int lc = y * g + x;
          left_cell[i] = lc;
          ++points_in[lc];
          const int votes = ++motion[static_cast<size_t>(lc) * right_cells + right_cell[i]];
          if (votes > best_votes[lc]) {
            best_votes[lc] = votes;
            best_right[lc] = right_cell[i];
          }
        }
        for (int lc = 0; lc < left_cells; ++lc) {
          pair[lc] = -1;
          if (points_in[lc] == 0) continue;
          const auto& nl = left_nb[lc];
          const auto& nr = right_nb[best_right[lc]];
          double score = 0, expected = 0;
          for (int k = 0; k < 9; ++k) {
            const int ll = nl[k], rr = nr[patterns[rot][k]];
            if (ll < 0 || rr < 0) continue;
            score += motion[static_cast<size_t>(ll) * right_cells + rr];
            expected += points_in[ll];
          }
          if (score >= options.threshold_factor * std::sqrt(expected / 9.0))
            pair[lc] = best_right[lc];
        }
        for (size_t i = 0; i < n; ++i)
          if (left_cell[i] >= 0 && pair[left_cell[i]] == right_cell[i]) mask[i] = 1;
      }
      const long count = std::count(mask.begin(), mask.end(), 1);
      if (count > best_count) {
        best_count = count;
        best_mask = std::move(mask);
      }
    }
  }
  std::vector<cv::DMatch> out;
  out.reserve(best_count > 0 ? best_count : 0);
  for (size_t i = 0; i < n; ++i)
    if (best_mask[i]) out.push_back(matches[i]);
  return out;
}

}  // namespace inspectmap
