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

// KITTI-like by default; EuRoC-like (752x480, fx 458, 600 free keypoints) with `euroc`.
Scene MakeScene(bool euroc = false) {
  Scene s;
  std::mt19937 rng(3);
  const double fx = euroc ? 458 : 718, half_w = euroc ? 376 : 620, half_h = euroc ? 240 : 188;
  std::uniform_real_distribution<double> ux(-half_w / fx, half_w / fx), uy(-half_h / fx, half_h / fx);
  for (int q = 0; q < (euroc ? 600 : 1500); ++q) {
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
  const Scene s = MakeScene(state.range(0) == 1);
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
BENCHMARK(BM_EpipolarGridNear)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_EpipolarBruteForce(benchmark::State& state) {
  const Scene s = MakeScene(state.range(0) == 1);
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
BENCHMARK(BM_EpipolarBruteForce)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace inspectmap::slam
