#include "features/matching.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/hal/hal.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/flann.hpp>

#include "util/bit_count.h"
#include "util/error.h"

namespace inspectmap {

void MatchOptions::Check() const {
  CheckOption(ratio > 0.0 && ratio <= 1.0, "ratio", "must be in (0, 1]");
  CheckOption(matcher == "brute_force" || matcher == "flann", "matcher",
              "must be brute_force or flann");
  CheckOption(lsh_tables >= 1 && lsh_tables <= 64, "lsh_tables", "must be in 1..64");
  CheckOption(lsh_key_bits >= 4 && lsh_key_bits <= 32, "lsh_key_bits", "must be in 4..32");
  CheckOption(lsh_probe_level >= 0 && lsh_probe_level <= 4, "lsh_probe_level", "must be in 0..4");
  CheckOption(flann_checks >= 1, "flann_checks", "must be >= 1");
}

void EpipolarRansacOptions::Check() const {
  CheckOption(method == "magsac" || method == "ransac", "method", "must be magsac or ransac");
  CheckOption(threshold_px > 0.0, "threshold_px", "must be > 0");
  CheckOption(confidence > 0.0 && confidence < 1.0, "confidence", "must be in (0, 1)");
  CheckOption(max_iterations > 0, "max_iterations", "must be > 0");
}

void WindowMatchOptions::Check() const {
  CheckOption(max_distance >= 0.0, "max_distance", "must be >= 0");
  CheckOption(ratio > 0.0 && ratio <= 1.0, "ratio", "must be in (0, 1]");
  CheckOption(max_octave_difference >= -1, "max_octave_difference", "must be >= -1");
}

namespace {

cv::Ptr<cv::DescriptorMatcher> MakeMatcher(const MatchOptions& o, int depth) {
  if (o.matcher == "brute_force")
    return cv::makePtr<cv::BFMatcher>(depth == CV_8U ? cv::NORM_HAMMING : cv::NORM_L2, false);
  cv::Ptr<cv::flann::IndexParams> index;
  if (depth == CV_8U)
    index = cv::makePtr<cv::flann::LshIndexParams>(o.lsh_tables, o.lsh_key_bits, o.lsh_probe_level);
  else
    index = cv::makePtr<cv::flann::KDTreeIndexParams>(4);
  return cv::makePtr<cv::FlannBasedMatcher>(index,
                                            cv::makePtr<cv::flann::SearchParams>(o.flann_checks));
}

// Brute-force Hamming matching in one pass over the query x train distances, the same
// result as cv::BFMatcher (NORM_HAMMING) knnMatch with k = 2 and, for the mutual check,
// match the other way, which compute every distance twice through a call per pair
// (~10x slower on 1000 x 2500 ORB descriptors). Ties go as in cv::batchDistance: a
// query's nearest train row is the first at the least distance, its second the least
// distance over the rest, a train row's nearest query row the first at its least.
struct HammingScan {
  const uint8_t* query;
  const uint8_t* train;
  int rows_q, rows_t, words;  // rows, 8-byte words per row
  int* best;                  // [rows_q] least distance
  int* second;                // [rows_q] second least distance (INT_MAX: one train row)
  int* best_index;            // [rows_q] train row at `best`
  int* back_best;             // [rows_t] least distance to a query row (null: not wanted)
  int* back_index;            // [rows_t] query row at `back_best`
};

template <int (*Count)(uint64_t)>
inline __attribute__((always_inline)) void ScanHammingWith(const HammingScan& s) {
  if (s.back_best) std::fill(s.back_best, s.back_best + s.rows_t, std::numeric_limits<int>::max());
  const size_t row_bytes = static_cast<size_t>(s.words) * 8;
  std::vector<uint64_t> q(static_cast<size_t>(s.words));
  for (int i = 0; i < s.rows_q; ++i) {
    std::memcpy(q.data(), s.query + static_cast<size_t>(i) * row_bytes, row_bytes);
    int d0 = std::numeric_limits<int>::max(), d1 = d0, i0 = -1;
    for (int j = 0; j < s.rows_t; ++j) {
      const uint8_t* t = s.train + static_cast<size_t>(j) * row_bytes;
      int d = 0;
      for (int w = 0; w < s.words; ++w) {
        uint64_t x;
        std::memcpy(&x, t + w * 8, 8);
        d += Count(q[static_cast<size_t>(w)] ^ x);
      }
      if (d < d1) {
        if (d < d0) {
          d1 = d0;
          d0 = d;
          i0 = j;
        } else {
          d1 = d;
        }
      }
      if (s.back_best && d < s.back_best[j]) {
        s.back_best[j] = d;
        s.back_index[j] = i;
      }
    }
    s.best[i] = d0;
    s.second[i] = d1;
    s.best_index[i] = i0;
  }
}

inline int PortableCount(uint64_t x) { return BitCount64(x); }
void ScanHammingPortable(const HammingScan& s) { ScanHammingWith<PortableCount>(s); }
#if defined(__x86_64__) && defined(__GNUC__)
// The same with the popcnt instruction (not in baseline x86-64), chosen at run time.
__attribute__((target("popcnt"))) inline int HardwareCount(uint64_t x) { return __builtin_popcountll(x); }
__attribute__((target("popcnt"))) void ScanHammingPopcnt(const HammingScan& s) {
  ScanHammingWith<HardwareCount>(s);
}
#endif

void ScanHamming(const HammingScan& s) {
#if defined(__x86_64__) && defined(__GNUC__)
  static const bool popcnt = __builtin_cpu_supports("popcnt");
  if (popcnt) return ScanHammingPopcnt(s);
#endif
  ScanHammingPortable(s);
}

std::vector<cv::DMatch> MatchHammingBruteForce(const cv::Mat& query, const cv::Mat& train,
                                               const MatchOptions& options) {
  const cv::Mat q = query.isContinuous() ? query : query.clone();
  const cv::Mat t = train.isContinuous() ? train : train.clone();
  const size_t nq = static_cast<size_t>(q.rows), nt = static_cast<size_t>(t.rows);
  std::vector<int> best(nq), second(nq), best_index(nq), back_best, back_index;
  if (options.mutual) {
    back_best.resize(nt);
    back_index.assign(nt, -1);
  }
  ScanHamming({q.ptr<uint8_t>(), t.ptr<uint8_t>(), q.rows, t.rows, q.cols / 8, best.data(), second.data(),
               best_index.data(), options.mutual ? back_best.data() : nullptr, back_index.data()});
  std::vector<cv::DMatch> out;
  for (size_t i = 0; i < nq; ++i) {
    const float d0 = static_cast<float>(best[i]);
    if (second[i] != std::numeric_limits<int>::max() && options.ratio < 1.0 &&
        !(d0 < options.ratio * static_cast<float>(second[i])))
      continue;
    const int j = best_index[i];
    if (options.mutual && back_index[static_cast<size_t>(j)] != static_cast<int>(i)) continue;
    out.emplace_back(static_cast<int>(i), j, 0, d0);
  }
  return out;
}

}  // namespace

void HomographyRansacOptions::Check() const {
  CheckOption(method == "magsac" || method == "ransac", "method", "must be magsac or ransac");
  CheckOption(threshold_px > 0.0, "threshold_px", "must be > 0");
  CheckOption(confidence > 0.0 && confidence < 1.0, "confidence", "must be in (0, 1)");
  CheckOption(max_iterations > 0, "max_iterations", "must be > 0");
}

std::vector<cv::DMatch> MatchDescriptors(const cv::Mat& query, const cv::Mat& train,
                                         const MatchOptions& options) {
  options.Check();
  std::vector<cv::DMatch> out;
  if (query.empty() || train.empty()) return out;
  if (options.matcher == "brute_force" && query.type() == CV_8U && train.type() == CV_8U &&
      query.cols == train.cols && query.cols % 8 == 0)
    return MatchHammingBruteForce(query, train, options);
  const cv::Ptr<cv::DescriptorMatcher> matcher = MakeMatcher(options, query.depth());
  std::vector<std::vector<cv::DMatch>> knn;
  matcher->knnMatch(query, train, knn, 2);
  std::vector<int> back;  // Nearest query row of each train row.
  if (options.mutual) {
    std::vector<cv::DMatch> reverse;
    const cv::Ptr<cv::DescriptorMatcher> backward = MakeMatcher(options, query.depth());
    backward->match(train, query, reverse);
    back.assign(train.rows, -1);
    for (const cv::DMatch& m : reverse) back[m.queryIdx] = m.trainIdx;
  }
  for (const auto& candidates : knn) {
    if (candidates.empty()) continue;
    const cv::DMatch& best = candidates[0];
    if (candidates.size() > 1 && options.ratio < 1.0 &&
        !(best.distance < options.ratio * candidates[1].distance))
      continue;
    if (options.mutual && back[best.trainIdx] != best.queryIdx) continue;
    out.push_back(best);
  }
  return out;
}

std::vector<cv::DMatch> RejectByHomography(const std::vector<cv::KeyPoint>& query,
                                           const std::vector<cv::KeyPoint>& train,
                                           const std::vector<cv::DMatch>& matches,
                                           const HomographyRansacOptions& options,
                                           cv::Mat* homography) {
  options.Check();
  if (homography) homography->release();
  std::vector<cv::DMatch> out;
  if (matches.size() < 4) return out;
  std::vector<cv::Point2f> p1, p2;
  p1.reserve(matches.size());
  p2.reserve(matches.size());
  for (const cv::DMatch& m : matches) {
    p1.push_back(query[m.queryIdx].pt);
    p2.push_back(train[m.trainIdx].pt);
  }
  std::vector<uchar> mask;
  const int method = options.method == "magsac" ? cv::USAC_MAGSAC : cv::RANSAC;
  const cv::Mat h = cv::findHomography(p1, p2, method, options.threshold_px, mask,
                                       options.max_iterations, options.confidence);
  if (h.empty()) return out;
  for (size_t i = 0; i < matches.size(); ++i)
    if (mask[i]) out.push_back(matches[i]);
  if (homography) *homography = h;
  return out;
}

namespace {

void MatchedPoints(const std::vector<cv::KeyPoint>& query, const std::vector<cv::KeyPoint>& train,
                   const std::vector<cv::DMatch>& matches, std::vector<cv::Point2f>* p1,
                   std::vector<cv::Point2f>* p2) {
  p1->reserve(matches.size());
  p2->reserve(matches.size());
  for (const cv::DMatch& m : matches) {
    p1->push_back(query[m.queryIdx].pt);
    p2->push_back(train[m.trainIdx].pt);
  }
}

std::vector<cv::DMatch> Masked(const std::vector<cv::DMatch>& matches,
                               const std::vector<uchar>& mask) {
  std::vector<cv::DMatch> out;
  for (size_t i = 0; i < matches.size() && i < mask.size(); ++i)
    if (mask[i]) out.push_back(matches[i]);
  return out;
}

}  // namespace

std::vector<cv::DMatch> RejectByFundamental(const std::vector<cv::KeyPoint>& query,
                                            const std::vector<cv::KeyPoint>& train,
                                            const std::vector<cv::DMatch>& matches,
                                            const EpipolarRansacOptions& options,
                                            cv::Mat* fundamental) {
  options.Check();
  if (fundamental) fundamental->release();
  if (matches.size() < 8) return {};
  std::vector<cv::Point2f> p1, p2;
  MatchedPoints(query, train, matches, &p1, &p2);
  std::vector<uchar> mask;
  const int method = options.method == "magsac" ? static_cast<int>(cv::USAC_MAGSAC)
                                                : static_cast<int>(cv::FM_RANSAC);
  cv::Mat f = cv::findFundamentalMat(p1, p2, method, options.threshold_px, options.confidence,
                                     options.max_iterations, mask);
  // OpenCV may return up to three stacked solutions (7-point case); keep the first.
  if (f.empty() || f.rows < 3) return {};
  if (fundamental) *fundamental = f.rowRange(0, 3).clone();
  return Masked(matches, mask);
}

std::vector<cv::DMatch> RejectByEssential(const std::vector<cv::KeyPoint>& query,
                                          const std::vector<cv::KeyPoint>& train,
                                          const std::vector<cv::DMatch>& matches,
                                          const cv::Matx33d& camera_matrix,
                                          const EpipolarRansacOptions& options,
                                          cv::Mat* essential) {
  options.Check();
  if (essential) essential->release();
  if (matches.size() < 5) return {};
  std::vector<cv::Point2f> p1, p2;
  MatchedPoints(query, train, matches, &p1, &p2);
  std::vector<uchar> mask;
  const int method = options.method == "magsac" ? cv::USAC_MAGSAC : cv::RANSAC;
  cv::Mat e = cv::findEssentialMat(p1, p2, cv::Mat(camera_matrix), method, options.confidence,
                                   options.threshold_px, options.max_iterations, mask);
  if (e.empty() || e.rows < 3) return {};
  if (essential) *essential = e.rowRange(0, 3).clone();
  return Masked(matches, mask);
}

KeypointGrid::KeypointGrid(const std::vector<cv::KeyPoint>& keypoints, float cell_px)
    : keypoints_(&keypoints), cell_(std::max(cell_px, 1.0f)) {
  if (keypoints.empty()) return;
  float x1 = -std::numeric_limits<float>::max(), y1 = x1;
  x0_ = y0_ = std::numeric_limits<float>::max();
  for (const cv::KeyPoint& k : keypoints) {
    x0_ = std::min(x0_, k.pt.x);
    y0_ = std::min(y0_, k.pt.y);
    x1 = std::max(x1, k.pt.x);
    y1 = std::max(y1, k.pt.y);
  }
  cols_ = static_cast<int>((x1 - x0_) / cell_) + 1;
  rows_ = static_cast<int>((y1 - y0_) / cell_) + 1;
  cells_.resize(static_cast<size_t>(cols_) * rows_);
  for (size_t i = 0; i < keypoints.size(); ++i) {
    const int cx = static_cast<int>((keypoints[i].pt.x - x0_) / cell_);
    const int cy = static_cast<int>((keypoints[i].pt.y - y0_) / cell_);
    cells_[static_cast<size_t>(cy) * cols_ + cx].push_back(static_cast<int>(i));
  }
}

void KeypointGrid::Query(const cv::Point2f& c, float r, std::vector<int>* out) const {
  if (cells_.empty() || !(r >= 0) || !std::isfinite(c.x) || !std::isfinite(c.y)) return;
  // Cell ranges clamped in floating point first (a far prediction must not overflow).
  auto cell = [&](float v, float origin, int n) {
    return static_cast<int>(
        std::clamp(std::floor((v - origin) / cell_), -1.0f, static_cast<float>(n)));
  };
  const int cx0 = std::max(0, cell(c.x - r, x0_, cols_)),
            cy0 = std::max(0, cell(c.y - r, y0_, rows_));
  const int cx1 = std::min(cols_ - 1, cell(c.x + r, x0_, cols_));
  const int cy1 = std::min(rows_ - 1, cell(c.y + r, y0_, rows_));
  const float r2 = r * r;
  for (int y = cy0; y <= cy1; ++y)
    for (int x = cx0; x <= cx1; ++x)
      for (int i : cells_[static_cast<size_t>(y) * cols_ + x]) {
        const cv::Point2f d = (*keypoints_)[i].pt - c;
        if (d.dot(d) <= r2) out->push_back(i);
      }
}

std::vector<cv::DMatch> MatchInWindow(const std::vector<cv::KeyPoint>& query_keypoints,
                                      const cv::Mat& query_descriptors,
                                      const std::vector<cv::Point2f>& predicted,
                                      const std::vector<cv::KeyPoint>& train_keypoints,
                                      const cv::Mat& train_descriptors, double radius_px,
                                      const WindowMatchOptions& options) {
  options.Check();
  if (!(radius_px >= 0)) throw InputError("MatchInWindow: radius_px must be >= 0");
  std::vector<cv::DMatch> candidates;
  if (query_descriptors.empty() || train_descriptors.empty()) return candidates;
  if (static_cast<int>(predicted.size()) != query_descriptors.rows)
    throw InputError("MatchInWindow: one predicted position per query descriptor expected");
  if (static_cast<int>(train_keypoints.size()) != train_descriptors.rows)
    throw InputError("MatchInWindow: one train keypoint per train descriptor expected");
  const bool octaves = options.max_octave_difference >= 0;
  if (octaves && static_cast<int>(query_keypoints.size()) != query_descriptors.rows)
    throw InputError("MatchInWindow: the octave check needs the query keypoints");
  CV_Assert(query_descriptors.type() == train_descriptors.type() &&
            query_descriptors.cols == train_descriptors.cols);
  const bool binary = query_descriptors.depth() == CV_8U;
  const int cols = query_descriptors.cols;
  const KeypointGrid grid(train_keypoints, static_cast<float>(std::max(radius_px, 4.0)));
  std::vector<int> near;
  for (int i = 0; i < query_descriptors.rows; ++i) {
    near.clear();
    grid.Query(predicted[i], static_cast<float>(radius_px), &near);
    if (near.empty()) continue;
    double best = std::numeric_limits<double>::max(), second = best;
    int best_j = -1;
    for (int j : near) {
      if (octaves && std::abs(query_keypoints[i].octave - train_keypoints[j].octave) >
                         options.max_octave_difference)
        continue;
      const double d = binary
                           ? cv::hal::normHamming(query_descriptors.ptr<uchar>(i),
                                                  train_descriptors.ptr<uchar>(j), cols)
                           : std::sqrt(cv::hal::normL2Sqr_(query_descriptors.ptr<float>(i),
                                                           train_descriptors.ptr<float>(j), cols));
      if (d < best) {
        second = best;
        best = d;
        best_j = j;
      } else if (d < second) {
        second = d;
      }
    }
    if (best_j < 0 || best > options.max_distance) continue;
    if (options.ratio < 1.0 && second != std::numeric_limits<double>::max() &&
        !(best < options.ratio * second))
      continue;
    candidates.emplace_back(i, best_j, static_cast<float>(best));
  }
  if (!options.unique) return candidates;
  std::map<int, size_t> best_of_train;
  for (size_t k = 0; k < candidates.size(); ++k) {
    auto [it, inserted] = best_of_train.emplace(candidates[k].trainIdx, k);
    if (!inserted && candidates[k].distance < candidates[it->second].distance) it->second = k;
  }
  std::vector<cv::DMatch> out;
  for (size_t k = 0; k < candidates.size(); ++k)
    if (best_of_train[candidates[k].trainIdx] == k) out.push_back(candidates[k]);
  return out;
}

namespace {

bool Map(const cv::Matx33d& h, const cv::Point2f& p, cv::Point2d* q) {
  const cv::Vec3d v = h * cv::Vec3d(p.x, p.y, 1.0);
  if (std::abs(v[2]) < 1e-12) return false;
  *q = {v[0] / v[2], v[1] / v[2]};
  return true;
}

}  // namespace

double HomographyAccuracy(const std::vector<cv::KeyPoint>& query,
                          const std::vector<cv::KeyPoint>& train,
                          const std::vector<cv::DMatch>& matches,
                          const cv::Matx33d& train_from_query, double tolerance_px) {
  if (matches.empty()) return 0.0;
  int good = 0;
  for (const cv::DMatch& m : matches) {
    cv::Point2d q;
    if (!Map(train_from_query, query[m.queryIdx].pt, &q)) continue;
    const cv::Point2d d = q - cv::Point2d(train[m.trainIdx].pt);
    if (d.dot(d) <= tolerance_px * tolerance_px) ++good;
  }
  return static_cast<double>(good) / matches.size();
}

double HomographyRepeatability(const std::vector<cv::KeyPoint>& query,
                               const std::vector<cv::KeyPoint>& train, cv::Size train_size,
                               const cv::Matx33d& train_from_query, double tolerance_px) {
  int inside = 0, repeated = 0;
  const double tol2 = tolerance_px * tolerance_px;
  for (const cv::KeyPoint& kp : query) {
    cv::Point2d q;
    if (!Map(train_from_query, kp.pt, &q)) continue;
    if (q.x < 0 || q.y < 0 || q.x >= train_size.width || q.y >= train_size.height) continue;
    ++inside;
    for (const cv::KeyPoint& t : train) {
      const cv::Point2d d = q - cv::Point2d(t.pt);
      if (d.dot(d) <= tol2) {
        ++repeated;
        break;
      }
    }
  }
  return inside > 0 ? static_cast<double>(repeated) / inside : 0.0;
}

}  // namespace inspectmap
