// Analytic Jacobians of point actions and logarithms on SO3, SE3 and Sim3.
//
// Written for inspectmap because Sophus is not packaged for Debian 12. Every
// Jacobian is taken with respect to a tangent perturbation delta at 0:
//   right perturbation: X -> X * Exp(delta)  (delta in the source frame),
//   left perturbation:  X -> Exp(delta) * X  (delta in the target frame).
// Tangent orders are those of the groups: SO3 phi, SE3 [rho; phi],
// Sim3 [rho; phi; sigma]. The Jacobian of an action X * p with respect to p is
// simply the linear part (R, R or s R) and is not repeated here.
#pragma once

#include <Eigen/Core>

#include "geometry/se3.h"
#include "geometry/sim3.h"
#include "geometry/so3.h"

namespace inspectmap {

using Matrix36d = Eigen::Matrix<double, 3, 6>;
using Matrix37d = Eigen::Matrix<double, 3, 7>;

// d(R Exp(d) p)/dd = -R Hat(p).
inline Eigen::Matrix3d RotatePointJacobianRight(const SO3& R, const Eigen::Vector3d& p) {
  return -R.matrix() * Hat(p);
}
// d(Exp(d) R p)/dd = -Hat(R p).
inline Eigen::Matrix3d RotatePointJacobianLeft(const SO3& R, const Eigen::Vector3d& p) {
  return -Hat(R * p);
}

// d(T Exp(d) p)/dd = [R, -R Hat(p)].
inline Matrix36d TransformPointJacobianRight(const SE3& T, const Eigen::Vector3d& p) {
  Matrix36d J;
  const Eigen::Matrix3d R = T.rotation().matrix();
  J.leftCols<3>() = R;
  J.rightCols<3>() = -R * Hat(p);
  return J;
}
// d(Exp(d) T p)/dd = [I, -Hat(T p)].
inline Matrix36d TransformPointJacobianLeft(const SE3& T, const Eigen::Vector3d& p) {
  Matrix36d J;
  J.leftCols<3>().setIdentity();
  J.rightCols<3>() = -Hat(T * p);
  return J;
}

// Jacobians of the inverse action T^-1 p (e.g. world_from_cam stored, a world
// point moved into the camera). Right: d((T Exp(d))^-1 p)/dd = [-I, Hat(T^-1 p)].
inline Matrix36d InverseTransformPointJacobianRight(const SE3& T, const Eigen::Vector3d& p) {
  Matrix36d J;
  J.leftCols<3>() = -Eigen::Matrix3d::Identity();
  J.rightCols<3>() = Hat(T.inverse() * p);
  return J;
}
// Left: d((Exp(d) T)^-1 p)/dd = [-R^T, R^T Hat(p)].
inline Matrix36d InverseTransformPointJacobianLeft(const SE3& T, const Eigen::Vector3d& p) {
  Matrix36d J;
  const Eigen::Matrix3d Rt = T.rotation().matrix().transpose();
  J.leftCols<3>() = -Rt;
  J.rightCols<3>() = Rt * Hat(p);
  return J;
}

// d(S Exp(d) p)/dd = s R [I, -Hat(p), p].
inline Matrix37d TransformPointJacobianRight(const Sim3& S, const Eigen::Vector3d& p) {
  Matrix37d J;
  const Eigen::Matrix3d sR = S.scale() * S.rotation().matrix();
  J.leftCols<3>() = sR;
  J.middleCols<3>(3) = -sR * Hat(p);
  J.col(6) = sR * p;
  return J;
}
// d(Exp(d) S p)/dd = [I, -Hat(S p), S p].
inline Matrix37d TransformPointJacobianLeft(const Sim3& S, const Eigen::Vector3d& p) {
  Matrix37d J;
  const Eigen::Vector3d q = S * p;
  J.leftCols<3>().setIdentity();
  J.middleCols<3>(3) = -Hat(q);
  J.col(6) = q;
  return J;
}

// d Log(R Exp(d))/dd = Jr^-1(Log R) and d Log(Exp(d) R)/dd = Jl^-1(Log R).
inline Eigen::Matrix3d LogJacobianRight(const SO3& R) {
  return SO3::RightJacobianInverse(R.Log());
}
inline Eigen::Matrix3d LogJacobianLeft(const SO3& R) { return SO3::LeftJacobianInverse(R.Log()); }

// The same for SE3 (6x6, [rho; phi]).
inline SE3::Matrix6d LogJacobianRight(const SE3& T) { return SE3::RightJacobianInverse(T.Log()); }
inline SE3::Matrix6d LogJacobianLeft(const SE3& T) { return SE3::LeftJacobianInverse(T.Log()); }

}  // namespace inspectmap
