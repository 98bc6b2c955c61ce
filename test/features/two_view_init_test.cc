// Two-view initialisation on synthetic scenes: a general point cloud (fundamental), a
// plane (homography), pure rotation and too few matches (clean failures), a distorted
// camera, determinism, the ORB-SLAM scores on hand-made matches, and the options.
#include "features/two_view_init.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>

#include "util/error.h"
#include "util/options.h"

namespace inspectmap {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

std::unique_ptr<CameraModel> Pinhole() {
  return MakeCameraModel(CameraModelType::kPinhole, 752, 480, 458.654, 457.296, 367.215, 248.375);
}

std::unique_ptr<CameraModel> RadTan() {
  return MakeCameraModel(CameraModelType::kRadTan, 752, 480, 458.654, 457.296, 367.215, 248.375,
                         {-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05});
}

enum class Shape { kCloud, kPlane };

struct Scene {
  SE3 cam2_from_cam1;
  std::vector<Eigen::Vector2d> px1, px2;
  std::vector<Eigen::Vector3d> truth;  // Per match, in frame 1 [m].
  std::vector<char> outlier;           // Per match.
};

// The camera centre moves `baseline` m sideways (+x) and turns by 2 deg yaw, 1 deg pitch.
SE3 Motion(double baseline) {
  const Eigen::Quaterniond q(Eigen::AngleAxisd(2.0 * kDeg, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(1.0 * kDeg, Eigen::Vector3d::UnitX()));
  const Eigen::Vector3d centre(baseline, 0.02 * baseline, 0.0);
  return SE3(q, -(q * centre));
}

// `count` matches seen by both frames with Gaussian pixel noise in both: 1 px RMS image
// displacement by default (sigma_axis = 1 / sqrt(2) px per coordinate), a share
// `outliers` of them with the frame-2 pixel replaced by a random one.
Scene MakeScene(const CameraModel& camera, Shape shape, double baseline, int count, int seed,
                double sigma_axis_px = 1.0 / std::sqrt(2.0), double outliers = 0.1) {
  Scene s;
  s.cam2_from_cam1 = Motion(baseline);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(20.0, camera.width() - 21.0);
  std::uniform_real_distribution<double> v(20.0, camera.height() - 21.0);
  std::uniform_real_distribution<double> depth(2.0, 8.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, sigma_axis_px);
  while (static_cast<int>(s.px1.size()) < count) {
    const Eigen::Vector2d uv1(u(rng), v(rng));
    const Eigen::Vector3d ray = camera.Unproject(uv1);
    // The plane Z = 4 + 0.4 X + 0.3 Y, or a depth drawn in 2..8 m.
    const double z =
        shape == Shape::kPlane ? 4.0 / (1.0 - 0.4 * ray.x() - 0.3 * ray.y()) : depth(rng);
    const Eigen::Vector3d p1 = z * ray;
    Eigen::Vector2d uv2;
    if (!camera.Project(s.cam2_from_cam1 * p1, &uv2) || !camera.InImage(uv2, 2.0)) continue;
    const bool bad = unit(rng) < outliers;
    s.truth.push_back(p1);
    s.outlier.push_back(bad);
    s.px1.push_back(uv1 + Eigen::Vector2d(noise(rng), noise(rng)));
    s.px2.push_back(bad ? Eigen::Vector2d(u(rng), v(rng))
                        : Eigen::Vector2d(uv2 + Eigen::Vector2d(noise(rng), noise(rng))));
  }
  return s;
}

struct Errors {
  double rotation_deg = 0, translation_deg = 0;
  double median_point = 0, p90_point = 0;  // Relative point errors [-].
  int compared = 0, outliers_kept = 0;
};

Errors Compare(const Scene& s, const TwoViewInitResult& r) {
  Errors e;
  const Eigen::Matrix3d dR =
      r.cam2_from_cam1.rotation().matrix() * s.cam2_from_cam1.rotation().matrix().transpose();
  e.rotation_deg = Eigen::AngleAxisd(dR).angle() / kDeg;
  const Eigen::Vector3d t_true = s.cam2_from_cam1.translation();
  const double cos_t =
      std::clamp(r.cam2_from_cam1.translation().dot(t_true.normalized()), -1.0, 1.0);
  e.translation_deg = std::acos(cos_t) / kDeg;
  std::vector<double> rel;
  for (size_t i = 0; i < s.truth.size(); ++i) {
    if (!r.triangulated[i]) continue;
    if (s.outlier[i]) {
      ++e.outliers_kept;
      continue;
    }
    rel.push_back((r.points_cam1[i] * t_true.norm() - s.truth[i]).norm() / s.truth[i].norm());
  }
  e.compared = static_cast<int>(rel.size());
  if (!rel.empty()) {
    std::sort(rel.begin(), rel.end());
    e.median_point = rel[rel.size() / 2];
    e.p90_point = rel[rel.size() * 9 / 10];
  }
  return e;
}

void Print(const char* name, const TwoViewInitResult& r, const Errors& e) {
  std::printf(
      "%s: ok=%d model=%s S_H=%.1f S_F=%.1f R_H=%.3f inliers=%d triangulated=%d parallax=%.2f "
      "deg rot_err=%.3f deg t_err=%.3f deg point_err median=%.2f%% p90=%.2f%% outliers_kept=%d "
      "failure='%s'\n",
      name, r.ok, r.model.c_str(), r.score_h, r.score_f, r.ratio_h, r.inliers, r.num_triangulated,
      r.parallax_deg, e.rotation_deg, e.translation_deg, 100 * e.median_point, 100 * e.p90_point,
      e.outliers_kept, r.failure.c_str());
}

void ExpectGoodReconstruction(const Scene& s, const TwoViewInitResult& r, const char* model) {
  ASSERT_TRUE(r.ok) << r.failure;
  EXPECT_EQ(r.model, model);
  EXPECT_TRUE(r.failure.empty());
  EXPECT_NEAR(r.cam2_from_cam1.translation().norm(), 1.0, 1e-9);
  ASSERT_EQ(r.points_cam1.size(), s.px1.size());
  ASSERT_EQ(r.triangulated.size(), s.px1.size());
  EXPECT_EQ(r.num_triangulated,
            std::count(r.triangulated.begin(), r.triangulated.end(), static_cast<char>(1)));
  const Errors e = Compare(s, r);
  EXPECT_LT(e.rotation_deg, 0.5);
  EXPECT_LT(e.translation_deg, 2.0);
  EXPECT_LT(e.median_point, 0.05);
  EXPECT_LT(e.p90_point, 0.15);
  const int true_inliers =
      static_cast<int>(std::count(s.outlier.begin(), s.outlier.end(), static_cast<char>(0)));
  EXPECT_GT(e.compared, 0.8 * true_inliers);
  EXPECT_LE(e.outliers_kept, 3);
  EXPECT_GE(r.parallax_deg, 1.0);
}

TEST(TwoViewInitTest, GeneralSceneChoosesFundamental) {
  const auto camera = Pinhole();
  const Scene s = MakeScene(*camera, Shape::kCloud, 0.3, 500, 1);
  const TwoViewInitResult r = InitializeTwoView(*camera, s.px1, s.px2);
  Print("cloud", r, Compare(s, r));
  EXPECT_LT(r.ratio_h, 0.40);
  ExpectGoodReconstruction(s, r, "fundamental");
}

TEST(TwoViewInitTest, GeneralSceneOverSeveralSeeds) {
  const auto camera = Pinhole();
  for (int seed = 2; seed <= 6; ++seed) {
    const Scene s = MakeScene(*camera, Shape::kCloud, 0.3, 500, seed);
    const TwoViewInitResult r = InitializeTwoView(*camera, s.px1, s.px2);
    Print(("cloud seed " + std::to_string(seed)).c_str(), r, Compare(s, r));
    ExpectGoodReconstruction(s, r, "fundamental");
  }
}

TEST(TwoViewInitTest, PlanarSceneChoosesHomography) {
  const auto camera = Pinhole();
  for (int seed = 1; seed <= 5; ++seed) {
    const Scene s = MakeScene(*camera, Shape::kPlane, 0.3, 500, seed);
    const TwoViewInitResult r = InitializeTwoView(*camera, s.px1, s.px2);
    Print(("plane seed " + std::to_string(seed)).c_str(), r, Compare(s, r));
    EXPECT_GT(r.ratio_h, 0.40);
    ExpectGoodReconstruction(s, r, "homography");
  }
}

// The harsher reading of "1 px noise": sigma = 1 px per coordinate, as large as the
// sigma_px the scores assume. The general scene still works.
TEST(TwoViewInitTest, GeneralSceneAtOnePixelPerAxis) {
  const auto camera = Pinhole();
  for (int seed = 1; seed <= 3; ++seed) {
    const Scene s = MakeScene(*camera, Shape::kCloud, 0.3, 500, seed, 1.0);
    const TwoViewInitResult r = InitializeTwoView(*camera, s.px1, s.px2);
    Print(("cloud sigma 1/axis seed " + std::to_string(seed)).c_str(), r, Compare(s, r));
    ExpectGoodReconstruction(s, r, "fundamental");
  }
}

// With sigma = sigma_px = 1 px per coordinate, ORB-SLAM's scores put a plane at
// R_H ~= 0.41 (expected per match and direction: H 2.89 = E[(5.991 - X)+], X ~ 2 chi2(2)
// truncated at 5.991; F 4.17, X ~ 2 chi2(1) truncated at 3.841), on the 0.40 threshold:
// model selection needs sigma_px above the real noise. This pins that margin.
TEST(TwoViewInitTest, PlanarRatioAtSigmaEqualToNoise) {
  const auto camera = Pinhole();
  double sum = 0;
  constexpr int kSeeds = 5;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    const Scene s = MakeScene(*camera, Shape::kPlane, 0.3, 500, seed, 1.0, 0.0);
    const TwoViewInitResult r = InitializeTwoView(*camera, s.px1, s.px2);
    std::printf("plane sigma 1/axis seed %d: R_H=%.3f model=%s\n", seed, r.ratio_h,
                r.model.c_str());
    sum += r.ratio_h;
  }
  EXPECT_NEAR(sum / kSeeds, 0.409, 0.02);
  // sigma_px = 1.5 px restores a clear margin (expected R_H ~= 0.457).
  TwoViewInitOptions wide;
  wide.sigma_px = 1.5;
  const Scene s = MakeScene(*camera, Shape::kPlane, 0.3, 500, 1, 1.0, 0.0);
  const TwoViewInitResult r = InitializeTwoView(*camera, s.px1, s.px2, wide);
  std::printf("plane sigma 1/axis, sigma_px 1.5: R_H=%.3f model=%s\n", r.ratio_h, r.model.c_str());
  EXPECT_GT(r.ratio_h, 0.43);
  EXPECT_EQ(r.model, "homography");
}

TEST(TwoViewInitTest, DistortedCameraWorksOnUndistortedCoordinates) {
  const auto camera = RadTan();
  const Scene s = MakeScene(*camera, Shape::kCloud, 0.3, 500, 7);
  const TwoViewInitResult r = InitializeTwoView(*camera, s.px1, s.px2);
  Print("radtan cloud", r, Compare(s, r));
  ExpectGoodReconstruction(s, r, "fundamental");
}

TEST(TwoViewInitTest, PureRotationFailsWithLowParallax) {
  const auto camera = Pinhole();
  for (int seed = 1; seed <= 5; ++seed) {
    const Scene s = MakeScene(*camera, Shape::kCloud, 0.0, 500, seed);
    const TwoViewInitResult r = InitializeTwoView(*camera, s.px1, s.px2);
    Print(("rotation seed " + std::to_string(seed)).c_str(), r, Compare(s, r));
    EXPECT_FALSE(r.ok);
    EXPECT_NE(r.failure.find("parallax"), std::string::npos) << r.failure;
    EXPECT_EQ(std::count(r.triangulated.begin(), r.triangulated.end(), static_cast<char>(1)), 0);
  }
}

TEST(TwoViewInitTest, TooFewMatchesFailCleanly) {
  const auto camera = Pinhole();
  const Scene s = MakeScene(*camera, Shape::kCloud, 0.3, 10, 3);
  const TwoViewInitResult r = InitializeTwoView(*camera, s.px1, s.px2);
  std::printf("10 matches: failure='%s'\n", r.failure.c_str());
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.failure.find("too few matches"), std::string::npos) << r.failure;
  EXPECT_EQ(r.triangulated, std::vector<char>(10, 0));
  EXPECT_EQ(r.points_cam1.size(), 10u);

  const TwoViewInitResult empty =
      InitializeTwoView(*camera, std::vector<Eigen::Vector2d>{}, std::vector<Eigen::Vector2d>{});
  EXPECT_FALSE(empty.ok);
  EXPECT_FALSE(empty.failure.empty());

  // With a lower bound, 10 matches reach the models but cannot pass the checks.
  TwoViewInitOptions few;
  few.min_triangulated = 8;
  const TwoViewInitResult r8 = InitializeTwoView(*camera, s.px1, s.px2, few);
  std::printf("10 matches, min_triangulated 8: ok=%d failure='%s'\n", r8.ok, r8.failure.c_str());

  std::vector<Eigen::Vector2d> shorter(s.px2.begin(), s.px2.end() - 1);
  EXPECT_THROW(InitializeTwoView(*camera, s.px1, shorter), InputError);
}

TEST(TwoViewInitTest, DeterministicAndThreadIndependent) {
  const auto camera = Pinhole();
  const Scene s = MakeScene(*camera, Shape::kCloud, 0.3, 500, 11);
  TwoViewInitOptions serial;
  serial.parallel = false;
  const TwoViewInitResult a = InitializeTwoView(*camera, s.px1, s.px2);
  const TwoViewInitResult b = InitializeTwoView(*camera, s.px1, s.px2);
  const TwoViewInitResult c = InitializeTwoView(*camera, s.px1, s.px2, serial);
  for (const TwoViewInitResult* o : {&b, &c}) {
    EXPECT_EQ(a.ok, o->ok);
    EXPECT_EQ(a.model, o->model);
    EXPECT_EQ(a.score_h, o->score_h);
    EXPECT_EQ(a.score_f, o->score_f);
    EXPECT_EQ(a.inliers, o->inliers);
    EXPECT_EQ(a.parallax_deg, o->parallax_deg);
    EXPECT_EQ(a.cam2_from_cam1.matrix(), o->cam2_from_cam1.matrix());
    EXPECT_EQ(a.triangulated, o->triangulated);
    for (size_t i = 0; i < a.points_cam1.size(); ++i) {
      if (a.triangulated[i]) {
        EXPECT_EQ(a.points_cam1[i], o->points_cam1[i]);
      }
    }
  }
  // A different seed samples different sets but lands on (nearly) the same pose.
  TwoViewInitOptions other;
  other.seed = 5;
  const TwoViewInitResult d = InitializeTwoView(*camera, s.px1, s.px2, other);
  ASSERT_TRUE(d.ok);
  EXPECT_LT(Eigen::AngleAxisd(d.cam2_from_cam1.rotation().matrix() *
                              a.cam2_from_cam1.rotation().matrix().transpose())
                .angle(),
            0.3 * kDeg);
}

TEST(TwoViewInitTest, PointOverloadAgrees) {
  const auto camera = Pinhole();
  const Scene s = MakeScene(*camera, Shape::kCloud, 0.3, 500, 12);
  std::vector<cv::Point2f> p1, p2;
  for (size_t i = 0; i < s.px1.size(); ++i) {
    p1.emplace_back(static_cast<float>(s.px1[i].x()), static_cast<float>(s.px1[i].y()));
    p2.emplace_back(static_cast<float>(s.px2[i].x()), static_cast<float>(s.px2[i].y()));
  }
  const TwoViewInitResult r = InitializeTwoView(*camera, p1, p2);
  ExpectGoodReconstruction(s, r, "fundamental");
}

TEST(TwoViewInitTest, TimingFor500Matches) {
  const auto camera = Pinhole();
  TwoViewInitOptions serial, linear;
  serial.parallel = false;
  linear.refine_pose = false;
  for (Shape shape : {Shape::kCloud, Shape::kPlane}) {
    const Scene s = MakeScene(*camera, shape, 0.3, 500, 21);
    for (const auto& [name, options] :
         {std::pair{"default", TwoViewInitOptions{}}, std::pair{"serial", serial},
          std::pair{"no pose refinement", linear}}) {
      constexpr int kRuns = 10;
      bool ok = true;
      const auto start = std::chrono::steady_clock::now();
      for (int i = 0; i < kRuns; ++i)
        ok = InitializeTwoView(*camera, s.px1, s.px2, options).ok && ok;
      const double ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
              .count() /
          kRuns;
      std::printf("InitializeTwoView, 500 matches (%s, %s): %.2f ms per call (mean of %d)\n",
                  shape == Shape::kCloud ? "cloud" : "plane", name, ms, kRuns);
      EXPECT_TRUE(ok);
    }
  }
}

TEST(TwoViewInitTest, ScoresFollowOrbSlam) {
  const std::vector<Eigen::Vector2d> x1 = {{100, 100}, {200, 150}, {300, 300}};
  const auto shifted = [&](const Eigen::Vector2d& d) {
    std::vector<Eigen::Vector2d> out;
    for (const auto& p : x1) out.push_back(p + d);
    return out;
  };
  // Identity homography, 1 px transfer error: chi2 = 1 in each direction.
  TwoViewModelScore h = ScoreHomography(Eigen::Matrix3d::Identity(), x1, shifted({1, 0}), 1.0);
  EXPECT_NEAR(h.score, 3 * 2 * (5.991 - 1.0), 1e-9);
  EXPECT_EQ(h.inliers, 3);
  // 3 px: chi2 = 9 > 5.991, no score, no inliers; sigma 2 px: chi2 = 2.25.
  h = ScoreHomography(Eigen::Matrix3d::Identity(), x1, shifted({3, 0}), 1.0);
  EXPECT_EQ(h.score, 0.0);
  EXPECT_EQ(h.inliers, 0);
  h = ScoreHomography(Eigen::Matrix3d::Identity(), x1, shifted({3, 0}), 2.0);
  EXPECT_NEAR(h.score, 3 * 2 * (5.991 - 2.25), 1e-9);

  // Sideways motion: horizontal epipolar lines, F = [e_x]_x; the residual is y1 - y2.
  Eigen::Matrix3d F;
  F << 0, 0, 0, 0, 0, -1, 0, 1, 0;
  TwoViewModelScore f = ScoreFundamental(F, x1, shifted({25, 0}), 1.0);
  EXPECT_NEAR(f.score, 3 * 2 * 5.991, 1e-9);
  f = ScoreFundamental(F, x1, shifted({0, 1}), 1.0);
  EXPECT_NEAR(f.score, 3 * 2 * (5.991 - 1.0), 1e-9);
  EXPECT_EQ(f.inliers, 3);
  f = ScoreFundamental(F, x1, shifted({0, 2}), 1.0);  // chi2 = 4 > 3.841.
  EXPECT_EQ(f.score, 0.0);
  EXPECT_EQ(f.inliers, 0);
}

TEST(TwoViewInitTest, OptionsReadAndChecked) {
  TwoViewInitOptions o;
  const auto reader = YamlOptionReader::FromString(
      "sigma_px: 1.5\nmin_triangulated: 80\nhomography_ratio: 0.45\nparallel: false\n", "test");
  o.Visit(*reader);
  reader->Finish();
  EXPECT_EQ(o.sigma_px, 1.5);
  EXPECT_EQ(o.min_triangulated, 80);
  EXPECT_EQ(o.homography_ratio, 0.45);
  EXPECT_FALSE(o.parallel);
  EXPECT_NO_THROW(o.Check());

  const auto expect_bad = [](auto change) {
    TwoViewInitOptions bad;
    change(bad);
    EXPECT_THROW(bad.Check(), InputError);
  };
  expect_bad([](TwoViewInitOptions& b) { b.sigma_px = 0; });
  expect_bad([](TwoViewInitOptions& b) { b.ransac_iterations = 0; });
  expect_bad([](TwoViewInitOptions& b) { b.homography_ratio = 1.5; });
  expect_bad([](TwoViewInitOptions& b) { b.min_triangulated = 0; });
  expect_bad([](TwoViewInitOptions& b) { b.min_triangulated_ratio = -0.1; });
  expect_bad([](TwoViewInitOptions& b) { b.ambiguity_ratio_h = 0; });
  expect_bad([](TwoViewInitOptions& b) { b.min_parallax_deg = 90; });

  const auto camera = Pinhole();
  const Scene s = MakeScene(*camera, Shape::kCloud, 0.3, 100, 4);
  TwoViewInitOptions bad;
  bad.sigma_px = -1;
  EXPECT_THROW(InitializeTwoView(*camera, s.px1, s.px2, bad), InputError);
}

}  // namespace
}  // namespace inspectmap
