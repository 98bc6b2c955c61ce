// Dense depth alignment of a frame to a keyframe: point-to-plane residuals with
// projective data association (KinectFusion's ICP, Newcombe et al. 2011), written for
// inspectmap. The sparse features fix the pose well across texture but are noisy
// along it; every valid depth pixel constrains the pose against the keyframe's
// surface, so the tracker adds these residuals to the feature residuals of its
// motion-only solve (RgbdTracker, joint Gauss-Newton).
//
// Frames: a depth image is taken at its own stamp; `T_c_d` moves its points into the
// colour camera at the colour stamp (identity for synchronised sensors). Poses are
// camera (colour) poses, the perturbation the right one of optim/pose_manifold.h:
// T_kc(delta) = T_kc Exp(delta), delta = [rho; phi].
// Residual of a sample p (current colour frame) associated with the reference vertex
// q and normal n (keyframe depth frame, A = T_dk_ck T_kc):
//   r = n . (A p - q) / sigma(z_q),   sigma(z) = k z^2 + sigma_min,
//   dr/ddelta = [m; p x m]^T / sigma with m = R_A^T n.
#pragma once

#include <opencv2/core.hpp>

#include <Eigen/Core>
#include <vector>

#include "geometry/se3.h"
#include "rgbd/rgbd_options.h"
#include "sensors/camera.h"

namespace inspectmap::rgbd {

// Unit-depth rays (z = 1) of a camera's pixels, each computed at its first use (the
// dense alignment reads a sub-grid only; undistortion is iterative). Not thread-safe.
class RayTable {
 public:
  explicit RayTable(const CameraModel& camera);
  const Eigen::Vector3f& at(int u, int v) const {
    const size_t i = static_cast<size_t>(v) * width_ + u;
    if (!known_[i]) Compute(u, v, i);
    return rays_[i];
  }

 private:
  void Compute(int u, int v, size_t i) const;
  const CameraModel& camera_;
  int width_;
  mutable std::vector<Eigen::Vector3f> rays_;
  mutable std::vector<char> known_;
};

// A keyframe's depth as vertex and normal maps on every `step`-th pixel, in the
// keyframe's depth-camera frame. A zero normal marks an invalid cell.
struct DepthReference {
  int step = 2, cols = 0, rows = 0;
  std::vector<Eigen::Vector3f> vertex, normal;
  SE3 T_d_c;  // depth camera (at the depth stamp) from colour camera (colour stamp)
  int valid = 0;
};

DepthReference BuildDepthReference(const CameraModel& camera, const RayTable& rays,
                                   const cv::Mat& depth_m, const SE3& T_c_d,
                                   const RgbdDepthOptions& depth, const RgbdDenseOptions& dense);

// Points of a frame's depth image on every `sample_step_px`-th pixel (not at depth
// jumps), moved into the colour camera at the colour stamp.
std::vector<Eigen::Vector3d> SampleDepth(const RayTable& rays, const cv::Mat& depth_m,
                                         const SE3& T_c_d, const RgbdDepthOptions& depth,
                                         const RgbdDenseOptions& dense);

struct DenseSystem {
  Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();  // J^T W J
  Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();  // J^T W r
  double cost = 0;  // sum of the robust costs
  int associated = 0;
};

// Associates every sample with the reference at T_kc (keyframe colour camera from
// current colour camera) and adds the weighted (dense.weight, Huber) normal equations
// of the point-to-plane residuals to `system`.
void AccumulateDense(const CameraModel& camera, const DepthReference& reference,
                     const std::vector<Eigen::Vector3d>& samples, const SE3& T_kc,
                     const RgbdDenseOptions& dense, DenseSystem* system);

}  // namespace inspectmap::rgbd
