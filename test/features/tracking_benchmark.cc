// FAST grid + KLT on 752x480 EuRoC frames, one thread (issue 5: 150 tracks between
// frames in at most 3 ms). The MAV stands still in the shared slice, so the frames are
// the first image under a slow synthetic motion (shift + rotation), played back and
// forth so that the motion between frames stays small.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "features/fast_grid.h"
#include "features/point_tracker.h"
#include "euroc_image.h"

namespace inspectmap {
namespace {

// 20 frames, 1.2 px and 0.15 deg apart, then the same back.
std::vector<cv::Mat> MovingFrames(const cv::Mat& img) {
  std::vector<cv::Mat> frames;
  for (int k = 0; k < 20; ++k) {
    cv::Mat m = cv::getRotationMatrix2D(cv::Point2f(376, 240), 0.15 * k, 1.0);
    m.at<double>(0, 2) += 1.2 * k;
    m.at<double>(1, 2) += 0.6 * k;
    cv::Mat out;
    cv::warpAffine(img, out, m, img.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
    frames.push_back(out);
  }
  for (int k = 18; k > 0; --k) frames.push_back(frames[k]);
  return frames;
}

void BM_PointTracker150(benchmark::State& state) {
  const cv::Mat img = BenchmarkImage(state);
  if (img.empty()) return;
  const std::vector<cv::Mat> frames = MovingFrames(img);
  PointTrackerOptions o;
  o.max_tracks = 150;
  PointTracker tracker(o);
  tracker.Track(frames[0]);
  size_t i = 1;
  double tracked = 0, added = 0, n = 0;
  for (auto _ : state) {
    const auto& t = tracker.Track(frames[i]);
    benchmark::DoNotOptimize(t.data());
    tracked += tracker.last_stats().tracked;
    added += tracker.last_stats().added;
    ++n;
    i = (i + 1) % frames.size();
  }
  state.counters["tracked"] = tracked / n;
  state.counters["added"] = added / n;
}
BENCHMARK(BM_PointTracker150)->Unit(benchmark::kMillisecond);

// The same, but 15 of the 150 tracks (the oldest) are dropped after every frame, as a
// geometric check would, so every frame also detects 15 new corners.
void BM_PointTracker150Replace15(benchmark::State& state) {
  const cv::Mat img = BenchmarkImage(state);
  if (img.empty()) return;
  const std::vector<cv::Mat> frames = MovingFrames(img);
  PointTracker tracker{PointTrackerOptions{}};
  tracker.Track(frames[0]);
  size_t i = 1;
  double added = 0, n = 0;
  std::vector<int64_t> drop;
  for (auto _ : state) {
    state.PauseTiming();
    drop.clear();
    for (size_t k = 0; k < 15 && k < tracker.tracks().size(); ++k)
      drop.push_back(tracker.tracks()[k].id);
    tracker.RemoveTracks(drop);
    state.ResumeTiming();
    const auto& t = tracker.Track(frames[i]);
    benchmark::DoNotOptimize(t.data());
    added += tracker.last_stats().added;
    ++n;
    i = (i + 1) % frames.size();
  }
  state.counters["added"] = added / n;
}
BENCHMARK(BM_PointTracker150Replace15)->Unit(benchmark::kMillisecond);

// Detection alone: 150 corners on the grid of an empty frame.
void BM_FastGrid150(benchmark::State& state) {
  const cv::Mat img = BenchmarkImage(state);
  if (img.empty()) return;
  size_t n = 0;
  for (auto _ : state) {
    const auto kps = DetectFastGrid(img, FastGridOptions{}, 150);
    n = kps.size();
    benchmark::DoNotOptimize(kps.data());
  }
  state.counters["corners"] = static_cast<double>(n);
}
BENCHMARK(BM_FastGrid150)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace inspectmap
