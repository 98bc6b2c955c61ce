#include "features/orb_extractor.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

namespace inspectmap {

namespace {

constexpr int kPatchSize = 31;      // BRIEF / orientation patch side [px].
constexpr int kHalfPatchSize = 15;  // Radius of the orientation patch [px].
constexpr int kFastBorder = 3;      // FAST needs this many pixels around a corner.

struct QuadNode {
  cv::Point2f ul, br;  // Upper-left and bottom-right corners of the node's region.
  std::vector<cv::KeyPoint> keys;
};

// Splits `node` into four children, dropping empty ones.
void SplitNode(const QuadNode& node, std::vector<QuadNode>* out) {
  const float mx = 0.5f * (node.ul.x + node.br.x);
  const float my = 0.5f * (node.ul.y + node.br.y);
  QuadNode c[4];
  c[0].ul = node.ul;
  c[0].br = {mx, my};
  c[1].ul = {mx, node.ul.y};
  c[1].br = {node.br.x, my};
  c[2].ul = {node.ul.x, my};
  c[2].br = {mx, node.br.y};
  c[3].ul = {mx, my};
  c[3].br = node.br;
  for (auto& child : c) child.keys.reserve(node.keys.size() / 2 + 1);
  for (const cv::KeyPoint& kp : node.keys) {
    const int i = (kp.pt.x < mx ? 0 : 1) + (kp.pt.y < my ? 0 : 2);
    c[i].keys.push_back(kp);
  }
  for (auto& child : c)
    if (!child.keys.empty()) out->push_back(std::move(child));
}

// A node can be split if it holds more than one keypoint and is not degenerate.
bool Splittable(const QuadNode& n) {
  return n.keys.size() > 1 && (n.br.x - n.ul.x) > 1.0f && (n.br.y - n.ul.y) > 1.0f;
}

// Intensity-centroid orientation [deg] of the circular patch around `pt` (ORB).
float IcAngle(const cv::Mat& image, cv::Point2f pt, const std::vector<int>& umax) {
  int m01 = 0, m10 = 0;
  const uchar* center = &image.at<uchar>(cvRound(pt.y), cvRound(pt.x));
  for (int u = -kHalfPatchSize; u <= kHalfPatchSize; ++u) m10 += u * center[u];
  const int step = static_cast<int>(image.step1());
  for (int v = 1; v <= kHalfPatchSize; ++v) {
    int v_sum = 0;
    const int d = umax[v];
    for (int u = -d; u <= d; ++u) {
      const int plus = center[u + v * step], minus = center[u - v * step];
      v_sum += plus - minus;
      m10 += u * (plus + minus);
    }
    m01 += v * v_sum;
  }
  return cv::fastAtan2(static_cast<float>(m01), static_cast<float>(m10));
}

// Harris corner score over a 7x7 block of Sobel-like gradients (as OpenCV's ORB).
float HarrisScore(const cv::Mat& img, cv::Point2f pt) {
  constexpr int kBlock = 7, kRadius = kBlock / 2;
  constexpr float kHarrisK = 0.04f;
  const int step = static_cast<int>(img.step1());
  const uchar* p0 = &img.at<uchar>(cvRound(pt.y) - kRadius, cvRound(pt.x) - kRadius);
  int a = 0, b = 0, c = 0;
  for (int y = 0; y < kBlock; ++y) {
    const uchar* p = p0 + y * step;
    for (int x = 0; x < kBlock; ++x, ++p) {
      const int dx =
          (p[1] - p[-1]) * 2 + (p[-step + 1] - p[-step - 1]) + (p[step + 1] - p[step - 1]);
      const int dy =
          (p[step] - p[-step]) * 2 + (p[step - 1] - p[-step - 1]) + (p[step + 1] - p[-step + 1]);
      a += dx * dx;
      b += dy * dy;
      c += dx * dy;
    }
  }
  const float scale = 1.0f / (4 * kBlock * 255.0f);
  const float s4 = scale * scale * scale * scale;
  const float fa = a, fb = b, fc = c;
  return (fa * fb - fc * fc - kHarrisK * (fa + fb) * (fa + fb)) * s4;
}

}  // namespace

void OrbExtractorOptions::Check() const {
  CheckOption(num_features > 0 && num_features <= 1'000'000, "num_features",
              "must be in 1..1000000");
  CheckOption(num_levels >= 1 && num_levels <= 32, "num_levels", "must be in 1..32");
  CheckOption(scale_factor > 1.0 && scale_factor <= 4.0, "scale_factor", "must be in (1, 4]");
  CheckOption(initial_fast_threshold >= 1 && initial_fast_threshold <= 254,
              "initial_fast_threshold", "must be in 1..254");
  CheckOption(min_fast_threshold >= 1 && min_fast_threshold <= initial_fast_threshold,
              "min_fast_threshold", "must be in 1..initial_fast_threshold");
  CheckOption(cell_size_px >= 8 && cell_size_px <= 1000, "cell_size_px", "must be in 8..1000");
  CheckOption(keypoints_per_node >= 1 && keypoints_per_node <= 100, "keypoints_per_node",
              "must be in 1..100");
  CheckOption(distribution == "quadtree" || distribution == "ssc" || distribution == "strongest",
              "distribution", "must be quadtree, ssc or strongest");
  CheckOption(edge_threshold_px >= kHalfPatchSize + 4 && edge_threshold_px <= 100,
              "edge_threshold_px", "must be in 19..100 (the 31 px patch must fit)");
}

OrbExtractor::OrbExtractor(const OrbExtractorOptions& options) : options_(options) {
  options_.Check();
  level_targets_.resize(options_.num_levels);
  const double factor = 1.0 / options_.scale_factor;
  const double first =
      options_.num_features * (1.0 - factor) / (1.0 - std::pow(factor, options_.num_levels));
  int sum = 0;
  double desired = first;
  for (int l = 0; l + 1 < options_.num_levels; ++l) {
    level_targets_[l] =
        std::min(static_cast<int>(std::lround(desired)), options_.num_features - sum);
    sum += level_targets_[l];
    desired *= factor;
  }
  level_targets_.back() = std::max(options_.num_features - sum, 0);

  // Half-widths of the circular patch, symmetric in u and v (as ORB / ORB-SLAM).
  umax_.assign(kHalfPatchSize + 1, 0);
  const int vmax = static_cast<int>(std::floor(kHalfPatchSize * std::sqrt(2.0) / 2 + 1));
  const int vmin = static_cast<int>(std::ceil(kHalfPatchSize * std::sqrt(2.0) / 2));
  const double hp2 = kHalfPatchSize * kHalfPatchSize;
  for (int v = 0; v <= vmax; ++v) umax_[v] = static_cast<int>(std::lround(std::sqrt(hp2 - v * v)));
  for (int v = kHalfPatchSize, v0 = 0; v >= vmin; --v) {
    while (umax_[v0] == umax_[v0 + 1]) ++v0;
    umax_[v] = v0;
    ++v0;
  }
}

std::vector<int> OrbExtractor::LevelTargets() const { return level_targets_; }

std::vector<cv::KeyPoint> DistributeQuadtree(const std::vector<cv::KeyPoint>& keypoints,
                                             const cv::Point2f& min, const cv::Point2f& max,
                                             int budget, int per_node) {
  std::vector<cv::KeyPoint> result;
  if (keypoints.empty() || budget <= 0) return result;
  per_node = std::max(per_node, 1);
  const int target = (budget + per_node - 1) / per_node;  // Nodes.
  const float width = max.x - min.x, height = max.y - min.y;
  if (width <= 0 || height <= 0) return result;
  // Initial nodes: about square, side by side along the longer axis.
  const int n_ini = std::max(1, static_cast<int>(std::lround(width / height)));
  const float hx = width / n_ini;
  std::vector<QuadNode> nodes(n_ini);
  for (int i = 0; i < n_ini; ++i) {
    nodes[i].ul = {min.x + hx * i, min.y};
    nodes[i].br = {min.x + hx * (i + 1), max.y};
  }
  for (const cv::KeyPoint& kp : keypoints) {
    const int i = std::clamp(static_cast<int>((kp.pt.x - min.x) / hx), 0, n_ini - 1);
    nodes[i].keys.push_back(kp);
  }
  std::erase_if(nodes, [](const QuadNode& n) { return n.keys.empty(); });

  const size_t want = static_cast<size_t>(target);
  while (nodes.size() < want) {
    std::vector<size_t> expandable;
    for (size_t i = 0; i < nodes.size(); ++i)
      if (Splittable(nodes[i])) expandable.push_back(i);
    if (expandable.empty()) break;
    std::vector<QuadNode> next;
    next.reserve(nodes.size() + 3 * expandable.size());
    if (nodes.size() + 3 * expandable.size() <= want) {
      // Split every expandable node.
      for (QuadNode& n : nodes) {
        if (Splittable(n))
          SplitNode(n, &next);
        else
          next.push_back(std::move(n));
      }
      nodes = std::move(next);
      continue;
    }
    // Close to the target: split the most crowded nodes first, stop on reaching it.
    std::stable_sort(expandable.begin(), expandable.end(), [&](size_t a, size_t b) {
      return nodes[a].keys.size() > nodes[b].keys.size();
    });
    std::vector<char> split(nodes.size(), 0);
    size_t count = nodes.size();
    for (size_t i : expandable) {
      if (count >= want) break;
      const size_t before = next.size();
      SplitNode(nodes[i], &next);
      count += (next.size() - before) - 1;
      split[i] = 1;
    }
    for (size_t i = 0; i < nodes.size(); ++i)
      if (!split[i]) next.push_back(std::move(nodes[i]));
    nodes = std::move(next);
  }

  auto stronger = [](const cv::KeyPoint& a, const cv::KeyPoint& b) {
    return a.response > b.response;
  };
  if (per_node <= 1) {
    result.reserve(nodes.size());
    for (const QuadNode& n : nodes)
      result.push_back(*std::min_element(n.keys.begin(), n.keys.end(), stronger));
    return result;
  }
  // Up to per_node strongest of each node; over the budget, the weakest go.
  for (QuadNode& n : nodes) {
    const size_t k = std::min(n.keys.size(), static_cast<size_t>(per_node));
    std::partial_sort(n.keys.begin(), n.keys.begin() + k, n.keys.end(), stronger);
    result.insert(result.end(), n.keys.begin(), n.keys.begin() + k);
  }
  if (result.size() > static_cast<size_t>(budget)) {
    std::stable_sort(result.begin(), result.end(), stronger);
    result.resize(budget);
  }
  return result;
}

std::vector<cv::KeyPoint> DistributeGreedySpacing(std::vector<cv::KeyPoint> keypoints, int target) {
  if (target <= 0) return {};
  if (static_cast<int>(keypoints.size()) <= target) return keypoints;
  std::stable_sort(
      keypoints.begin(), keypoints.end(),
      [](const cv::KeyPoint& a, const cv::KeyPoint& b) { return a.response > b.response; });
  float x1 = 0, y1 = 0;
  for (const cv::KeyPoint& k : keypoints) {
    x1 = std::max(x1, k.pt.x);
    y1 = std::max(y1, k.pt.y);
  }
  // Greedy selection at spacing r; stops once more than `target` are kept.
  std::vector<int> kept;
  auto select = [&](float r) {
    kept.clear();
    const float cell = std::max(r, 1.0f);
    const int cols = static_cast<int>(x1 / cell) + 2, rows = static_cast<int>(y1 / cell) + 2;
    std::vector<std::vector<int>> grid(static_cast<size_t>(cols) * rows);
    const float r2 = r * r;
    for (int i = 0; i < static_cast<int>(keypoints.size()); ++i) {
      const cv::Point2f p = keypoints[i].pt;
      const int cx = std::max(0, static_cast<int>(p.x / cell)),
                cy = std::max(0, static_cast<int>(p.y / cell));
      bool free = true;
      for (int y = std::max(0, cy - 1); free && y <= std::min(rows - 1, cy + 1); ++y)
        for (int x = std::max(0, cx - 1); free && x <= std::min(cols - 1, cx + 1); ++x)
          for (int j : grid[static_cast<size_t>(y) * cols + x]) {
            const cv::Point2f d = keypoints[j].pt - p;
            if (d.dot(d) < r2) {
              free = false;
              break;
            }
          }
      if (!free) continue;
      grid[static_cast<size_t>(cy) * cols + cx].push_back(i);
      kept.push_back(i);
      if (static_cast<int>(kept.size()) > target) return;
    }
  };
  float lo = 0.0f, hi = std::max(x1, y1);  // select(lo) keeps > target, select(hi) <= target
  while (hi - lo > 0.5f) {
    const float mid = 0.5f * (lo + hi);
    select(mid);
    (static_cast<int>(kept.size()) > target ? lo : hi) = mid;
  }
  select(lo);
  std::vector<cv::KeyPoint> out;
  out.reserve(target);
  for (int i = 0; i < target && i < static_cast<int>(kept.size()); ++i)
    out.push_back(keypoints[kept[i]]);
  return out;
}

std::vector<cv::KeyPoint> OrbExtractor::DetectOnPyramid(
    const std::vector<cv::Mat>& pyramid, std::vector<cv::Point2f>* level_pixels) const {
  std::vector<cv::KeyPoint> all;
  all.reserve(options_.num_features + 16);
  const int edge = options_.edge_threshold_px;
  const int cell = options_.cell_size_px;
  std::vector<cv::KeyPoint> cell_keys;
  std::vector<cv::KeyPoint> level_keys;
  for (int level = 0; level < static_cast<int>(pyramid.size()); ++level) {
    const cv::Mat& img = pyramid[level];
    const int min_x = edge - kFastBorder, min_y = edge - kFastBorder;
    const int max_x = img.cols - edge + kFastBorder, max_y = img.rows - edge + kFastBorder;
    const int width = max_x - min_x, height = max_y - min_y;
    if (width <= 2 * kFastBorder + 1 || height <= 2 * kFastBorder + 1) continue;
    const int n_cols = std::max(1, width / cell), n_rows = std::max(1, height / cell);
    const int w_cell = (width + n_cols - 1) / n_cols, h_cell = (height + n_rows - 1) / n_rows;
    level_keys.clear();
    const bool strongest = options_.distribution == "strongest";
    if (strongest) {
      // Plain ORB's selection (cv::ORB): FAST on the whole level, the 2 N strongest by
      // FAST score, of those the N strongest by Harris score.
      const cv::Mat roi = img(cv::Range(min_y, max_y), cv::Range(min_x, max_x));
      cv::FAST(roi, level_keys, options_.initial_fast_threshold, true);
      cv::KeyPointsFilter::retainBest(level_keys, 2 * level_targets_[level]);
      for (cv::KeyPoint& kp : level_keys) {
        kp.pt.x += static_cast<float>(min_x);
        kp.pt.y += static_cast<float>(min_y);
        kp.response = HarrisScore(img, kp.pt);
      }
      cv::KeyPointsFilter::retainBest(level_keys, level_targets_[level]);
    }
    if (!strongest) {
      // FAST at the initial threshold once over the level (cell (i, j) detects in
      // [ini + 3, ini + side + 3) of its ROI [ini, ini + side + 6), so the cells tile
      // the level's detection area), then the lower threshold in each cell left empty.
      // (The same corners as FAST per cell, except that non-maximum suppression also
      // sees neighbours across cell borders; one call per level instead of ~300.)
      const cv::Mat roi = img(cv::Range(min_y, max_y), cv::Range(min_x, max_x));
      cv::FAST(roi, cell_keys, options_.initial_fast_threshold, true);
      std::vector<char> occupied(static_cast<size_t>(n_rows) * n_cols, 0);
      for (cv::KeyPoint& kp : cell_keys) {
        kp.pt.x += static_cast<float>(min_x);
        kp.pt.y += static_cast<float>(min_y);
        const int j = std::min(n_cols - 1, (static_cast<int>(kp.pt.x) - min_x - kFastBorder) / w_cell);
        const int i = std::min(n_rows - 1, (static_cast<int>(kp.pt.y) - min_y - kFastBorder) / h_cell);
        occupied[static_cast<size_t>(i) * n_cols + j] = 1;
        level_keys.push_back(kp);
      }
      for (int i = 0; i < n_rows; ++i) {
        const int ini_y = min_y + i * h_cell;
        if (ini_y >= max_y - kFastBorder) continue;
        const int end_y = std::min(ini_y + h_cell + 2 * kFastBorder, max_y);
        for (int j = 0; j < n_cols; ++j) {
          if (occupied[static_cast<size_t>(i) * n_cols + j]) continue;
          const int ini_x = min_x + j * w_cell;
          if (ini_x >= max_x - kFastBorder) continue;
          const int end_x = std::min(ini_x + w_cell + 2 * kFastBorder, max_x);
          const cv::Mat cell_roi = img(cv::Range(ini_y, end_y), cv::Range(ini_x, end_x));
          cell_keys.clear();
          cv::FAST(cell_roi, cell_keys, options_.min_fast_threshold, true);
          for (cv::KeyPoint& kp : cell_keys) {
            kp.pt.x += static_cast<float>(ini_x);
            kp.pt.y += static_cast<float>(ini_y);
            level_keys.push_back(kp);
          }
        }
      }
      if (options_.harris_score)
        for (cv::KeyPoint& kp : level_keys) kp.response = HarrisScore(img, kp.pt);
    }
    std::vector<cv::KeyPoint> kept =
        strongest ? std::move(level_keys)
        : options_.distribution == "ssc"
            ? DistributeGreedySpacing(std::move(level_keys), level_targets_[level])
            : DistributeQuadtree(level_keys, cv::Point2f(min_x, min_y), cv::Point2f(max_x, max_y),
                                 level_targets_[level], options_.keypoints_per_node);
    const float scale = static_cast<float>(std::pow(options_.scale_factor, level));
    // Level pixel centres to level-0 pixel centres: x0 = (x + 0.5) * W0 / W - 0.5 (the
    // resize maps pixel areas). Multiplying by the scale alone, as OpenCV's ORB and
    // ORB-SLAM do, shifts level l by 0.5 (s^l - 1) px: 1.3 px per axis at level 7.
    const float sx = static_cast<float>(pyramid[0].cols) / img.cols;
    const float sy = static_cast<float>(pyramid[0].rows) / img.rows;
    for (cv::KeyPoint& kp : kept) {
      if (level_pixels) level_pixels->push_back(kp.pt * scale);
      kp.angle = IcAngle(img, kp.pt, umax_);
      kp.octave = level;
      kp.size = kPatchSize * scale;
      kp.pt = {(kp.pt.x + 0.5f) * sx - 0.5f, (kp.pt.y + 0.5f) * sy - 0.5f};
      all.push_back(kp);
    }
  }
  return all;
}

namespace {

cv::Mat ToGray(const cv::Mat& image) {
  if (image.empty()) return {};
  cv::Mat gray;
  if (image.channels() == 3)
    cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  else if (image.channels() == 4)
    cv::cvtColor(image, gray, cv::COLOR_BGRA2GRAY);
  else
    gray = image;
  if (gray.depth() != CV_8U) gray.convertTo(gray, CV_8U);
  return gray;
}

std::vector<cv::Mat> BuildPyramid(const cv::Mat& gray, int levels, double scale_factor) {
  std::vector<cv::Mat> pyramid;
  pyramid.reserve(levels);
  pyramid.push_back(gray);
  for (int l = 1; l < levels; ++l) {
    const double s = std::pow(scale_factor, l);
    const cv::Size size(cvRound(gray.cols / s), cvRound(gray.rows / s));
    if (size.width < 2 * kPatchSize || size.height < 2 * kPatchSize) break;
    cv::Mat level;
    cv::resize(pyramid.back(), level, size, 0, 0, cv::INTER_LINEAR);
    pyramid.push_back(level);
  }
  return pyramid;
}

}  // namespace

std::vector<cv::KeyPoint> OrbExtractor::Detect(const cv::Mat& image) const {
  const cv::Mat gray = ToGray(image);
  if (gray.empty()) return {};
  return DetectOnPyramid(BuildPyramid(gray, options_.num_levels, options_.scale_factor));
}

FeatureSet OrbExtractor::Extract(const cv::Mat& image) const {
  FeatureSet out;
  const cv::Mat gray = ToGray(image);
  if (gray.empty()) return out;
  std::vector<cv::Point2f> level_pixels;
  const std::vector<cv::KeyPoint> detected = DetectOnPyramid(
      BuildPyramid(gray, options_.num_levels, options_.scale_factor), &level_pixels);
  if (detected.empty()) return out;
  // Rotated BRIEF on OpenCV's own (Gaussian-smoothed) pyramid; keeps our angles and
  // octaves. compute() samples level l at round(pt / s^l), so it gets the detected level
  // pixel times s^l (our pixel-centre coordinates would land one pixel off at coarse
  // levels, where W0 / W_l differs from s^l); class_id carries the index back, since
  // compute() may drop keypoints whose patch leaves the image.
  out.keypoints = detected;
  for (size_t i = 0; i < detected.size(); ++i) {
    out.keypoints[i].pt = level_pixels[i];
    out.keypoints[i].class_id = static_cast<int>(i);
  }
  cv::Ptr<cv::ORB> orb =
      cv::ORB::create(options_.num_features, static_cast<float>(options_.scale_factor),
                      options_.num_levels, options_.edge_threshold_px, 0, 2, cv::ORB::HARRIS_SCORE,
                      kPatchSize, options_.initial_fast_threshold);
  orb->compute(gray, out.keypoints, out.descriptors);
  for (cv::KeyPoint& kp : out.keypoints) {
    const int i = kp.class_id;
    kp = detected[i];
  }
  return out;
}

FeatureSet OrbExtractor::Describe(const cv::Mat& image, const std::vector<cv::Point2f>& points) const {
  FeatureSet out;
  const cv::Mat gray = ToGray(image);
  if (gray.empty()) return out;
  const int border = std::max(kHalfPatchSize + 1, options_.edge_threshold_px);
  std::vector<cv::KeyPoint> kps;
  for (size_t i = 0; i < points.size(); ++i) {
    const cv::Point2f& p = points[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || cvRound(p.x) < border || cvRound(p.y) < border ||
        cvRound(p.x) >= gray.cols - border || cvRound(p.y) >= gray.rows - border)
      continue;
    cv::KeyPoint k(p, static_cast<float>(kPatchSize), IcAngle(gray, p, umax_), 0.f, 0, static_cast<int>(i));
    kps.push_back(k);
  }
  if (kps.empty()) return out;
  cv::Ptr<cv::ORB> orb =
      cv::ORB::create(options_.num_features, static_cast<float>(options_.scale_factor), options_.num_levels,
                      options_.edge_threshold_px, 0, 2, cv::ORB::HARRIS_SCORE, kPatchSize,
                      options_.initial_fast_threshold);
  orb->compute(gray, kps, out.descriptors);
  out.keypoints = std::move(kps);
  return out;
}

std::vector<std::array<uint8_t, 32>> OrbDescriptorRows(const cv::Mat& descriptors, int rows) {
  const int n = rows < 0 ? descriptors.rows : std::min(rows, descriptors.rows);
  std::vector<std::array<uint8_t, 32>> out(static_cast<size_t>(std::max(n, 0)));
  for (int r = 0; r < n; ++r) std::memcpy(out[static_cast<size_t>(r)].data(), descriptors.ptr(r), 32);
  return out;
}

}  // namespace inspectmap
