// Rectified stereo matching on a 752x480 EuRoC frame, one thread: 1000 ORB keypoints
// in each image, the right image the left one shifted by 7.3 px (the shared slice has
// no rectified pair; the matching cost depends on the keypoints and the texture, not
// on where the disparity comes from). Target: well under 3 ms with sub-pixel
// refinement.
#include <benchmark/benchmark.h>

#include <opencv2/imgproc.hpp>

#include "euroc_image.h"
#include "features/orb_extractor.h"
#include "features/stereo_matching.h"

namespace inspectmap {
namespace {

struct StereoInput {
  cv::Mat left_img, right_img;
  FeatureSet left, right;
};

StereoInput MakeInput(const cv::Mat& img) {
  StereoInput in;
  in.left_img = img;
  const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, -7.3, 0, 1, 0);
  cv::warpAffine(img, in.right_img, m, img.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  const OrbExtractor orb{OrbExtractorOptions{}};
  in.left = orb.Extract(in.left_img);
  in.right = orb.Extract(in.right_img);
  return in;
}

void RunMatch(benchmark::State& state, const StereoMatchOptions& o) {
  const cv::Mat img = BenchmarkImage(state);
  if (img.empty()) return;
  const StereoInput in = MakeInput(img);
  double matched = 0, n = 0;
  for (auto _ : state) {
    const StereoMatches m = MatchStereo(in.left.keypoints, in.left.descriptors, in.right.keypoints,
                                        in.right.descriptors, in.left_img, in.right_img, o);
    benchmark::DoNotOptimize(m.u_right.data());
    matched += m.matched;
    ++n;
  }
  state.counters["left"] = static_cast<double>(in.left.keypoints.size());
  state.counters["right"] = static_cast<double>(in.right.keypoints.size());
  state.counters["matched"] = matched / n;
}

void BM_StereoMatch1000(benchmark::State& state) { RunMatch(state, StereoMatchOptions{}); }
BENCHMARK(BM_StereoMatch1000)->Unit(benchmark::kMillisecond);

// Descriptor search alone (no pyramid, no SAD).
void BM_StereoMatch1000NoSubpixel(benchmark::State& state) {
  StereoMatchOptions o;
  o.subpixel = false;
  RunMatch(state, o);
}
BENCHMARK(BM_StereoMatch1000NoSubpixel)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace inspectmap
