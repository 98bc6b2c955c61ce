// Local bundle adjustment of the RGB-D map around a new keyframe (ORB-SLAM's local
// BA): the keyframe and its best covisible keyframes are optimised with every
// landmark they observe; the other keyframes observing those landmarks are held fixed
// (as is the first keyframe, the gauge). Ceres, Huber loss, Schur complement
// (landmarks eliminated first). After a first solve, observations whose error is
// beyond the 95% chi-square bound (or behind the camera) are removed and the problem
// is solved again without them; landmarks left without observations are deleted.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "optim/rgbd_residual.h"
#include "rgbd/rgbd_map.h"
#include "rgbd/rgbd_options.h"
#include "sensors/camera.h"

namespace inspectmap::rgbd {

struct LocalBaStats {
  int keyframes = 0, fixed_keyframes = 0, landmarks = 0, observations = 0;
  int removed_observations = 0;
  double initial_cost = 0, final_cost = 0;
};

// The residual of a keypoint observation (uv [px], depth [m] or 0 for none, pyramid
// octave, clamped to the levels) with the options' noise: tracking.sigma_px x
// scale^octave and depth.sigma_inv_depth. Shared by the motion-only solves and the BA.
RgbdResidual* NewObservationResidual(const CameraModel& camera, const RgbdOptions& options,
                                     const std::vector<double>& level_scale,
                                     const Eigen::Vector2d& uv, double depth_m, int octave);

LocalBaStats LocalBundleAdjust(const CameraModel& camera, const RgbdOptions& options,
                               const std::vector<double>& level_scale, int64_t keyframe_id,
                               WorkingMap* map);

}  // namespace inspectmap::rgbd
