// Stereo matching of the VIO's tracks (frontend/stereo_matcher.h): a real EuRoC frame as
// a plane at kDepth seen by a left camera and by a right camera 0.11 m to its right
// (slightly turned, as EuRoC's cam1); every match must give the plane's depth, a right
// image shifted off the epipolar lines must be rejected, bad rigs are one-line errors.
#include "frontend/stereo_matcher.h"

#include <gtest/gtest.h>

#include "features/fast_grid.h"
#include "frontend/plane_views.h"
#include "util/error.h"
#include "util/stats.h"

namespace inspectmap {
namespace {

struct Rig {
  CameraCalibration left, right;
  Rig() {
    left.name = "cam0";
    left.camera = Pinhole();
    right.name = "cam1";
    right.camera = Pinhole();
    right.body_from_camera = SE3(SO3::Exp(Eigen::Vector3d(0.003, -0.004, 0.002)), Eigen::Vector3d(0.11, 0.001, 0));
  }
  SE3 RightFromLeft() const { return right.body_from_camera.inverse() * left.body_from_camera; }
};

std::vector<FeatureObservation> Corners(const cv::Mat& image, const CameraModel& cam) {
  std::vector<FeatureObservation> out;
  int64_t id = 0;
  for (const cv::KeyPoint& k : DetectFastGrid(image, {}, 150)) {
    FeatureObservation o;
    o.id = id++;
    o.pixel = Eigen::Vector2d(k.pt.x, k.pt.y);
    const Eigen::Vector3d ray = cam.Unproject(o.pixel);
    o.normalised = ray.head<2>() / ray.z();
    out.push_back(o);
  }
  return out;
}

TEST(StereoMatcher, MatchesGiveThePlanesDepth) {
  const cv::Mat left = Base();
  if (left.empty()) GTEST_SKIP() << "shared EuRoC frame not found";
  Rig rig;
  const cv::Mat right = View(left, *rig.right.camera, rig.RightFromLeft());
  StereoMatcher matcher(rig.left, rig.right, {});
  const std::vector<FeatureObservation> tracks = Corners(left, *rig.left.camera);
  // Without known depths (the 5 m prior start) and with the true ones.
  for (bool known : {false, true}) {
    std::map<int64_t, double> depth;
    if (known)
      for (const FeatureObservation& o : tracks) depth[o.id] = kDepth;
    const std::vector<StereoMatch> m = matcher.Match(left, right, tracks, depth);
    ASSERT_GT(tracks.size(), 100u);
    // Points near the border leave the right image (disparity ~20 px).
    EXPECT_GT(m.size(), 0.85 * tracks.size()) << "known depths " << known;
    std::vector<double> err;
    for (const StereoMatch& s : m) {
      err.push_back(std::abs(s.depth_m - kDepth) / kDepth);
      // The right observation is where the plane puts it.
      const Eigen::Vector3d p = rig.RightFromLeft() * (tracks[static_cast<size_t>(s.id)].normalised.homogeneous() /
                                                       tracks[static_cast<size_t>(s.id)].normalised.homogeneous().z() *
                                                       kDepth);
      EXPECT_LT((p.head<2>() / p.z() - s.normalised).norm() * 458, 0.5) << "track " << s.id;
    }
    EXPECT_LT(Percentile(err, 0.5), 0.01);
    EXPECT_LT(Percentile(err, 0.95), 0.04);
    EXPECT_EQ(matcher.stats().matched, static_cast<int>(m.size()));
    EXPECT_EQ(matcher.stats().tried, static_cast<int>(tracks.size()));
  }
}

TEST(StereoMatcher, ImagesOffTheEpipolarGeometryAreRejected) {
  const cv::Mat left = Base();
  if (left.empty()) GTEST_SKIP() << "shared EuRoC frame not found";
  Rig rig;
  const cv::Mat right = View(left, *rig.right.camera, rig.RightFromLeft());
  // The right image moved 6 px down: every true match is 6 px off its epipolar line.
  cv::Mat shifted;
  const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, 0, 0, 1, 6);
  cv::warpAffine(right, shifted, m, right.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  StereoMatcher matcher(rig.left, rig.right, {});
  const std::vector<FeatureObservation> tracks = Corners(left, *rig.left.camera);
  const std::vector<StereoMatch> matches = matcher.Match(left, shifted, tracks, {});
  EXPECT_LT(matches.size(), 0.05 * tracks.size());
  EXPECT_GT(matcher.stats().lost_epipolar, static_cast<int>(tracks.size() / 2));
  // A black right image matches nothing.
  EXPECT_LT(matcher.Match(left, cv::Mat::zeros(left.size(), CV_8U), tracks, {}).size(), 5u);
  EXPECT_TRUE(matcher.Match(left, cv::Mat(), tracks, {}).empty());
}

TEST(StereoMatcher, BadRigsAndOptionsAreOneLineErrors) {
  Rig rig;
  CameraCalibration same = rig.left;
  same.name = "cam1";
  EXPECT_THROW(StereoMatcher(rig.left, same, {}), InputError);  // no baseline
  CameraCalibration small = rig.right;
  small.camera = MakeCameraModel(CameraModelType::kPinhole, 640, 480, 458.0, 457.0, 320.0, 240.0);
  EXPECT_THROW(StereoMatcher(rig.left, small, {}), InputError);
  StereoMatcherOptions o;
  o.window_px = 20;
  EXPECT_THROW(StereoMatcher(rig.left, rig.right, o), InputError);
  o = {};
  o.min_depth_m = 5, o.max_depth_m = 1;
  EXPECT_THROW(StereoMatcher(rig.left, rig.right, o), InputError);
}

}  // namespace
}  // namespace inspectmap
