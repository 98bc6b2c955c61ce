// Consistency of the VIO's covariance (issue 15): the normalised estimation error
// squared (NEES) of each keyframe's position and rotation against a ground truth, with
// the covariance the window reported (vio.covariance). A consistent estimator has a mean
// NEES equal to the dimension (3 for position, 3 for rotation, 6 for both) and ~95 % of
// the keyframes inside the 95 % chi-square bound (7.81 for 3, 12.59 for 6); a larger mean
// is an over-confident estimator (what a marginalisation with inconsistent
// linearisation points produces), a smaller one an under-confident one.
//
// The VIO's gauge (position and heading of its first frame, held by the initial prior)
// is fixed by aligning the truth to the first estimated pose in position and yaw only
// (roll and pitch are observed through gravity and are compared as they are).
#pragma once

#include <vector>

#include "estimator/sliding_window.h"
#include "io/trajectory.h"

namespace inspectmap {

struct VioConsistency {
  int keyframes = 0;  // keyframes with a covariance and a ground truth
  double nees_position_mean = 0, nees_rotation_mean = 0, nees_pose_mean = 0;
  double within95_position = 0, within95_rotation = 0, within95_pose = 0;  // fractions [-]
};

// `truth`: world_from_body, sorted (interpolated at the frame times); `frames`: the
// run's results (with world_from_body and, for keyframes, covariance_world of the IMU
// pose); body_from_imu: the rig's. Frames outside the truth's time span are skipped.
VioConsistency EvaluateConsistency(const Trajectory& truth, const std::vector<VioFrameResult>& frames,
                                   const SE3& body_from_imu);

}  // namespace inspectmap
