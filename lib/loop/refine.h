// The offline back end of every system (issue 18): over a finished run's keyframe map,
// find its loops by place recognition, verify them geometrically, fuse the landmarks
// seen at both ends, correct the keyframes with one SE(3) pose graph holding every loop,
// and re-solve the whole map in a global bundle adjustment. `inspectmap refine` runs it
// over a run folder (docs/loop.md).
//
// Offline means every keyframe is compared with every earlier one: nothing is missed
// because a mapping thread was busy, and all loops enter one pose graph instead of
// being closed one at a time as they are met.
//
// Steps (ORB-SLAM's loop closing, Mur-Artal and Tardos 2017, adapted to a finished map):
//  1. Bag of words per keyframe (place/vocabulary.h) from its ORB descriptors: those the
//     map stores (the keyframe core) or, for maps without them (the VIO's FAST tracks),
//     ORB extracted from the keyframe image, its map points described at their own
//     keypoints (loop/map_matcher.h LoadMapForMatching).
//  2. Candidates: earlier keyframes at least min_gap_s older and not covisible whose
//     score reaches the lowest score of the query's covisible keyframes (the
//     normalisation that makes the score independent of the scene's texture), grouped
//     with their covisible keyframes (accumulated score >= group_ratio x the best), and
//     confirmed by `consistent_keyframes` consecutive queries whose groups overlap.
//  3. Verification: descriptor matches (same vocabulary node, ratio test) from the query's
//     keypoints to the candidate's map points, PnP-RANSAC (OpenCV), then the candidate's
//     covisible map points projected into the query, matched in a window and the pose
//     refitted; accepted with >= min_inliers inliers, of which the query's measured
//     depths (RGB-D, stereo) must agree, and for gravity-aligned maps (VIO) a tilt within
//     max_tilt_deg of the odometry's.
//  4. Fusion: each inlier's query keypoint observes the candidate's point (its own point,
//     if any, merged into it).
//  5. Pose graph (Ceres; SE(3), or 4-DoF x, y, z, yaw for gravity-aligned maps): temporal
//     and covisibility edges of the odometry map and one edge per accepted loop;
//     landmarks move with the keyframe that created them.
//  6. Global BA (slam/local_ba.h, the core's residuals: reprojection, and inverse depth
//     where a keypoint has one), first keyframe fixed, Huber, outlier pass. A BA whose
//     mean reprojection error grows beyond max_error_growth is refused (diverged).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "io/trajectory.h"
#include "loop/map_matcher.h"
#include "map/map.h"
#include "place/vocabulary.h"
#include "slam/saved_run_wheels.h"
#include "util/options.h"
#include "util/progress.h"

namespace inspectmap {

struct LoopDetectionOptions {
  double min_gap_s = 10.0;          // loop ends at least this far apart in time [s]
  int min_keyframe_gap = 10;        // ... and in keyframes [-]
  int max_candidates = 3;           // groups verified per query keyframe [-]
  // Candidates score at least this x the query's lowest covisible score [-] (ORB-SLAM: 1).
  double min_score_ratio = 1.0;
  double group_ratio = 0.75;        // groups kept: accumulated score >= this x the best [-]
  int consistent_keyframes = 1;     // neighbouring queries (either side in time) with overlapping groups [-]
  int covisible_for_score = 10;     // covisible keyframes giving the query's lowest score [-]
  int covisibility_min = 15;        // shared points for two keyframes to be covisible [-]
  void Visit(OptionVisitor& v) {
    v.Field("min_gap_s", &min_gap_s, "loop ends at least this far apart in time [s]");
    v.Field("min_keyframe_gap", &min_keyframe_gap, "loop ends at least this many keyframes apart");
    v.Field("max_candidates", &max_candidates, "candidate groups verified per query keyframe");
    v.Field("min_score_ratio", &min_score_ratio, "candidates score >= this x the query's lowest covisible score");
    v.Field("group_ratio", &group_ratio, "groups kept when their accumulated score is >= this x the best");
    v.Field("consistent_keyframes", &consistent_keyframes,
            "neighbouring queries (within this many keyframes either side) with overlapping candidate groups (0: none)");
    v.Field("covisible_for_score", &covisible_for_score, "covisible keyframes giving the query's lowest score");
    v.Field("covisibility_min", &covisibility_min, "shared points for two keyframes to be covisible");
  }
};

struct RefineOptions {
  std::string vocabulary;  // vocab.bin; empty: trained from the run's own keyframes
  place::VocabularyOptions vocabulary_training;  // when trained from the run
  int direct_index_levels_up = 2;  // matching shares a node this far above the words [-]
  LoopDetectionOptions detection;
  LoopVerifyOptions verify;
  // "auto" (4dof for gravity-aligned maps, the VIO; sim3 for monocular maps; se3
  // otherwise), "se3", "4dof" (x, y, z, yaw; roll and pitch held,
  // optim/four_dof_residual.h) or "sim3" (scale too: the loop's scale is the median depth
  // ratio of the query's own points between the loop and the odometry poses).
  std::string pose_graph = "auto";
  double loop_edge_weight = 10.0;   // loop edge information relative to the odometry edges [-]
  int covisibility_edge_min = 100;  // shared points for a covisibility edge of the pose graph [-]
  int pose_graph_iterations = 50;   // [-]
  // Global BA iterations after the pose graph (0: none) [-]. With the keyframes' dense
  // constraints in the map (version 2) it keeps the pose graph's result (corridor
  // 0.0287 -> 0.0293 m) while merging and refining the fused points.
  int ba_iterations = 20;
  int ba_threads = 1;               // Ceres threads (1 keeps results bit-identical) [-]
  // The global BA's linear solver: auto (dense Schur up to 100 keyframes, sparse Schur
  // beyond, iterative Schur for maps of more than 500 keyframes made dense by their
  // loops; slam/local_ba.h), dense_schur, sparse_schur or iterative_schur.
  std::string ba_solver = "auto";
  // "ceres" (slam/local_ba.h) or "colmap" (Debian's `colmap bundle_adjuster` on the map
  // exported as a COLMAP model, loop/colmap_bridge.h; run by `inspectmap refine` after
  // RefineMap, which then leaves the BA to it).
  std::string ba_backend = "ceres";
  double max_error_growth = 1.5;    // BA refused if the mean reprojection error grows beyond [x] (< 1 demands a drop)
  bool loops = true;                // detect and close loops (false: global BA only)
  // Global BA of a run without an accepted loop (off: the tracked map is kept; on TUM
  // fr1/xyz and fr1/desk it changed the ATE by < 0.1 mm).
  bool ba_without_loops = false;
  void Visit(OptionVisitor& v) {
    v.Field("vocabulary", &vocabulary, "vocabulary file (inspectmap vocab train); empty: trained from the run");
    v.Section("vocabulary_training", &vocabulary_training);
    v.Field("direct_index_levels_up", &direct_index_levels_up, "matching shares a vocabulary node this far above the words");
    v.Section("detection", &detection);
    v.Section("verify", &verify);
    v.Field("pose_graph", &pose_graph, "auto (4dof for the VIO, sim3 for mono, else se3), se3, 4dof or sim3");
    v.Field("loop_edge_weight", &loop_edge_weight, "loop edge information relative to the odometry edges");
    v.Field("covisibility_edge_min", &covisibility_edge_min, "shared points for a covisibility edge of the pose graph");
    v.Field("pose_graph_iterations", &pose_graph_iterations, "pose graph iterations");
    v.Field("ba_iterations", &ba_iterations, "global BA iterations (0: none)");
    v.Field("ba_backend", &ba_backend, "ceres or colmap (colmap bundle_adjuster on the exported model)");
    v.Field("ba_threads", &ba_threads, "Ceres threads of the global BA (1 keeps results bit-identical)");
    v.Field("ba_solver", &ba_solver,
            "global BA linear solver: auto, dense_schur, sparse_schur or iterative_schur");
    v.Field("max_error_growth", &max_error_growth, "BA refused if the mean reprojection error grows by more");
    v.Field("loops", &loops, "detect and close loops (false: global BA only)");
    v.Field("ba_without_loops", &ba_without_loops, "run the global BA when no loop was accepted");
  }
  // Throws InputError naming the first bad option.
  void Check() const;
};

// One verified candidate (accepted or rejected), as loops.csv lists it.
struct LoopRecord {
  int64_t query_kf = 0, match_kf = 0;  // newer, older
  double score = 0;                    // raw BoW score
  double normalised_score = 0;         // score / the query's lowest covisible score
  int matches = 0, inliers = 0;
  bool accepted = false;
  std::string reason;     // why rejected; empty when accepted
  SE3 match_from_query;   // relative camera pose measured by the loop
  double scale = 1.0;     // loop / odometry scale at the query (sim3 graphs use it)
  // With a ground truth: distance and angle of the two keyframes' true poses, and
  // whether they are a revisit (within revisit_m and revisit_deg).
  double gt_distance_m = -1, gt_angle_deg = -1;
  int gt_revisit = -1;  // -1: unknown
  // With a ground truth: error of match_from_query against the true relative pose; a
  // loop is correct within 0.3 m and 5 deg.
  double gt_error_m = -1, gt_error_deg = -1;
};

// Raw BoW scores of each query's best candidates (for the precision-recall curve).
struct BowScore {
  int64_t query_kf = 0, match_kf = 0;
  double score = 0, normalised_score = 0;
  int gt_revisit = -1;
};

struct RefineStats {
  int keyframes = 0, points_before = 0, points_after = 0;
  int candidates = 0, verified = 0, accepted = 0, fused = 0;
  int ba_observations = 0, ba_removed = 0;
  int ba_wheel_factors = 0;  // a visual-wheel run's wheel factors in the BA (slam/saved_run_wheels.h)
  double error_before_px = 0, error_after_px = 0;  // mean reprojection error of the map
  double ms_vocabulary = 0, ms_bow = 0, ms_detect = 0, ms_pose_graph = 0, ms_ba = 0;
  double ms_query_mean = 0;  // database query per keyframe
  std::string descriptors;   // "map" or "extracted"
  std::string pose_graph;    // "se3", "4dof", "sim3" or empty (no loop)
  bool ba_wanted = false;    // a BA is due (loops accepted, or asked for without)
  std::string ba_backend;    // what ran it: "ceres", "colmap" or empty (none)
  double ba_seconds_colmap = 0;
  std::string vocabulary;    // file or "trained from the run"
  int vocabulary_words = 0;
  // With a ground truth: loop detection against the true revisits.
  // Keyframes with a true revisit of a keyframe they are not covisible with (a loop to
  // find), of those found; revisits the tracking already connected (covisible).
  int gt_revisit_keyframes = -1, gt_found_keyframes = -1, gt_true_accepted = -1;
  int gt_covisible_revisit_keyframes = -1;
  int gt_correct_accepted = -1;  // accepted loops whose relative pose is correct
};

struct RefineResult {
  Map map;                     // refined
  std::vector<LoopRecord> loops;
  std::vector<BowScore> scores;
  RefineStats stats;
  std::vector<std::string> log;
};

// Ground truth for scoring the loops: the true world_from_body poses and the body pose
// of each keyframe camera (keyframe T_world_cam = T_world_body * body_from_cam).
struct RefineGroundTruth {
  Trajectory trajectory;
  SE3 body_from_cam;
  double revisit_m = 1.0, revisit_deg = 30.0;  // a true revisit: keyframes this close [m, deg]
  double correct_m = 0.3, correct_deg = 5.0;   // a correct loop: relative pose error within [m, deg]
};

// Refines `map` (a run's map.bin). Relative image paths (needed when ORB must be
// extracted) resolve as the exports do (export/map_cloud.h ResolveMapPath): the map's
// image_root and dataset, then `image_roots`. Throws InputError for a map it cannot
// refine (no keyframes, no camera, images that cannot be read when needed, a bad
// vocabulary) and RuntimeError
// when the BA diverges (the caller keeps the previous map).
// `progress` is told each phase's advance: vocabulary, candidates, verification, pose
// graph, bundle adjustment.
// `wheels`: a visual-wheel run's wheels (slam/saved_run_wheels.h), whose factors join the
// global BA.
RefineResult RefineMap(const Map& map, const RefineOptions& options,
                       const std::vector<std::filesystem::path>& image_roots = {},
                       const RefineGroundTruth* ground_truth = nullptr, const PhaseProgressFn& progress = {},
                       std::optional<slam::SavedRunWheels> wheels = std::nullopt);

// Applies the keyframes' corrections to every pose of `trajectory` (world_from_body):
// each pose moves with the correction interpolated between its two neighbouring
// keyframes (by time; the nearest one outside them).
Trajectory CorrectTrajectory(const Trajectory& trajectory, const Map& before, const Map& after);

}  // namespace inspectmap
