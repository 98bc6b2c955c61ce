// The residual of one keypoint observation, chosen by what the keypoint has: a right
// image coordinate (stereo: optim/stereo_residual.h, rows u_left, v, u_right), a depth
// (RGB-D: optim/rgbd_residual.h, rows u, v, inverse depth) or neither (monocular: the
// same residual with a zero third row). Shared by the motion-only solves, the dense
// refinement and the local BA, so every solve weighs an observation the same way.
#pragma once

#include <ceres/sized_cost_function.h>

#include <Eigen/Core>
#include <vector>

#include "sensors/camera.h"
#include "slam/slam_options.h"

namespace inspectmap::slam {

using ObservationResidual = ceres::SizedCostFunction<3, 7, 3>;

// 95 % bounds of chi-square with 3 and 2 degrees of freedom.
inline constexpr double kChi2Depth = 7.815;
inline constexpr double kChi2Mono = 5.991;

class ObservationModel {
 public:
  // `camera` must outlive the model; bf = fx * baseline [px m] for stereo, else 0.
  ObservationModel(const CameraModel& camera, const SlamOptions& options, double bf);

  // uv [px], depth [m] (0: none), u_right [px] (< 0: none), pyramid octave (clamped).
  ObservationResidual* New(const Eigen::Vector2d& uv, double depth_m, double u_right,
                           int octave) const;
  // The chi-square bound of an observation with (3 rows) or without (2) its depth.
  static double Chi2(bool has_depth) { return has_depth ? kChi2Depth : kChi2Mono; }

  const std::vector<double>& level_scale() const { return level_scale_; }
  int Octave(int octave) const;
  double SigmaPx(int octave) const { return sigma_px_ * level_scale_[static_cast<size_t>(Octave(octave))]; }
  double bf() const { return bf_; }
  const CameraModel& camera() const { return *camera_; }

 private:
  const CameraModel* camera_;
  double sigma_px_, sigma_inv_depth_, bf_;
  std::vector<double> level_scale_;
};

}  // namespace inspectmap::slam
