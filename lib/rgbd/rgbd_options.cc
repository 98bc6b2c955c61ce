// Validation of the depth-source options (see rgbd_options.h).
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

}  // namespace inspectmap
