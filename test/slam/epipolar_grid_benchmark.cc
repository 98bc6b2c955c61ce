// The triangulation's epipolar candidate search on a KITTI-like keyframe pair (1500
// free keypoints over 1241x376 px, fx 718, bounds by octave; lines through an epipole
// near the image centre, as in forward motion): the grid against testing every point.
#include <benchmark/benchmark.h>

#include <cmath>
#include <array>
#include <random>
#include <vector>

#include "slam/epipolar_grid.h"

namespace inspectmap::slam {
namespace {

struct Scene {
  std::vector<double> x, y, bound2;
  std::vector<std::array<double, 3>> lines;
};

Scene MakeScene() {
  Scene s;
  std::mt19937 rng(3);
  const double fx = 718;
  std::uniform_real_distribution<double> ux(-620 / fx, 620 / fx), uy(-188 / fx, 188 / fx);
  for (int q = 0; q < 1500; ++q) {
    s.x.push_back(ux(rng));
    s.y.push_back(uy(rng));
    const double sigma = std::pow(1.2, q % 8) / fx;
    s.bound2.push_back(3.84 * sigma * sigma);
  }
  const double ex = 10 / fx, ey = -5 / fx;  // the epipole
  for (int k = 0; k < 1000; ++k) {
    const double px = ux(rng), py = uy(rng);  // the line through the epipole and (px, py)
    const double a = py - ey, b = ex - px;
    s.lines.push_back({a, b, -(a * ex + b * ey)});
  }
  return s;
}

void BM_EpipolarGridNear(benchmark::State& state) {
  const Scene s = MakeScene();
  const EpipolarGrid grid(s.x, s.y, s.bound2);
  std::vector<int> near;
  size_t found = 0;
  for (auto _ : state) {
    found = 0;
    for (const auto& l : s.lines) {
      grid.Near(l[0], l[1], l[2], &near);
      found += near.size();
    }
    benchmark::DoNotOptimize(found);
  }
  state.counters["candidates_per_line"] = static_cast<double>(found) / s.lines.size();
}
BENCHMARK(BM_EpipolarGridNear)->Unit(benchmark::kMicrosecond);

void BM_EpipolarBruteForce(benchmark::State& state) {
  const Scene s = MakeScene();
  std::vector<int> near;
  size_t found = 0;
  for (auto _ : state) {
    found = 0;
    for (const auto& l : s.lines) {
      near.clear();
      const double n2 = std::max(1e-24, l[0] * l[0] + l[1] * l[1]);
      for (size_t q = 0; q < s.x.size(); ++q) {
        const double e = l[0] * s.x[q] + l[1] * s.y[q] + l[2];
        if (e * e <= s.bound2[q] * n2) near.push_back(static_cast<int>(q));
      }
      found += near.size();
    }
    benchmark::DoNotOptimize(found);
  }
  state.counters["candidates_per_line"] = static_cast<double>(found) / s.lines.size();
}
BENCHMARK(BM_EpipolarBruteForce)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace inspectmap::slam
