// Matching and homography RANSAC: a synthetic warp with a known homography, the Oxford
// boat and graf pairs against their ground truth, options and degenerate inputs.
#include "features/matching.h"

#include <gtest/gtest.h>

#include <opencv2/features2d.hpp>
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

// cv::BFMatcher's knnMatch (k = 2) with the ratio test and, for the mutual check, its
// match the other way: what MatchDescriptors' own brute-force Hamming scan must equal.
std::vector<cv::DMatch> OpenCvBruteForce(const cv::Mat& query, const cv::Mat& train, const MatchOptions& o) {
  std::vector<std::vector<cv::DMatch>> knn;
  cv::BFMatcher(cv::NORM_HAMMING, false).knnMatch(query, train, knn, 2);
  std::vector<int> back(static_cast<size_t>(train.rows), -1);
  if (o.mutual) {
    std::vector<cv::DMatch> reverse;
    cv::BFMatcher(cv::NORM_HAMMING, false).match(train, query, reverse);
    for (const cv::DMatch& m : reverse) back[static_cast<size_t>(m.queryIdx)] = m.trainIdx;
  }
  std::vector<cv::DMatch> out;
  for (const auto& c : knn) {
    if (c.empty()) continue;
    if (c.size() > 1 && o.ratio < 1.0 && !(c[0].distance < o.ratio * c[1].distance)) continue;
    if (o.mutual && back[static_cast<size_t>(c[0].trainIdx)] != c[0].queryIdx) continue;
    out.push_back(c[0]);
  }
  return out;
}

TEST(MatchingTest, HammingBruteForceEqualsOpenCvIncludingTies) {
  std::mt19937 rng(7);
  // Few varying bits: many equal distances, so the tie rules are exercised.
  auto descriptors = [&](int rows, int bytes, int varying_bytes) {
    cv::Mat d(rows, bytes, CV_8U, cv::Scalar(0x5a));
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < varying_bytes; ++c) d.at<uint8_t>(r, c) = static_cast<uint8_t>(rng() & 0x13);
    return d;
  };
  int compared = 0, matched = 0;
  for (int bytes : {32, 8, 61}) {  // ORB, one word, and a width the scan leaves to OpenCV
    for (int train_rows : {1, 2, 37, 600}) {
      for (int varying : {2, bytes}) {
        const cv::Mat query = descriptors(300, bytes, varying), train = descriptors(train_rows, bytes, varying);
        for (bool mutual : {false, true}) {
          for (double ratio : {0.8, 1.0}) {
            MatchOptions o;
            o.mutual = mutual;
            o.ratio = ratio;
            const std::vector<cv::DMatch> ours = MatchDescriptors(query, train, o);
            const std::vector<cv::DMatch> ref = OpenCvBruteForce(query, train, o);
            ASSERT_EQ(ours.size(), ref.size()) << bytes << " " << train_rows << " " << varying << " " << mutual;
            for (size_t k = 0; k < ref.size(); ++k) {
              EXPECT_EQ(ours[k].queryIdx, ref[k].queryIdx);
              EXPECT_EQ(ours[k].trainIdx, ref[k].trainIdx);
              EXPECT_EQ(ours[k].distance, ref[k].distance);
            }
            ++compared;
            matched += static_cast<int>(ref.size());
          }
        }
      }
    }
  }
  EXPECT_EQ(compared, 3 * 4 * 2 * 4);
  EXPECT_GT(matched, 1000);
  // A non-continuous query (a column range) reads the same rows.
  const cv::Mat wide = descriptors(50, 64, 64), train = descriptors(80, 32, 32);
  const cv::Mat view = wide.colRange(0, 32);
  ASSERT_FALSE(view.isContinuous());
  const std::vector<cv::DMatch> a = MatchDescriptors(view, train, MatchOptions{});
  const std::vector<cv::DMatch> b = OpenCvBruteForce(view.clone(), train, MatchOptions{});
  ASSERT_EQ(a.size(), b.size());
  for (size_t k = 0; k < a.size(); ++k) EXPECT_EQ(a[k].trainIdx, b[k].trainIdx);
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
