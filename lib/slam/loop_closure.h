// Loop closure of the keyframe core (slam.loop, see LoopOptions): the geometric part,
// candidate selection and the SE(3) pose-graph correction. The tracker verifies a
// candidate (descriptor matching, PnP, projection of the old local map) and fuses the
// landmarks; see keyframe_tracker.cc.
//
// Written for inspectmap (ORB-SLAM's loop closing without its bag of words and Sim(3):
// the systems that use it have metric poses; issue 18 adds place recognition).
#pragma once

#include <map>
#include <vector>

#include "geometry/se3.h"
#include "geometry/sim3.h"
#include "slam/slam_options.h"
#include "slam/working_map.h"

namespace inspectmap::slam {

// Older keyframes that may close a loop with `kf_id`: at least min_keyframe_gap keyframes
// and min_time_gap_s older, not covisible with it, within search_radius_m of its
// position and looking the same way (optical axes within max_view_angle_deg); nearest
// first, at most max_candidates.
std::vector<int64_t> LoopCandidates(const WorkingMap& map, int64_t kf_id, const LoopOptions& options);

// A relative-pose measurement between two keyframes of the pose graph (identity
// information scaled by `weight`).
struct PoseGraphEdge {
  int64_t a = 0, b = 0;
  SE3 a_from_b;
  double weight = 1.0;
};

// The essential graph of the current map: temporal edges between consecutive keyframes
// and covisibility edges (>= covisibility_edge_min shared landmarks), each measured by
// the current relative pose.
std::vector<PoseGraphEdge> EssentialGraphEdges(const WorkingMap& map, int covisibility_edge_min);

// SE(3) pose graph over `poses` (keyframe id -> T_wc, initial values in, solution out)
// with keyframe `fixed_id` held (the gauge); edges naming other keyframes are skipped.
// Ceres, sparse normal Cholesky, at most `iterations`. Returns the iterations run.
int SolvePoseGraph(const std::vector<PoseGraphEdge>& edges, int64_t fixed_id, int iterations,
                   std::map<int64_t, SE3>* poses);

// The same in 4 DoF for gravity-aligned maps (world z up; the VIO): positions and yaw
// free, each keyframe's roll and pitch held (optim/four_dof_residual.h).
int SolvePoseGraph4Dof(const std::vector<PoseGraphEdge>& edges, int64_t fixed_id, int iterations,
                       std::map<int64_t, SE3>* poses);

// A relative similarity between two keyframes' world_from_camera transforms (monocular
// maps, whose scale drifts): a_from_b = S_a^-1 S_b.
struct Sim3Edge {
  int64_t a = 0, b = 0;
  Sim3 a_from_b;
  double weight = 1.0;
};

// Sim(3) pose graph (ORB-SLAM's essential graph for monocular maps) over `poses`
// (world_from_camera similarities in and out), keyframe `fixed_id` held; each block is a
// left increment Exp(d) S0 (numeric central differences), residual Log(M^-1 S_a^-1 S_b).
int SolvePoseGraphSim3(const std::vector<Sim3Edge>& edges, int64_t fixed_id, int iterations,
                       std::map<int64_t, Sim3>* poses);

// Sets each keyframe's pose to the rotation and translation of its similarity and moves
// each landmark with its reference keyframe (new S * old pose^-1, so the scale applies).
int ApplyKeyframeSimilarities(const std::map<int64_t, Sim3>& poses, WorkingMap* map);

// Sets the keyframes' poses to `poses` and moves each landmark with the keyframe that
// created it; returns the keyframes that moved.
int ApplyKeyframePoses(const std::map<int64_t, SE3>& poses, WorkingMap* map);

struct LoopCorrection {
  int keyframes_moved = 0;
  int edges = 0;
  double translation_m = 0;  // of the current keyframe
  double rotation_deg = 0;
};

// Corrects the map for a loop between `kf_id` (the newest keyframe) and `loop_kf`, where
// `T_wc_corrected` is kf_id's pose in loop_kf's frame of the map. The keyframes after
// loop_kf start from the correction spread along the chain; an SE(3) pose graph
// (temporal edges, covisibility edges with >= covisibility_edge_min shared landmarks,
// all from the current relative poses, and the loop edge weighted loop_edge_weight)
// with the first keyframe fixed then settles them; each landmark moves with the
// keyframe that created it.
LoopCorrection CorrectLoop(int64_t kf_id, int64_t loop_kf, const SE3& T_wc_corrected, const LoopOptions& options,
                           WorkingMap* map);

}  // namespace inspectmap::slam
