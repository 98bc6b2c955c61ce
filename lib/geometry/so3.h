// SO(3) on Eigen: rotations stored as unit quaternions.
//
// Sophus is not packaged for Debian 12; this is the small part inspectmap needs,
// written for the project. Tangent vectors are rotation vectors (axis * angle, rad).
// Conventions: Exp(phi) = I + sin|phi|/|phi| [phi]x + ..., the right Jacobian Jr
// satisfies Exp(phi + dphi) ~= Exp(phi) Exp(Jr(phi) dphi), and the left Jacobian
// Jl(phi) = Jr(-phi) satisfies Exp(phi + dphi) ~= Exp(Jl(phi) dphi) Exp(phi).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace inspectmap {

// Skew-symmetric matrix [v]x with [v]x w = v x w.
inline Eigen::Matrix3d Hat(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

// Inverse of Hat for a skew-symmetric matrix.
inline Eigen::Vector3d Vee(const Eigen::Matrix3d& m) { return {m(2, 1), m(0, 2), m(1, 0)}; }

class SO3 {
 public:
  using Tangent = Eigen::Vector3d;

  SO3() : q_(Eigen::Quaterniond::Identity()) {}
  // Normalises q; q and -q give the same rotation.
  explicit SO3(const Eigen::Quaterniond& q) : q_(q.normalized()) {}
  // From a rotation matrix (re-orthonormalised through the quaternion).
  explicit SO3(const Eigen::Matrix3d& R) : q_(Eigen::Quaterniond(R).normalized()) {}

  static SO3 Identity() { return SO3(); }

  // Exponential map: rotation vector [rad] -> rotation.
  static SO3 Exp(const Tangent& phi) {
    const double theta2 = phi.squaredNorm();
    const double theta = std::sqrt(theta2);
    double real, imag_factor;
    if (theta < 1e-8) {
      // Taylor expansion of cos(theta/2) and sin(theta/2)/theta.
      real = 1.0 - theta2 / 8.0;
      imag_factor = 0.5 - theta2 / 48.0;
    } else {
      real = std::cos(0.5 * theta);
      imag_factor = std::sin(0.5 * theta) / theta;
    }
    SO3 r;
    r.q_ = Eigen::Quaterniond(real, imag_factor * phi.x(), imag_factor * phi.y(),
                              imag_factor * phi.z());
    r.q_.normalize();
    return r;
  }

  // Logarithm: rotation -> rotation vector with angle in [0, pi].
  Tangent Log() const {
    // Work with w >= 0 so the angle is in [0, pi].
    Eigen::Quaterniond q = q_;
    if (q.w() < 0.0) q.coeffs() = -q.coeffs();
    const Eigen::Vector3d v = q.vec();
    const double n = v.norm();
    if (n < 1e-8) {
      // atan(n/w)*2/n ~= 2/w * (1 - n^2/(3w^2)).
      const double w = q.w();
      return (2.0 / w - 2.0 / 3.0 * n * n / (w * w * w)) * v;
    }
    const double theta = 2.0 * std::atan2(n, q.w());
    return (theta / n) * v;
  }

  const Eigen::Quaterniond& quaternion() const { return q_; }
  Eigen::Matrix3d matrix() const { return q_.toRotationMatrix(); }

  SO3 inverse() const {
    SO3 r;
    r.q_ = q_.conjugate();
    return r;
  }
  SO3 operator*(const SO3& other) const {
    SO3 r;
    r.q_ = (q_ * other.q_).normalized();
    return r;
  }
  Eigen::Vector3d operator*(const Eigen::Vector3d& p) const { return q_ * p; }

  // Adjoint: R Exp(phi) R^T = Exp(Adj * phi), Adj = R.
  Eigen::Matrix3d Adjoint() const { return matrix(); }

  // Rotation angle in [0, pi] rad.
  double angle() const { return Log().norm(); }

  // Right Jacobian Jr(phi) = I - a [phi]x + b [phi]x^2 with
  // a = (1 - cos t) / t^2 = 2 sin^2(t/2) / t^2 (half-angle form, no cancellation) and
  // b = (t - sin t) / t^3, t = |phi|; both by Taylor series below t = 1e-2.
  static Eigen::Matrix3d RightJacobian(const Tangent& phi) {
    const double theta2 = phi.squaredNorm();
    const Eigen::Matrix3d W = Hat(phi);
    double a, b;
    if (theta2 < 1e-4) {
      a = 0.5 - theta2 / 24.0 + theta2 * theta2 / 720.0;
      b = 1.0 / 6.0 - theta2 / 120.0 + theta2 * theta2 / 5040.0;
    } else {
      const double theta = std::sqrt(theta2);
      const double half_sinc = std::sin(0.5 * theta) / theta;
      a = 2.0 * half_sinc * half_sinc;
      b = (theta - std::sin(theta)) / (theta2 * theta);
    }
    return Eigen::Matrix3d::Identity() - a * W + b * W * W;
  }
  // Jr^-1(phi) = I + [phi]x / 2 + c [phi]x^2, c = 1/t^2 - (1 + cos t) / (2 t sin t),
  // by its Taylor series below t = 1e-2. Valid for t < 2 pi (Log gives t <= pi).
  static Eigen::Matrix3d RightJacobianInverse(const Tangent& phi) {
    const double theta2 = phi.squaredNorm();
    const Eigen::Matrix3d W = Hat(phi);
    double c;
    if (theta2 < 1e-4) {
      c = 1.0 / 12.0 + theta2 / 720.0 + theta2 * theta2 / 30240.0;
    } else {
      const double theta = std::sqrt(theta2);
      c = 1.0 / theta2 - (1.0 + std::cos(theta)) / (2.0 * theta * std::sin(theta));
    }
    return Eigen::Matrix3d::Identity() + 0.5 * W + c * W * W;
  }
  // Left Jacobian Jl(phi) = Jr(-phi) = Exp(phi) Jr(phi), and its inverse.
  static Eigen::Matrix3d LeftJacobian(const Tangent& phi) { return RightJacobian(-phi); }
  static Eigen::Matrix3d LeftJacobianInverse(const Tangent& phi) {
    return RightJacobianInverse(-phi);
  }

 private:
  Eigen::Quaterniond q_;
};

}  // namespace inspectmap
