// FAST on a grid and the KLT point tracker: spacing and spread of the corners, tracks
// against a known shift and a known homography (synthetic texture and a real EuRoC
// frame), the forward-backward check on an occluded region, track bookkeeping, the
// motion prior, options and degenerate inputs.
#include "features/point_tracker.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <opencv2/imgproc.hpp>
#include <random>
#include <set>

#include "features/uniformity.h"
#include "io/image_io.h"
#include "support/test_support.h"
#include "util/error.h"

namespace inspectmap {
namespace {

using test::SharedDataDir;

constexpr const char* kEuroc0 = "euroc/V1_01_easy_first95/mav0/cam0/data/1403715273262142976.png";
constexpr const char* kEuroc1 = "euroc/V1_01_easy_first95/mav0/cam0/data/1403715273312143104.png";

// Blurred random blobs: corners everywhere.
cv::Mat Texture(int w, int h, int seed) {
  cv::Mat img(h, w, CV_8UC1, cv::Scalar(128));
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> x(0, w), y(0, h), r(3, 14), g(0, 255);
  for (int i = 0; i < 2500; ++i)
    cv::circle(img, {x(rng), y(rng)}, r(rng), cv::Scalar(g(rng)), cv::FILLED, cv::LINE_AA);
  cv::GaussianBlur(img, img, {0, 0}, 1.2);
  return img;
}

// OpenCV warps with bilinear weights on a 1/32 px grid, so shifts here are multiples
// of 1/32 px; a homography's sample positions are rounded to it (<= 0.016 px).
cv::Mat Warp(const cv::Mat& img, const cv::Matx33d& h) {
  cv::Mat out;
  cv::warpPerspective(img, out, cv::Mat(h), img.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  return out;
}

cv::Point2f Map(const cv::Matx33d& h, const cv::Point2f& p) {
  const cv::Vec3d q = h * cv::Vec3d(p.x, p.y, 1.0);
  return {static_cast<float>(q[0] / q[2]), static_cast<float>(q[1] / q[2])};
}

struct ErrorStats {
  double median = 0, p95 = 0, max = 0;
  size_t n = 0;
};

// Position errors of the tracks that survived into frame 2 against the truth h(previous).
ErrorStats TrackErrors(const std::vector<PointTrack>& tracks, const cv::Matx33d& h) {
  std::vector<double> e;
  for (const PointTrack& t : tracks) {
    if (t.length < 2) continue;
    e.push_back(cv::norm(t.pt - Map(h, t.previous_pt)));
  }
  ErrorStats s;
  s.n = e.size();
  if (e.empty()) return s;
  std::sort(e.begin(), e.end());
  s.median = e[e.size() / 2];
  s.p95 = e[std::min(e.size() - 1, static_cast<size_t>(0.95 * e.size()))];
  s.max = e.back();
  return s;
}

TEST(FastGridTest, SpacedSpreadAndAwayFromExistingPoints) {
  const cv::Mat img = Texture(752, 480, 1);
  FastGridOptions o;
  const std::vector<cv::Point2f> existing = {{100, 100}, {400, 240}, {700, 400}};
  const auto kps = DetectFastGrid(img, o, 300, existing);
  ASSERT_EQ(kps.size(), 300u);
  for (size_t i = 0; i < kps.size(); ++i) {
    const cv::Point2f& p = kps[i].pt;
    ASSERT_TRUE(p.x >= o.border_px && p.y >= o.border_px && p.x < 752 - o.border_px &&
                p.y < 480 - o.border_px);
    for (const cv::Point2f& q : existing) ASSERT_GE(cv::norm(p - q), o.min_distance_px);
    for (size_t j = 0; j < i; ++j) ASSERT_GE(cv::norm(p - kps[j].pt), o.min_distance_px);
  }
  // 300 corners over 23 x 15 cells: the round-robin leaves few cells empty.
  const Uniformity u = MeasureUniformity(kps, 752, 480);
  std::printf("fast grid: occupied %.3f entropy %.3f\n", u.occupied_share, u.entropy);
  EXPECT_GT(u.occupied_share, 0.75);
  EXPECT_GT(u.entropy, 0.9);
  // No more than max_per_cell in any cell.
  o.max_per_cell = 1;
  o.min_distance_px = 0;
  const auto one = DetectFastGrid(img, o, 10000);
  std::set<std::pair<int, int>> cells;
  for (const auto& k : one)
    cells.insert({static_cast<int>((k.pt.x - o.border_px) / o.cell_size_px),
                  static_cast<int>((k.pt.y - o.border_px) / o.cell_size_px)});
  EXPECT_EQ(cells.size(), one.size());
  EXPECT_GT(one.size(), 300u);  // 23 x 15 = 345 cells
}

TEST(FastGridTest, FallbackThresholdFindsWeakCorners) {
  // Low-contrast texture (grey levels 110..150): few corners at 20, many in the
  // fallback pass at 5.
  cv::Mat img = Texture(320, 240, 2);
  img.convertTo(img, CV_8U, 40.0 / 255.0, 110);
  FastGridOptions o;
  o.min_threshold = o.threshold;
  EXPECT_LT(DetectFastGrid(img, o, 500).size(), 5u);
  o.min_threshold = 5;
  EXPECT_GT(DetectFastGrid(img, o, 500).size(), 60u);
}

TEST(FastGridTest, DegenerateInputsAndOptions) {
  EXPECT_TRUE(DetectFastGrid(cv::Mat(), FastGridOptions{}, 100).empty());
  EXPECT_TRUE(DetectFastGrid(cv::Mat::zeros(480, 752, CV_8UC1), FastGridOptions{}, 100).empty());
  EXPECT_TRUE(
      DetectFastGrid(cv::Mat(20, 20, CV_8UC1, cv::Scalar(9)), FastGridOptions{}, 100).empty());
  EXPECT_TRUE(DetectFastGrid(Texture(100, 100, 3), FastGridOptions{}, 0).empty());
  auto expect_bad = [](auto mutate, const std::string& name) {
    FastGridOptions o;
    mutate(o);
    try {
      o.Check();
      ADD_FAILURE() << "accepted bad " << name;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  };
  expect_bad([](FastGridOptions& o) { o.threshold = 0; }, "threshold");
  expect_bad([](FastGridOptions& o) { o.min_threshold = 30; }, "min_threshold");
  expect_bad([](FastGridOptions& o) { o.cell_size_px = 1; }, "cell_size_px");
  expect_bad([](FastGridOptions& o) { o.max_per_cell = 0; }, "max_per_cell");
  expect_bad([](FastGridOptions& o) { o.min_distance_px = -1; }, "min_distance_px");
  expect_bad([](FastGridOptions& o) { o.border_px = 1; }, "border_px");
}

TEST(PointTrackerTest, KnownShiftWithinATenthOfAPixel) {
  const cv::Mat a = Texture(752, 480, 4);
  const cv::Matx33d h(1, 0, 2.375, 0, 1, -1.65625, 0, 0, 1);
  PointTracker tracker{PointTrackerOptions{}};
  const auto& first = tracker.Track(a);
  ASSERT_EQ(first.size(), 150u);
  const auto& second = tracker.Track(Warp(a, h));
  const ErrorStats e = TrackErrors(second, h);
  std::printf("shift: %zu tracked, error median %.4f p95 %.4f max %.4f px\n", e.n, e.median, e.p95,
              e.max);
  EXPECT_GE(e.n, 145u);
  EXPECT_LT(e.median, 0.05);
  EXPECT_LT(e.p95, 0.1);
  EXPECT_LT(e.max, 0.3);
  EXPECT_EQ(second.size(), 150u);
}

TEST(PointTrackerTest, KnownHomographyWithinAFewTenthsOfAPixel) {
  const cv::Mat a = Texture(752, 480, 5);
  // 1 deg of rotation, 1.5 % zoom and some perspective around the image centre: a fast
  // frame-to-frame motion. Lucas-Kanade models a shift of the 21 px window, so the local
  // deformation (about 2 % here) biases the result by a fraction of its 0.15 px at the
  // window's rim.
  const cv::Matx33d c(1, 0, -376, 0, 1, -240, 0, 0, 1);
  const double th = 1.0 * CV_PI / 180;
  const cv::Matx33d r(1.015 * std::cos(th), -1.015 * std::sin(th), 3.1, 1.015 * std::sin(th),
                      1.015 * std::cos(th), -2.2, 2e-5, -1e-5, 1);
  const cv::Matx33d h = c.inv() * r * c;
  PointTracker tracker{PointTrackerOptions{}};
  tracker.Track(a);
  const auto& second = tracker.Track(Warp(a, h));
  const ErrorStats e = TrackErrors(second, h);
  std::printf("homography: %zu tracked, error median %.4f p95 %.4f max %.4f px\n", e.n, e.median,
              e.p95, e.max);
  EXPECT_GE(e.n, 135u);
  EXPECT_LT(e.median, 0.1);
  EXPECT_LT(e.p95, 0.3);
  EXPECT_LT(e.max, 0.6);
}

TEST(PointTrackerTest, SubpixelRefinementOfNewCorners) {
  // Black squares on white rendered 8x larger and area-averaged down: exact partial
  // pixel coverage, square corners at known subpixel positions. FAST's integer positions
  // sit off the corner; cv::cornerSubPix moves them onto it.
  constexpr int kUp = 8;
  cv::Mat big(480 * kUp, 752 * kUp, CV_8UC1, cv::Scalar(255));
  std::vector<cv::Point2d> corners;  // Pixel-centre coordinates of the small image.
  for (int y = 0; y < 10; ++y)
    for (int x = 0; x < 16; ++x) {
      const int x0 = (30 + 45 * x) * kUp + (x * 3) % kUp, y0 = (25 + 44 * y) * kUp + (y * 5) % kUp;
      const int side = 20 * kUp + 3;
      cv::rectangle(big, cv::Rect(x0, y0, side, side), cv::Scalar(0), cv::FILLED);
      for (int dx : {0, side})
        for (int dy : {0, side})
          corners.emplace_back((x0 + dx) / double(kUp) - 0.5, (y0 + dy) / double(kUp) - 0.5);
    }
  cv::Mat img;
  cv::resize(big, img, cv::Size(752, 480), 0, 0, cv::INTER_AREA);
  cv::GaussianBlur(img, img, {0, 0}, 0.7);
  auto distance_to_corner = [&](const cv::Point2f& p) {
    double best = 1e9;
    for (const cv::Point2d& c : corners) best = std::min(best, std::hypot(p.x - c.x, p.y - c.y));
    return best;
  };
  PointTrackerOptions o;
  o.detection.min_distance_px = 8;
  double refined = 0, raw = 0;
  for (bool subpixel : {true, false}) {
    o.subpixel = subpixel;
    PointTracker tracker(o);
    const auto& tracks = tracker.Track(img);
    ASSERT_GT(tracks.size(), 100u);
    std::vector<double> d;
    for (const auto& t : tracks) d.push_back(distance_to_corner(t.pt));
    std::sort(d.begin(), d.end());
    (subpixel ? refined : raw) = d[d.size() / 2];
  }
  // cornerSubPix's own bias on a blurred right angle is about 0.12 px along each axis,
  // towards the inside.
  std::printf("corner distance median: subpixel %.3f, FAST %.3f px\n", refined, raw);
  EXPECT_LT(refined, 0.25);
  EXPECT_GT(raw, 1.0);
}

TEST(PointTrackerTest, BookkeepingIdsLengthsAndReplenishment) {
  const cv::Mat a = Texture(752, 480, 6);
  PointTrackerOptions o;
  PointTracker tracker(o);
  const std::vector<PointTrack> f0 = tracker.Track(a);
  ASSERT_EQ(f0.size(), 150u);
  for (size_t i = 0; i < f0.size(); ++i) {
    EXPECT_EQ(f0[i].id, static_cast<int64_t>(i));
    EXPECT_EQ(f0[i].length, 1);
    EXPECT_EQ(f0[i].first_frame, 0);
  }
  const cv::Matx33d h(1, 0, 1.5, 0, 1, 0.5, 0, 0, 1);
  const cv::Mat b = Warp(a, h);
  const std::vector<PointTrack> f1 = tracker.Track(b);
  // Frame 2: the left third replaced by another texture, so those tracks are lost.
  cv::Mat c = Warp(b, h);
  Texture(752, 480, 99)(cv::Rect(0, 0, 250, 480)).copyTo(c(cv::Rect(0, 0, 250, 480)));
  const std::vector<PointTrack> f2 = tracker.Track(c);
  const PointTrackerStats s = tracker.last_stats();
  std::printf("occlusion: tracked %d lost klt %d fb %d border %d added %d\n", s.tracked, s.lost_klt,
              s.lost_fb, s.lost_border, s.added);
  EXPECT_EQ(tracker.frames(), 3);
  EXPECT_EQ(f2.size(), 150u);
  EXPECT_EQ(s.tracked + s.added, 150);
  EXPECT_EQ(s.tracked + s.lost_klt + s.lost_fb + s.lost_border, static_cast<int>(f1.size()));
  int in_left = 0;
  for (const auto& t : f1) in_left += t.pt.x < 245;
  EXPECT_GT(in_left, 30);
  EXPECT_GE(s.lost_klt + s.lost_fb, in_left - 5);
  std::set<int64_t> ids;
  int64_t max_old = 0;
  int survived_left = 0;
  for (const auto& t : f1) max_old = std::max(max_old, t.id);
  for (const auto& t : f2) {
    EXPECT_TRUE(ids.insert(t.id).second) << "duplicate id " << t.id;
    if (t.length == 1) {
      EXPECT_GT(t.id, max_old);
      EXPECT_EQ(t.first_frame, 2);
    } else {
      EXPECT_EQ(t.length, 3) << t.id;  // surviving tracks were seen in all three frames
      EXPECT_LE(t.id, 149);
      survived_left += t.pt.x < 245;
    }
  }
  EXPECT_LE(survived_left, 2);  // A chance match in the new texture may pass.
  // New corners keep the minimum distance from the survivors.
  for (const auto& n : f2) {
    if (n.length != 1) continue;
    for (const auto& t : f2)
      if (t.length > 1) EXPECT_GE(cv::norm(n.pt - t.pt), o.detection.min_distance_px - 1.0);
  }
  // Reset forgets the tracks but not the ids.
  tracker.Reset();
  EXPECT_TRUE(tracker.tracks().empty());
  EXPECT_GT(tracker.Track(a).front().id, max_old);
}

TEST(PointTrackerTest, ForwardBackwardCheckRejectsDriftingTracks) {
  // The right half of frame 2 is another texture: Lucas-Kanade still converges somewhere
  // for many of those points, tracking back does not return to the start.
  const cv::Mat a = Texture(752, 480, 7);
  cv::Mat b = Warp(a, cv::Matx33d(1, 0, 1, 0, 1, 1, 0, 0, 1));
  Texture(752, 480, 77)(cv::Rect(376, 0, 376, 480)).copyTo(b(cv::Rect(376, 0, 376, 480)));
  int survivors[2];
  for (int strict = 0; strict < 2; ++strict) {
    PointTrackerOptions o;
    o.max_fb_error_px = strict ? 0.2 : 100.0;
    PointTracker tracker(o);
    tracker.Track(a);
    tracker.Track(b);
    survivors[strict] = tracker.last_stats().tracked;
  }
  std::printf("fb check: %d survive without, %d with\n", survivors[0], survivors[1]);
  // About half of the tracks lie in the replaced half.
  EXPECT_GT(survivors[0], 130);
  EXPECT_LT(survivors[1], 85);
}

TEST(PointTrackerTest, MotionPriorTracksALargeShift) {
  const cv::Mat a = Texture(752, 480, 8);
  const cv::Matx33d h(1, 0, 37.3125, 0, 1, -21.59375, 0, 0, 1);
  const cv::Mat b = Warp(a, h);
  PointTrackerOptions o;
  o.pyramid_levels = 0;  // No pyramid: 37 px is far beyond a 15 px window.
  o.fb_pyramid_levels = 0;
  PointTracker blind(o), primed(o);
  blind.Track(a);
  primed.Track(a);
  const ErrorStats without = TrackErrors(blind.Track(b), h);
  const ErrorStats with =
      TrackErrors(primed.Track(b, cv::Matx33d(1, 0, 36, 0, 1, -20, 0, 0, 1)), h);
  std::printf("prior: %zu tracked without, %zu with (median %.4f px)\n", without.n, with.n,
              with.median);
  EXPECT_LT(without.n, 30u);
  EXPECT_GT(with.n, 120u);
  EXPECT_LT(with.median, 0.05);
}

TEST(PointTrackerTest, EurocConsecutiveFrames) {
  IM_REQUIRE_SHARED_DATA(kEuroc1);
  const cv::Mat a = LoadImage(SharedDataDir() / kEuroc0, ImageLoadMode::kGray);
  const cv::Mat b = LoadImage(SharedDataDir() / kEuroc1, ImageLoadMode::kGray);
  PointTracker tracker{PointTrackerOptions{}};
  ASSERT_EQ(tracker.Track(a).size(), 150u);
  // The MAV stands still in these frames: the true motion is zero.
  const ErrorStats e = TrackErrors(tracker.Track(b), cv::Matx33d::eye());
  std::printf("euroc consecutive: %zu tracked, motion median %.4f p95 %.4f px\n", e.n, e.median,
              e.p95);
  EXPECT_GE(e.n, 140u);
  EXPECT_LT(e.median, 0.1);
  EXPECT_LT(e.p95, 0.3);
  // And the real frame under a known subpixel shift.
  const cv::Matx33d h(1, 0, -1.71875, 0, 1, 0.8125, 0, 0, 1);
  PointTracker shifted{PointTrackerOptions{}};
  shifted.Track(a);
  const ErrorStats s = TrackErrors(shifted.Track(Warp(a, h)), h);
  std::printf("euroc shifted: %zu tracked, error median %.4f p95 %.4f px\n", s.n, s.median, s.p95);
  EXPECT_GE(s.n, 140u);
  EXPECT_LT(s.median, 0.1);
  EXPECT_LT(s.p95, 0.3);
}

TEST(PointTrackerTest, DegenerateInputsAndOptions) {
  PointTracker tracker{PointTrackerOptions{}};
  EXPECT_TRUE(tracker.Track(cv::Mat()).empty());
  EXPECT_TRUE(tracker.Track(cv::Mat::zeros(480, 752, CV_8UC1)).empty());
  // Colour input is converted; a frame of another size restarts the tracks.
  cv::Mat colour;
  cv::cvtColor(Texture(752, 480, 9), colour, cv::COLOR_GRAY2BGR);
  EXPECT_EQ(tracker.Track(colour).size(), 150u);
  EXPECT_EQ(tracker.Track(Texture(400, 300, 9)).size(), 150u);
  EXPECT_EQ(tracker.last_stats().tracked, 0);
  auto expect_bad = [](auto mutate, const std::string& name) {
    PointTrackerOptions o;
    mutate(o);
    try {
      o.Check();
      ADD_FAILURE() << "accepted bad " << name;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
    EXPECT_THROW(PointTracker{o}, InputError);
  };
  expect_bad([](PointTrackerOptions& o) { o.max_tracks = 0; }, "max_tracks");
  expect_bad([](PointTrackerOptions& o) { o.window_px = 20; }, "window_px");
  expect_bad([](PointTrackerOptions& o) { o.pyramid_levels = 9; }, "pyramid_levels");
  expect_bad([](PointTrackerOptions& o) { o.fb_pyramid_levels = 4; }, "fb_pyramid_levels");
  expect_bad([](PointTrackerOptions& o) { o.max_iterations = 0; }, "max_iterations");
  expect_bad([](PointTrackerOptions& o) { o.epsilon_px = 0; }, "epsilon_px");
  expect_bad([](PointTrackerOptions& o) { o.max_fb_error_px = 0; }, "max_fb_error_px");
  expect_bad([](PointTrackerOptions& o) { o.subpixel_window_px = 0; }, "subpixel_window_px");
  expect_bad([](PointTrackerOptions& o) { o.detection.min_threshold = 50; }, "min_threshold");
}

}  // namespace
}  // namespace inspectmap
