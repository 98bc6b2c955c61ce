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
  expect_bad([](OrbExtractorOptions& o) { o.distribution = "octree"; }, "distribution");
  OrbExtractorOptions strongest;
  strongest.distribution = "strongest";
  EXPECT_NO_THROW(strongest.Check());
  expect_bad([](OrbExtractorOptions& o) { o.keypoints_per_node = 0; }, "keypoints_per_node");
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

TEST(DistributeQuadtreeTest, SeveralPerNode) {
  // Left half: dense strong corners; right half: sparse weak ones.
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> x(0, 320), y(0, 480), r(0, 1);
  std::vector<cv::KeyPoint> kps;
  for (int i = 0; i < 4000; ++i)
    kps.emplace_back(cv::Point2f(x(rng), y(rng)), 7.f, -1, 50 + 50 * r(rng));
  for (int i = 0; i < 1000; ++i)
    kps.emplace_back(cv::Point2f(320 + x(rng), y(rng)), 7.f, -1, 10 * r(rng));
  const auto one = DistributeQuadtree(kps, {0, 0}, {640, 480}, 300, 1);
  const auto three = DistributeQuadtree(kps, {0, 0}, {640, 480}, 300, 3);
  EXPECT_GE(one.size(), 300u);
  EXPECT_LE(one.size(), 303u);
  EXPECT_EQ(three.size(), 300u);  // never above the budget
  auto left = [](const std::vector<cv::KeyPoint>& v) {
    int n = 0;
    for (const auto& k : v) n += k.pt.x < 320;
    return n;
  };
  std::printf("per node 1: %d of %zu on the strong half; 3: %d of %zu\n", left(one), one.size(),
              left(three), three.size());
  EXPECT_GT(left(three), left(one) + 30);  // three per node: denser where corners are strong
  EXPECT_GT(300 - left(three), 50);        // but the weak half still gets its share
}

TEST(DistributeGreedySpacingTest, StrongestUnderACommonMinimumDistance) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> x(0, 640), y(0, 480), r(0, 100);
  std::vector<cv::KeyPoint> kps;
  for (int i = 0; i < 4000; ++i) kps.emplace_back(cv::Point2f(x(rng), y(rng)), 7.f, -1, r(rng));
  for (int i = 0; i < 4000; ++i)  // A dense, strong cluster.
    kps.emplace_back(cv::Point2f(10 + x(rng) / 32, 10 + y(rng) / 24), 7.f, -1, 100 + r(rng));
  const auto kept = DistributeGreedySpacing(kps, 400);
  ASSERT_EQ(kept.size(), 400u);
  double min_d = 1e9;
  int in_cluster = 0;
  for (size_t i = 0; i < kept.size(); ++i) {
    in_cluster += kept[i].pt.x < 30 && kept[i].pt.y < 30;
    for (size_t j = 0; j < i; ++j) min_d = std::min(min_d, cv::norm(kept[i].pt - kept[j].pt));
  }
  // 400 points over 640 x 480: a spacing of about 15-20 px, so the cluster gets a few.
  std::printf("greedy spacing: min distance %.1f px, %d in the cluster\n", min_d, in_cluster);
  EXPECT_GT(min_d, 12.0);
  EXPECT_LT(in_cluster, 8);
  EXPECT_GE(in_cluster, 1);  // its strongest one goes first
  EXPECT_EQ(
      DistributeGreedySpacing(std::vector<cv::KeyPoint>(kps.begin(), kps.begin() + 10), 400).size(),
      10u);
  EXPECT_TRUE(DistributeGreedySpacing(kps, 0).empty());
}

TEST(OrbExtractorTest, LevelCoordinatesMapPixelCentres) {
  // x0 = (x + 0.5) * W0 / W - 0.5 for an integer level position x: mapping back must
  // give integers (pt * scale alone would be off by 0.5 (s - 1)).
  IM_REQUIRE_SHARED_DATA(kEurocImage);
  const cv::Mat img = LoadImage(SharedDataDir() / kEurocImage, ImageLoadMode::kGray);
  OrbExtractor ex{OrbExtractorOptions{}};
  const auto kps = ex.Detect(img);
  ASSERT_FALSE(kps.empty());
  std::set<int> levels;
  for (const cv::KeyPoint& k : kps) {
    const double s = std::pow(1.2, k.octave);
    const int w = cvRound(img.cols / s), h = cvRound(img.rows / s);
    const double xl = (k.pt.x + 0.5) * w / img.cols - 0.5, yl = (k.pt.y + 0.5) * h / img.rows - 0.5;
    ASSERT_NEAR(xl, std::round(xl), 1e-3) << "octave " << k.octave;
    ASSERT_NEAR(yl, std::round(yl), 1e-3) << "octave " << k.octave;
    levels.insert(k.octave);
  }
  EXPECT_EQ(levels.size(), 8u);
}

TEST(OrbExtractorTest, VariantsExtract) {
  IM_REQUIRE_SHARED_DATA(kEurocImage);
  const cv::Mat img = LoadImage(SharedDataDir() / kEurocImage, ImageLoadMode::kGray);
  OrbExtractorOptions ssc;
  ssc.distribution = "ssc";
  const FeatureSet f = OrbExtractor(ssc).Extract(img);
  EXPECT_GE(f.keypoints.size(), 990u);
  EXPECT_LE(f.keypoints.size(), 1000u);
  EXPECT_GT(MeasureUniformity(f.keypoints, img.cols, img.rows).occupied_share, 0.8);
  OrbExtractorOptions two;
  two.keypoints_per_node = 2;
  const FeatureSet g = OrbExtractor(two).Extract(img);
  EXPECT_GE(g.keypoints.size(), 950u);
  EXPECT_LE(g.keypoints.size(), 1000u);
  // The control: plain ORB's selection, as clustered as plain ORB.
  OrbExtractorOptions strongest;
  strongest.distribution = "strongest";
  const FeatureSet h = OrbExtractor(strongest).Extract(img);
  std::vector<cv::KeyPoint> plain;
  cv::ORB::create(1000)->detect(img, plain);
  const double occupied = MeasureUniformity(h.keypoints, img.cols, img.rows).occupied_share;
  const double plain_occupied = MeasureUniformity(plain, img.cols, img.rows).occupied_share;
  std::printf("strongest: %zu keypoints, occupied %.3f (plain ORB %zu, %.3f)\n", h.keypoints.size(),
              occupied, plain.size(), plain_occupied);
  EXPECT_GE(h.keypoints.size(), 900u);
  EXPECT_LE(h.keypoints.size(), 1000u);
  EXPECT_NEAR(occupied, plain_occupied, 0.06);
  EXPECT_LT(occupied, MeasureUniformity(f.keypoints, img.cols, img.rows).occupied_share - 0.4);
}

TEST(OrbExtractorTest, DescriptorsSampleTheDetectedLevelPixel) {
  // cv::ORB::compute samples level l at round(pt / 1.2^l); our pixel-centre coordinates
  // divided by 1.2^l round one pixel off for some keypoints of levels 4, 5 and 7 (W0 / W_l
  // differs from 1.2^l), so Extract hands it the detected level pixel times 1.2^l.
  IM_REQUIRE_SHARED_DATA(kEurocImage);
  const cv::Mat img = LoadImage(SharedDataDir() / kEurocImage, ImageLoadMode::kGray);
  const OrbExtractorOptions o;
  const FeatureSet f = OrbExtractor(o).Extract(img);
  ASSERT_FALSE(f.keypoints.empty());
  std::vector<cv::KeyPoint> at_pixel = f.keypoints, divided = f.keypoints;
  int differ = 0;
  for (size_t i = 0; i < at_pixel.size(); ++i) {
    cv::KeyPoint& k = at_pixel[i];
    const double s = std::pow(o.scale_factor, k.octave);
    const int w = cvRound(img.cols / s), h = cvRound(img.rows / s);
    const long xl = std::lround((k.pt.x + 0.5) * w / img.cols - 0.5);
    const long yl = std::lround((k.pt.y + 0.5) * h / img.rows - 0.5);
    k.pt = cv::Point2f(static_cast<float>(xl * s), static_cast<float>(yl * s));
    k.class_id = divided[i].class_id = static_cast<int>(i);
    differ += cvRound(divided[i].pt.x / static_cast<float>(s)) != xl ||
              cvRound(divided[i].pt.y / static_cast<float>(s)) != yl;
  }
  cv::Ptr<cv::ORB> orb = cv::ORB::create(o.num_features, static_cast<float>(o.scale_factor),
                                         o.num_levels, o.edge_threshold_px, 0, 2,
                                         cv::ORB::HARRIS_SCORE, 31, o.initial_fast_threshold);
  cv::Mat expected, shifted;
  orb->compute(img, at_pixel, expected);
  orb->compute(img, divided, shifted);
  ASSERT_EQ(at_pixel.size(), f.keypoints.size());
  int same = 0, same_shifted = 0;
  for (size_t i = 0; i < at_pixel.size(); ++i) {
    const int j = at_pixel[i].class_id;
    same +=
        cv::norm(expected.row(static_cast<int>(i)), f.descriptors.row(j), cv::NORM_HAMMING) == 0;
  }
  for (size_t i = 0; i < divided.size(); ++i) {
    const int j = divided[i].class_id;
    same_shifted +=
        cv::norm(shifted.row(static_cast<int>(i)), f.descriptors.row(j), cv::NORM_HAMMING) == 0;
  }
  std::printf(
      "%d of %zu keypoints round one pixel off; descriptors equal at the level pixel %d, "
      "at pt / s^l %d\n",
      differ, f.keypoints.size(), same, same_shifted);
  EXPECT_EQ(same, static_cast<int>(f.keypoints.size()));
  EXPECT_GT(differ, 20);  // 72 of 1005 on this frame
  EXPECT_LE(same_shifted, static_cast<int>(f.keypoints.size()) - differ);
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
