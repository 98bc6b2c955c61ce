// Options of the RGB-D tracking and mapping system (issue 6, seed paper 001): one
// struct per stage, all with defaults and units, nested under `rgbd:` sections of
// configs/rgbd/*.yaml.
#pragma once

#include <cmath>

#include "features/orb_extractor.h"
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

struct RgbdTrackingOptions {
  double sigma_px = 1.0;              // Keypoint noise at level 0 [px] (x scale^level).
  int max_hamming = 80;               // Largest ORB descriptor distance of a match [bits].
  double ratio = 0.85;                // Best < ratio * second best within a window [-].
  double last_frame_radius_px = 7.0;  // Search radius around the motion-model prediction [px].
  double local_map_radius_px = 4.0;   // Search radius for the local map after a first pose [px].
  int min_matches = 20;               // Matches needed before optimising a prediction [-].
  int min_inliers = 30;               // Inliers for a frame to count as tracked [-].
  int local_keyframes = 12;           // Keyframes whose points form the local map [-].
  int optimisation_rounds = 4;        // Outlier classification rounds of the pose solve [-].
  int iterations_per_round = 10;      // Ceres iterations per round [-].
  int relocalisation_keyframes = 20;  // Recent keyframes matched against when lost [-].
  bool subpixel_refinement = false;   // cornerSubPix on level-0 keypoints.
  void Visit(OptionVisitor& v) {
    v.Field("subpixel_refinement", &subpixel_refinement,
            "refine level-0 keypoints to sub-pixel corner positions");
    v.Field("sigma_px", &sigma_px, "keypoint noise at level 0 [px]");
    v.Field("max_hamming", &max_hamming, "largest ORB descriptor distance of a match [bits]");
    v.Field("ratio", &ratio, "best < ratio * second-best distance in a window");
    v.Field("last_frame_radius_px", &last_frame_radius_px,
            "search radius around the motion-model prediction [px]");
    v.Field("local_map_radius_px", &local_map_radius_px,
            "search radius for local-map points after a first pose [px]");
    v.Field("min_matches", &min_matches, "matches needed before optimising a prediction");
    v.Field("min_inliers", &min_inliers, "inliers for a frame to count as tracked");
    v.Field("local_keyframes", &local_keyframes, "keyframes whose points form the local map");
    v.Field("optimisation_rounds", &optimisation_rounds,
            "outlier classification rounds of the motion-only solve");
    v.Field("iterations_per_round", &iterations_per_round, "Ceres iterations per round");
    v.Field("relocalisation_keyframes", &relocalisation_keyframes,
            "recent keyframes matched against when tracking is lost");
  }
  void Check() const;
};

struct RgbdKeyframeOptions {
  double min_tracked_ratio = 0.75;  // New keyframe when tracked < ratio x reference's [-].
  int max_frames = 30;              // ... or after this many frames [-].
  int min_close_tracked = 100;      // ... or when fewer close points are tracked [-]
  int min_close_untracked = 70;     //     and this many close keypoints are unmatched [-].
  void Visit(OptionVisitor& v) {
    v.Field("min_tracked_ratio", &min_tracked_ratio,
            "new keyframe when tracked points < ratio x the reference keyframe's");
    v.Field("max_frames", &max_frames, "new keyframe at the latest after this many frames");
    v.Field("min_close_tracked", &min_close_tracked,
            "new keyframe when fewer close points are tracked ...");
    v.Field("min_close_untracked", &min_close_untracked,
            "... and this many close keypoints with depth are unmatched");
  }
  void Check() const;
};

struct RgbdMappingOptions {
  bool local_ba = true;        // Run local bundle adjustment after each keyframe.
  int ba_keyframes = 10;       // Covisible keyframes optimised with the new one [-].
  int ba_fixed_keyframes = 20; // Largest number of fixed keyframes anchoring it [-].
  int ba_iterations = 10;      // Ceres iterations, before and after outlier removal [-].
  double min_found_ratio = 0.25;  // Cull points found in < ratio of the frames that see them.
  // At the end, re-solve every non-keyframe pose against the final map (off: on the
  // simulated desk it raised the 1-frame RPE from 1.4 to 1.6 mm at equal ATE).
  bool final_pose_refinement = false;
  void Visit(OptionVisitor& v) {
    v.Field("final_pose_refinement", &final_pose_refinement,
            "at the end, re-solve every non-keyframe pose against the final landmarks");
    v.Field("local_ba", &local_ba, "run local bundle adjustment after each keyframe");
    v.Field("ba_keyframes", &ba_keyframes, "covisible keyframes optimised with the new one");
    v.Field("ba_fixed_keyframes", &ba_fixed_keyframes,
            "largest number of fixed keyframes anchoring the local BA");
    v.Field("ba_iterations", &ba_iterations,
            "Ceres iterations, before and after outlier removal");
    v.Field("min_found_ratio", &min_found_ratio,
            "cull points found in fewer than this share of the frames that should see them");
  }
  void Check() const;
};

// Dense depth alignment (rgbd/dense_depth.h): point-to-plane residuals between the
// frame's depth image and the reference keyframe's, solved jointly with the feature
// residuals after the local-map solve.
struct RgbdDenseOptions {
  bool enabled = true;            // Refine each tracked frame with its dense depth.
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

struct RgbdOptions {
  OrbExtractorOptions orb;
  RgbdDepthOptions depth;
  RgbdTrackingOptions tracking;
  RgbdKeyframeOptions keyframes;
  RgbdMappingOptions mapping;
  RgbdDenseOptions dense;
  void Visit(OptionVisitor& v) {
    v.Section("orb", &orb);
    v.Section("depth", &depth);
    v.Section("tracking", &tracking);
    v.Section("keyframes", &keyframes);
    v.Section("mapping", &mapping);
    v.Section("dense", &dense);
  }
  void Check() const;
};

}  // namespace inspectmap
