// FLANN (LSH / KD-tree) against brute force, matching in a search window around a
// prediction (against a brute-force window search), GMS, and fundamental / essential
// RANSAC on synthetic two-view geometry with known outliers.
#include <gtest/gtest.h>

#include <algorithm>
#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <set>

#include "features/gms.h"
#include "features/matching.h"
#include "features/orb_extractor.h"
#include "util/error.h"

namespace inspectmap {
namespace {

cv::Mat Texture(int w, int h, int seed) {
  cv::Mat img(h, w, CV_8UC1, cv::Scalar(128));
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> x(0, w), y(0, h), r(2, 12), g(0, 255);
  for (int i = 0; i < 3000; ++i)
    cv::circle(img, {x(rng), y(rng)}, r(rng), cv::Scalar(g(rng)), cv::FILLED, cv::LINE_AA);
  cv::GaussianBlur(img, img, {3, 3}, 0.8);
  return img;
}

cv::Point2f Map(const cv::Matx33d& h, const cv::Point2f& p) {
  const cv::Vec3d q = h * cv::Vec3d(p.x, p.y, 1.0);
  return {static_cast<float>(q[0] / q[2]), static_cast<float>(q[1] / q[2])};
}

// A pair related by a known homography, with ORB features on both.
struct WarpedPair {
  cv::Mat a, b;
  cv::Matx33d h;
  FeatureSet fa, fb;
};

WarpedPair MakePair(int seed, const cv::Matx33d& h, int features = 1000) {
  WarpedPair p;
  p.a = Texture(752, 480, seed);
  p.h = h;
  cv::warpPerspective(p.a, p.b, cv::Mat(h), p.a.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  OrbExtractorOptions o;
  o.num_features = features;
  OrbExtractor ex(o);
  p.fa = ex.Extract(p.a);
  p.fb = ex.Extract(p.b);
  return p;
}

const cv::Matx33d kMildH(0.95, 0.08, 20, -0.06, 0.97, 15, 1e-5, 2e-5, 1);

int Correct(const WarpedPair& p, const std::vector<cv::DMatch>& m, double tol = 3.0) {
  int good = 0;
  for (const cv::DMatch& d : m)
    good +=
        cv::norm(Map(p.h, p.fa.keypoints[d.queryIdx].pt) - p.fb.keypoints[d.trainIdx].pt) <= tol;
  return good;
}

TEST(FlannMatchingTest, LshAndKdTreeAgreeWithBruteForce) {
  const WarpedPair p = MakePair(1, kMildH);
  MatchOptions bf;
  MatchOptions flann;
  flann.matcher = "flann";
  const auto m_bf = MatchDescriptors(p.fa.descriptors, p.fb.descriptors, bf);
  const auto m_fl = MatchDescriptors(p.fa.descriptors, p.fb.descriptors, flann);
  std::set<std::pair<int, int>> bf_pairs;
  for (const auto& m : m_bf) bf_pairs.insert({m.queryIdx, m.trainIdx});
  int shared = 0;
  for (const auto& m : m_fl) shared += bf_pairs.count({m.queryIdx, m.trainIdx});
  std::printf("LSH: %zu matches (%d correct), brute force %zu (%d), shared %d\n", m_fl.size(),
              Correct(p, m_fl), m_bf.size(), Correct(p, m_bf), shared);
  EXPECT_GT(m_fl.size(), 0.7 * m_bf.size());
  EXPECT_GT(shared, 0.6 * m_bf.size());
  EXPECT_GT(Correct(p, m_fl), 0.9 * m_fl.size());

  // Float descriptors (SIFT) go to randomised KD-trees.
  cv::Ptr<cv::SIFT> sift = cv::SIFT::create(800);
  FeatureSet sa, sb;
  sift->detectAndCompute(p.a, cv::noArray(), sa.keypoints, sa.descriptors);
  sift->detectAndCompute(p.b, cv::noArray(), sb.keypoints, sb.descriptors);
  const auto s_bf = MatchDescriptors(sa.descriptors, sb.descriptors, bf);
  const auto s_fl = MatchDescriptors(sa.descriptors, sb.descriptors, flann);
  std::printf("KD-tree: %zu matches, brute force %zu\n", s_fl.size(), s_bf.size());
  EXPECT_GT(s_fl.size(), 0.85 * s_bf.size());
  EXPECT_LE(s_fl.size(), s_bf.size() + 5);

  MatchOptions bad;
  bad.matcher = "annoy";
  EXPECT_THROW(bad.Check(), InputError);
  bad = {};
  bad.lsh_key_bits = 2;
  EXPECT_THROW(bad.Check(), InputError);
}

// The reference: every train keypoint within the radius, no grid.
std::vector<cv::DMatch> BruteForceWindow(const FeatureSet& q, const std::vector<cv::Point2f>& pred,
                                         const FeatureSet& t, double r,
                                         const WindowMatchOptions& o) {
  std::vector<cv::DMatch> cand;
  for (int i = 0; i < q.descriptors.rows; ++i) {
    double best = 1e9, second = 1e9;
    int bj = -1;
    for (int j = 0; j < t.descriptors.rows; ++j) {
      if (cv::norm(t.keypoints[j].pt - pred[i]) > r) continue;
      const double d = cv::norm(q.descriptors.row(i), t.descriptors.row(j), cv::NORM_HAMMING);
      if (d < best) {
        second = best;
        best = d;
        bj = j;
      } else if (d < second) {
        second = d;
      }
    }
    if (bj < 0 || best > o.max_distance || (second < 1e9 && !(best < o.ratio * second))) continue;
    cand.emplace_back(i, bj, static_cast<float>(best));
  }
  std::vector<cv::DMatch> out;
  for (const auto& c : cand) {
    bool best_for_train = true;
    for (const auto& d : cand)
      if (d.trainIdx == c.trainIdx &&
          (d.distance < c.distance || (d.distance == c.distance && d.queryIdx < c.queryIdx)))
        best_for_train = false;
    if (best_for_train) out.push_back(c);
  }
  return out;
}

TEST(WindowMatchingTest, MatchesAroundPredictionsLikeABruteForceSearch) {
  const WarpedPair p = MakePair(2, kMildH);
  // Predictions: the true positions plus up to 4 px of noise.
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> noise(-4, 4);
  std::vector<cv::Point2f> pred;
  for (const auto& k : p.fa.keypoints)
    pred.push_back(Map(p.h, k.pt) + cv::Point2f(noise(rng), noise(rng)));
  const WindowMatchOptions o;
  const auto m = MatchInWindow(p.fa.keypoints, p.fa.descriptors, pred, p.fb.keypoints,
                               p.fb.descriptors, 10.0, o);
  const auto ref = BruteForceWindow(p.fa, pred, p.fb, 10.0, o);
  const auto global = MatchDescriptors(p.fa.descriptors, p.fb.descriptors, MatchOptions{});
  std::printf("window: %zu matches (%d correct), reference %zu, global ratio+mutual %zu (%d)\n",
              m.size(), Correct(p, m), ref.size(), global.size(), Correct(p, global));
  ASSERT_EQ(m.size(), ref.size());
  for (size_t i = 0; i < m.size(); ++i) {
    EXPECT_EQ(m[i].queryIdx, ref[i].queryIdx);
    EXPECT_EQ(m[i].trainIdx, ref[i].trainIdx);
  }
  // Nearly all within 3 px (the rest are neighbouring corners inside the window).
  EXPECT_GT(Correct(p, m), 0.96 * m.size());
  EXPECT_GT(m.size(), global.size());  // The prior admits matches the global ratio test drops.
  // Predictions 60 px off: (almost) nothing right inside a 10 px window.
  std::vector<cv::Point2f> wrong = pred;
  for (auto& w : wrong) w += cv::Point2f(60, 0);
  const auto off =
      MatchInWindow({}, p.fa.descriptors, wrong, p.fb.keypoints, p.fb.descriptors, 10.0, o);
  EXPECT_LT(Correct(p, off), 5);
  // The octave check: keypoints of other levels are not candidates.
  WindowMatchOptions same_level;
  same_level.max_octave_difference = 0;
  for (const auto& d : MatchInWindow(p.fa.keypoints, p.fa.descriptors, pred, p.fb.keypoints,
                                     p.fb.descriptors, 10.0, same_level))
    EXPECT_EQ(p.fa.keypoints[d.queryIdx].octave, p.fb.keypoints[d.trainIdx].octave);
  // Non-finite predictions skip their query.
  std::vector<cv::Point2f> none(pred.size(), cv::Point2f(NAN, NAN));
  EXPECT_TRUE(
      MatchInWindow({}, p.fa.descriptors, none, p.fb.keypoints, p.fb.descriptors, 10.0, o).empty());
  // Bad input.
  EXPECT_THROW(MatchInWindow({}, p.fa.descriptors, {}, p.fb.keypoints, p.fb.descriptors, 10.0, o),
               InputError);
  EXPECT_THROW(
      MatchInWindow({}, p.fa.descriptors, pred, p.fb.keypoints, p.fb.descriptors, 10.0, same_level),
      InputError);
  EXPECT_THROW(MatchInWindow({}, p.fa.descriptors, pred, p.fb.keypoints, p.fb.descriptors, -1.0, o),
               InputError);
  WindowMatchOptions bad;
  bad.ratio = 0;
  EXPECT_THROW(bad.Check(), InputError);
}

TEST(KeypointGridTest, SameAsALinearScan) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> x(0, 752), y(0, 480);
  std::vector<cv::KeyPoint> kps;
  for (int i = 0; i < 2000; ++i) kps.emplace_back(cv::Point2f(x(rng), y(rng)), 7.f);
  const KeypointGrid grid(kps, 12.f);
  for (int q = 0; q < 200; ++q) {
    const cv::Point2f c(x(rng) * 1.2f - 70, y(rng) * 1.2f - 50);
    const float r = 3.f + q % 40;
    std::vector<int> got, want;
    grid.Query(c, r, &got);
    for (int i = 0; i < static_cast<int>(kps.size()); ++i)
      if (cv::norm(kps[i].pt - c) <= r) want.push_back(i);
    std::sort(got.begin(), got.end());
    ASSERT_EQ(got, want) << c << " r " << r;
  }
  std::vector<int> out;
  grid.Query({1e30f, -1e30f}, 5.f, &out);
  EXPECT_TRUE(out.empty());
  KeypointGrid({}, 10.f).Query({0, 0}, 100.f, &out);
  EXPECT_TRUE(out.empty());
}

// Nearest-neighbour matches without ratio test or mutual check: what GMS is made for.
std::vector<cv::DMatch> NearestNeighbours(const FeatureSet& a, const FeatureSet& b) {
  MatchOptions o;
  o.ratio = 1.0;
  o.mutual = false;
  return MatchDescriptors(a.descriptors, b.descriptors, o);
}

void ExpectGmsSeparates(const WarpedPair& p, const GmsOptions& o, double min_precision,
                        double min_recall, const char* what) {
  const auto nn = NearestNeighbours(p.fa, p.fb);
  const auto kept = MatchGms(p.a.size(), p.fa.keypoints, p.b.size(), p.fb.keypoints, nn, o);
  const int correct_nn = Correct(p, nn), correct_kept = Correct(p, kept);
  const double precision = kept.empty() ? 0 : static_cast<double>(correct_kept) / kept.size();
  const double recall = static_cast<double>(correct_kept) / std::max(1, correct_nn);
  std::printf(
      "GMS %s: %zu nearest neighbours (%d correct) -> %zu kept, precision %.3f recall %.3f\n", what,
      nn.size(), correct_nn, kept.size(), precision, recall);
  EXPECT_GT(precision, min_precision) << what;
  EXPECT_GT(recall, min_recall) << what;
}

TEST(GmsTest, SeparatesTrueFromFalseNearestNeighbours) {
  const WarpedPair p = MakePair(4, kMildH, 5000);
  // Precision counts matches within 3 px; GMS judges whole cells (37 x 24 px here), so a
  // wrong neighbour inside the right cell pair survives it (RANSAC comes next).
  ExpectGmsSeparates(p, GmsOptions{}, 0.93, 0.9, "homography");
  // Kept matches come out in input order and are a subset.
  const auto nn = NearestNeighbours(p.fa, p.fb);
  const auto kept =
      MatchGms(p.a.size(), p.fa.keypoints, p.b.size(), p.fb.keypoints, nn, GmsOptions{});
  for (size_t i = 1; i < kept.size(); ++i) EXPECT_LT(kept[i - 1].queryIdx, kept[i].queryIdx);
  // Random matches: GMS keeps next to nothing.
  std::mt19937 rng(8);
  std::uniform_int_distribution<int> qa(0, static_cast<int>(p.fa.keypoints.size()) - 1),
      qb(0, static_cast<int>(p.fb.keypoints.size()) - 1);
  std::vector<cv::DMatch> random;
  for (int i = 0; i < 5000; ++i) random.emplace_back(qa(rng), qb(rng), 0.f);
  EXPECT_LT(
      MatchGms(p.a.size(), p.fa.keypoints, p.b.size(), p.fb.keypoints, random, GmsOptions{}).size(),
      50u);
  EXPECT_TRUE(
      MatchGms(p.a.size(), p.fa.keypoints, p.b.size(), p.fb.keypoints, {}, GmsOptions{}).empty());
}

TEST(GmsTest, RotationAndScaleVariants) {
  // 90 degrees about the centre: the plain neighbourhood fails, the rotated one works.
  const cv::Matx33d c(1, 0, -376, 0, 1, -240, 0, 0, 1);
  const cv::Matx33d rot = c.inv() * cv::Matx33d(0, -1, 0, 1, 0, 0, 0, 0, 1) * c;
  const WarpedPair p = MakePair(6, rot, 5000);
  GmsOptions plain, rotating;
  rotating.with_rotation = true;
  const auto nn = NearestNeighbours(p.fa, p.fb);
  const size_t kept_plain =
      MatchGms(p.a.size(), p.fa.keypoints, p.b.size(), p.fb.keypoints, nn, plain).size();
  std::printf("GMS rotated 90 deg: plain keeps %zu\n", kept_plain);
  ExpectGmsSeparates(p, rotating, 0.87, 0.75, "rotation 90 deg");
  EXPECT_LT(kept_plain, static_cast<size_t>(Correct(p, nn)) / 3);
  // Zoom by 2 (the second image shows the middle quarter of the first).
  const cv::Matx33d zoom =
      cv::Matx33d(1, 0, 376, 0, 1, 240, 0, 0, 1) * cv::Matx33d(2, 0, 0, 0, 2, 0, 0, 0, 1) * c;
  const WarpedPair z = MakePair(7, zoom, 5000);
  GmsOptions scaling;
  scaling.with_scale = true;
  ExpectGmsSeparates(z, scaling, 0.8, 0.9, "zoom 2");
  GmsOptions unscaled;
  const auto znn = NearestNeighbours(z.fa, z.fb);
  const auto z_plain =
      MatchGms(z.a.size(), z.fa.keypoints, z.b.size(), z.fb.keypoints, znn, unscaled);
  std::printf("GMS zoom 2 without scales: %zu kept, %d correct\n", z_plain.size(),
              Correct(z, z_plain));
  EXPECT_LT(Correct(z, z_plain), Correct(z, MatchGms(z.a.size(), z.fa.keypoints, z.b.size(),
                                                     z.fb.keypoints, znn, scaling)));
  GmsOptions bad;
  bad.grid_size = 1;
  EXPECT_THROW(bad.Check(), InputError);
}

// Two pinhole views of random 3D points, plus outlier correspondences.
struct TwoViews {
  cv::Matx33d k{500, 0, 376, 0, 500, 240, 0, 0, 1};
  cv::Matx33d r;  // camera2_from_camera1
  cv::Vec3d t;
  std::vector<cv::KeyPoint> k1, k2;
  std::vector<cv::DMatch> matches;
  std::vector<char> inlier;
};

TwoViews MakeTwoViews(int inliers, int outliers, double noise_px) {
  TwoViews v;
  cv::Rodrigues(cv::Vec3d(0.02, -0.08, 0.03), v.r);
  v.t = cv::Vec3d(0.5, 0.05, 0.1);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> ux(-3, 3), uy(-2, 2), uz(4, 12), px(0, 752), py(0, 480);
  std::normal_distribution<double> n(0, noise_px);
  auto project = [&](const cv::Vec3d& x) {
    const cv::Vec3d p = v.k * x;
    return cv::Point2f(static_cast<float>(p[0] / p[2] + n(rng)),
                       static_cast<float>(p[1] / p[2] + n(rng)));
  };
  while (static_cast<int>(v.k1.size()) < inliers) {
    const cv::Vec3d x(ux(rng), uy(rng), uz(rng));
    const cv::Vec3d x2 = v.r * x + v.t;
    const cv::Point2f a = project(x), b = project(x2);
    if (x2[2] <= 0 || b.x < 0 || b.y < 0 || b.x >= 752 || b.y >= 480) continue;
    v.k1.emplace_back(a, 7.f);
    v.k2.emplace_back(b, 7.f);
    v.inlier.push_back(1);
  }
  for (int i = 0; i < outliers; ++i) {
    v.k1.emplace_back(cv::Point2f(px(rng), py(rng)), 7.f);
    v.k2.emplace_back(cv::Point2f(px(rng), py(rng)), 7.f);
    v.inlier.push_back(0);
  }
  for (int i = 0; i < static_cast<int>(v.k1.size()); ++i) v.matches.emplace_back(i, i, 0.f);
  return v;
}

void CountKept(const TwoViews& v, const std::vector<cv::DMatch>& kept, int* true_kept,
               int* false_kept) {
  *true_kept = *false_kept = 0;
  for (const auto& m : kept) (v.inlier[m.queryIdx] ? *true_kept : *false_kept) += 1;
}

TEST(EpipolarRansacTest, FundamentalSeparatesInliersAndOutliers) {
  const TwoViews v = MakeTwoViews(300, 120, 0.3);
  for (const std::string method : {"magsac", "ransac"}) {
    EpipolarRansacOptions o;
    o.method = method;
    cv::Mat f;
    const auto kept = RejectByFundamental(v.k1, v.k2, v.matches, o, &f);
    int t = 0, fl = 0;
    CountKept(v, kept, &t, &fl);
    ASSERT_EQ(f.rows, 3);
    // The true correspondences (noise-free positions) lie on their epipolar lines.
    const cv::Matx33d F(f);
    std::vector<double> dist;
    for (int i = 0; i < 300; ++i) {
      const cv::Vec3d a(v.k1[i].pt.x, v.k1[i].pt.y, 1), b(v.k2[i].pt.x, v.k2[i].pt.y, 1);
      const cv::Vec3d l = F * a;
      dist.push_back(std::abs(b.dot(l)) / std::hypot(l[0], l[1]));
    }
    std::sort(dist.begin(), dist.end());
    const double median = dist[150], worst = dist.back();
    std::printf(
        "F %s: kept %d of 300 inliers and %d of 120 outliers; inlier distance median "
        "%.2f, worst %.2f px\n",
        method.c_str(), t, fl, median, worst);
    EXPECT_LT(median, method == "magsac" ? 0.5 : 0.8) << method;  // noise: 0.3 px a coordinate
    // Classic RANSAC keeps its best minimal-sample model: fewer inliers, looser fit.
    EXPECT_GE(t, method == "magsac" ? 295 : 270) << method;
    EXPECT_LE(fl, 3) << method;
    EXPECT_LT(worst, method == "magsac" ? 3.0 : 6.0) << method;
  }
  EXPECT_TRUE(RejectByFundamental(v.k1, v.k2,
                                  std::vector<cv::DMatch>(v.matches.begin(), v.matches.begin() + 7),
                                  EpipolarRansacOptions{})
                  .empty());
}

TEST(EpipolarRansacTest, EssentialRecoversTheRelativePose) {
  const TwoViews v = MakeTwoViews(300, 120, 0.3);
  cv::Mat e;
  const auto kept = RejectByEssential(v.k1, v.k2, v.matches, v.k, EpipolarRansacOptions{}, &e);
  int t = 0, fl = 0;
  CountKept(v, kept, &t, &fl);
  ASSERT_EQ(e.rows, 3);
  std::vector<cv::Point2f> p1, p2;
  for (const auto& m : kept) {
    p1.push_back(v.k1[m.queryIdx].pt);
    p2.push_back(v.k2[m.trainIdx].pt);
  }
  cv::Mat r, tr;
  cv::recoverPose(e, p1, p2, cv::Mat(v.k), r, tr);
  const cv::Matx33d dr = cv::Matx33d(r) * v.r.t();
  const double angle_err = std::acos(std::clamp((cv::trace(dr) - 1) / 2, -1.0, 1.0)) * 180 / CV_PI;
  const cv::Vec3d t_est(tr.at<double>(0), tr.at<double>(1), tr.at<double>(2));
  const double t_err =
      std::acos(std::clamp(t_est.dot(v.t) / cv::norm(t_est) / cv::norm(v.t), -1.0, 1.0)) * 180 /
      CV_PI;
  std::printf(
      "E: kept %d of 300 inliers and %d of 120 outliers; rotation error %.3f deg, "
      "translation direction error %.2f deg\n",
      t, fl, angle_err, t_err);
  EXPECT_GE(t, 290);
  EXPECT_LE(fl, 3);
  EXPECT_LT(angle_err, 0.3);
  EXPECT_LT(t_err, 3.0);
  EpipolarRansacOptions bad;
  bad.method = "lmeds";
  EXPECT_THROW(bad.Check(), InputError);
  bad = {};
  bad.threshold_px = 0;
  EXPECT_THROW(RejectByEssential(v.k1, v.k2, v.matches, v.k, bad), InputError);
}

}  // namespace
}  // namespace inspectmap
