// Options of the keyframe SLAM core (RGB-D, stereo and monocular; issues 6 and 14):
// one struct per stage, all with defaults and units, nested under the `slam:` section
// of configs/slam/*.yaml (`rgbd:` is read too, the section's name before issue 14).
// The depth-image options (`depth:`, `dense:`) are in rgbd/rgbd_options.h.
#pragma once

#include <cmath>
#include <string>

#include "features/orb_extractor.h"
#include "features/stereo_matching.h"
#include "features/two_view_init.h"
#include "inertial/wheel_preintegration.h"
#include "rgbd/rgbd_options.h"
#include "util/options.h"

namespace inspectmap {

struct TrackingOptions {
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

struct KeyframeOptions {
  double min_tracked_ratio = 0.75;  // New keyframe when tracked < ratio x reference's [-].
  int max_frames = 30;              // ... or after this many frames [-].
  // At least this many frames between keyframes while tracking keeps 2 x min_inliers
  // inliers (ORB-SLAM's mMinFrames; its mapping thread, busy for a frame or two after
  // each keyframe, throttles the same way) [-].
  int min_frames = 0;
  int min_close_tracked = 100;      // ... or when fewer close points are tracked [-]
  int min_close_untracked = 70;     //     and this many close keypoints are unmatched [-].
  // The reference keyframe's tracked count counts landmarks seen by at least this many
  // keyframes (one fewer while the map has two) [-]. ORB-SLAM: 3; RGB-D keeps 2.
  int reference_min_observations = 2;
  void Visit(OptionVisitor& v) {
    v.Field("min_tracked_ratio", &min_tracked_ratio,
            "new keyframe when tracked points < ratio x the reference keyframe's");
    v.Field("max_frames", &max_frames, "new keyframe at the latest after this many frames");
    v.Field("min_frames", &min_frames,
            "at least this many frames between keyframes while tracking keeps 2 x min_inliers inliers");
    v.Field("min_close_tracked", &min_close_tracked,
            "new keyframe when fewer close points are tracked ...");
    v.Field("min_close_untracked", &min_close_untracked,
            "... and this many close keypoints with depth are unmatched");
    v.Field("reference_min_observations", &reference_min_observations,
            "the reference keyframe counts landmarks seen by at least this many keyframes");
  }
  void Check() const;
};

struct MappingOptions {
  bool local_ba = true;        // Run local bundle adjustment after each keyframe.
  int ba_keyframes = 10;       // Covisible keyframes optimised with the new one [-].
  int ba_fixed_keyframes = 20; // Largest number of fixed keyframes anchoring it [-].
  int ba_iterations = 10;      // Ceres iterations, before and after outlier removal [-].
  double min_found_ratio = 0.25;  // Cull points found in < ratio of the frames that see them.
  // At the end, re-solve every non-keyframe pose against the final map (off: on the
  // simulated desk it raised the 1-frame RPE from 1.4 to 1.6 mm at equal ATE).
  bool final_pose_refinement = false;
  // At the end of a run, a bundle adjustment over every keyframe and landmark (first
  // keyframe fixed) with this many Ceres iterations; 0 = none [-]. Offline, the whole
  // map can be refined once the last frame is in (issue 18 adds the loop closures).
  int final_ba_iterations = 0;
  // While the map has at most this many keyframes, each new keyframe bundle adjusts the
  // whole map (20 iterations) instead of its neighbourhood: a monocular map's first
  // keyframes rest on a low-parallax two-view start, and errors in them set the scale
  // of what follows [-]. 0 = off.
  int early_global_ba_keyframes = 0;
  // Triangulate new points between the new keyframe and its covisible keyframes from
  // unmatched keypoints (epipolar search, parallax and reprojection checks; ORB-SLAM's
  // CreateNewMapPoints). The only source of points in monocular runs.
  bool triangulate = false;
  int triangulation_keyframes = 10;     // Covisible keyframes searched for new points [-].
  int triangulation_max_hamming = 50;   // Largest descriptor distance of a new pair [bits].
  double triangulation_ratio = 0.7;     // Best < ratio * second best along the epipolar band [-].
  double min_parallax_deg = 1.0;        // Smallest ray angle of a triangulated point [deg].
  // Project each new keyframe's landmarks into its covisible keyframes (and theirs
  // into it) and merge duplicates or add the observations (ORB-SLAM's fusion).
  bool fuse = false;
  double fuse_radius_px = 3.0;          // Search radius of the fusion [px] (x scale^level).
  void Visit(OptionVisitor& v) {
    v.Field("final_pose_refinement", &final_pose_refinement,
            "at the end, re-solve every non-keyframe pose against the final landmarks");
    v.Field("final_ba_iterations", &final_ba_iterations,
            "at the end, bundle adjust every keyframe and landmark with this many iterations (0 = none)");
    v.Field("early_global_ba_keyframes", &early_global_ba_keyframes,
            "while the map has at most this many keyframes, each keyframe bundle adjusts the whole map");
    v.Field("triangulate", &triangulate,
            "triangulate new points between the new keyframe and its covisible keyframes");
    v.Field("triangulation_keyframes", &triangulation_keyframes,
            "covisible keyframes searched for new points");
    v.Field("triangulation_max_hamming", &triangulation_max_hamming,
            "largest descriptor distance of a new point's two keypoints [bits]");
    v.Field("triangulation_ratio", &triangulation_ratio,
            "best < ratio * second-best distance along the epipolar band");
    v.Field("min_parallax_deg", &min_parallax_deg, "smallest ray angle of a triangulated point [deg]");
    v.Field("fuse", &fuse, "merge duplicate landmarks between the new keyframe and its neighbours");
    v.Field("fuse_radius_px", &fuse_radius_px, "search radius of the fusion [px at level 0]");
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

// Where a keypoint's depth comes from.
enum class DepthSource { kDepthImage, kStereo, kMono };
std::string ToString(DepthSource source);  // "rgbd", "stereo", "mono"
// "rgbd", "stereo" or "mono"; throws InputError naming `origin` otherwise.
DepthSource DepthSourceFromString(const std::string& name, const std::string& origin);

struct StereoOptions {
  // Left-right ORB matching along the rows with sub-pixel SAD refinement. Its
  // scale_factor is the extractor's, and a zero disparity bound is set from the depth
  // range (max: bf / depth.min_depth_m, min: bf / depth.max_depth_m).
  StereoMatchOptions match;
  // Points up to this many baselines away are "close": created from one frame's stereo
  // depth; farther ones only when fewer than min_new_points close ones exist, else by
  // triangulation (ORB-SLAM's thDepth = 40 baselines) [-].
  double close_depth_baselines = 40.0;
  int min_new_points = 100;        // A keyframe creates at least this many stereo points [-].
  double max_gap_s = 0.003;        // Largest left/right stamp difference of a pair [s].
  // Extract the right image's ORB on a second thread (same result; off = one thread).
  // Used only without prefetching (inspectmap --prefetch 0): the prefetch workers run
  // frames in parallel already.
  bool parallel_extraction = true;
  void Visit(OptionVisitor& v) {
    v.Section("match", &match);
    v.Field("parallel_extraction", &parallel_extraction,
            "extract the right image's ORB on a second thread (same result; only with --prefetch 0)");
    v.Field("close_depth_baselines", &close_depth_baselines,
            "points up to this many baselines away are close (created from one frame)");
    v.Field("min_new_points", &min_new_points,
            "a keyframe creates at least this many stereo points (farther ones if needed)");
    v.Field("max_gap_s", &max_gap_s, "largest left/right image stamp difference of a pair [s]");
  }
  void Check() const;
};

struct MonoOptions {
  // Homography / fundamental model selection, pose and triangulation checks.
  TwoViewInitOptions init;
  double init_window_px = 100.0;   // Search radius of the initial matching [px].
  int init_min_matches = 100;      // Matches with the reference frame to try an initialisation [-].
  int init_max_hamming = 50;       // Largest descriptor distance of an initial match [bits].
  double init_ratio = 0.9;         // Best < ratio * second best in the window [-].
  // Finest pyramid levels whose keypoints are matched for the initialisation (each with
  // its own level). ORB-SLAM takes level 0 only, of an extractor with twice the
  // features; all levels give KITTI's 1000-feature frames 3x the matches [-].
  int init_max_octave = 7;
  int min_tracked_after_ba = 50;   // Points left after the initial BA, else start again [-].
  int max_reference_age = 30;      // Frames a reference frame is kept without success [-].
  // No two-view fit while fewer than init.parallax_rank matches have moved by this
  // (angle of the image displacement; 0 = always fit) [deg].
  double init_min_motion_deg = 0.5;
  void Visit(OptionVisitor& v) {
    v.Section("init", &init);
    v.Field("init_window_px", &init_window_px, "search radius of the initial matching [px]");
    v.Field("init_min_matches", &init_min_matches,
            "matches with the reference frame needed to try an initialisation");
    v.Field("init_max_hamming", &init_max_hamming, "largest descriptor distance of an initial match");
    v.Field("init_ratio", &init_ratio, "best < ratio * second best in the initial window");
    v.Field("init_max_octave", &init_max_octave,
            "finest pyramid levels matched for the initialisation (0 = level 0 only)");
    v.Field("min_tracked_after_ba", &min_tracked_after_ba,
            "points left after the initial bundle adjustment, else start again");
    v.Field("max_reference_age", &max_reference_age,
            "frames a reference frame is kept without a successful initialisation");
    v.Field("init_min_motion_deg", &init_min_motion_deg,
            "no two-view fit while fewer than init.parallax_rank matches moved this far [deg] (0 = always)");
  }
  void Check() const;
};

// Wheel odometry in the keyframe core (the visual-wheel system, seed 3 / W-VSLAM;
// systems wheel-rgbd, wheel-stereo, wheel-mono). Wheel preintegration factors
// (optim/wheel_residual.h) between consecutive keyframes in the local and the final
// BA, the planar-motion prior, the wheel motion as the tracker's prediction and prior,
// online calibration of the radii and the baseline, slip detection, and wheel-only
// poses where vision fails.
struct WheelFusionOptions {
  bool enabled = false;  // Set by the wheel-* systems (or slam.wheel.enabled).
  WheelPreintegratorOptions preintegration;
  // Planar-motion prior between consecutive keyframes: height change [m] and tilt
  // [rad] of the wheel frame; a non-flat floor wants larger values; 0 = no prior.
  double planar_sigma_z_m = 0.02;
  double planar_sigma_tilt_rad = 0.01;
  // The floor as one plane (SE(2)-XYZ): each keyframe's wheel frame keeps the first
  // keyframe's height [m] and tilt [rad] within these; 0 = off (ramps, several floors).
  double planar_global_sigma_z_m = 0.05;
  double planar_global_sigma_tilt_rad = 0.02;
  // The wheel delta as a prior in the motion-only solve (else only the prediction).
  bool motion_prior = true;
  // Estimate the left/right radius and baseline corrections in the local and final BA.
  bool online_calibration = true;
  // Prior on the calibration corrections: sigma as a share of the nominal value [-].
  double calibration_prior_rel = 0.05;
  // The baseline estimated from the wheel factors' rotation alone, not their position:
  // the heading noise that reaches the position pulls a baseline estimated from both
  // (optim/wheel_residual.h; docs/wvslam.md, "The baseline's errors-in-variables bias").
  bool baseline_from_rotation = true;
  // Wheel factors turning less than this leave the baseline out of the estimate (the
  // cure before baseline_from_rotation, 0.2 rad; 0 = every factor) [rad].
  double baseline_min_turn_rad = 0.0;
  // Keyframes the wheel-system local BA optimises along time (besides the covisible ones) [-].
  int temporal_keyframes = 10;
  // Monocular: previous keyframes in time a new keyframe triangulates against besides
  // the covisible ones (after a wheel-only span it has none; a slow robot's last two are
  // too close for the 1.5 deg parallax). 2 / 10 / 20 on the Pioneer replays and the
  // corridor: docs/wvslam.md [-].
  int mono_temporal_triangulation = 20;
  // A wheel factor whose whitened squared error exceeds this after a BA is a slip: its
  // covariance is inflated by slip_inflation for later solves (6-dof chi-square 99.9 %).
  double slip_chi2 = 22.46;
  double slip_inflation = 100.0;
  // Longest span the wheels alone carry the pose when vision fails [s]; 0 = never.
  double max_wheel_only_s = 120.0;
  // Keypoints with depth a wheel-posed frame needs to become a keyframe (RGB-D, stereo),
  // so vision re-attaches there [-].
  int reattach_min_depth_points = 80;
  // Largest plausible wheel speed [rad/s]: a tick jump implying more is dropped.
  double max_speed_rad_s = 200.0;
  void Visit(OptionVisitor& v) {
    v.Field("enabled", &enabled, "fuse the wheel stream (set by the wheel-* systems)");
    v.Section("preintegration", &preintegration);
    v.Field("planar_sigma_z_m", &planar_sigma_z_m,
            "planar prior between consecutive keyframes: height change [m] (0 = no prior)");
    v.Field("planar_sigma_tilt_rad", &planar_sigma_tilt_rad,
            "planar prior: tilt of the wheel frame [rad] (0 = no prior)");
    v.Field("planar_global_sigma_z_m", &planar_global_sigma_z_m,
            "one floor plane: each keyframe's height above the first's [m] (0 = off)");
    v.Field("planar_global_sigma_tilt_rad", &planar_global_sigma_tilt_rad,
            "one floor plane: each keyframe's tilt against the first's [rad] (0 = off)");
    v.Field("motion_prior", &motion_prior, "the wheel delta as a prior in the motion-only solve");
    v.Field("online_calibration", &online_calibration,
            "estimate the wheel radii and baseline in the local and final BA");
    v.Field("calibration_prior_rel", &calibration_prior_rel,
            "prior sigma of the calibration corrections, share of the nominal value");
    v.Field("baseline_min_turn_rad", &baseline_min_turn_rad,
            "wheel factors turning less leave the baseline out of the estimate [rad] (0 = none)");
    v.Field("baseline_from_rotation", &baseline_from_rotation,
            "estimate the baseline from the wheel factors' rotation alone, not their position");
    v.Field("temporal_keyframes", &temporal_keyframes,
            "keyframes the local BA optimises along time besides the covisible ones");
    v.Field("mono_temporal_triangulation", &mono_temporal_triangulation,
            "monocular: previous keyframes in time a new keyframe triangulates against");
    v.Field("slip_chi2", &slip_chi2, "a wheel factor beyond this whitened squared error is a slip");
    v.Field("slip_inflation", &slip_inflation, "covariance factor of a slipping wheel factor");
    v.Field("max_wheel_only_s", &max_wheel_only_s,
            "longest span the wheels alone carry the pose when vision fails [s] (0 = never)");
    v.Field("reattach_min_depth_points", &reattach_min_depth_points,
            "keypoints with depth a wheel-posed frame needs to become a keyframe");
    v.Field("max_speed_rad_s", &max_speed_rad_s, "largest plausible wheel speed; faster jumps are dropped");
  }
  void Check() const;
};

// Loop closure in the keyframe core (issue 17's co-visibility constraints; issue 18 adds
// place recognition by bag of words): each new keyframe is matched against older
// keyframes near its estimated position that look the same way (descriptor matching +
// PnP-RANSAC + projection of the old local map); an accepted loop corrects the
// keyframes since the old one by an SE(3) pose graph (temporal, covisibility and loop
// edges), moves the landmarks with their keyframes, fuses the re-observed landmarks
// (so the old and new keyframes share them in every later BA) and runs a global BA.
// Needs metric poses: on for RGB-D, stereo and the wheel systems, off for mono.
struct LoopOptions {
  bool enabled = true;
  int min_keyframe_gap = 30;        // Keyframes between a loop's two ends, at least [-].
  double min_time_gap_s = 20.0;     // ... and seconds [s].
  double search_radius_m = 3.0;     // Candidates within this distance of the estimate [m].
  double max_view_angle_deg = 45.0; // ... whose optical axes differ by less [deg].
  int max_candidates = 3;           // Nearest candidates verified per keyframe [-].
  int min_matches = 40;             // Descriptor matches to try PnP [-].
  int min_inliers = 40;             // PnP + pose solve inliers [-].
  int min_projected = 80;           // Inliers after projecting the old local map [-].
  int covisibility_edge_min = 100;  // Shared landmarks for a pose-graph covisibility edge [-].
  double loop_edge_weight = 10.0;   // Information of the loop edge relative to the others [-].
  int global_ba_iterations = 10;    // Global BA after a correction (0 = none) [-].
  int cooldown_keyframes = 10;      // Keyframes after a loop before the next is searched [-].
  void Visit(OptionVisitor& v) {
    v.Field("enabled", &enabled, "detect and close loops (RGB-D, stereo, wheel systems)");
    v.Field("min_keyframe_gap", &min_keyframe_gap, "keyframes between a loop's two ends, at least");
    v.Field("min_time_gap_s", &min_time_gap_s, "seconds between a loop's two ends, at least [s]");
    v.Field("search_radius_m", &search_radius_m, "candidates within this distance of the estimate [m]");
    v.Field("max_view_angle_deg", &max_view_angle_deg, "candidates whose optical axes differ by less [deg]");
    v.Field("max_candidates", &max_candidates, "nearest candidates verified per keyframe");
    v.Field("min_matches", &min_matches, "descriptor matches to try PnP");
    v.Field("min_inliers", &min_inliers, "inliers of the PnP and pose solve");
    v.Field("min_projected", &min_projected, "inliers after projecting the old local map");
    v.Field("covisibility_edge_min", &covisibility_edge_min,
            "shared landmarks for a covisibility edge of the pose graph");
    v.Field("loop_edge_weight", &loop_edge_weight, "information of the loop edge relative to the others");
    v.Field("global_ba_iterations", &global_ba_iterations, "global BA iterations after a correction (0 = none)");
    v.Field("cooldown_keyframes", &cooldown_keyframes, "keyframes after a loop before the next is searched");
  }
  void Check() const;
};

struct SlamOptions {
  OrbExtractorOptions orb;
  RgbdDepthOptions depth;
  StereoOptions stereo;
  MonoOptions mono;
  TrackingOptions tracking;
  KeyframeOptions keyframes;
  MappingOptions mapping;
  RgbdDenseOptions dense;
  WheelFusionOptions wheel;
  LoopOptions loop;
  void Visit(OptionVisitor& v) {
    v.Section("orb", &orb);
    v.Section("depth", &depth);
    v.Section("stereo", &stereo);
    v.Section("mono", &mono);
    v.Section("tracking", &tracking);
    v.Section("keyframes", &keyframes);
    v.Section("mapping", &mapping);
    v.Section("dense", &dense);
    v.Section("wheel", &wheel);
    v.Section("loop", &loop);
  }
  void Check() const;
};

// The defaults of one system: SlamOptions{} is the RGB-D system's (issue 6, unchanged);
// stereo and mono turn on triangulation and fusion, mono asks for keyframes at 90 %
// tracked (ORB-SLAM's monocular ratio) and drops the depth range's lower bound.
// With `wheels`, the visual-wheel system on that source (wheel.enabled, a final global
// BA with the wheel factors and the calibration).
SlamOptions DefaultSlamOptions(DepthSource source, bool wheels = false);

}  // namespace inspectmap
