// Line segments on a 752x480 EuRoC frame, one thread (issue 5: LSD + LBD in at most
// 15 ms): detection + merging + filtering + LBD for each detector, LBD alone, and
// OpenCV's LSD alone at the scales it can run at.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "features/line_detector.h"
#include "euroc_image.h"

namespace inspectmap {
namespace {

void RunDetector(benchmark::State& state, const LineDetectorOptions& o) {
  const cv::Mat img = BenchmarkImage(state);
  if (img.empty()) return;
  LineDetector det(o);
  size_t n = 0;
  for (auto _ : state) {
    const LineFeatureSet f = det.Detect(img);
    n = f.lines.size();
    benchmark::DoNotOptimize(f.descriptors.data);
  }
  state.counters["lines"] = static_cast<double>(n);
}

// The default: OpenCV's LSD at scale 0.5, merge, filters, 150 longest, LBD.
void BM_LsdLbd(benchmark::State& state) { RunDetector(state, LineDetectorOptions{}); }
BENCHMARK(BM_LsdLbd)->Unit(benchmark::kMillisecond);

void BM_LsdLbdNoRefine(benchmark::State& state) {
  LineDetectorOptions o;
  o.lsd_refine = false;
  RunDetector(state, o);
}
BENCHMARK(BM_LsdLbdNoRefine)->Unit(benchmark::kMillisecond);

void BM_LsdLbdScale08(benchmark::State& state) {
  LineDetectorOptions o;
  o.lsd_scale = 0.8;
  RunDetector(state, o);
}
BENCHMARK(BM_LsdLbdScale08)->Unit(benchmark::kMillisecond);

void BM_EdlinesLbd(benchmark::State& state) {
  LineDetectorOptions o;
  o.detector = "edlines";
  RunDetector(state, o);
}
BENCHMARK(BM_EdlinesLbd)->Unit(benchmark::kMillisecond);

void BM_LsdContribLbd(benchmark::State& state) {
  LineDetectorOptions o;
  o.detector = "lsd_contrib";
  RunDetector(state, o);
}
BENCHMARK(BM_LsdContribLbd)->Unit(benchmark::kMillisecond);

// Detection, merging and filtering without descriptors.
void BM_LsdNoLbd(benchmark::State& state) {
  LineDetectorOptions o;
  o.describe = false;
  RunDetector(state, o);
}
BENCHMARK(BM_LsdNoLbd)->Unit(benchmark::kMillisecond);

// LBD alone: Describe() on the default's 133 lines (its subsampling included).
void BM_LbdDescribe(benchmark::State& state) {
  const cv::Mat img = BenchmarkImage(state);
  if (img.empty()) return;
  LineDetector det{LineDetectorOptions{}};
  const std::vector<LineSegment> lines = det.Detect(img).lines;
  for (auto _ : state) {
    const cv::Mat d = det.Describe(img, lines);
    benchmark::DoNotOptimize(d.data);
  }
  state.counters["lines"] = static_cast<double>(lines.size());
}
BENCHMARK(BM_LbdDescribe)->Unit(benchmark::kMillisecond);

// OpenCV's LSD alone, by scale.
void BM_OpenCvLsd(benchmark::State& state) {
  const cv::Mat img = BenchmarkImage(state);
  if (img.empty()) return;
  const double scale = state.range(0) / 10.0;
  cv::Ptr<cv::LineSegmentDetector> lsd = cv::createLineSegmentDetector(cv::LSD_REFINE_STD, scale);
  std::vector<cv::Vec4f> lines;
  for (auto _ : state) {
    lsd->detect(img, lines);
    benchmark::DoNotOptimize(lines.data());
  }
  state.counters["segments"] = static_cast<double>(lines.size());
}
BENCHMARK(BM_OpenCvLsd)->Arg(5)->Arg(8)->Arg(10)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace inspectmap
