// Local bundle adjustment of the keyframe map around a new keyframe (ORB-SLAM's local
// BA): the keyframe and its best covisible keyframes are optimised with every
// landmark they observe; the other keyframes observing those landmarks are held fixed
// (as is the first keyframe, the gauge). Ceres, Huber loss, Schur complement
// (landmarks eliminated first). After a first solve, observations whose error is
// beyond the 95% chi-square bound (or behind the camera) are removed and the problem
// is solved again without them; landmarks left without observations are deleted.
#pragma once

#include <optional>
#include <set>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "slam/observation.h"
#include "slam/slam_options.h"
#include "slam/working_map.h"

namespace inspectmap::slam {

struct LocalBaStats {
  int keyframes = 0, fixed_keyframes = 0, landmarks = 0, observations = 0;
  int removed_observations = 0;
  int wheel_factors = 0;
  std::vector<int64_t> new_slips;  // keyframes whose wheel factor was found slipping
  double initial_cost = 0, final_cost = 0;
};

// The wheel part of a visual-wheel BA (slam.wheel, seed 3): a wheel preintegration factor
// from each keyframe's temporal predecessor (optim/wheel_residual.h; covariance inflated
// once it was found slipping), the planar-motion prior between them, and the calibration
// correction [d r_l, d r_r, d b] [m] (estimated with a prior on the nominal values when
// `estimate_calibration`). A factor whose whitened squared error exceeds slip_chi2 after
// the first solve is marked as slipping (Keyframe::wheel_slip).
struct WheelBaTerms {
  const WheelFusionOptions* options = nullptr;
  SE3 camera_from_wheel;
  WheelCalibration nominal;
  Eigen::Vector3d* calibration = nullptr;  // in/out
  bool estimate_calibration = false;
  // Monocular: the map's scale comes from the wheels, so the radii's common scale is not
  // observable (only their ratio and the baseline): hold the mean relative radius
  // correction at zero.
  bool hold_mean_radius = false;
  // Out (global BA): the calibration's covariance [m^2]; NaN if it could not be computed.
  Eigen::Matrix3d* calibration_covariance = nullptr;
};

// The linear solver of a global BA's Ceres steps. kAuto: dense Schur up to 100 keyframes,
// sparse Schur (SuiteSparse) beyond, and iterative Schur for maps of more than 500
// keyframes whose loops make the reduced camera system dense (each keyframe sharing
// landmarks with more than 150 others on average). kIterativeSchur: conjugate gradients
// on the reduced camera system with a Schur-Jacobi preconditioner.
enum class BaLinearSolver { kAuto, kDenseSchur, kSparseSchur, kIterativeSchur };
// "auto", "dense_schur", "sparse_schur", "iterative_schur"; nullopt for anything else.
std::optional<BaLinearSolver> ParseBaLinearSolver(const std::string& name);

// Every keyframe and landmark, the first keyframe fixed (the gauge; a monocular map's
// scale stays free, as ORB-SLAM's global BA), with the same outlier rule; `threads` Ceres
// threads (more than one may change the last bits of the result).
// `fixed`: keyframes held instead of the first (e.g. a reference map's, loop/merge.h).
LocalBaStats GlobalBundleAdjust(const ObservationModel& model, const SlamOptions& options, int iterations,
                                WorkingMap* map, const WheelBaTerms* wheel = nullptr, int threads = 1,
                                BaLinearSolver solver = BaLinearSolver::kAuto, std::set<int64_t> fixed = {});

// With `wheel`, the wheel.temporal_keyframes latest keyframes join the covisible ones and
// the keyframe before them is held fixed.
LocalBaStats LocalBundleAdjust(const ObservationModel& model, const SlamOptions& options,
                               int64_t keyframe_id, WorkingMap* map, const WheelBaTerms* wheel = nullptr);

}  // namespace inspectmap::slam
