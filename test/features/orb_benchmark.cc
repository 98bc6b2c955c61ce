// Homogenised ORB (1000 features, 8 levels) and plain OpenCV ORB on a 752x480 EuRoC
// image, one thread (issue 5: target <= 10 ms per image for ours).
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <opencv2/features2d.hpp>

#include "features/orb_extractor.h"
#include "euroc_image.h"

namespace inspectmap {
namespace {

void BM_HomogenisedOrb1000(benchmark::State& state) {
  const cv::Mat img = BenchmarkImage(state);
  if (img.empty()) return;
  OrbExtractor ex{OrbExtractorOptions{}};
  size_t n = 0;
  for (auto _ : state) {
    FeatureSet f = ex.Extract(img);
    n = f.keypoints.size();
    benchmark::DoNotOptimize(f);
  }
  state.counters["keypoints"] = static_cast<double>(n);
}
BENCHMARK(BM_HomogenisedOrb1000)->Unit(benchmark::kMillisecond);

// Its stages: detection with distribution and orientation only (Detect), and
// descriptors of a fixed keypoint set (cv::ORB::compute, which builds its own
// smoothed pyramid).
void BM_HomogenisedOrb1000DetectOnly(benchmark::State& state) {
  const cv::Mat img = BenchmarkImage(state);
  if (img.empty()) return;
  OrbExtractor ex{OrbExtractorOptions{}};
  size_t n = 0;
  for (auto _ : state) {
    std::vector<cv::KeyPoint> k = ex.Detect(img);
    n = k.size();
    benchmark::DoNotOptimize(k);
  }
  state.counters["keypoints"] = static_cast<double>(n);
}
BENCHMARK(BM_HomogenisedOrb1000DetectOnly)->Unit(benchmark::kMillisecond);

void BM_OpenCvOrbDescribe1000(benchmark::State& state) {
  const cv::Mat img = BenchmarkImage(state);
  if (img.empty()) return;
  cv::Ptr<cv::ORB> orb = cv::ORB::create(1000);
  std::vector<cv::KeyPoint> detected;
  orb->detect(img, detected);
  for (auto _ : state) {
    std::vector<cv::KeyPoint> kps = detected;
    cv::Mat desc;
    orb->compute(img, kps, desc);
    benchmark::DoNotOptimize(desc);
  }
}
BENCHMARK(BM_OpenCvOrbDescribe1000)->Unit(benchmark::kMillisecond);

void BM_PlainOpenCvOrb1000(benchmark::State& state) {
  const cv::Mat img = BenchmarkImage(state);
  if (img.empty()) return;
  cv::Ptr<cv::ORB> orb = cv::ORB::create(1000);
  size_t n = 0;
  for (auto _ : state) {
    std::vector<cv::KeyPoint> kps;
    cv::Mat desc;
    orb->detectAndCompute(img, cv::noArray(), kps, desc);
    n = kps.size();
    benchmark::DoNotOptimize(desc);
  }
  state.counters["keypoints"] = static_cast<double>(n);
}
BENCHMARK(BM_PlainOpenCvOrb1000)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace inspectmap
