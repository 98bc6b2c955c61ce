// Ceres residual of a relative pose in 4 DoF (x, y, z, yaw about the world's z axis) for
// gravity-aligned maps (the VIO; VINS-Mono's 4-DoF pose graph, Qin et al. 2018): roll
// and pitch are observable from gravity there, so a loop must not change them. Written
// for inspectmap.
//
// Parameter blocks per keyframe: yaw [1] (rad) and position [3] (world [m]); each
// keyframe's tilt R_tilt (roll and pitch, world_from_frame = Rz(yaw) R_tilt) is held.
// With the measurement (t_ab in a's frame, yaw_ab):
//   r[0..2] = (R_a^T (p_b - p_a) - t_ab) / sigma_t,   R_a = Rz(yaw_a) R_tilt_a
//   r[3]    = wrap(yaw_b - yaw_a - yaw_ab) / sigma_yaw
#pragma once

#include <ceres/autodiff_cost_function.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace inspectmap {

// ZYX decomposition of a world_from_frame rotation: R = Rz(yaw) * R_tilt.
inline double YawOf(const Eigen::Matrix3d& R) { return std::atan2(R(1, 0), R(0, 0)); }
inline Eigen::Matrix3d TiltOf(const Eigen::Matrix3d& R) {
  return Eigen::AngleAxisd(-YawOf(R), Eigen::Vector3d::UnitZ()).toRotationMatrix() * R;
}

struct FourDofError {
  FourDofError(const Eigen::Vector3d& t_ab, double yaw_ab, const Eigen::Matrix3d& tilt_a, double sigma_t,
               double sigma_yaw)
      : t_ab(t_ab), yaw_ab(yaw_ab), tilt_a(tilt_a), inv_t(1.0 / sigma_t), inv_yaw(1.0 / sigma_yaw) {}

  template <typename T>
  bool operator()(const T* yaw_a, const T* p_a, const T* yaw_b, const T* p_b, T* r) const {
    const T c = ceres::cos(yaw_a[0]), s = ceres::sin(yaw_a[0]);
    Eigen::Matrix<T, 3, 3> Rz;
    Rz << c, -s, T(0), s, c, T(0), T(0), T(0), T(1);
    const Eigen::Matrix<T, 3, 3> Ra = Rz * tilt_a.cast<T>();
    const Eigen::Matrix<T, 3, 1> d(p_b[0] - p_a[0], p_b[1] - p_a[1], p_b[2] - p_a[2]);
    const Eigen::Matrix<T, 3, 1> t = Ra.transpose() * d;
    for (int i = 0; i < 3; ++i) r[i] = (t[i] - T(t_ab[i])) * T(inv_t);
    T e = yaw_b[0] - yaw_a[0] - T(yaw_ab);
    // Wrap to (-pi, pi] (the yaw blocks are unbounded).
    while (e > T(M_PI)) e -= T(2 * M_PI);
    while (e <= T(-M_PI)) e += T(2 * M_PI);
    r[3] = e * T(inv_yaw);
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Vector3d& t_ab, double yaw_ab, const Eigen::Matrix3d& tilt_a,
                                     double sigma_t = 1.0, double sigma_yaw = 1.0) {
    return new ceres::AutoDiffCostFunction<FourDofError, 4, 1, 3, 1, 3>(
        new FourDofError(t_ab, yaw_ab, tilt_a, sigma_t, sigma_yaw));
  }

  Eigen::Vector3d t_ab;
  double yaw_ab;
  Eigen::Matrix3d tilt_a;
  double inv_t, inv_yaw;
};

}  // namespace inspectmap
