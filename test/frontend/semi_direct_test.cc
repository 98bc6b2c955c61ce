// The semi-direct front end (issue 16): sparse image alignment, feature alignment and the
// tracker, on a real EuRoC frame warped by known motions (a textured plane seen by a
// pinhole camera, so every warp is an exact homography), including exposure changes.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <opencv2/imgproc.hpp>

#include "features/fast_grid.h"
#include "frontend/direct_alignment.h"
#include "frontend/feature_frontend.h"
#include "frontend/semi_direct_tracker.h"
#include "io/dataset.h"
#include "io/image_io.h"
#include "io/trajectory.h"
#include "util/stats.h"
#include "support/test_support.h"
#include "frontend/plane_views.h"

namespace inspectmap {
namespace {

TEST(DirectAlignmentTest, PatchAlignmentFindsAKnownShift) {
  const cv::Mat base = Base();
  if (base.empty()) GTEST_SKIP() << "shared EuRoC frame not found";
  cv::Mat shifted;
  const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, 1.3, 0, 1, -0.7);
  cv::warpAffine(base, shifted, m, base.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  const auto corners = DetectFastGrid(base, {}, 60);
  ASSERT_GT(corners.size(), 40u);
  int ok = 0;
  double worst = 0;
  for (const cv::KeyPoint& k : corners) {
    const Eigen::Vector2d p(k.pt.x, k.pt.y);
    const ReferenceCrop crop = CropReference(base, p, 10);
    if (crop.pixels.empty()) continue;
    const PatchAlignmentResult r = AlignPatch(shifted, crop, Eigen::Matrix2d::Identity(), p, 8, 20, 0.01);
    if (!r.converged) continue;
    ++ok;
    worst = std::max(worst, (r.position - (p + Eigen::Vector2d(1.3, -0.7))).norm());
  }
  EXPECT_GE(ok, static_cast<int>(0.9 * corners.size()));
  EXPECT_LT(worst, 0.1);
  // A patch near the border has no crop and does not converge.
  EXPECT_TRUE(CropReference(base, Eigen::Vector2d(3, 3), 10).pixels.empty());
  EXPECT_FALSE(AlignPatch(shifted, CropReference(base, Eigen::Vector2d(3, 3), 10), Eigen::Matrix2d::Identity(),
                          Eigen::Vector2d(3, 3), 8, 20, 0.01)
                   .converged);
}

struct SparseCase {
  std::vector<cv::Mat> ref, cur;
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector2d> pixels;
};

SparseCase MakeSparseCase(const cv::Mat& base, const CameraModel& cam, const SE3& motion, double gain,
                          double offset) {
  SparseCase c;
  cv::buildPyramid(base, c.ref, 3);
  cv::buildPyramid(View(base, cam, motion, gain, offset), c.cur, 3);
  for (const cv::KeyPoint& k : DetectFastGrid(base, {}, 120)) {
    const Eigen::Vector2d px(k.pt.x, k.pt.y);
    const Eigen::Vector3d ray = cam.Unproject(px);
    c.points.push_back(ray / ray.z() * kDepth);
    c.pixels.push_back(px);
  }
  return c;
}

TEST(DirectAlignmentTest, SparseAlignmentRecoversTheMotionOfAPlane) {
  const cv::Mat base = Base();
  if (base.empty()) GTEST_SKIP() << "shared EuRoC frame not found";
  const auto cam = Pinhole();
  const SE3 motion = Motion(1.5, -1.0, Eigen::Vector3d(0.04, -0.02, 0.03));
  const SparseCase c = MakeSparseCase(base, *cam, motion, 1, 0);
  SparseAlignmentOptions o;
  o.min_level = 0;
  const SparseAlignmentResult r = AlignSparse(c.ref, c.cur, *cam, c.points, c.pixels, SE3(), o);
  ASSERT_TRUE(r.ok) << r.failure;
  const SE3 err = r.cur_from_ref * motion.inverse();
  EXPECT_LT(err.translation().norm(), 0.003);
  EXPECT_LT(err.rotation().angle() * 180 / M_PI, 0.05);
  EXPECT_LT(r.rms_final, 0.5 * r.rms_initial);
  EXPECT_NEAR(r.gain, 1.0, 0.02);
}

TEST(DirectAlignmentTest, SparseAlignmentAbsorbsAnExposureChange) {
  const cv::Mat base = Base();
  if (base.empty()) GTEST_SKIP() << "shared EuRoC frame not found";
  const auto cam = Pinhole();
  const SE3 motion = Motion(-1.0, 0.5, Eigen::Vector3d(-0.03, 0.01, 0.02));
  const SparseCase c = MakeSparseCase(base, *cam, motion, 0.7, 20);  // darker, nothing clips
  SparseAlignmentOptions o;
  o.min_level = 0;
  const SparseAlignmentResult r = AlignSparse(c.ref, c.cur, *cam, c.points, c.pixels, SE3(), o);
  ASSERT_TRUE(r.ok) << r.failure;
  const SE3 err = r.cur_from_ref * motion.inverse();
  EXPECT_LT(err.translation().norm(), 0.004);
  EXPECT_LT(err.rotation().angle() * 180 / M_PI, 0.06);
  EXPECT_NEAR(r.gain, 0.7, 0.03);
  EXPECT_NEAR(r.offset, 20, 4);
  // Without the brightness model the same case ends farther off.
  o.affine_brightness = false;
  const SparseAlignmentResult plain = AlignSparse(c.ref, c.cur, *cam, c.points, c.pixels, SE3(), o);
  EXPECT_GT(plain.rms_final, 2 * r.rms_final);
}

TEST(DirectAlignmentTest, SparseAlignmentRefusesTooFewPointsAndBadInput) {
  const cv::Mat base = Base();
  if (base.empty()) GTEST_SKIP() << "shared EuRoC frame not found";
  const auto cam = Pinhole();
  SparseCase c = MakeSparseCase(base, *cam, Motion(0.5, 0, Eigen::Vector3d(0.01, 0, 0)), 1, 0);
  c.points.resize(5), c.pixels.resize(5);
  const SparseAlignmentResult r = AlignSparse(c.ref, c.cur, *cam, c.points, c.pixels, SE3(), {});
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.failure.find("too few"), std::string::npos);
  c.pixels.resize(4);
  EXPECT_THROW(AlignSparse(c.ref, c.cur, *cam, c.points, c.pixels, SE3(), {}), InputError);
  SparseAlignmentOptions bad;
  bad.min_level = 4;
  bad.max_level = 3;
  EXPECT_THROW(bad.Check(), InputError);
}

// A slow motion over the plane; the tracker gets the true motion and, optionally, the
// true depths (the estimator's role).
void RunSequence(bool with_depth, double exposure_jump, int* alive, double* worst_px, double* mean_px,
                 int* aligned, double noise = 0, double speed = 1) {
  const cv::Mat base = Base();
  const auto cam = Pinhole();
  PointTrackerOptions to;
  to.max_tracks = 120;
  to.detection.min_distance_px = 25;
  SemiDirectTracker tracker(cam, to, {});
  std::map<int64_t, Eigen::Vector2d> first_px;  // track id -> pixel in the first frame
  SE3 prev;
  *worst_px = 0, *mean_px = 0, *aligned = 0;
  int n = 0;
  for (int k = 0; k <= 12; ++k) {
    const double a = speed * k;
    const SE3 pose = Motion(0.4 * a, -0.2 * a, Eigen::Vector3d(0.01 * a, 0.004 * a, 0.008 * a));
    const double gain = k >= 6 ? exposure_jump : 1.0;
    SemiDirectPrior prior;
    prior.cur_from_prev = pose * prev.inverse();
    if (with_depth)
      for (const PointTrack& t : tracker.tracks()) {
        const Eigen::Vector3d p = prev * (cam->Unproject(first_px[t.id]) * kDepth);
        prior.depth[t.id] = p.z();
      }
    const auto& tracks = tracker.Track(View(base, *cam, pose, gain, 0, noise, k), prior);
    *aligned += tracker.last_semi_direct().aligned ? 1 : 0;
    for (const PointTrack& t : tracks) {
      const Eigen::Vector2d px(t.pt.x, t.pt.y);
      if (t.length == 1) {  // new: where is it in the first frame?
        const Eigen::Vector3d ray = cam->Unproject(px);
        // Intersect the ray with the plane z = kDepth of the first camera.
        const SE3 first_from_cam = pose.inverse();
        const Eigen::Vector3d o = first_from_cam.translation(), d = first_from_cam.rotation() * ray;
        const Eigen::Vector3d x = o + d * ((kDepth - o.z()) / d.z());
        Eigen::Vector2d uv;
        cam->Project(x, &uv);
        first_px[t.id] = uv;
        continue;
      }
      const double e = (px - Truth(*cam, pose, first_px[t.id])).norm();
      *worst_px = std::max(*worst_px, e);
      *mean_px += e, ++n;
    }
    prev = pose;
    *alive = tracker.last_stats().tracked;
  }
  *mean_px /= std::max(n, 1);
}

TEST(SemiDirectTrackerTest, TracksWithoutDepthStayOnTheirPoints) {
  if (Base().empty()) GTEST_SKIP() << "shared EuRoC frame not found";
  int alive = 0, aligned = 0;
  double worst = 0, mean = 0;
  RunSequence(false, 1.0, &alive, &worst, &mean, &aligned);
  EXPECT_GE(alive, 100);
  EXPECT_LT(mean, 0.15);
  EXPECT_LT(worst, 1.0);
  EXPECT_EQ(aligned, 0);  // no depths, no image alignment
}

TEST(SemiDirectTrackerTest, TracksWithDepthUseTheImageAlignment) {
  if (Base().empty()) GTEST_SKIP() << "shared EuRoC frame not found";
  int alive = 0, aligned = 0;
  double worst = 0, mean = 0;
  RunSequence(true, 1.0, &alive, &worst, &mean, &aligned);
  EXPECT_GE(alive, 100);
  EXPECT_LT(mean, 0.15);
  EXPECT_LT(worst, 1.0);
  EXPECT_GE(aligned, 10);  // every frame after the first
}

TEST(SemiDirectTrackerTest, NoisyNearlyStillFramesKeepTheirTracks) {
  if (Base().empty()) GTEST_SKIP() << "shared EuRoC frame not found";
  for (bool depth : {false, true}) {
    int alive = 0, aligned = 0;
    double worst = 0, mean = 0;
    RunSequence(depth, 1.0, &alive, &worst, &mean, &aligned, 3.0, 0.05);
    EXPECT_GE(alive, 110) << depth;
    EXPECT_LT(mean, 0.13) << depth;  // 0.107 px at 12 px patches (0.15 at 8 px)
    EXPECT_LT(worst, 1.5) << depth;
  }
}

TEST(SemiDirectTrackerTest, SuddenExposureChangeKeepsTheTracks) {
  if (Base().empty()) GTEST_SKIP() << "shared EuRoC frame not found";
  int alive = 0, aligned = 0;
  double worst = 0, mean = 0;
  RunSequence(true, 1.5, &alive, &worst, &mean, &aligned);
  EXPECT_GE(alive, 90);
  EXPECT_LT(mean, 0.2);
  EXPECT_GE(aligned, 10);
}

TEST(SemiDirectTrackerTest, FrontendOptionSelectsTheTrackerAndRejectsUnknownNames) {
  FeatureFrontendOptions o;
  o.tracking = "semi_direct";
  EXPECT_NO_THROW(o.Check());
  FeatureFrontend f(Pinhole(), o);
  EXPECT_TRUE(f.semi_direct());
  o.tracking = "optical_flow";
  EXPECT_THROW(o.Check(), InputError);
  cv::Mat black(480, 752, CV_8U, cv::Scalar(0));
  const FrameFeatures out = f.Process(black, 0, std::nullopt);
  EXPECT_TRUE(out.features.empty());  // a black frame: nothing to track, no failure
}

}  // namespace
}  // namespace inspectmap

namespace inspectmap {
namespace {

// Real data: the TUM fr1 slices (RGB only for the alignment; their depth images give each
// aligned patch's true position and the motion capture the true motion). Frame pairs
// 2 frames (1/15 s) apart across each slice.
struct TumAlignmentStats {
  int pairs = 0, converged = 0;
  std::vector<double> rotation_err_deg, translation_err_m, patch_err_px, model_err_px;
  std::vector<double> motion_deg, motion_m;  // the true motion of each pair
  double rms_before = 0, rms_after = 0, rms_truth = 0;
};

TumAlignmentStats AlignTumPairs(const std::string& name) {
  TumAlignmentStats st;
  const auto root = test::SharedDataDir() / "tum" / name;
  if (!std::filesystem::exists(root)) return st;
  const auto ds = OpenDataset(root);
  const CameraModel& cam = *ds->rig().cameras[0].camera;
  const double depth_factor = ds->rig().depth ? ds->rig().depth->depth_factor : 5000.0;
  const std::vector<RgbdPair> pairs = ds->AssociateRgbd(0.02);
  const auto& rgb = ds->cameras()[0].records;
  const auto& depth = ds->depth()->records;
  const SE3 body_from_cam = ds->rig().cameras[0].body_from_camera;
  SemiDirectOptions sd;
  for (size_t k = 0; k + 2 < pairs.size(); k += 3) {
    const RgbdPair& a = pairs[k];
    const RgbdPair& b = pairs[k + 2];
    const auto gt_a = ds->ground_truth()->PoseAt(rgb[a.color_index].t_ns);
    const auto gt_b = ds->ground_truth()->PoseAt(rgb[b.color_index].t_ns);
    if (!gt_a || !gt_b) continue;
    const SE3 truth = (*gt_b * body_from_cam).inverse() * (*gt_a * body_from_cam);  // cam_b from cam_a
    const cv::Mat ia = LoadImage(rgb[a.color_index].path, ImageLoadMode::kGray);
    const cv::Mat ib = LoadImage(rgb[b.color_index].path, ImageLoadMode::kGray);
    const cv::Mat da = LoadImage(depth[a.depth_index].path, ImageLoadMode::kUnchanged);
    std::vector<cv::Mat> pa, pb;
    cv::buildPyramid(ia, pa, 2);
    cv::buildPyramid(ib, pb, 2);
    std::vector<Eigen::Vector3d> points;
    std::vector<Eigen::Vector2d> pixels;
    for (const cv::KeyPoint& kp : DetectFastGrid(ia, {.min_distance_px = 20}, 150)) {
      const int u = cvRound(kp.pt.x), v = cvRound(kp.pt.y);
      const double z = da.at<uint16_t>(v, u) / depth_factor;
      if (!(z > 0.3 && z < 5)) continue;
      const Eigen::Vector2d px(kp.pt.x, kp.pt.y);
      const Eigen::Vector3d ray = cam.Unproject(px);
      points.push_back(ray / ray.z() * z);
      pixels.push_back(px);
    }
    ++st.pairs;
    st.motion_deg.push_back(truth.rotation().angle() * 180 / M_PI);
    st.motion_m.push_back(truth.translation().norm());
    // The start is the identity: the whole motion (up to ~3 cm, ~2 deg) is found.
    const SparseAlignmentResult r = AlignSparse(pa, pb, cam, points, pixels, SE3(), sd.alignment);
    if (!r.ok) continue;
    ++st.converged;
    const SE3 err = r.cur_from_ref * truth.inverse();
    st.rotation_err_deg.push_back(err.rotation().angle() * 180 / M_PI);
    st.translation_err_m.push_back(err.translation().norm());
    st.rms_before += r.rms_initial, st.rms_after += r.rms_final;
    {
      SparseAlignmentOptions at_truth = sd.alignment;
      at_truth.max_iterations = 1;
      const SparseAlignmentResult t = AlignSparse(pa, pb, cam, points, pixels, truth, at_truth);
      st.rms_truth += t.rms_initial;
    }
    // Feature alignment from the aligned pose: each patch against the depth-and-motion-
    // capture position.
    for (size_t i = 0; i < points.size(); ++i) {
      Eigen::Vector2d predicted, truth_px;
      if (!cam.Project(r.cur_from_ref * points[i], &predicted) || !cam.Project(truth * points[i], &truth_px))
        continue;
      const ReferenceCrop crop = CropReference(ia, pixels[i], 10);
      const PatchAlignmentResult f =
          AlignPatch(ib, crop, Eigen::Matrix2d::Identity(), predicted, sd.patch_size, sd.max_iterations, 0.03);
      if (!f.converged || f.rms > sd.max_rms) continue;
      st.patch_err_px.push_back((f.position - truth_px).norm());
      st.model_err_px.push_back((f.position - predicted).norm());
    }
  }
  st.rms_before /= std::max(st.converged, 1), st.rms_after /= std::max(st.converged, 1);
  return st;
}

class TumAlignment : public ::testing::TestWithParam<const char*> {};

TEST_P(TumAlignment, RealFramesAlignToTheMotionCaptureWithinTolerance) {
  const TumAlignmentStats st = AlignTumPairs(GetParam());
  if (st.pairs == 0) GTEST_SKIP() << "TUM slice not found";
  const double rot = Percentile(st.rotation_err_deg, 0.5), trans = Percentile(st.translation_err_m, 0.5);
  const double patch = Percentile(st.patch_err_px, 0.5);
  RecordProperty("pairs", st.pairs);
  RecordProperty("converged", st.converged);
  std::cout << GetParam() << ": " << st.converged << "/" << st.pairs << " pairs aligned, median error "
            << rot << " deg, " << trans * 1000 << " mm; photometric RMS " << st.rms_before << " -> "
            << st.rms_after << " (at the motion capture's pose " << st.rms_truth / std::max(st.converged, 1)
            << "); patches " << st.patch_err_px.size() << ", median " << patch << " px, p90 "
            << Percentile(st.patch_err_px, 0.9) << " px; from the aligned pose "
            << Percentile(st.model_err_px, 0.5) << " px; true motion " << Percentile(st.motion_deg, 0.5)
            << " deg, " << Percentile(st.motion_m, 0.5) * 1000 << " mm\n";
  EXPECT_GE(st.converged, 0.9 * st.pairs);
  // Frame-to-frame motion capture on TUM is not a sub-pixel reference (its clock and the
  // hand-eye calibration move the "true" positions by 1-2 px): the images agree better
  // with the aligned pose than with it. Measured 2026-12-20: fr1/xyz 0.48 deg / 6.5 mm off
  // the motion capture for motions of 0.9 deg / 26 mm, photometric RMS 12.3 vs 27.8 at
  // the motion capture's pose; fr1/desk 0.59 deg / 8.2 mm, 10.5 vs 23.0.
  EXPECT_LT(rot, 1.0);
  EXPECT_LT(trans, 0.015);
  EXPECT_LT(st.rms_after, 0.5 * st.rms_before);
  EXPECT_LT(st.rms_after, st.rms_truth / std::max(st.converged, 1));
  // Feature alignment lands where the aligned pose and the depth image put the point.
  EXPECT_LT(Percentile(st.model_err_px, 0.5), 0.8);
  EXPECT_LT(patch, 2.5);
}

INSTANTIATE_TEST_SUITE_P(Fr1, TumAlignment,
                         ::testing::Values("rgbd_dataset_freiburg1_xyz", "rgbd_dataset_freiburg1_desk"));

}  // namespace
}  // namespace inspectmap
