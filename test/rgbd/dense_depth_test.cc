// Dense depth alignment on an analytic scene (a room corner: floor and two walls,
// depth by ray-plane intersection): Gauss-Newton over the point-to-plane residuals
// alone recovers a known camera motion; invalid depth yields no reference and no
// samples; depth jumps are not sampled.
#include "rgbd/dense_depth.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

namespace inspectmap::rgbd {
namespace {

std::unique_ptr<CameraModel> Camera() {
  return MakeCameraModel(CameraModelType::kPinhole, 320, 240, 260.0, 260.0, 159.5, 119.5, {});
}

struct Plane {
  Eigen::Vector3d n;
  double c;  // n . p = c
};

// Depth image of the corner seen from world_from_camera T_wc (camera y down, z forward).
cv::Mat RenderCorner(const CameraModel& cam, const SE3& T_wc) {
  const Plane planes[] = {{{0, 1, 0}, 1.0}, {{0, 0, 1}, 3.0}, {{1, 0, 0}, 1.5}};
  cv::Mat depth(cam.height(), cam.width(), CV_32F, cv::Scalar(0));
  for (int v = 0; v < cam.height(); ++v)
    for (int u = 0; u < cam.width(); ++u) {
      const Eigen::Vector3d d = cam.Unproject(Eigen::Vector2d(u, v));
      const Eigen::Vector3d o = T_wc.translation(), dir = T_wc.rotation() * d;
      double best = std::numeric_limits<double>::infinity();
      for (const Plane& p : planes) {
        const double den = p.n.dot(dir);
        if (std::abs(den) < 1e-12) continue;
        const double l = (p.c - p.n.dot(o)) / den;
        if (l > 0 && l < best) best = l;
      }
      if (std::isfinite(best)) depth.at<float>(v, u) = static_cast<float>(best * d.z());
    }
  return depth;
}

TEST(DenseDepth, RecoversKnownMotionOnARoomCorner) {
  const auto cam = Camera();
  const RayTable rays(*cam);
  RgbdDepthOptions depth;
  RgbdDenseOptions dense;
  dense.sample_step_px = 4;
  dense.max_distance_m = 0.1;
  const SE3 T_wk(SO3::Exp(Eigen::Vector3d(0.1, 0.5, 0.0)), Eigen::Vector3d(-0.2, 0.1, 0.4));
  const SE3 motion(SO3::Exp(Eigen::Vector3d(0.01, -0.03, 0.02)), Eigen::Vector3d(0.03, -0.01, 0.02));
  const SE3 T_wc = T_wk * motion;
  const DepthReference ref = BuildDepthReference(*cam, rays, RenderCorner(*cam, T_wk), SE3(), depth, dense);
  ASSERT_GT(ref.valid, 0.9 * 160 * 120 * 0.9);
  const std::vector<Eigen::Vector3d> samples = SampleDepth(rays, RenderCorner(*cam, T_wc), SE3(), depth, dense);
  ASSERT_GT(samples.size(), 3000u);
  SE3 T_kc;  // start from no motion: 3.7 cm and 2.1 deg off
  int associated = 0;
  for (int it = 0; it < 15; ++it) {
    DenseSystem sys;
    AccumulateDense(*cam, ref, samples, T_kc, dense, &sys);
    associated = sys.associated;
    T_kc = T_kc * SE3::Exp(-sys.H.ldlt().solve(sys.g));
  }
  EXPECT_GT(associated, static_cast<int>(0.9 * samples.size()));
  const SE3::Tangent err = (motion.inverse() * T_kc).Log();
  std::printf("corner: %d of %zu samples associated, error %.2e m, %.2e rad\n", associated,
              samples.size(), err.head<3>().norm(), err.tail<3>().norm());
  // Noise-free planes; what is left comes from the normals across the two creases.
  EXPECT_LT(err.head<3>().norm(), 1e-3);  // m (from 3.7 cm)
  EXPECT_LT(err.tail<3>().norm(), 5e-4);  // rad (from 0.037)
}

TEST(DenseDepth, InvalidDepthGivesNoReferenceAndNoSamples) {
  const auto cam = Camera();
  const RayTable rays(*cam);
  RgbdDepthOptions depth;
  RgbdDenseOptions dense;
  const cv::Mat zero(cam->height(), cam->width(), CV_32F, cv::Scalar(0));
  const cv::Mat far(cam->height(), cam->width(), CV_32F, cv::Scalar(depth.max_depth_m + 1));
  const cv::Mat nan(cam->height(), cam->width(), CV_32F, cv::Scalar(std::nan("")));
  for (const cv::Mat& d : {zero, far, nan}) {
    EXPECT_EQ(BuildDepthReference(*cam, rays, d, SE3(), depth, dense).valid, 0);
    EXPECT_TRUE(SampleDepth(rays, d, SE3(), depth, dense).empty());
  }
  // A depth image of another size (corrupt data set) is not used.
  EXPECT_EQ(BuildDepthReference(*cam, rays, cv::Mat(10, 10, CV_32F, cv::Scalar(1)), SE3(), depth, dense).valid, 0);
}

TEST(DenseDepth, DepthJumpsAreNotSampled) {
  const auto cam = Camera();
  const RayTable rays(*cam);
  RgbdDepthOptions depth;
  RgbdDenseOptions dense;
  dense.sample_step_px = 1;
  cv::Mat d(cam->height(), cam->width(), CV_32F, cv::Scalar(1.0));
  d.colRange(160, 320).setTo(2.0);  // a step edge at u = 160
  const std::vector<Eigen::Vector3d> s = SampleDepth(rays, d, SE3(), depth, dense);
  for (const Eigen::Vector3d& p : s) {
    const double u = 260.0 * p.x() / p.z() + 159.5;
    EXPECT_TRUE(u < 157.5 || u > 161.5) << u;
  }
  // Two columns on each side of the edge are dropped, every other pixel is kept.
  EXPECT_EQ(s.size(), static_cast<size_t>(cam->height() * (cam->width() - 4)));
}

}  // namespace
}  // namespace inspectmap::rgbd
