// Summary statistics of timing and error samples for run summaries (summary.json) and
// thresholds: the mean and a nearest-rank percentile.
#pragma once

#include <algorithm>
#include <vector>

namespace inspectmap {

// Arithmetic mean; 0 for no samples.
inline double Mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

// The sample at rank round(q (n - 1)) of the sorted samples (q in [0, 1]); 0 for no
// samples. q = 0.5 is the upper of the two middle samples for an even count.
inline double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size() - 1) + 0.5))];
}

}  // namespace inspectmap
