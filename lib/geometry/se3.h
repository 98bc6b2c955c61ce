// SE(3) on Eigen: a rigid transform target_from_source = (R, t) with
// p_target = R * p_source + t.
//
// Tangent vectors are ordered xi = [rho; phi] (translation part first, then the
// rotation vector), Exp(xi) = [Exp(phi), Jl(phi) rho; 0, 1]. Written for inspectmap
// because Sophus is not in Debian 12.
#pragma once

#include <Eigen/Core>

#include "geometry/so3.h"

namespace inspectmap {

class SE3 {
 public:
  using Tangent = Eigen::Matrix<double, 6, 1>;
  using Matrix6d = Eigen::Matrix<double, 6, 6>;

  SE3() : translation_(Eigen::Vector3d::Zero()) {}
  SE3(const SO3& rotation, const Eigen::Vector3d& translation)
      : rotation_(rotation), translation_(translation) {}
  SE3(const Eigen::Quaterniond& q, const Eigen::Vector3d& translation)
      : rotation_(q), translation_(translation) {}
  // From a 4x4 or the top 3x4 of a homogeneous matrix.
  explicit SE3(const Eigen::Matrix4d& T)
      : rotation_(Eigen::Matrix3d(T.topLeftCorner<3, 3>())), translation_(T.topRightCorner<3, 1>()) {}

  static SE3 Identity() { return SE3(); }

  static SE3 Exp(const Tangent& xi) {
    const Eigen::Vector3d rho = xi.head<3>();
    const Eigen::Vector3d phi = xi.tail<3>();
    return SE3(SO3::Exp(phi), SO3::LeftJacobian(phi) * rho);
  }
  Tangent Log() const {
    const Eigen::Vector3d phi = rotation_.Log();
    Tangent xi;
    xi.head<3>() = SO3::LeftJacobianInverse(phi) * translation_;
    xi.tail<3>() = phi;
    return xi;
  }

  const SO3& rotation() const { return rotation_; }
  SO3& rotation() { return rotation_; }
  const Eigen::Vector3d& translation() const { return translation_; }
  Eigen::Vector3d& translation() { return translation_; }
  const Eigen::Quaterniond& quaternion() const { return rotation_.quaternion(); }

  Eigen::Matrix4d matrix() const {
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    T.topLeftCorner<3, 3>() = rotation_.matrix();
    T.topRightCorner<3, 1>() = translation_;
    return T;
  }
  Eigen::Matrix<double, 3, 4> matrix3x4() const { return matrix().topRows<3>(); }

  SE3 inverse() const {
    const SO3 r_inv = rotation_.inverse();
    return SE3(r_inv, -(r_inv * translation_));
  }
  // (a_from_b * b_from_c) = a_from_c.
  SE3 operator*(const SE3& other) const {
    return SE3(rotation_ * other.rotation_, rotation_ * other.translation_ + translation_);
  }
  Eigen::Vector3d operator*(const Eigen::Vector3d& p_source) const {
    return rotation_ * p_source + translation_;
  }

  // Adjoint: T Exp(xi) T^-1 = Exp(Adj * xi), for xi = [rho; phi].
  Matrix6d Adjoint() const {
    Matrix6d A = Matrix6d::Zero();
    const Eigen::Matrix3d R = rotation_.matrix();
    A.topLeftCorner<3, 3>() = R;
    A.topRightCorner<3, 3>() = Hat(translation_) * R;
    A.bottomRightCorner<3, 3>() = R;
    return A;
  }

 private:
  SO3 rotation_;
  Eigen::Vector3d translation_;
};

}  // namespace inspectmap
