// Homogenised ORB: level targets, quadtree distribution, options, degenerate images,
// and uniformity against plain OpenCV ORB on real images (EuRoC, Oxford).
#include "features/orb_extractor.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <opencv2/features2d.hpp>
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

constexpr const char* kEurocImage =
    "euroc/V1_01_easy_first95/mav0/cam0/data/1403715273262142976.png";
constexpr const char* kBoatImage = "oxford/boat/img1.pgm";

TEST(OrbExtractorTest, LevelTargetsAreAGeometricSeriesSummingToTheBudget) {
  OrbExtractor ex{OrbExtractorOptions{}};
  const std::vector<int> t = ex.LevelTargets();
  ASSERT_EQ(t.size(), 8u);
  EXPECT_EQ(std::accumulate(t.begin(), t.end(), 0), 1000);
  for (size_t l = 1; l + 1 < t.size(); ++l) EXPECT_LT(t[l], t[l - 1]);
  EXPECT_NEAR(t[0], 1000 * (1 - 1 / 1.2) / (1 - std::pow(1 / 1.2, 8)), 1.0);  // 217
}

TEST(OrbExtractorTest, CheckRejectsBadValues) {
  EXPECT_NO_THROW(OrbExtractorOptions{}.Check());
  auto expect_bad = [](auto mutate, const std::string& name) {
    OrbExtractorOptions o;
    mutate(o);
    try {
      o.Check();
      ADD_FAILURE() << "accepted bad " << name;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
    EXPECT_THROW(OrbExtractor{o}, InputError);
  };
  expect_bad([](OrbExtractorOptions& o) { o.num_features = 0; }, "num_features");
  expect_bad([](OrbExtractorOptions& o) { o.num_levels = 0; }, "num_levels");
  expect_bad([](OrbExtractorOptions& o) { o.scale_factor = 1.0; }, "scale_factor");
  expect_bad([](OrbExtractorOptions& o) { o.initial_fast_threshold = 0; },
             "initial_fast_threshold");
  expect_bad([](OrbExtractorOptions& o) { o.min_fast_threshold = 30; }, "min_fast_threshold");
  expect_bad([](OrbExtractorOptions& o) { o.cell_size_px = 2; }, "cell_size_px");
  expect_bad([](OrbExtractorOptions& o) { o.edge_threshold_px = 5; }, "edge_threshold_px");
}

TEST(OrbExtractorTest, EmptyBlackAndTinyImagesGiveNoFeatures) {
  OrbExtractor ex{OrbExtractorOptions{}};
  EXPECT_TRUE(ex.Extract(cv::Mat()).keypoints.empty());
  const FeatureSet black = ex.Extract(cv::Mat::zeros(480, 752, CV_8UC1));
  EXPECT_TRUE(black.keypoints.empty());
  EXPECT_TRUE(black.descriptors.empty());
  EXPECT_TRUE(ex.Extract(cv::Mat(12, 9, CV_8UC1, cv::Scalar(128))).keypoints.empty());
  EXPECT_TRUE(ex.Extract(cv::Mat::zeros(480, 752, CV_8UC3)).keypoints.empty());
  const Uniformity u = MeasureUniformity({}, 752, 480);
  EXPECT_EQ(u.occupied_share, 0.0);
  EXPECT_EQ(u.entropy, 0.0);
}

TEST(DistributeQuadtreeTest, KeepsAboutTheTargetAndTheStrongestPerNode) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> x(0, 640), y(0, 480), r(0, 100);
  std::vector<cv::KeyPoint> kps;
  for (int i = 0; i < 5000; ++i) kps.emplace_back(cv::Point2f(x(rng), y(rng)), 7.f, -1, r(rng));
  // A dense cluster must not take the budget.
  for (int i = 0; i < 5000; ++i)
    kps.emplace_back(cv::Point2f(10 + x(rng) / 64, 10 + y(rng) / 48), 7.f, -1, r(rng));
  const auto kept = DistributeQuadtree(kps, {0, 0}, {640, 480}, 500);
  EXPECT_GE(kept.size(), 500u);
  EXPECT_LE(kept.size(), 503u);
  int in_cluster = 0;
  for (const auto& k : kept) in_cluster += (k.pt.x < 20 && k.pt.y < 20);
  EXPECT_LT(in_cluster, 20);
  // Fewer keypoints than the target: all kept.
  std::vector<cv::KeyPoint> few(kps.begin(), kps.begin() + 50);
  EXPECT_EQ(DistributeQuadtree(few, {0, 0}, {640, 480}, 500).size(), 50u);
  EXPECT_TRUE(DistributeQuadtree({}, {0, 0}, {640, 480}, 500).empty());
  // Identical positions do not loop forever.
  std::vector<cv::KeyPoint> same(10, cv::KeyPoint(cv::Point2f(5, 5), 7.f, -1, 1.f));
  same[3].response = 9.f;
  const auto one = DistributeQuadtree(same, {0, 0}, {640, 480}, 5);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].response, 9.f);
}

// Count, validity and uniformity against plain ORB with the same budget.
void CheckRealImage(const cv::Mat& img, double min_occupied_gain) {
  OrbExtractor ex{OrbExtractorOptions{}};
  const FeatureSet f = ex.Extract(img);
  EXPECT_GE(f.keypoints.size(), 900u);
  EXPECT_LE(f.keypoints.size(), 1100u);
  ASSERT_EQ(f.descriptors.rows, static_cast<int>(f.keypoints.size()));
  EXPECT_EQ(f.descriptors.cols, 32);
  for (const auto& k : f.keypoints) {
    ASSERT_GE(k.angle, 0.f);
    ASSERT_LT(k.angle, 360.f);
    ASSERT_GE(k.octave, 0);
    ASSERT_LT(k.octave, 8);
    ASSERT_TRUE(k.pt.x >= 0 && k.pt.y >= 0 && k.pt.x < img.cols && k.pt.y < img.rows);
  }
  std::vector<cv::KeyPoint> plain;
  cv::ORB::create(1000)->detect(img, plain);
  const Uniformity ours = MeasureUniformity(f.keypoints, img.cols, img.rows);
  const Uniformity theirs = MeasureUniformity(plain, img.cols, img.rows);
  std::printf("ours: %zu keypoints, occupied %.3f, entropy %.3f; plain ORB: %zu, %.3f, %.3f\n",
              f.keypoints.size(), ours.occupied_share, ours.entropy, plain.size(),
              theirs.occupied_share, theirs.entropy);
  EXPECT_GT(ours.occupied_share, theirs.occupied_share + min_occupied_gain);
  EXPECT_GT(ours.entropy, theirs.entropy + 0.05);
}

TEST(OrbExtractorTest, MoreUniformThanPlainOrbOnEuroc) {
  IM_REQUIRE_SHARED_DATA(kEurocImage);
  CheckRealImage(LoadImage(SharedDataDir() / kEurocImage, ImageLoadMode::kGray), 0.2);
}

TEST(OrbExtractorTest, MoreUniformThanPlainOrbOnOxfordBoat) {
  IM_REQUIRE_SHARED_DATA(kBoatImage);
  CheckRealImage(LoadImage(SharedDataDir() / kBoatImage, ImageLoadMode::kGray), 0.3);
}

}  // namespace
}  // namespace inspectmap
