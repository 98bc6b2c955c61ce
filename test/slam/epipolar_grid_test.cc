// EpipolarGrid returns exactly the brute-force candidate set.
#include "slam/epipolar_grid.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace inspectmap::slam {
namespace {

std::vector<int> BruteForce(const std::vector<double>& x, const std::vector<double>& y,
                            const std::vector<double>& bound2, double a, double b, double c) {
  std::vector<int> out;
  for (size_t q = 0; q < x.size(); ++q) {
    const double e = a * x[q] + b * y[q] + c;
    if (e * e <= bound2[q] * std::max(1e-24, a * a + b * b)) out.push_back(static_cast<int>(q));
  }
  return out;
}

TEST(EpipolarGrid, SameCandidatesAsBruteForceForLinesOfEverySlope) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(-0.6, 0.6), uy(-0.4, 0.4), angle(0, M_PI), off(-0.8, 0.8);
  std::vector<double> x, y, bound2;
  for (int q = 0; q < 1500; ++q) {
    x.push_back(ux(rng));
    y.push_back(uy(rng));
    const double sigma = std::pow(1.2, q % 8) / 450.0;  // one px at level 0, fx 450
    bound2.push_back(3.84 * sigma * sigma);
  }
  const EpipolarGrid grid(x, y, bound2);
  ASSERT_EQ(grid.size(), x.size());
  std::vector<int> near;
  size_t total = 0;
  for (int k = 0; k < 3000; ++k) {
    const double th = angle(rng), scale = std::exp(off(rng) * 5);
    double a = std::cos(th) * scale, b = std::sin(th) * scale;
    if (k % 100 == 0) a = 0;  // exactly horizontal
    if (k % 100 == 1) b = 0;  // exactly vertical
    const double c = -(a * ux(rng) + b * uy(rng)) + off(rng) * 0.01 * scale;
    grid.Near(a, b, c, &near);
    std::sort(near.begin(), near.end());
    ASSERT_EQ(near, BruteForce(x, y, bound2, a, b, c)) << "line " << k << ": " << a << " " << b << " " << c;
    total += near.size();
  }
  EXPECT_GT(total, 3000u);  // the lines pass through the points, so candidates exist
  // Degenerate lines: zero normal (every point or none), far away (none).
  grid.Near(0, 0, 0, &near);
  std::sort(near.begin(), near.end());
  EXPECT_EQ(near, BruteForce(x, y, bound2, 0, 0, 0));
  grid.Near(1, 0, 1e6, &near);
  EXPECT_TRUE(near.empty());
  grid.Near(1e-300, 1, 0.1, &near);
  std::sort(near.begin(), near.end());
  EXPECT_EQ(near, BruteForce(x, y, bound2, 1e-300, 1, 0.1));
}

TEST(EpipolarGrid, EmptyAndSinglePointGrids) {
  const EpipolarGrid empty({}, {}, {});
  std::vector<int> near{1, 2};
  empty.Near(1, 1, 0, &near);
  EXPECT_TRUE(near.empty());
  const EpipolarGrid one({0.1}, {0.2}, {1e-6});
  one.Near(1, 0, -0.1, &near);
  EXPECT_EQ(near, std::vector<int>{0});
  one.Near(1, 0, -0.2, &near);
  EXPECT_TRUE(near.empty());
}

}  // namespace
}  // namespace inspectmap::slam
