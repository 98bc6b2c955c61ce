// Validation of the RGB-D options (see rgbd_options.h).
#include "rgbd/rgbd_options.h"

#include <cmath>

namespace inspectmap {

void RgbdDepthOptions::Check() const {
  CheckOption(min_depth_m >= 0 && min_depth_m < max_depth_m, "depth.min_depth_m",
              "must be >= 0 and below depth.max_depth_m");
  CheckOption(max_point_depth_m > 0 && max_point_depth_m <= max_depth_m, "depth.max_point_depth_m",
              "must be > 0 and at most depth.max_depth_m");
  CheckOption(sigma_inv_depth > 0 && std::isfinite(sigma_inv_depth), "depth.sigma_inv_depth",
              "must be > 0");
}

void RgbdTrackingOptions::Check() const {
  CheckOption(sigma_px > 0, "tracking.sigma_px", "must be > 0");
  CheckOption(max_hamming > 0 && max_hamming <= 256, "tracking.max_hamming", "must be in 1..256");
  CheckOption(ratio > 0 && ratio <= 1, "tracking.ratio", "must be in (0, 1]");
  CheckOption(last_frame_radius_px > 0 && local_map_radius_px > 0, "tracking.*_radius_px",
              "must be > 0");
  CheckOption(min_matches >= 4 && min_inliers >= 4, "tracking.min_matches",
              "min_matches and min_inliers must be >= 4");
  CheckOption(local_keyframes >= 1 && relocalisation_keyframes >= 1, "tracking.local_keyframes",
              "local_keyframes and relocalisation_keyframes must be >= 1");
  CheckOption(optimisation_rounds >= 1 && iterations_per_round >= 1, "tracking.optimisation_rounds",
              "optimisation_rounds and iterations_per_round must be >= 1");
}

void RgbdKeyframeOptions::Check() const {
  CheckOption(min_tracked_ratio > 0 && min_tracked_ratio <= 1, "keyframes.min_tracked_ratio",
              "must be in (0, 1]");
  CheckOption(max_frames >= 1, "keyframes.max_frames", "must be >= 1");
  CheckOption(min_close_tracked >= 0 && min_close_untracked >= 0, "keyframes.min_close_tracked",
              "min_close_tracked and min_close_untracked must be >= 0");
}

void RgbdMappingOptions::Check() const {
  CheckOption(ba_keyframes >= 1 && ba_fixed_keyframes >= 1, "mapping.ba_keyframes",
              "ba_keyframes and ba_fixed_keyframes must be >= 1");
  CheckOption(ba_iterations >= 1, "mapping.ba_iterations", "must be >= 1");
  CheckOption(min_found_ratio >= 0 && min_found_ratio < 1, "mapping.min_found_ratio",
              "must be in [0, 1)");
}

void RgbdDenseOptions::Check() const {
  CheckOption(sample_step_px >= 1 && reference_step_px >= 1, "dense.sample_step_px",
              "sample_step_px and reference_step_px must be >= 1");
  CheckOption(sigma_coeff >= 0 && sigma_min_m > 0, "dense.sigma_coeff",
              "sigma_coeff must be >= 0 and sigma_min_m > 0");
  CheckOption(weight > 0 && std::isfinite(weight), "dense.weight", "must be > 0");
  CheckOption(huber > 0, "dense.huber", "must be > 0");
  CheckOption(max_distance_m > 0 && max_edge_ratio > 0, "dense.max_distance_m",
              "max_distance_m and max_edge_ratio must be > 0");
  CheckOption(iterations >= 1, "dense.iterations", "must be >= 1");
  CheckOption(min_association_ratio >= 0 && min_association_ratio <= 1,
              "dense.min_association_ratio", "must be in [0, 1]");
  CheckOption(max_correction_m > 0 && max_correction_deg > 0, "dense.max_correction_m",
              "max_correction_m and max_correction_deg must be > 0");
  CheckOption(reference_keyframes >= 1, "dense.reference_keyframes", "must be >= 1");
}

void RgbdOptions::Check() const {
  orb.Check();
  depth.Check();
  tracking.Check();
  keyframes.Check();
  mapping.Check();
  dense.Check();
}

}  // namespace inspectmap
