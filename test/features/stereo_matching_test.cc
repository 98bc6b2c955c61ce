// Rectified stereo matching: the gates on hand-made keypoints (row band, octave,
// disparity range, Hamming threshold, ties), then ORB on a synthetic texture and on the
// EuRoC frame against the same image shifted left by a known fractional disparity
// (matched share, median disparity error with and without sub-pixel refinement, both
// fits, gross errors), unrelated right content, empty and bad input, determinism.
#include "features/stereo_matching.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <climits>
#include <cmath>
#include <cstdio>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "features/orb_extractor.h"
#include "io/image_io.h"
#include "sensors/calibration.h"
#include "sensors/rectification.h"
#include "support/test_support.h"
#include "util/error.h"

namespace inspectmap {
namespace {

using test::SharedDataDir;

constexpr const char* kEurocMav = "euroc/V1_01_easy_first95/mav0";
constexpr const char* kEurocFrame = "1403715273262142976.png";
constexpr const char* kEuroc0 = "euroc/V1_01_easy_first95/mav0/cam0/data/1403715273262142976.png";
constexpr double kShift = 7.3;  // true disparity [px]

// A 32-byte descriptor row whose first `bits` bits are set.
void SetBits(cv::Mat* desc, int row, int bits) {
  uchar* p = desc->ptr<uchar>(row);
  std::fill(p, p + desc->cols, 0);
  for (int b = 0; b < bits; ++b) p[b / 8] |= static_cast<uchar>(1u << (b % 8));
}

cv::KeyPoint Kp(float u, float v, int octave) {
  cv::KeyPoint kp(u, v, 31.0f);
  kp.octave = octave;
  return kp;
}

// 752x480 texture at several scales (so that every pyramid level has corners).
cv::Mat Texture(uint64_t seed) {
  cv::RNG rng(seed);
  cv::Mat sum = cv::Mat::zeros(480, 752, CV_32F);
  for (double sigma : {1.0, 2.5, 6.0}) {
    cv::Mat noise(480, 752, CV_32F);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, 1.0);
    cv::GaussianBlur(noise, noise, cv::Size(), sigma);
    cv::Scalar mean, std;
    cv::meanStdDev(noise, mean, std);
    sum += noise / std[0];
  }
  cv::Mat out;
  cv::normalize(sum, sum, 15, 240, cv::NORM_MINMAX);
  sum.convertTo(out, CV_8U);
  return out;
}

// The right image of a rectified pair at constant disparity d: right(x) = left(x + d).
cv::Mat ShiftLeft(const cv::Mat& img, double d) {
  const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, -d, 0, 1, 0);
  cv::Mat out;
  cv::warpAffine(img, out, m, img.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  return out;
}

struct Pair {
  cv::Mat left_img, right_img;
  FeatureSet left, right;
};

Pair MakePair(const cv::Mat& left_img, const cv::Mat& right_img) {
  const OrbExtractor orb{OrbExtractorOptions{}};
  Pair p{left_img, right_img, orb.Extract(left_img), orb.Extract(right_img)};
  return p;
}

StereoMatches Match(const Pair& p, const StereoMatchOptions& o) {
  return MatchStereo(p.left.keypoints, p.left.descriptors, p.right.keypoints, p.right.descriptors,
                     p.left_img, p.right_img, o);
}

struct Errors {
  int left = 0, matched = 0;
  int matchable = 0;  // left keypoints with a right keypoint at the true position
  double recall = 0;  // share of those matched within 1 px
  double median = 0;  // median |disparity - truth| [px]
  double gross = 0;   // share of matches off by more than 1 px
  double matched_share = 0;
};

// A left keypoint is matchable if a right keypoint within one octave lies within
// max(1, s^octave_r) px of its true position (the right image is detected on its own).
std::vector<bool> Matchable(const Pair& p, double truth) {
  std::vector<bool> ok(p.left.keypoints.size(), false);
  for (size_t i = 0; i < ok.size(); ++i) {
    const cv::KeyPoint& l = p.left.keypoints[i];
    for (const cv::KeyPoint& r : p.right.keypoints) {
      const double tol = std::max(1.0, std::pow(1.2, r.octave));
      if (std::abs(r.octave - l.octave) <= 1 && std::abs(r.pt.y - l.pt.y) <= tol &&
          std::abs(r.pt.x - (l.pt.x - truth)) <= tol) {
        ok[i] = true;
        break;
      }
    }
  }
  return ok;
}

Errors Evaluate(const StereoMatches& m, double truth, const std::vector<bool>& matchable = {}) {
  Errors e;
  int recalled = 0;
  for (size_t i = 0; i < matchable.size(); ++i) {
    if (!matchable[i]) continue;
    ++e.matchable;
    if (m.right_index[i] >= 0 && std::abs(m.disparity[i] - truth) <= 1.0) ++recalled;
  }
  e.recall = e.matchable > 0 ? static_cast<double>(recalled) / e.matchable : 0.0;
  e.left = static_cast<int>(m.disparity.size());
  std::vector<double> err;
  int consistent = 0;
  for (size_t i = 0; i < m.disparity.size(); ++i) {
    if (m.right_index[i] < 0) {
      EXPECT_EQ(m.disparity[i], -1.0f);
      EXPECT_EQ(m.u_right[i], -1.0f);
      continue;
    }
    ++consistent;
    err.push_back(std::abs(m.disparity[i] - truth));
  }
  EXPECT_EQ(consistent, m.matched);
  e.matched = m.matched;
  if (err.empty()) return e;
  std::sort(err.begin(), err.end());
  e.median = err[err.size() / 2];
  e.gross =
      static_cast<double>(std::count_if(err.begin(), err.end(), [](double x) { return x > 1.0; })) /
      err.size();
  e.matched_share = static_cast<double>(e.matched) / e.left;
  return e;
}

void Print(const char* what, const Errors& e) {
  std::printf(
      "%-32s matched %4d / %4d (%.3f), recall %.3f of %4d matchable, median |d err| %.4f px, "
      "> 1 px %.4f\n",
      what, e.matched, e.left, e.matched_share, e.recall, e.matchable, e.median, e.gross);
}

// --- gates on hand-made keypoints (no images, no sub-pixel refinement) ---

TEST(StereoMatching, GatesOnHandMadeKeypoints) {
  const std::vector<cv::KeyPoint> left{Kp(100, 50, 0), Kp(200, 100, 0), Kp(300, 150, 0)};
  cv::Mat ld(3, 32, CV_8U);
  for (int i = 0; i < 3; ++i) SetBits(&ld, i, 0);
  const std::vector<cv::KeyPoint> right{
      Kp(95, 50.5f, 0),   // 0: in band, d = 5, 10 bits
      Kp(96, 53.0f, 0),   // 1: 3 px off the row (band 2 px at octave 0), 0 bits
      Kp(97, 50.0f, 2),   // 2: two octaves away, 0 bits
      Kp(101, 50.0f, 0),  // 3: negative disparity, 0 bits
      Kp(98, 52.3f, 1),   // 4: band 2.4 px at octave 1, d = 2, 5 bits -> best
      Kp(290, 150, 0),    // 5: the only candidate of left 2, 80 bits (> 75)
  };
  cv::Mat rd(6, 32, CV_8U);
  for (int j : {1, 2, 3}) SetBits(&rd, j, 0);
  SetBits(&rd, 0, 10);
  SetBits(&rd, 4, 5);
  SetBits(&rd, 5, 80);
  StereoMatchOptions o;
  o.subpixel = false;
  StereoMatches m = MatchStereo(left, ld, right, rd, cv::Mat(), cv::Mat(), o);
  ASSERT_EQ(m.right_index.size(), 3u);
  EXPECT_EQ(m.right_index[0], 4);
  EXPECT_FLOAT_EQ(m.u_right[0], 98.0f);
  EXPECT_FLOAT_EQ(m.disparity[0], 2.0f);
  EXPECT_EQ(m.sad[0], -1.0f);
  EXPECT_EQ(m.right_index[1], -1);
  EXPECT_EQ(m.right_index[2], -1);
  EXPECT_EQ(m.matched, 1);

  // A Hamming threshold of 80 admits right keypoint 5.
  o.max_hamming = 80;
  m = MatchStereo(left, ld, right, rd, cv::Mat(), cv::Mat(), o);
  EXPECT_EQ(m.right_index[2], 5);
  EXPECT_FLOAT_EQ(m.disparity[2], 10.0f);
  o.max_hamming = 75;

  // Disparity range: min 3 px removes keypoint 4 (d = 2); max 4 px then leaves nothing.
  o.min_disparity_px = 3.0;
  m = MatchStereo(left, ld, right, rd, cv::Mat(), cv::Mat(), o);
  EXPECT_EQ(m.right_index[0], 0);
  EXPECT_FLOAT_EQ(m.disparity[0], 5.0f);
  o.max_disparity_px = 4.0;
  m = MatchStereo(left, ld, right, rd, cv::Mat(), cv::Mat(), o);
  EXPECT_EQ(m.matched, 0);
  o.min_disparity_px = 0.0;
  o.max_disparity_px = 0.0;

  // A wider row band admits keypoint 1 (0 bits); two octaves of tolerance, keypoint 2
  // (also 0 bits): on equal distance the smaller u wins (96 over 97).
  o.row_tolerance_px = 3.5;
  m = MatchStereo(left, ld, right, rd, cv::Mat(), cv::Mat(), o);
  EXPECT_EQ(m.right_index[0], 1);
  o.row_tolerance_px = 2.0;
  o.max_octave_difference = 2;
  m = MatchStereo(left, ld, right, rd, cv::Mat(), cv::Mat(), o);
  EXPECT_EQ(m.right_index[0], 2);
  o.row_tolerance_px = 3.5;
  m = MatchStereo(left, ld, right, rd, cv::Mat(), cv::Mat(), o);
  EXPECT_EQ(m.right_index[0], 1);

  // Zero disparity is kept (min 0) but stored as 0.01 px.
  const std::vector<cv::KeyPoint> same{Kp(101, 50, 0)};
  cv::Mat sd(1, 32, CV_8U);
  SetBits(&sd, 0, 0);
  o = StereoMatchOptions{};
  o.subpixel = false;
  m = MatchStereo(same, sd, {Kp(101, 50, 0)}, sd, cv::Mat(), cv::Mat(), o);
  EXPECT_EQ(m.right_index[0], 0);
  EXPECT_FLOAT_EQ(m.disparity[0], 0.01f);
  EXPECT_FLOAT_EQ(m.u_right[0], 100.99f);
}

TEST(StereoMatching, EmptyAndBadInput) {
  const StereoMatchOptions o;
  const cv::Mat img = Texture(3);
  StereoMatches m = MatchStereo({}, cv::Mat(), {}, cv::Mat(), img, img, o);
  EXPECT_TRUE(m.u_right.empty());
  EXPECT_TRUE(m.disparity.empty());
  EXPECT_TRUE(m.right_index.empty());
  EXPECT_EQ(m.matched, 0);

  const Pair p = MakePair(img, ShiftLeft(img, kShift));
  ASSERT_GT(p.left.keypoints.size(), 100u);
  // No right keypoints: one "no match" per left keypoint.
  m = MatchStereo(p.left.keypoints, p.left.descriptors, {}, cv::Mat(), p.left_img, p.right_img, o);
  EXPECT_EQ(m.u_right.size(), p.left.keypoints.size());
  EXPECT_EQ(m.matched, 0);
  // Descriptor rows must match the keypoints; images must be there for sub-pixel work.
  EXPECT_THROW(MatchStereo(p.left.keypoints, p.left.descriptors.rowRange(0, 10), p.right.keypoints,
                           p.right.descriptors, p.left_img, p.right_img, o),
               InputError);
  EXPECT_THROW(MatchStereo(p.left.keypoints, p.left.descriptors, p.right.keypoints,
                           p.right.descriptors, cv::Mat(), p.right_img, o),
               InputError);
  cv::Mat float_desc;
  p.right.descriptors.convertTo(float_desc, CV_32F);
  EXPECT_THROW(MatchStereo(p.left.keypoints, p.left.descriptors, p.right.keypoints, float_desc,
                           p.left_img, p.right_img, o),
               InputError);
  StereoMatchOptions bad;
  bad.subpixel_fit = "cubic";
  EXPECT_THROW(bad.Check(), InputError);
  bad = StereoMatchOptions{};
  bad.max_disparity_px = -1;
  EXPECT_THROW(bad.Check(), InputError);
  bad = StereoMatchOptions{};
  bad.scale_factor = 1.0;
  EXPECT_THROW(bad.Check(), InputError);
  EXPECT_NO_THROW(StereoMatchOptions{}.Check());
}

// --- synthetic texture shifted by 7.3 px ---

TEST(StereoMatching, SyntheticShiftSubpixel) {
  const cv::Mat img = Texture(7);
  const Pair p = MakePair(img, ShiftLeft(img, kShift));
  ASSERT_GT(p.left.keypoints.size(), 800u);
  const std::vector<bool> ok = Matchable(p, kShift);
  StereoMatchOptions o;
  // About two thirds of the left keypoints have a right keypoint at the true position
  // (the right image is detected on its own); most of those must be found.
  const Errors sub = Evaluate(Match(p, o), kShift, ok);
  Print("synthetic, equiangular", sub);
  EXPECT_GT(sub.matchable, 0.5 * sub.left);
  EXPECT_GT(sub.matched_share, 0.5);
  EXPECT_GT(sub.recall, 0.8);
  EXPECT_LT(sub.median, 0.05);
  EXPECT_LT(sub.gross, 0.01);

  o.subpixel_fit = "parabola";
  const Errors parabola = Evaluate(Match(p, o), kShift, ok);
  Print("synthetic, parabola (ORB-SLAM)", parabola);
  EXPECT_GT(parabola.recall, 0.8);
  EXPECT_LT(parabola.median, 0.15);
  EXPECT_LT(parabola.gross, 0.01);
  EXPECT_LT(sub.median, 0.5 * parabola.median);

  o.subpixel = false;
  const Errors whole = Evaluate(Match(p, o), kShift, ok);
  Print("synthetic, no sub-pixel", whole);
  EXPECT_GT(whole.matched_share, 0.5);
  EXPECT_GT(whole.median, 0.2);  // whole pixels: 0.3 px off at best
}

TEST(StereoMatching, UnrelatedRightImageGivesFewMatches) {
  const Pair p = MakePair(Texture(7), Texture(8));
  const Errors e = Evaluate(Match(p, StereoMatchOptions{}), kShift);
  Print("synthetic, unrelated right image", e);
  EXPECT_LT(e.matched, 0.03 * e.left);
}

TEST(StereoMatching, Deterministic) {
  const cv::Mat img = Texture(11);
  const Pair p = MakePair(img, ShiftLeft(img, 4.6));
  const StereoMatches a = Match(p, StereoMatchOptions{});
  const StereoMatches b = Match(p, StereoMatchOptions{});
  EXPECT_EQ(a.right_index, b.right_index);
  EXPECT_EQ(a.u_right, b.u_right);
  EXPECT_EQ(a.disparity, b.disparity);
  EXPECT_EQ(a.sad, b.sad);
  EXPECT_EQ(a.matched, b.matched);
}

// --- the EuRoC frame shifted by 7.3 px ---

TEST(StereoMatching, EurocFrameShift) {
  IM_REQUIRE_SHARED_DATA(kEuroc0);
  cv::setNumThreads(1);
  const cv::Mat img = LoadImage(SharedDataDir() / kEuroc0, ImageLoadMode::kGray);
  const Pair p = MakePair(img, ShiftLeft(img, kShift));
  ASSERT_GT(p.left.keypoints.size(), 800u);
  const std::vector<bool> ok = Matchable(p, kShift);
  StereoMatchOptions o;
  const Errors sub = Evaluate(Match(p, o), kShift, ok);
  Print("EuRoC, equiangular", sub);
  EXPECT_GT(sub.matched_share, 0.5);
  EXPECT_GT(sub.recall, 0.75);
  EXPECT_LT(sub.median, 0.05);
  EXPECT_LT(sub.gross, 0.01);

  o.subpixel_fit = "parabola";
  const Errors parabola = Evaluate(Match(p, o), kShift, ok);
  Print("EuRoC, parabola (ORB-SLAM)", parabola);
  EXPECT_LT(parabola.median, 0.15);
  EXPECT_LT(sub.median, 0.5 * parabola.median);
  o.subpixel = false;
  Print("EuRoC, no sub-pixel", Evaluate(Match(p, o), kShift, ok));

  // Timing (reported, not asserted: the machine is shared): best of 20 runs.
  for (bool subpixel : {true, false}) {
    o = StereoMatchOptions{};
    o.subpixel = subpixel;
    double best_ms = 1e9;
    int matched = 0;
    for (int k = 0; k < 20; ++k) {
      const auto t0 = std::chrono::steady_clock::now();
      const StereoMatches r = Match(p, o);
      const auto t1 = std::chrono::steady_clock::now();
      matched += r.matched;
      best_ms = std::min(best_ms, std::chrono::duration<double, std::milli>(t1 - t0).count());
    }
    std::printf("EuRoC %zu x %zu keypoints, subpixel %d: best %.3f ms (%d matched)\n",
                p.left.keypoints.size(), p.right.keypoints.size(), subpixel ? 1 : 0, best_ms,
                matched / 20);
  }
}

// --- a real pair: EuRoC cam0 / cam1, rectified ---

// The matches must be many, inside the disparity range of the room (nearest 0.5 m) and
// on the rectified rows; as a reference, OpenCV's semi-global block matching (dense,
// 1/16 px) at the left keypoints, where it is valid and locally smooth: the sub-pixel
// disparities must agree with it better than the whole-pixel ones.
TEST(StereoMatching, EurocRectifiedPair) {
  IM_REQUIRE_SHARED_DATA(kEurocMav);
  const auto dir = SharedDataDir() / kEurocMav;
  const StereoRectification rect = RectifyStereo(ReadEurocCameraYaml(dir / "cam0/sensor.yaml"),
                                                 ReadEurocCameraYaml(dir / "cam1/sensor.yaml"));
  cv::Mat left, right;
  cv::remap(LoadImage(dir / "cam0/data" / kEurocFrame, ImageLoadMode::kGray), left, rect.left_map_x,
            rect.left_map_y, cv::INTER_LINEAR);
  cv::remap(LoadImage(dir / "cam1/data" / kEurocFrame, ImageLoadMode::kGray), right,
            rect.right_map_x, rect.right_map_y, cv::INTER_LINEAR);
  const Pair p = MakePair(left, right);
  const double bf = rect.rectified->fx() * rect.baseline_m;
  StereoMatchOptions o;
  o.max_disparity_px = bf / 0.5;
  const StereoMatches m = Match(p, o);
  o.subpixel = false;
  const StereoMatches whole = Match(p, o);
  cv::Ptr<cv::StereoSGBM> sgbm = cv::StereoSGBM::create(0, 64, 5, 8 * 25, 32 * 25, 1, 0, 10);
  cv::Mat sgbm16;
  sgbm->compute(left, right, sgbm16);  // CV_16S, disparity x 16
  // The reference at (u, v) if valid and within 1 px over the 3x3 neighbourhood.
  auto reference = [&](const cv::Point2f& pt, float* out) {
    const int x = cvRound(pt.x), y = cvRound(pt.y);
    if (x < 1 || y < 1 || x >= sgbm16.cols - 1 || y >= sgbm16.rows - 1) return false;
    short lo = SHRT_MAX, hi = SHRT_MIN;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const short v = sgbm16.at<short>(y + dy, x + dx);
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
    if (lo <= 0 || hi - lo > 16) return false;
    // Bilinear at the keypoint's sub-pixel position.
    const float fx = pt.x - (x - 1), fy = pt.y - (y - 1);
    const int x0 = x - 1 + static_cast<int>(fx), y0 = y - 1 + static_cast<int>(fy);
    const float ax = pt.x - x0, ay = pt.y - y0;
    auto at = [&](int yy, int xx) { return sgbm16.at<short>(yy, xx) / 16.0f; };
    *out = (1 - ay) * ((1 - ax) * at(y0, x0) + ax * at(y0, x0 + 1)) +
           ay * ((1 - ax) * at(y0 + 1, x0) + ax * at(y0 + 1, x0 + 1));
    return true;
  };
  std::vector<float> d, err_sub, err_whole;
  int off = 0;
  for (size_t i = 0; i < m.disparity.size(); ++i) {
    if (m.right_index[i] < 0) continue;
    d.push_back(m.disparity[i]);
    EXPECT_GE(m.disparity[i], 0.0f);
    EXPECT_LE(m.disparity[i], o.max_disparity_px);
    const cv::KeyPoint& r = p.right.keypoints[m.right_index[i]];
    EXPECT_LE(std::abs(r.pt.y - p.left.keypoints[i].pt.y), 2.0 * std::pow(1.2, r.octave));
    ASSERT_EQ(whole.right_index[i], m.right_index[i]);
    if (std::abs(whole.disparity[i] - m.disparity[i]) >
        std::max(1.0, std::pow(1.2, p.left.keypoints[i].octave)))
      ++off;
    float ref;
    if (reference(p.left.keypoints[i].pt, &ref)) {
      err_sub.push_back(std::abs(m.disparity[i] - ref));
      err_whole.push_back(std::abs(whole.disparity[i] - ref));
    }
  }
  ASSERT_FALSE(d.empty());
  ASSERT_GT(err_sub.size(), 100u);
  std::sort(d.begin(), d.end());
  auto median = [](std::vector<float> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  auto share_above = [](const std::vector<float>& v, float t) {
    return static_cast<double>(std::count_if(v.begin(), v.end(), [t](float x) { return x > t; })) /
           v.size();
  };
  std::printf(
      "EuRoC rectified: bf %.2f px m, matched %d / %zu (whole pixels %d), disparity "
      "10/50/90%% %.2f / %.2f / %.2f px, sub-pixel vs whole beyond the quantisation %d\n",
      bf, m.matched, p.left.keypoints.size(), whole.matched, d[d.size() / 10], d[d.size() / 2],
      d[d.size() * 9 / 10], off);
  std::printf(
      "  vs SGBM at %zu keypoints: sub-pixel median %.3f px, > 1 px %.3f, > 3 px %.3f; "
      "whole pixels median %.3f px, > 1 px %.3f, > 3 px %.3f\n",
      err_sub.size(), median(err_sub), share_above(err_sub, 1), share_above(err_sub, 3),
      median(err_whole), share_above(err_whole, 1), share_above(err_whole, 3));
  EXPECT_GT(m.matched, 0.3 * p.left.keypoints.size());
  // The Vicon room: mostly 1.5 - 8 m away, i.e. disparities of a few to ~30 px.
  EXPECT_GT(d[d.size() / 2], 3.0);
  EXPECT_LT(d[d.size() / 2], 40.0);
  EXPECT_LT(median(err_sub), 0.5);
  EXPECT_LT(median(err_sub), median(err_whole));
  EXPECT_LT(share_above(err_sub, 3), 0.05);
}

}  // namespace
}  // namespace inspectmap
