// A known simulated world for the export tests and benchmark: the inside of a closed
// box room (lib/sim) seen by RGB-D keyframes at known poses. Depth (factor 5000) and
// colour PNGs are rendered into a folder; the Map carries the keyframes, one camera,
// and map points sampled on the depth with observations in every keyframe that sees
// them (keypoints displaced by a known sub-pixel offset, so the reprojection error is
// known).
#pragma once

#include <Eigen/Core>
#include <filesystem>

#include "geometry/se3.h"
#include "map/map.h"

namespace inspectmap::test {

struct RoomSpec {
  Eigen::Vector3d center{0, 0, 1.5};  // world z up [m]
  Eigen::Vector3d size{6, 4, 3};      // full extents [m]; floor at z = 0
  int width = 160, height = 120;      // camera [px]
  double f = 100;                     // focal length [px]
  // Keyframes on a circle around the centre, each looking across the room (inwards,
  // turned by yaw_offset) and pitched down, so every part of the room is seen.
  int keyframes = 8;
  double circle_radius_m = 1.0;
  double camera_height_m = 1.2;
  double yaw_offset_rad = 0.5;
  double pitch_down_rad = 0.17;
  int point_step_px = 16;            // map points: every n-th pixel of each keyframe
  double keypoint_offset_px = 0.25;  // |keypoint - projection| per axis [px]
  // Poses and points are expressed in frame F = frame_from_world * world (e.g. a
  // rotation making the room's up axis -y); depth images do not change.
  SE3 frame_from_world;
};

// Renders the keyframes into `dir` and returns the map (paths absolute).
Map MakeRoomMap(const std::filesystem::path& dir, const RoomSpec& spec);

// Distance from a world-frame (not F) point to the nearest of the six walls [m].
double DistanceToRoomWalls(const RoomSpec& spec, const Eigen::Vector3d& p_world);

}  // namespace inspectmap::test
