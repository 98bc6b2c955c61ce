// SE(3) on Eigen: a rigid transform target_from_source = (R, t) with
// p_target = R * p_source + t.
//
// Tangent vectors are ordered xi = [rho; phi] (translation part first, then the
// rotation vector), Exp(xi) = [Exp(phi), Jl(phi) rho; 0, 1]. Written for inspectmap
// because Sophus is not in Debian 12.
//
// The 6x6 Jacobians follow the SO3 conventions:
//   Exp(xi + dxi) ~= Exp(xi) Exp(Jr(xi) dxi) ~= Exp(Jl(xi) dxi) Exp(xi),
// with Jl(xi) = [Jl(phi), Q(rho, phi); 0, Jl(phi)] (Barfoot, "State Estimation for
// Robotics", eq. 7.86 in the [rho; phi] ordering) and Jr(xi) = Jl(-xi).
#pragma once

#include <Eigen/Core>
#include <cmath>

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
  // From a 4x4 homogeneous matrix (the rotation block is re-orthonormalised).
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

  // Off-diagonal block Q(rho, phi) of the left Jacobian Jl(xi). Uses a Taylor
  // series of the coefficients below |phi| = 0.1 where the closed form cancels.
  static Eigen::Matrix3d LeftJacobianQ(const Eigen::Vector3d& rho, const Eigen::Vector3d& phi) {
    const double theta2 = phi.squaredNorm();
    double c1, c2, c3;
    if (theta2 < 1e-2) {
      const double theta4 = theta2 * theta2;
      const double theta6 = theta4 * theta2;
      c1 = 1.0 / 6.0 - theta2 / 120.0 + theta4 / 5040.0 - theta6 / 362880.0;
      c2 = 1.0 / 24.0 - theta2 / 720.0 + theta4 / 40320.0 - theta6 / 3628800.0;
      c3 = 1.0 / 120.0 - theta2 / 2520.0 + theta4 / 120960.0 - theta6 / 9979200.0;
    } else {
      const double theta = std::sqrt(theta2);
      const double s = std::sin(theta), c = std::cos(theta), half_s = std::sin(0.5 * theta);
      c1 = (theta - s) / (theta2 * theta);
      // theta^2 + 2 cos(theta) - 2 = theta^2 - 4 sin^2(theta / 2).
      c2 = (theta2 - 4.0 * half_s * half_s) / (2.0 * theta2 * theta2);
      c3 = (2.0 * theta - 3.0 * s + theta * c) / (2.0 * theta2 * theta2 * theta);
    }
    const Eigen::Matrix3d P = Hat(phi);
    const Eigen::Matrix3d V = Hat(rho);
    const Eigen::Matrix3d PV = P * V, VP = V * P, PVP = P * V * P;
    return 0.5 * V + c1 * (PV + VP + PVP) + c2 * (P * PV + VP * P - 3.0 * PVP) +
           c3 * (PVP * P + P * PVP);
  }

  // Left Jacobian Jl(xi) and its inverse
  // Jl^-1 = [Jl^-1(phi), -Jl^-1(phi) Q Jl^-1(phi); 0, Jl^-1(phi)].
  static Matrix6d LeftJacobian(const Tangent& xi) {
    const Eigen::Vector3d rho = xi.head<3>();
    const Eigen::Vector3d phi = xi.tail<3>();
    Matrix6d J = Matrix6d::Zero();
    J.topLeftCorner<3, 3>() = J.bottomRightCorner<3, 3>() = SO3::LeftJacobian(phi);
    J.topRightCorner<3, 3>() = LeftJacobianQ(rho, phi);
    return J;
  }
  static Matrix6d LeftJacobianInverse(const Tangent& xi) {
    const Eigen::Vector3d rho = xi.head<3>();
    const Eigen::Vector3d phi = xi.tail<3>();
    const Eigen::Matrix3d Jl_inv = SO3::LeftJacobianInverse(phi);
    Matrix6d J = Matrix6d::Zero();
    J.topLeftCorner<3, 3>() = J.bottomRightCorner<3, 3>() = Jl_inv;
    J.topRightCorner<3, 3>() = -Jl_inv * LeftJacobianQ(rho, phi) * Jl_inv;
    return J;
  }
  // Right Jacobian Jr(xi) = Jl(-xi) and its inverse.
  static Matrix6d RightJacobian(const Tangent& xi) { return LeftJacobian(-xi); }
  static Matrix6d RightJacobianInverse(const Tangent& xi) { return LeftJacobianInverse(-xi); }

 private:
  SO3 rotation_;
  Eigen::Vector3d translation_;
};

}  // namespace inspectmap
