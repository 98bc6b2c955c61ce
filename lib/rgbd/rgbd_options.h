// Options of the depth-image source of the keyframe SLAM core (lib/slam): the depth
// range and noise (`depth:`, also the range of stereo depths) and the dense depth
// alignment (`dense:`), sections of the `slam:` options (slam/slam_options.h).
#pragma once

#include <cmath>

#include "util/options.h"

namespace inspectmap {

struct RgbdDepthOptions {
  double min_depth_m = 0.2;   // Depths below are invalid [m].
  double max_depth_m = 6.0;   // Depths beyond are invalid for tracking [m].
  double max_point_depth_m = 4.0;  // New map points only up to this depth [m].
  // Inverse-depth noise: sigma_z = k z^2 -> sigma_{1/z} = k [1/m]. 0.025 is what
  // ORB-SLAM's TUM settings imply (1 px on a virtual baseline bf = 40 px m).
  double sigma_inv_depth = 0.025;
  // A keypoint's depth is dropped when a 3x3 neighbour differs by more than this
  // share of it (depth edge); 0 = keep every depth [-].
  double max_relative_spread = 0.0;
  // Move depth points from the depth image's stamp to the colour image's with the
  // constant-velocity motion (unsynchronised RGB-D sensors such as TUM fr1's). Off by
  // default: with the dense depth alignment it made TUM fr1 worse (docs/rgbd.md).
  bool compensate_time_offset = false;
  // True for a finite depth within [min_depth_m, max_depth_m].
  bool InRange(float z) const { return std::isfinite(z) && z >= min_depth_m && z <= max_depth_m; }
  void Visit(OptionVisitor& v) {
    v.Field("compensate_time_offset", &compensate_time_offset,
            "move depth points from the depth stamp to the colour stamp (constant velocity)");
    v.Field("max_relative_spread", &max_relative_spread,
            "drop a keypoint's depth when a 3x3 neighbour differs by more than this share (0 = off)");
    v.Field("min_depth_m", &min_depth_m, "depths below are invalid [m]");
    v.Field("max_depth_m", &max_depth_m, "depths beyond are invalid for tracking [m]");
    v.Field("max_point_depth_m", &max_point_depth_m, "new map points only up to this depth [m]");
    v.Field("sigma_inv_depth", &sigma_inv_depth,
            "inverse-depth noise k of sigma_z = k z^2 [1/m]");
  }
  void Check() const;
};

// Dense depth alignment (rgbd/dense_depth.h): point-to-plane residuals between the
// frame's depth image and the reference keyframe's, solved jointly with the feature
// residuals after the local-map solve.
struct RgbdDenseOptions {
  // Refine each tracked frame with its dense depth. Off by default: on the validation
  // suite (scripts/rgbd_suite.sh, docs/rgbd.md: the real slices and five replays of real
  // TUM hand-held motions) it lost on all five replays (ATE x2.0 on average there, and
  // frames lost on fr1/desk's) and won only on the 9-frame fr1/desk slice.
  bool enabled = false;
  int sample_step_px = 8;         // Frame depth sampled every N pixels (both axes) [px].
  int reference_step_px = 2;      // Keyframe vertex/normal maps at every N pixels [px].
  double sigma_coeff = 0.0015;    // Depth noise sigma_z = k z^2 + sigma_min [1/m].
  double sigma_min_m = 0.001;     // Floor of the depth noise [m].
  double weight = 5.0;            // Information scale of the dense terms [-].
  double huber = 2.0;             // Huber threshold on the normalised residual [sigma].
  double max_distance_m = 0.02;   // Associations farther apart are rejected [m].
  double max_edge_ratio = 0.05;   // A pixel next to a depth jump above ratio x z is skipped [-].
  int iterations = 8;             // Gauss-Newton iterations [-].
  double min_association_ratio = 0.3;  // Share of samples that must associate [-].
  double max_correction_m = 0.03;      // Larger corrections of the feature pose are refused [m].
  double max_correction_deg = 2.0;     // ... [deg].
  int reference_keyframes = 3;    // Newest keyframes whose depth maps are kept [-].
  void Visit(OptionVisitor& v) {
    v.Field("enabled", &enabled, "refine each tracked frame with its dense depth");
    v.Field("sample_step_px", &sample_step_px, "frame depth sampled every N pixels [px]");
    v.Field("reference_step_px", &reference_step_px, "keyframe vertex/normal maps every N pixels [px]");
    v.Field("sigma_coeff", &sigma_coeff, "depth noise sigma_z = k z^2 + sigma_min: k [1/m]");
    v.Field("sigma_min_m", &sigma_min_m, "floor of the depth noise [m]");
    v.Field("weight", &weight, "information scale of the dense terms (pixel correlation)");
    v.Field("huber", &huber, "Huber threshold on the normalised residual [sigma]");
    v.Field("max_distance_m", &max_distance_m, "associations farther apart are rejected [m]");
    v.Field("max_edge_ratio", &max_edge_ratio,
            "pixels next to a depth jump above this share of z are skipped");
    v.Field("iterations", &iterations, "Gauss-Newton iterations");
    v.Field("min_association_ratio", &min_association_ratio,
            "share of the samples that must associate for the refinement to count");
    v.Field("max_correction_m", &max_correction_m,
            "larger corrections of the feature pose are refused [m]");
    v.Field("max_correction_deg", &max_correction_deg,
            "larger corrections of the feature pose are refused [deg]");
    v.Field("reference_keyframes", &reference_keyframes,
            "newest keyframes whose depth maps are kept");
  }
  void Check() const;
};

}  // namespace inspectmap
