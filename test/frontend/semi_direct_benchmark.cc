// The semi-direct tracker against KLT on the same 752x480 frames, one thread: a real EuRoC
// frame seen as a textured plane 2.5 m away by a pinhole camera moving 1 cm and 0.4 deg a
// frame (exact homographies), played back and forth. "with_depth" passes the plane's true
// depths and motion (the VIO's role), "no_depth" only the rotation; KLT gets the true
// motion as its homography prior. Whole-VIO figures: docs/vio.md.
#include <benchmark/benchmark.h>

#include <opencv2/imgproc.hpp>

#include "../features/euroc_image.h"
#include "features/point_tracker.h"
#include "frontend/semi_direct_tracker.h"

namespace inspectmap {
namespace {

constexpr double kDepth = 2.5;

struct Sequence {
  std::shared_ptr<const CameraModel> cam =
      MakeCameraModel(CameraModelType::kPinhole, 752, 480, 458.0, 457.0, 367.0, 248.0);
  std::vector<cv::Mat> frames;
  std::vector<SE3> poses;  // cam_from_first
};

Sequence MakeSequence(const cv::Mat& base) {
  Sequence s;
  const Eigen::Matrix3d K = s.cam->K();
  std::vector<int> order;
  for (int k = 0; k < 20; ++k) order.push_back(k);
  for (int k = 18; k > 0; --k) order.push_back(k);
  for (int k : order) {
    const SE3 pose(SO3::Exp(Eigen::Vector3d(-0.2 * k, 0.4 * k, 0) * M_PI / 180),
                   Eigen::Vector3d(0.01 * k, 0.004 * k, 0.008 * k));
    const Eigen::Matrix3d H =
        K * (pose.rotation().matrix() + pose.translation() * Eigen::Vector3d(0, 0, 1).transpose() / kDepth) *
        K.inverse();
    cv::Mat Hcv(3, 3, CV_64F), out;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) Hcv.at<double>(r, c) = H(r, c);
    cv::warpPerspective(base, out, Hcv, base.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
    s.frames.push_back(out);
    s.poses.push_back(pose);
  }
  return s;
}

void BM_SemiDirect(benchmark::State& state, bool with_depth) {
  const cv::Mat img = BenchmarkImage(state);
  if (img.empty()) return;
  const Sequence seq = MakeSequence(img);
  SemiDirectTracker tracker(seq.cam, PointTrackerOptions{.detection = {.min_threshold = 10, .min_distance_px = 30}},
                            {});
  tracker.Track(seq.frames[0], {});
  size_t prev = 0, i = 1;
  double tracked = 0, aligned = 0, n = 0;
  for (auto _ : state) {
    state.PauseTiming();
    SemiDirectPrior prior;
    const SE3 cur_from_prev = seq.poses[i] * seq.poses[prev].inverse();
    if (with_depth) {
      prior.cur_from_prev = cur_from_prev;
      // The plane z = kDepth of the first camera, in the previous camera.
      const SE3 prev_from_first = seq.poses[prev];
      const Eigen::Vector3d n_prev = prev_from_first.rotation() * Eigen::Vector3d::UnitZ();
      const double d_prev = kDepth + n_prev.dot(prev_from_first.translation());
      for (const PointTrack& t : tracker.tracks()) {
        const Eigen::Vector3d ray = seq.cam->Unproject(Eigen::Vector2d(t.pt.x, t.pt.y));
        prior.depth[t.id] = d_prev / n_prev.dot(ray / ray.z());
      }
    } else {
      prior.prev_from_cur_rotation = cur_from_prev.rotation().inverse();
    }
    state.ResumeTiming();
    const auto& t = tracker.Track(seq.frames[i], prior);
    benchmark::DoNotOptimize(t.data());
    tracked += tracker.last_stats().tracked;
    aligned += tracker.last_semi_direct().aligned ? 1 : 0;
    ++n;
    prev = i;
    i = (i + 1) % seq.frames.size();
  }
  state.counters["tracked"] = tracked / n;
  state.counters["aligned"] = aligned / n;
}
BENCHMARK_CAPTURE(BM_SemiDirect, with_depth, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SemiDirect, no_depth, false)->Unit(benchmark::kMillisecond);

void BM_KltSameFrames(benchmark::State& state) {
  const cv::Mat img = BenchmarkImage(state);
  if (img.empty()) return;
  const Sequence seq = MakeSequence(img);
  PointTracker tracker(PointTrackerOptions{.detection = {.min_threshold = 10, .min_distance_px = 30}});
  tracker.Track(seq.frames[0]);
  const Eigen::Matrix3d K = seq.cam->K();
  size_t prev = 0, i = 1;
  double tracked = 0, n = 0;
  for (auto _ : state) {
    const SE3 m = seq.poses[i] * seq.poses[prev].inverse();
    const Eigen::Matrix3d H =
        K * (m.rotation().matrix() + m.translation() * Eigen::Vector3d(0, 0, 1).transpose() / kDepth) * K.inverse();
    const auto& t = tracker.Track(seq.frames[i], cv::Matx33d(H(0, 0), H(0, 1), H(0, 2), H(1, 0), H(1, 1), H(1, 2),
                                                              H(2, 0), H(2, 1), H(2, 2)));
    benchmark::DoNotOptimize(t.data());
    tracked += tracker.last_stats().tracked;
    ++n;
    prev = i;
    i = (i + 1) % seq.frames.size();
  }
  state.counters["tracked"] = tracked / n;
}
BENCHMARK(BM_KltSameFrames)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace inspectmap
