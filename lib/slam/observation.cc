// Observation residuals by depth source (see observation.h).
#include "slam/observation.h"

#include <algorithm>
#include <cmath>

#include "optim/rgbd_residual.h"
#include "optim/stereo_residual.h"

namespace inspectmap::slam {

ObservationModel::ObservationModel(const CameraModel& camera, const SlamOptions& options, double bf)
    : camera_(&camera),
      sigma_px_(options.tracking.sigma_px),
      sigma_inv_depth_(options.depth.sigma_inv_depth),
      bf_(bf) {
  for (int l = 0; l < options.orb.num_levels; ++l)
    level_scale_.push_back(std::pow(options.orb.scale_factor, l));
}

int ObservationModel::Octave(int octave) const {
  return std::clamp(octave, 0, static_cast<int>(level_scale_.size()) - 1);
}

ObservationResidual* ObservationModel::New(const Eigen::Vector2d& uv, double depth_m, double u_right,
                                           int octave) const {
  const double sigma = SigmaPx(octave);
  if (u_right >= 0 && bf_ > 0) return new StereoResidual(camera_, uv, u_right, bf_, sigma);
  return new RgbdResidual(camera_, uv, depth_m, sigma, sigma_inv_depth_);
}

}  // namespace inspectmap::slam
