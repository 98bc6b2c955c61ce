#include "estimator/vio_consistency.h"

#include <cmath>
#include <optional>

namespace inspectmap {
namespace {

// The angle about the world z axis of a rotation that is close to one about z: of its
// nearest rotation about z (robust for any body orientation, unlike a difference of
// Euler yaws, which mixes in roll and pitch errors when the body is rolled).
double YawAboutZ(const Eigen::Matrix3d& R) { return std::atan2(R(1, 0) - R(0, 1), R(0, 0) + R(1, 1)); }

}  // namespace

VioConsistency EvaluateConsistency(const Trajectory& truth, const std::vector<VioFrameResult>& frames,
                                   const SE3& body_from_imu) {
  VioConsistency out;
  std::optional<SE3> align;  // estimate_world_from_truth_world (yaw + translation)
  int in_p = 0, in_r = 0, in_pose = 0;
  for (const VioFrameResult& f : frames) {
    if (!f.has_pose) continue;
    const std::optional<SE3> t_body = truth.PoseAt(f.t_ns);
    if (!t_body) continue;
    const SE3 est_imu = f.world_from_body * body_from_imu;
    const SE3 true_imu = *t_body * body_from_imu;
    if (!align) {
      // Heading difference about the world z axis, then the position offset.
      const double yaw = YawAboutZ((est_imu.rotation() * true_imu.rotation().inverse()).matrix());
      const SO3 Rz = SO3::Exp(Eigen::Vector3d(0, 0, yaw));
      align = SE3(Rz, est_imu.translation() - (Rz * true_imu.translation()));
    }
    if (!f.has_covariance) continue;
    const SE3 truth_in_est = *align * true_imu;
    Eigen::Matrix<double, 6, 1> e;
    e.head<3>() = truth_in_est.translation() - est_imu.translation();
    e.tail<3>() = (truth_in_est.rotation() * est_imu.rotation().inverse()).Log();
    const Eigen::Matrix<double, 6, 6>& P = f.covariance_world;
    const double np = e.head<3>().dot(P.topLeftCorner<3, 3>().ldlt().solve(e.head<3>()));
    const double nr = e.tail<3>().dot(P.bottomRightCorner<3, 3>().ldlt().solve(e.tail<3>()));
    const double n6 = e.dot(P.ldlt().solve(e));
    if (!std::isfinite(np) || !std::isfinite(nr) || !std::isfinite(n6)) continue;
    ++out.keyframes;
    out.nees_position_mean += np, out.nees_rotation_mean += nr, out.nees_pose_mean += n6;
    in_p += np <= 7.815 ? 1 : 0, in_r += nr <= 7.815 ? 1 : 0, in_pose += n6 <= 12.592 ? 1 : 0;
  }
  if (out.keyframes > 0) {
    const double n = out.keyframes;
    out.nees_position_mean /= n, out.nees_rotation_mean /= n, out.nees_pose_mean /= n;
    out.within95_position = in_p / n, out.within95_rotation = in_r / n, out.within95_pose = in_pose / n;
  }
  return out;
}

}  // namespace inspectmap
