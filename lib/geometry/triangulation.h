// Two-view triangulation of a point from normalised image coordinates.
//
// Written for inspectmap (Sophus is not packaged for Debian 12 and OpenCV is kept
// out of the geometry module). Poses are cam_from_world: p_cam = T * p_world.
// Normalised coordinates are x = (X / Z, Y / Z) of p_cam (undistorted, K^-1
// applied). Each function returns the world point, or nullopt when it fails the
// cheirality check (depth <= min_depth in either camera), the rays are parallel
// (point at infinity, zero baseline), or an input is not finite.
#pragma once

#include <Eigen/Core>
#include <optional>

#include "geometry/se3.h"

namespace inspectmap {

// Linear (DLT) triangulation: the null vector of the 4x4 system
// x * P.row(2) - P.row(0), y * P.row(2) - P.row(1) of both cameras (via SVD).
std::optional<Eigen::Vector3d> TriangulateDlt(const SE3& cam1_from_world,
                                              const SE3& cam2_from_world,
                                              const Eigen::Vector2d& x1,
                                              const Eigen::Vector2d& x2,
                                              double min_depth = 1e-9);

// Midpoint triangulation: the midpoint of the shortest segment between the two
// viewing rays; both ray parameters (the depths) must exceed min_depth.
std::optional<Eigen::Vector3d> TriangulateMidpoint(const SE3& cam1_from_world,
                                                   const SE3& cam2_from_world,
                                                   const Eigen::Vector2d& x1,
                                                   const Eigen::Vector2d& x2,
                                                   double min_depth = 1e-9);

// Angle [rad] at p_world between the rays to the two camera centres (parallax).
double TriangulationAngle(const SE3& cam1_from_world, const SE3& cam2_from_world,
                          const Eigen::Vector3d& p_world);

}  // namespace inspectmap
