// Trajectory evaluation: association, alignment, ATE, RPE, KITTI drift, scale and
// completeness. The definitions (and which reference tool each one reproduces) are
// in docs/evaluation.md; every building block is exposed for tests.
//
// Conventions: the reference ("ref", ground truth) and the estimate ("est") are
// Trajectory objects whose poses are world_from_body of their own world frames. The
// alignment is ref_world_from_est_world and is applied to the estimate.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "eval/eval_options.h"
#include "geometry/se3.h"
#include "geometry/sim3.h"
#include "io/trajectory.h"

namespace inspectmap {

// Summary statistics of a set of errors. count == 0 means "n/a" (the other fields
// are NaN then); std is the population standard deviation (numpy.std).
struct ErrorStats {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  size_t count = 0;
  double rmse = kNaN, mean = kNaN, median = kNaN, std = kNaN, min = kNaN, max = kNaN;
  bool available() const { return count > 0; }
};
// Statistics of `values` (empty -> count 0 and NaN fields). NaN values are an error
// (IM_CHECK): callers reject NaN poses first.
ErrorStats ComputeStats(std::vector<double> values);

// One associated pair: indices into ref and est.
struct Match {
  size_t ref_index = 0;
  size_t est_index = 0;
};

// TUM associate.py: all pairs with |t_ref - (t_est + offset)| < max_diff are
// candidates; they are taken greedily by increasing difference, each stamp at most
// once. Returned sorted by estimate stamp.
std::vector<Match> AssociateByTime(const std::vector<TimeNs>& ref_stamps,
                                   const std::vector<TimeNs>& est_stamps, TimeNs max_diff_ns,
                                   TimeNs offset_ns);

// Poses at common stamps, ready for alignment and metrics.
struct MatchedPoses {
  std::vector<TimeNs> t_ns;  // estimate stamps (with the offset applied)
  std::vector<SE3> ref;      // world_from_body of the reference
  std::vector<SE3> est;      // world_from_body of the estimate (hand-eye applied)
};

// Associates (or interpolates, options.interpolate_ref) and applies the hand-eye
// transform. Throws InputError when the trajectories do not overlap in time.
MatchedPoses MatchPoses(const Trajectory& ref, const Trajectory& est, const EvalOptions& options);

// Fits ref_from_est on the chosen poses (options.align, align_first_n / _s). Throws
// InputError (one line naming the mode) on fewer than 3 poses or degenerate
// positions. kNone returns the identity.
Sim3 FitAlignment(const MatchedPoses& matched, const EvalOptions& options,
                  size_t* used_poses = nullptr);

// Applies S to every estimate pose: position S * p, rotation R_S * R.
void ApplyAlignment(const Sim3& ref_from_est, std::vector<SE3>* est);

// Absolute errors per pose: |t_ref - t_est| [m] and angle(R_ref^T R_est) [deg].
void AbsoluteErrors(const std::vector<SE3>& ref, const std::vector<SE3>& est,
                    std::vector<double>* trans_m, std::vector<double>* rot_deg);

// One RPE pair (indices into the matched poses) and its errors.
struct RpePair {
  size_t i = 0, j = 0;
  double trans_m = 0.0;
  double rot_deg = 0.0;
};
struct RpeResult {
  double delta = 0.0;
  DeltaUnit unit = DeltaUnit::kFrames;
  std::vector<RpePair> pairs;
  ErrorStats trans_m;  // translation error [m]
  ErrorStats rot_deg;  // rotation error [deg]
};
// The pairs for one delta (see docs/evaluation.md for each unit's rule).
std::vector<std::pair<size_t, size_t>> RpePairs(const MatchedPoses& matched, double delta,
                                                DeltaUnit unit, bool all_pairs);
// E = (ref_i^-1 ref_j)^-1 (est_i^-1 est_j) for each pair; |t_E| and angle(E).
RpeResult ComputeRpe(const MatchedPoses& matched, double delta, DeltaUnit unit, bool all_pairs);

// KITTI devkit drift (evaluate_odometry.cpp): segments of each length starting at
// every step-th pose, error/length averaged over all segments.
struct DriftResult {
  size_t segments = 0;            // 0 = n/a (reference path shorter than every length)
  double trans_percent = 0.0;     // mean t_err / length * 100 [%]
  double rot_deg_per_100m = 0.0;  // mean r_err / length [deg / 100 m]
  bool available() const { return segments > 0; }
};
DriftResult ComputeKittiDrift(const MatchedPoses& matched, const std::vector<double>& lengths_m,
                              int step_frames);

// Share of [ref start, ref end] covered by the matched estimate stamps, counting
// only intervals between consecutive stamps no longer than max_gap_s [0..1].
double Completeness(const Trajectory& ref, const std::vector<TimeNs>& matched_t_ns,
                    double max_gap_s);

// Per-pose record for the CSV and the plots.
struct PoseError {
  TimeNs t_ns = 0;
  Eigen::Vector3d ref_position;
  Eigen::Vector3d est_position;  // aligned
  double trans_m = 0.0;
  double rot_deg = 0.0;
};

// One map of a multi-map estimate (ORB-SLAM3's atlas, TrajectoryReadInfo::map_starts),
// aligned and evaluated on its own.
struct MapEvalResult {
  size_t first_pose = 0;  // index into the estimate
  size_t poses = 0;
  TimeNs start_ns = 0, end_ns = 0;
  bool evaluated = false;
  std::string note;  // why it was not evaluated (e.g. "2 poses: fewer than 3 matched")
  size_t matched = 0;
  double scale = 1.0;
  ErrorStats ate_trans_m;
  double completeness = 0.0;  // of the reference's span, this map alone
};

struct EvalResult {
  size_t ref_poses = 0;
  size_t est_poses = 0;
  size_t matched = 0;
  size_t align_poses = 0;  // poses the alignment was fitted on (0 for none)
  AlignMode align = AlignMode::kNone;
  Sim3 ref_from_est;   // the alignment applied to the estimate
  double scale = 1.0;  // recovered scale (sim3), 1 otherwise
  ErrorStats ate_trans_m;
  ErrorStats ate_rot_deg;
  std::vector<RpeResult> rpe;  // one per delta
  DriftResult drift;
  double completeness = 0.0;       // [0..1]
  double overlap_fraction = 0.0;   // share of the estimate's span inside the ref's
  double ref_path_length_m = 0.0;  // along the matched reference poses
  std::vector<PoseError> per_pose;
  std::vector<std::string> warnings;
  // Empty for one map; otherwise one entry per map and the fields above are those of
  // the map with the most matched poses (largest_map).
  std::vector<MapEvalResult> maps;
  size_t largest_map = 0;
  double maps_completeness = 0.0;  // of the reference's span, all maps together
};

// The whole evaluation. Throws InputError on bad options, fewer than 3 matched poses,
// no time overlap, degenerate alignment input or non-finite poses.
EvalResult Evaluate(const Trajectory& ref, const Trajectory& est, const EvalOptions& options);

// Evaluate for an estimate made of several maps starting at `map_starts` (ascending
// pose indices, the first 0): each map is aligned and evaluated on its own (a map that
// cannot be, e.g. with fewer than 3 matched poses, is listed with a note); the result
// is that of the map with the most matched poses, with `maps` filled. One map (or an
// empty / {0} list) is plain Evaluate. Throws InputError when no map can be evaluated.
EvalResult EvaluateMaps(const Trajectory& ref, const Trajectory& est,
                        const std::vector<size_t>& map_starts, const EvalOptions& options);

}  // namespace inspectmap
