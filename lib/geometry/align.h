// Closed-form alignment of corresponding 3-D point sets.
//
// Written for inspectmap (Sophus is not packaged for Debian 12, and the Eigen
// umeyama() does not report degenerate input). Used to align an estimated
// trajectory to ground truth before computing errors. Both functions return
// target_from_source minimising sum_i |target_i - X * source_i|^2.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "geometry/se3.h"
#include "geometry/sim3.h"

namespace inspectmap {

// Umeyama (1991) least-squares similarity (with_scale) or rigid transform
// (with_scale = false, the result has scale exactly 1). The rotation is always
// proper (det +1). Throws InputError if the sets differ in size, have fewer than
// 3 points, contain non-finite values, or are degenerate (all source points equal,
// or collinear points that leave the rotation undetermined).
Sim3 AlignUmeyama(const std::vector<Eigen::Vector3d>& source,
                  const std::vector<Eigen::Vector3d>& target, bool with_scale);

// 4-DoF alignment: translation plus a rotation about the world z axis (yaw) only,
// for gravity-aligned frames (VIO vs ground truth). Throws InputError if the sets
// differ in size, have fewer than 2 points, contain non-finite values, or have
// no horizontal extent (all points on one vertical line).
SE3 AlignPositionYaw(const std::vector<Eigen::Vector3d>& source,
                     const std::vector<Eigen::Vector3d>& target);

}  // namespace inspectmap
