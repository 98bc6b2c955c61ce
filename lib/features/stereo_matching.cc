// Stereo matching of ORB keypoints on a rectified pair (see stereo_matching.h).
#include "features/stereo_matching.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <opencv2/core/hal/intrin.hpp>

#include "util/bit_count.h"
#include "util/error.h"

namespace inspectmap {

void StereoMatchOptions::Check() const {
  CheckOption(max_hamming >= 0 && max_hamming <= 8 * 256, "max_hamming", "must be in 0..2048");
  CheckOption(std::isfinite(row_tolerance_px) && row_tolerance_px >= 0.0, "row_tolerance_px",
              "must be >= 0");
  CheckOption(max_octave_difference >= 0 && max_octave_difference <= 64, "max_octave_difference",
              "must be in 0..64");
  CheckOption(std::isfinite(min_disparity_px) && min_disparity_px >= 0.0, "min_disparity_px",
              "must be >= 0");
  CheckOption(std::isfinite(max_disparity_px) &&
                  (max_disparity_px == 0.0 || max_disparity_px >= min_disparity_px),
              "max_disparity_px", "must be 0 (no limit) or >= min_disparity_px");
  CheckOption(scale_factor > 1.0 && scale_factor <= 4.0, "scale_factor", "must be in (1, 4]");
  // A row of SAD terms (up to 510 each) must fit the 16-bit row sums (side <= 64).
  CheckOption(patch_half_px >= 1 && patch_half_px <= 20, "patch_half_px", "must be in 1..20");
  CheckOption(search_half_px >= 1 && search_half_px <= 64, "search_half_px", "must be in 1..64");
  CheckOption(subpixel_fit == "equiangular" || subpixel_fit == "parabola", "subpixel_fit",
              "must be equiangular or parabola");
  CheckOption(std::isfinite(sad_outlier_factor) && sad_outlier_factor >= 0.0, "sad_outlier_factor",
              "must be >= 0 (0 = off)");
}

namespace {

constexpr int kMaxOctave = 63;
constexpr float kMinStoredDisparity = 0.01f;  // [px], as ORB-SLAM

// The right keypoints listed under every row of their band, one list per (row,
// octave), each sorted by u (compressed: list (row, o) holds the entries
// start[row * levels + o] .. start[row * levels + o + 1]); u and v are copied next to
// the index so that the scan touches only these arrays.
struct RowBuckets {
  int levels = 1;
  std::vector<int> start;
  std::vector<int> index;
  std::vector<float> u, v;
};

RowBuckets BucketByRow(const std::vector<cv::KeyPoint>& right, int first_row, int rows,
                       const std::vector<float>& band) {
  RowBuckets b;
  std::vector<std::pair<float, int>> order;  // (u, index): ties by index
  order.reserve(right.size());
  for (int j = 0; j < static_cast<int>(right.size()); ++j) {
    if (!std::isfinite(right[j].pt.x) || !std::isfinite(right[j].pt.y)) continue;
    order.emplace_back(right[j].pt.x, j);
    b.levels = std::max(b.levels, right[j].octave + 1);
  }
  std::sort(order.begin(), order.end());
  b.start.assign(static_cast<size_t>(rows) * b.levels + 1, 0);
  // Band of j: rows floor(v - r) .. floor(v + r), the rows floor(v_l) of every v_l
  // with |v_l - v| <= r; the exact test follows in the matching loop.
  std::vector<int> lo(order.size()), hi(order.size());
  for (size_t k = 0; k < order.size(); ++k) {
    const cv::KeyPoint& kp = right[order[k].second];
    const double r = band[kp.octave];
    // In double and clamped before the conversion (the band may be huge).
    lo[k] = static_cast<int>(
        std::clamp(std::floor(static_cast<double>(kp.pt.y) - r) - first_row, 0.0, 1.0 * rows));
    hi[k] = static_cast<int>(
        std::clamp(std::floor(static_cast<double>(kp.pt.y) + r) - first_row, -1.0, rows - 1.0));
    for (int row = lo[k]; row <= hi[k]; ++row) ++b.start[row * b.levels + kp.octave + 1];
  }
  for (size_t e = 1; e < b.start.size(); ++e) b.start[e] += b.start[e - 1];
  const int total = b.start.back();
  b.index.resize(total);
  b.u.resize(total);
  b.v.resize(total);
  std::vector<int> fill(b.start.begin(), b.start.end() - 1);
  for (size_t k = 0; k < order.size(); ++k) {
    const int j = order[k].second;
    for (int row = lo[k]; row <= hi[k]; ++row) {
      const int e = fill[row * b.levels + right[j].octave]++;
      b.index[e] = j;
      b.u[e] = right[j].pt.x;
      b.v[e] = right[j].pt.y;
    }
  }
  return b;
}

struct Refined {
  float disparity;  // [px]
  float sad;        // zero-mean SAD per sample [grey levels]
};

// Zero-mean SAD search along the row at level 0 with a strided window (see the
// header); false if the match is to be dropped. The search shifts are the vector
// lanes: for every patch sample, the right pixels of all shifts are contiguous in the
// copied strip. Integer arithmetic: 16-bit terms scaled by a power of two, per-row sums
// in 16 bits, totals in 32 bits. Keeps its buffers between calls.
class PatchRefiner {
 public:
  static constexpr int kBlock = 16;  // lanes per block of shifts

  explicit PatchRefiner(const StereoMatchOptions& o)
      : w_(o.patch_half_px),
        side_(2 * o.patch_half_px + 1),
        n_(side_ * side_),
        parabola_(o.subpixel_fit == "parabola") {
    // |term| <= 2^shift * 510 must fit int16 and side terms a uint16 row sum.
    while ((1 << (shift_ + 1)) * 510 <= 32767 && side_ * (1 << (shift_ + 1)) * 510 <= 65535)
      ++shift_;
  }

  // `step`: pixels between patch samples; `search`: largest shift [px].
  bool Refine(const cv::Mat& L, const cv::Mat& R, int step, int search, float u_left, float v_left,
              float u_right, Refined* out) {
    const int xl = cvRound(u_left), yl = cvRound(v_left), xr0 = cvRound(u_right);
    const int half = w_ * step;
    if (yl - half < 0 || yl + half >= L.rows || xl - half < 0 || xl + half >= L.cols) return false;
    const int x_strip = xr0 - half - search;
    const int width = 2 * (half + search) + 1;
    if (x_strip < 0 || x_strip + width > R.cols) return false;
    const int lanes = 2 * search + 1;
    const int padded = (lanes + kBlock - 1) / kBlock * kBlock;
    const int row_len = width + kBlock;  // covers (side - 1) step + padded

    // Left samples and their sum; the right strip, zero-padded, scaled to 16 bits, and
    // its column sums.
    left_.resize(n_);
    strip_.assign(static_cast<size_t>(side_) * row_len, 0);
    colsum_.assign(row_len, 0);
    int sum_left = 0;
    for (int r = 0; r < side_; ++r) {
      const int y = yl - half + r * step;
      const uchar* pl = L.ptr<uchar>(y) + (xl - half);
      for (int c = 0; c < side_; ++c) {
        left_[r * side_ + c] = static_cast<int16_t>(pl[c * step] << shift_);
        sum_left += pl[c * step];
      }
      const uchar* pr = R.ptr<uchar>(y) + x_strip;
      int16_t* ps = strip_.data() + static_cast<size_t>(r) * row_len;
      for (int x = 0; x < width; ++x) {
        colsum_[x] += pr[x];
        ps[x] = static_cast<int16_t>(pr[x] << shift_);
      }
    }
    // Right window sum per shift, then the fixed-point mean difference per shift,
    // 2^shift (sum_left - sum_right) / n rounded half away from zero.
    sum_right_.assign(padded, 0);
    for (int c = 0; c < side_; ++c) {
      const int* col = colsum_.data() + c * step;
      for (int k = 0; k < padded; ++k) sum_right_[k] += col[k];
    }
    delta_.resize(padded);
    const float inv_n = 1.0f / n_;
    for (int k = 0; k < padded; ++k) {
      const float mean = static_cast<float>((sum_left - sum_right_[k]) << shift_) * inv_n;
      delta_[k] = static_cast<int16_t>(mean + (mean >= 0 ? 0.5f : -0.5f));
    }
    cost_.resize(padded);
    for (int b = 0; b < padded; b += kBlock) SumBlock(step, row_len, b);
    int best = 0;
    for (int k = 1; k < lanes; ++k)
      if (cost_[k] < cost_[best]) best = k;
    if (best == 0 || best == lanes - 1) return false;
    const double c1 = cost_[best - 1], c2 = cost_[best], c3 = cost_[best + 1];
    const double den = parabola_ ? 2.0 * (c1 + c3 - 2.0 * c2) : 2.0 * (std::max(c1, c3) - c2);
    if (!(den > 0.0)) return false;
    const double delta = (c1 - c3) / den;
    if (std::abs(delta) > 1.0) return false;
    const double x_right = xr0 + (best - search) + delta;
    out->disparity = static_cast<float>(xl - x_right);
    out->sad = static_cast<float>(c2 / (static_cast<double>(n_) * (1 << shift_)));
    return true;
  }

 private:
  // cost_[b .. b + 16): the SAD (scaled) of the 16 shifts from b, exact in integers.
  // OpenCV's universal intrinsics (two vectors of 8 x 16 bits) where available; the
  // scalar loop gives the same numbers.
  void SumBlock(int step, int row_len, int b) {
#if CV_SIMD128
    const cv::v_int16x8 d0 = cv::v_load(delta_.data() + b), d1 = cv::v_load(delta_.data() + b + 8);
    cv::v_uint32x4 t0 = cv::v_setzero_u32(), t1 = t0, t2 = t0, t3 = t0;
    for (int r = 0; r < side_; ++r) {
      cv::v_uint16x8 acc0 = cv::v_setzero_u16(), acc1 = acc0;
      const int16_t* ps = strip_.data() + static_cast<size_t>(r) * row_len + b;
      const int16_t* pl = left_.data() + r * side_;
      for (int c = 0; c < side_; ++c) {
        const cv::v_int16x8 a = cv::v_setall_s16(pl[c]);
        const int16_t* q = ps + c * step;
        // Sums stay below 2^16 (shift_), so the saturating adds are exact.
        acc0 = acc0 + cv::v_absdiff(a - d0, cv::v_load(q));
        acc1 = acc1 + cv::v_absdiff(a - d1, cv::v_load(q + 8));
      }
      cv::v_uint32x4 lo, hi;
      cv::v_expand(acc0, lo, hi);
      t0 = t0 + lo;
      t1 = t1 + hi;
      cv::v_expand(acc1, lo, hi);
      t2 = t2 + lo;
      t3 = t3 + hi;
    }
    uint32_t* out = cost_.data() + b;
    cv::v_store(out, t0);
    cv::v_store(out + 4, t1);
    cv::v_store(out + 8, t2);
    cv::v_store(out + 12, t3);
#else
    uint32_t total[kBlock] = {};
    for (int r = 0; r < side_; ++r) {
      uint16_t acc[kBlock] = {};
      const int16_t* ps = strip_.data() + static_cast<size_t>(r) * row_len + b;
      const int16_t* pl = left_.data() + r * side_;
      for (int c = 0; c < side_; ++c) {
        const int16_t* q = ps + c * step;
        for (int k = 0; k < kBlock; ++k) {
          const int z = pl[c] - delta_[b + k] - q[k];
          acc[k] = static_cast<uint16_t>(acc[k] + (z < 0 ? -z : z));
        }
      }
      for (int k = 0; k < kBlock; ++k) total[k] += acc[k];
    }
    std::copy(total, total + kBlock, cost_.begin() + b);
#endif
  }

  int w_, side_, n_;
  bool parabola_;
  int shift_ = 0;  // the terms are scaled by 2^shift_
  std::vector<int16_t> left_;
  std::vector<int16_t> strip_;
  std::vector<int> colsum_;
  std::vector<int> sum_right_;
  std::vector<int16_t> delta_;
  std::vector<uint32_t> cost_;
};

void CheckInput(const std::vector<cv::KeyPoint>& keypoints, const cv::Mat& descriptors,
                const char* side) {
  if (static_cast<int>(keypoints.size()) != descriptors.rows)
    throw InputError(std::string("MatchStereo: one ") + side +
                     " descriptor row per keypoint expected");
  if (descriptors.depth() != CV_8U || descriptors.channels() != 1)
    throw InputError(std::string("MatchStereo: ") + side + " descriptors must be CV_8U");
  for (const cv::KeyPoint& kp : keypoints)
    if (kp.octave < 0 || kp.octave > kMaxOctave)
      throw InputError(std::string("MatchStereo: ") + side + " keypoint octave " +
                       std::to_string(kp.octave) + " outside 0..63");
}

}  // namespace

StereoMatches MatchStereo(const std::vector<cv::KeyPoint>& left, const cv::Mat& left_descriptors,
                          const std::vector<cv::KeyPoint>& right, const cv::Mat& right_descriptors,
                          const cv::Mat& left_grey, const cv::Mat& right_grey,
                          const StereoMatchOptions& options) {
  options.Check();
  StereoMatches out;
  const int n_left = static_cast<int>(left.size());
  out.u_right.assign(n_left, -1.0f);
  out.disparity.assign(n_left, -1.0f);
  out.right_index.assign(n_left, -1);
  out.sad.assign(n_left, -1.0f);
  if (left.empty()) return out;
  CheckInput(left, left_descriptors, "left");
  if (right.empty()) return out;
  CheckInput(right, right_descriptors, "right");
  if (left_descriptors.cols != right_descriptors.cols)
    throw InputError("MatchStereo: left and right descriptors differ in width");
  if (options.subpixel) {
    if (left_grey.empty() || left_grey.type() != CV_8UC1 || right_grey.type() != CV_8UC1 ||
        left_grey.size() != right_grey.size())
      throw InputError("MatchStereo: sub-pixel refinement needs two CV_8UC1 images of one size");
  }

  // Row band half-width per octave [px at level 0]. Octave factors are capped (absurd
  // octaves then simply find nothing).
  auto octave_scale = [&](int o) { return std::min(std::pow(options.scale_factor, o), 1e4); };
  std::vector<float> band(kMaxOctave + 1);
  for (int o = 0; o <= kMaxOctave; ++o)
    band[o] = static_cast<float>(options.row_tolerance_px * octave_scale(o));

  // Rows spanned by the left keypoints.
  float v_min = std::numeric_limits<float>::max(), v_max = std::numeric_limits<float>::lowest();
  for (const cv::KeyPoint& kp : left) {
    if (!std::isfinite(kp.pt.x) || !std::isfinite(kp.pt.y)) continue;
    v_min = std::min(v_min, kp.pt.y);
    v_max = std::max(v_max, kp.pt.y);
  }
  if (v_min > v_max) return out;
  const int first_row = static_cast<int>(std::floor(v_min));
  const int rows = static_cast<int>(std::floor(v_max)) - first_row + 1;
  const RowBuckets buckets = BucketByRow(right, first_row, rows, band);

  const float min_d = static_cast<float>(options.min_disparity_px);
  const float max_d = options.max_disparity_px > 0 ? static_cast<float>(options.max_disparity_px)
                                                   : std::numeric_limits<float>::max();
  const int bytes = left_descriptors.cols;

  // Descriptor matching along the row band.
  for (int i = 0; i < n_left; ++i) {
    const cv::KeyPoint& kl = left[i];
    if (!std::isfinite(kl.pt.x) || !std::isfinite(kl.pt.y)) continue;
    const int row = static_cast<int>(std::floor(kl.pt.y)) - first_row;
    const float u_lo = kl.pt.x - max_d, u_hi = kl.pt.x - min_d;
    const uchar* dl = left_descriptors.ptr<uchar>(i);
    int best = std::numeric_limits<int>::max(), best_j = -1;
    const int o_lo = std::max(0, kl.octave - options.max_octave_difference);
    const int o_hi = std::min(buckets.levels - 1, kl.octave + options.max_octave_difference);
    for (int o = o_lo; o <= o_hi; ++o) {
      const int list = row * buckets.levels + o;
      const int end = buckets.start[list + 1];
      const auto first = buckets.u.begin();
      for (int k = static_cast<int>(
               std::lower_bound(first + buckets.start[list], first + end, u_lo) - first);
           k < end && buckets.u[k] <= u_hi; ++k) {
        if (std::abs(buckets.v[k] - kl.pt.y) > band[o]) continue;
        const int j = buckets.index[k];
        const int d = HammingBytes(dl, right_descriptors.ptr<uchar>(j), bytes);
        // Ties: the smaller u, then the smaller index (octaves are scanned in order).
        if (d < best || (d == best && (right[j].pt.x < right[best_j].pt.x ||
                                       (right[j].pt.x == right[best_j].pt.x && j < best_j)))) {
          best = d;
          best_j = j;
        }
      }
    }
    if (best_j < 0 || best > options.max_hamming) continue;
    out.right_index[i] = best_j;
    out.disparity[i] = std::max(kl.pt.x - right[best_j].pt.x, kMinStoredDisparity);
    out.u_right[i] = kl.pt.x - out.disparity[i];
  }

  auto drop = [&](int i) {
    out.right_index[i] = -1;
    out.u_right[i] = -1.0f;
    out.disparity[i] = -1.0f;
    out.sad[i] = -1.0f;
  };

  if (options.subpixel) {
    // Sample step and search half-range at level 0 per octave.
    std::vector<int> step(kMaxOctave + 1), search(kMaxOctave + 1);
    for (int o = 0; o <= kMaxOctave; ++o) {
      const double s = octave_scale(o);
      step[o] = std::max(1, static_cast<int>(std::lround(s)));
      search[o] = std::max(1, static_cast<int>(std::lround(options.search_half_px * s)));
    }
    PatchRefiner refiner(options);
    std::vector<float> sads;
    for (int i = 0; i < n_left; ++i) {
      if (out.right_index[i] < 0) continue;
      const cv::KeyPoint& kl = left[i];
      Refined r;
      if (!refiner.Refine(left_grey, right_grey, step[kl.octave], search[kl.octave], kl.pt.x,
                          kl.pt.y, right[out.right_index[i]].pt.x, &r) ||
          r.disparity < min_d || r.disparity > max_d) {
        drop(i);
        continue;
      }
      const float d = std::max(r.disparity, kMinStoredDisparity);
      out.disparity[i] = d;
      out.u_right[i] = kl.pt.x - d;
      out.sad[i] = r.sad;
      sads.push_back(r.sad);
    }
    if (options.sad_outlier_factor > 0 && !sads.empty()) {
      auto mid = sads.begin() + sads.size() / 2;
      std::nth_element(sads.begin(), mid, sads.end());
      const float limit = static_cast<float>(options.sad_outlier_factor * *mid);
      for (int i = 0; i < n_left; ++i)
        if (out.right_index[i] >= 0 && out.sad[i] > limit) drop(i);
    }
  }

  for (int i = 0; i < n_left; ++i)
    if (out.right_index[i] >= 0) ++out.matched;
  return out;
}

}  // namespace inspectmap
