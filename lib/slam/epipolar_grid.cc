// Epipolar candidate bands (see epipolar_grid.h).
#include "slam/epipolar_grid.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace inspectmap::slam {
namespace {

constexpr double kBandDivisor = 40;  // sqrt(n / this) bands (at most 64)
constexpr int kPointsPerBin = 4;  // about this many points a bin along a band (at most 256 bins)

}  // namespace

EpipolarGrid::EpipolarGrid(const std::vector<double>& x, const std::vector<double>& y,
                           const std::vector<double>& bound2) {
  n_ = x.size();
  if (n_ == 0) return;
  for (size_t q = 0; q < n_; ++q) max_bound_ = std::max(max_bound_, std::sqrt(bound2[q]));
  Fill(y, x, x, y, bound2, &rows_);
  Fill(x, y, x, y, bound2, &cols_);
}

void EpipolarGrid::Fill(const std::vector<double>& w, const std::vector<double>& s, const std::vector<double>& x,
                        const std::vector<double>& y, const std::vector<double>& bound2, Bands* b) const {
  const auto [w_min, w_max] = std::minmax_element(w.begin(), w.end());
  b->count = std::clamp(static_cast<int>(std::lround(std::sqrt(n_ / kBandDivisor))), 1, 64);
  b->w0 = *w_min;
  b->height = std::max((*w_max - *w_min) / b->count * (1 + 1e-12), 1e-12);
  std::vector<int> band_of(n_);
  for (size_t q = 0; q < n_; ++q)
    band_of[q] = std::min(b->count - 1, static_cast<int>((w[q] - b->w0) / b->height));
  // Points by band, then along the band (ties by index: deterministic).
  std::vector<int> order(n_);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int i, int j) {
    const size_t a = static_cast<size_t>(i), c = static_cast<size_t>(j);
    if (band_of[a] != band_of[c]) return band_of[a] < band_of[c];
    if (s[a] != s[c]) return s[a] < s[c];
    return i < j;
  });
  b->start.assign(static_cast<size_t>(b->count) + 1, 0);
  for (size_t q = 0; q < n_; ++q) ++b->start[static_cast<size_t>(band_of[q]) + 1];
  for (size_t k = 1; k < b->start.size(); ++k) b->start[k] += b->start[k - 1];
  b->s.resize(n_);
  b->x.resize(n_);
  b->y.resize(n_);
  b->bound2.resize(n_);
  b->index.resize(n_);
  for (size_t k = 0; k < n_; ++k) {
    const size_t q = static_cast<size_t>(order[k]);
    b->s[k] = s[q];
    b->x[k] = x[q];
    b->y[k] = y[q];
    b->bound2[k] = bound2[q];
    b->index[k] = static_cast<int>(q);
  }
  const auto [s_min, s_max] = std::minmax_element(s.begin(), s.end());
  b->bins = std::clamp(static_cast<int>(n_) / (b->count * kPointsPerBin), 1, 256);
  b->s0 = *s_min;
  b->bin_len = std::max((*s_max - *s_min) / b->bins * (1 + 1e-12), 1e-12);
  const size_t stride = static_cast<size_t>(b->bins) + 1;
  b->bin_start.assign(static_cast<size_t>(b->count) * stride, 0);
  for (int k = 0; k < b->count; ++k) {
    int* starts = b->bin_start.data() + static_cast<size_t>(k) * stride;
    int i = b->start[static_cast<size_t>(k)];
    const int end = b->start[static_cast<size_t>(k) + 1];
    for (int bin = 0; bin < b->bins; ++bin) {
      const double edge = b->s0 + bin * b->bin_len;  // first point with s >= edge (s0 is the least s)
      while (i < end && b->s[static_cast<size_t>(i)] < edge) ++i;
      starts[bin] = i;
    }
    starts[b->bins] = end;
  }
}

void EpipolarGrid::Near(double a, double b, double c, std::vector<int>* out) const {
  out->clear();
  if (n_ == 0) return;
  const double n2 = std::max(1e-24, a * a + b * b);
  const bool steep = std::abs(a) >= std::abs(b);  // x as a function of y: bands of y
  const Bands& B = steep ? rows_ : cols_;
  auto test = [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      const double e = a * B.x[i] + b * B.y[i] + c;
      if (e * e <= B.bound2[i] * n2) out->push_back(B.index[i]);
    }
  };
  const double norm = std::sqrt(a * a + b * b);
  if (!(norm > 0) || !std::isfinite(c)) {
    // A degenerate line (k1's ray through k2's centre): the exact test decides alone.
    test(0, n_);
    return;
  }
  // On band [wa, wb] the line is at s = (-c - v w) / u; points within max_bound_ of it
  // (plus a margin) lie within t / |u| of that stretch along s.
  const double u = steep ? a : b, v = steep ? b : a;  // u s + v w + c = 0
  const double ds = (max_bound_ * norm * (1 + 1e-9) + 1e-12) / std::abs(u);
  for (int k = 0; k < B.count; ++k) {
    const size_t begin = static_cast<size_t>(B.start[static_cast<size_t>(k)]);
    const size_t end = static_cast<size_t>(B.start[static_cast<size_t>(k) + 1]);
    if (begin == end) continue;
    const double wa = B.w0 + k * B.height, wb = wa + B.height;
    const double s1 = (-c - v * wa) / u, s2 = (-c - v * wb) / u;
    const double lo = std::min(s1, s2) - ds, hi = std::max(s1, s2) + ds;
    // The bins that overlap [lo, hi] (all points of a bin are tested; the test is exact).
    const double f_lo = (lo - B.s0) / B.bin_len, f_hi = (hi - B.s0) / B.bin_len;
    if (!(f_hi >= 0) || !(f_lo < B.bins)) continue;
    const int b_lo = f_lo > 0 ? static_cast<int>(f_lo) : 0;
    const int b_hi = f_hi < B.bins - 1 ? static_cast<int>(f_hi) : B.bins - 1;
    const int* starts = B.bin_start.data() + static_cast<size_t>(k) * (static_cast<size_t>(B.bins) + 1);
    test(static_cast<size_t>(starts[b_lo]), static_cast<size_t>(starts[b_hi + 1]));
  }
}

}  // namespace inspectmap::slam
