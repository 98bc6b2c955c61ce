// Matching and homography RANSAC: a synthetic warp with a known homography, the Oxford
// boat and graf pairs against their ground truth, options and degenerate inputs.
#include "features/matching.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>

#include "features/orb_extractor.h"
#include "features/oxford_bench.h"
#include "io/image_io.h"
#include "support/test_support.h"
#include "util/error.h"

namespace inspectmap {
namespace {

using test::SharedDataDir;

// Blurred random blobs: texture everywhere.
cv::Mat Texture(int w, int h, int seed) {
  cv::Mat img(h, w, CV_8UC1, cv::Scalar(128));
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> x(0, w), y(0, h), r(2, 12), g(0, 255);
  for (int i = 0; i < 3000; ++i)
    cv::circle(img, {x(rng), y(rng)}, r(rng), cv::Scalar(g(rng)), cv::FILLED, cv::LINE_AA);
  cv::GaussianBlur(img, img, {3, 3}, 0.8);
  return img;
}

TEST(MatchingTest, RecoversAKnownHomography) {
  const cv::Mat a = Texture(752, 480, 1);
  const cv::Matx33d h(0.95, 0.08, 20, -0.06, 0.97, 15, 1e-5, 2e-5, 1);
  cv::Mat b;
  cv::warpPerspective(a, b, cv::Mat(h), a.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  OrbExtractor ex{OrbExtractorOptions{}};
  const FeatureSet fa = ex.Extract(a), fb = ex.Extract(b);
  const auto matches = MatchDescriptors(fa.descriptors, fb.descriptors, MatchOptions{});
  ASSERT_GT(matches.size(), 200u);
  cv::Mat est;
  const auto inliers =
      RejectByHomography(fa.keypoints, fb.keypoints, matches, HomographyRansacOptions{}, &est);
  const double before = HomographyAccuracy(fa.keypoints, fb.keypoints, matches, h);
  const double after = HomographyAccuracy(fa.keypoints, fb.keypoints, inliers, h);
  std::printf("synthetic: %zu matches, %.3f correct; %zu inliers, %.3f correct\n", matches.size(),
              before, inliers.size(), after);
  EXPECT_GT(before, 0.8);
  EXPECT_GT(after, 0.98);
  EXPECT_GE(after, before);
  ASSERT_FALSE(est.empty());
  // The estimate maps the image corners within 2 px of the truth.
  for (cv::Point2d c :
       {cv::Point2d(0, 0), cv::Point2d(751, 0), cv::Point2d(0, 479), cv::Point2d(751, 479)}) {
    const cv::Vec3d t = h * cv::Vec3d(c.x, c.y, 1), e = cv::Matx33d(est) * cv::Vec3d(c.x, c.y, 1);
    EXPECT_NEAR(t[0] / t[2], e[0] / e[2], 2.0);
    EXPECT_NEAR(t[1] / t[2], e[1] / e[2], 2.0);
  }
}

// img1 vs img2 of an Oxford set with homogenised ORB: accuracy after RANSAC.
void CheckOxfordPair(const std::string& set, double min_before, double min_after) {
  const auto dir = SharedDataDir() / "oxford" / set;
  const cv::Mat a = LoadImage(OxfordImagePath(dir, 1), ImageLoadMode::kGray);
  const cv::Mat b = LoadImage(OxfordImagePath(dir, 2), ImageLoadMode::kGray);
  const cv::Matx33d h = ReadOxfordHomography(dir / "H1to2p");
  OrbExtractor ex{OrbExtractorOptions{}};
  const FeatureSet fa = ex.Extract(a), fb = ex.Extract(b);
  const auto matches = MatchDescriptors(fa.descriptors, fb.descriptors, MatchOptions{});
  const auto inliers =
      RejectByHomography(fa.keypoints, fb.keypoints, matches, HomographyRansacOptions{});
  const double before = HomographyAccuracy(fa.keypoints, fb.keypoints, matches, h);
  const double after = HomographyAccuracy(fa.keypoints, fb.keypoints, inliers, h);
  std::printf("%s 1-2: %zu matches, %.3f correct; %zu inliers, %.3f correct\n", set.c_str(),
              matches.size(), before, inliers.size(), after);
  EXPECT_GT(before, min_before);
  EXPECT_GT(after, min_after);
  EXPECT_GT(inliers.size(), 50u);
}

TEST(MatchingTest, OxfordBoatPairAfterRansac) {
  IM_REQUIRE_SHARED_DATA("oxford/boat/H1to2p");
  CheckOxfordPair("boat", 0.85, 0.97);
}

TEST(MatchingTest, OxfordGrafPairAfterRansac) {
  IM_REQUIRE_SHARED_DATA("oxford/graf/H1to2p");
  CheckOxfordPair("graf", 0.75, 0.93);
}

TEST(MatchingTest, OptionsCheckRejectsBadValues) {
  EXPECT_NO_THROW(MatchOptions{}.Check());
  EXPECT_NO_THROW(HomographyRansacOptions{}.Check());
  MatchOptions m;
  m.ratio = 0;
  EXPECT_THROW(m.Check(), InputError);
  m.ratio = 1.5;
  EXPECT_THROW(MatchDescriptors(cv::Mat(), cv::Mat(), m), InputError);
  HomographyRansacOptions r;
  r.method = "lmeds";
  EXPECT_THROW(r.Check(), InputError);
  r = {};
  r.threshold_px = 0;
  EXPECT_THROW(r.Check(), InputError);
  r = {};
  r.confidence = 1.0;
  EXPECT_THROW(r.Check(), InputError);
  r = {};
  r.max_iterations = 0;
  EXPECT_THROW(r.Check(), InputError);
}

TEST(MatchingTest, DegenerateInputs) {
  EXPECT_TRUE(MatchDescriptors(cv::Mat(), cv::Mat(), MatchOptions{}).empty());
  const std::vector<cv::KeyPoint> kps(3, cv::KeyPoint(1, 1, 7));
  const std::vector<cv::DMatch> three = {{0, 0, 0.f}, {1, 1, 0.f}, {2, 2, 0.f}};
  cv::Mat h = cv::Mat::eye(3, 3, CV_64F);
  EXPECT_TRUE(RejectByHomography(kps, kps, three, HomographyRansacOptions{}, &h).empty());
  EXPECT_TRUE(h.empty());
  EXPECT_EQ(HomographyAccuracy(kps, kps, {}, cv::Matx33d::eye()), 0.0);
  EXPECT_DOUBLE_EQ(HomographyAccuracy(kps, kps, three, cv::Matx33d::eye()), 1.0);
}

TEST(OxfordTest, BadHomographyFileIsAnInputError) {
  test::TempDir dir;
  test::WriteText(dir / "H1to2p", "1 0 0\n0 1\n");
  EXPECT_THROW(ReadOxfordHomography(dir / "H1to2p"), InputError);
  EXPECT_THROW(ReadOxfordHomography(dir / "absent"), InputError);
  EXPECT_THROW(OxfordImagePath(dir.path(), 1), InputError);
}

}  // namespace
}  // namespace inspectmap
