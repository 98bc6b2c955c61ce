// SE3 pose manifold (see pose_manifold.h).
#include "optim/pose_manifold.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace inspectmap {

void PoseToParams(const SE3& pose, double* x) {
  Eigen::Map<Eigen::Vector3d> t(x);
  Eigen::Map<Eigen::Vector4d> q(x + 3);
  t = pose.translation();
  q = pose.quaternion().coeffs();
}

SE3 PoseFromParams(const double* x) {
  return SE3(Eigen::Quaterniond(x[6], x[3], x[4], x[5]), Eigen::Vector3d(x[0], x[1], x[2]));
}

bool SE3Manifold::Plus(const double* x, const double* delta, double* x_plus_delta) const {
  PoseToParams(PoseFromParams(x) * SE3::Exp(Eigen::Map<const SE3::Tangent>(delta)), x_plus_delta);
  return true;
}

bool SE3Manifold::Minus(const double* y, const double* x, double* y_minus_x) const {
  Eigen::Map<SE3::Tangent> out(y_minus_x);
  out = (PoseFromParams(x).inverse() * PoseFromParams(y)).Log();
  return true;
}

namespace {
Eigen::Quaterniond QuaternionFromParams(const double* x) { return Eigen::Quaterniond(x[3], x[0], x[1], x[2]); }
}  // namespace

bool RotationManifold::Plus(const double* x, const double* delta, double* x_plus_delta) const {
  const SO3 r = SO3(QuaternionFromParams(x)) * SO3::Exp(Eigen::Map<const Eigen::Vector3d>(delta));
  Eigen::Map<Eigen::Vector4d> out(x_plus_delta);
  out = r.quaternion().coeffs();
  return true;
}

bool RotationManifold::Minus(const double* y, const double* x, double* y_minus_x) const {
  Eigen::Map<Eigen::Vector3d> out(y_minus_x);
  out = (SO3(QuaternionFromParams(x)).inverse() * SO3(QuaternionFromParams(y))).Log();
  return true;
}

}  // namespace inspectmap
