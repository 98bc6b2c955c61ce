// Interpolation of rotations and poses.
//
// Written for inspectmap because Sophus is not packaged for Debian 12. Poses are
// interpolated piecewise: the rotation by slerp (geodesic on SO3, shortest arc)
// and the translation linearly. This is not the SE3 geodesic (which would screw
// the translation along with the rotation), but it is what trajectory sampling
// between timestamped poses (ground truth, odometry) conventionally uses.
// alpha = 0 gives a, alpha = 1 gives b; values outside [0, 1] extrapolate.
#pragma once

#include <cstdint>
#include <string>

#include "geometry/se3.h"
#include "geometry/so3.h"
#include "util/error.h"

namespace inspectmap {

// Slerp: a * Exp(alpha * Log(a^-1 b)).
inline SO3 Interpolate(const SO3& a, const SO3& b, double alpha) {
  return a * SO3::Exp(alpha * (a.inverse() * b).Log());
}

// Rotation slerp + linear translation. Both poses must share the same frames
// (e.g. both world_from_body).
inline SE3 Interpolate(const SE3& a, const SE3& b, double alpha) {
  return SE3(Interpolate(a.rotation(), b.rotation(), alpha),
             (1.0 - alpha) * a.translation() + alpha * b.translation());
}

// The pose at t_ns from poses stamped t_a_ns and t_b_ns (int64 nanoseconds);
// t_ns outside [t_a_ns, t_b_ns] extrapolates. alpha is computed from the stamp
// differences, so large Unix-epoch stamps lose no precision. Throws InputError
// when t_a_ns == t_b_ns, unless t_ns equals them too (then returns pose_a).
inline SE3 InterpolatePose(int64_t t_a_ns, const SE3& pose_a, int64_t t_b_ns,
                           const SE3& pose_b, int64_t t_ns) {
  if (t_a_ns == t_b_ns) {
    if (t_ns == t_a_ns) return pose_a;
    throw InputError("InterpolatePose: the two poses have the same timestamp " +
                     std::to_string(t_a_ns) + " ns");
  }
  const double alpha =
      static_cast<double>(t_ns - t_a_ns) / static_cast<double>(t_b_ns - t_a_ns);
  return Interpolate(pose_a, pose_b, alpha);
}

}  // namespace inspectmap
