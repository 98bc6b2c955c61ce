// Sim(3) on Eigen: a similarity transform target_from_source = (s, R, t) with
// p_target = s * R * p_source + t and scale s > 0.
//
// Sophus is not packaged for Debian 12; this was written for inspectmap. Tangent
// vectors are 7-vectors xi = [rho; phi; sigma] (translation part, rotation vector,
// log scale), matching the [rho; phi] order of SE3. The generator of xi is
//   xi^ = [Hat(phi) + sigma I, rho; 0, 0],
// so Exp(xi) = (exp(sigma), Exp(phi), W(phi, sigma) rho) with
//   W(phi, sigma) = integral_0^1 exp(sigma tau) Exp(tau phi) dtau
//                 = c0 I + a Hat(phi) + b Hat(phi)^2   (see ExpW).
// For sigma = 0, W is the SO3 left Jacobian and Exp agrees with SE3::Exp.
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>
#include <cmath>

#include "geometry/se3.h"
#include "geometry/so3.h"
#include "util/error.h"

namespace inspectmap {

class Sim3 {
 public:
  using Tangent = Eigen::Matrix<double, 7, 1>;
  using Matrix7d = Eigen::Matrix<double, 7, 7>;

  Sim3() : translation_(Eigen::Vector3d::Zero()) {}
  // Requires scale > 0 (IM_CHECK, throws std::logic_error otherwise).
  Sim3(double scale, const SO3& rotation, const Eigen::Vector3d& translation)
      : scale_(scale), rotation_(rotation), translation_(translation) {
    IM_CHECK(scale > 0.0 && std::isfinite(scale));
  }
  Sim3(double scale, const Eigen::Quaterniond& q, const Eigen::Vector3d& translation)
      : Sim3(scale, SO3(q), translation) {}
  // A rigid transform as a similarity with scale 1.
  explicit Sim3(const SE3& se3)
      : rotation_(se3.rotation()), translation_(se3.translation()) {}

  static Sim3 Identity() { return Sim3(); }

  // The translation matrix W(phi, sigma) of Exp. Closed form through the complex
  // integral F(z) = (e^z - 1) / z, z = sigma + i |phi|, evaluated with expm1 so it
  // stays accurate for small sigma; Taylor limits for |phi| -> 0 and sigma -> 0.
  static Eigen::Matrix3d ExpW(const Eigen::Vector3d& phi, double sigma) {
    const double theta = phi.norm();
    const Eigen::Matrix3d Omega = Hat(phi);
    // c0 = (e^sigma - 1) / sigma.
    const double c0 = std::abs(sigma) < 1e-12 ? 1.0 + 0.5 * sigma : std::expm1(sigma) / sigma;
    double a, b;  // a = int e^(s t) sin(theta t) / theta, b = (c0 - int e^(s t) cos(theta t)) / theta^2
    if (theta < 1e-6) {
      // a -> int tau e^(sigma tau), b -> int tau^2/2 e^(sigma tau).
      if (std::abs(sigma) < 1e-3) {
        const double s2 = sigma * sigma;
        a = 0.5 + sigma / 3.0 + s2 / 8.0 + s2 * sigma / 30.0;
        b = 1.0 / 6.0 + sigma / 8.0 + s2 / 20.0 + s2 * sigma / 72.0;
      } else {
        const double e = std::exp(sigma);
        a = (sigma * e - std::expm1(sigma)) / (sigma * sigma);
        b = (e * (0.5 * sigma * sigma - sigma + 1.0) - 1.0) / (sigma * sigma * sigma);
      }
    } else {
      const double half_sin = std::sin(0.5 * theta);
      // e^z - 1 with its real part free of cancellation.
      const double re_n = std::expm1(sigma) * std::cos(theta) - 2.0 * half_sin * half_sin;
      const double im_n = std::exp(sigma) * std::sin(theta);
      const double d = sigma * sigma + theta * theta;
      const double re_f = (sigma * re_n + theta * im_n) / d;
      const double im_f = (sigma * im_n - theta * re_n) / d;
      a = im_f / theta;
      b = (c0 - re_f) / (theta * theta);
    }
    return c0 * Eigen::Matrix3d::Identity() + a * Omega + b * Omega * Omega;
  }

  // Exponential map: [rho; phi; sigma] -> similarity.
  static Sim3 Exp(const Tangent& xi) {
    const Eigen::Vector3d rho = xi.head<3>();
    const Eigen::Vector3d phi = xi.segment<3>(3);
    const double sigma = xi[6];
    return Sim3(std::exp(sigma), SO3::Exp(phi), ExpW(phi, sigma) * rho);
  }
  // Logarithm, rotation angle in [0, pi]. W is invertible for angles < 2 pi.
  Tangent Log() const {
    const Eigen::Vector3d phi = rotation_.Log();
    const double sigma = std::log(scale_);
    Tangent xi;
    xi.head<3>() = ExpW(phi, sigma).partialPivLu().solve(translation_);
    xi.segment<3>(3) = phi;
    xi[6] = sigma;
    return xi;
  }

  double scale() const { return scale_; }
  void set_scale(double scale) {
    IM_CHECK(scale > 0.0 && std::isfinite(scale));
    scale_ = scale;
  }
  const SO3& rotation() const { return rotation_; }
  SO3& rotation() { return rotation_; }
  const Eigen::Vector3d& translation() const { return translation_; }
  Eigen::Vector3d& translation() { return translation_; }
  const Eigen::Quaterniond& quaternion() const { return rotation_.quaternion(); }

  // Homogeneous 4x4 [s R, t; 0, 1].
  Eigen::Matrix4d matrix() const {
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    T.topLeftCorner<3, 3>() = scale_ * rotation_.matrix();
    T.topRightCorner<3, 1>() = translation_;
    return T;
  }
  Eigen::Matrix<double, 3, 4> matrix3x4() const { return matrix().topRows<3>(); }

  // The rigid part (R, t); the scale is dropped.
  SE3 ToSE3() const { return SE3(rotation_, translation_); }

  // source_from_target = (1/s, R^T, -(1/s) R^T t).
  Sim3 inverse() const {
    const SO3 r_inv = rotation_.inverse();
    const double s_inv = 1.0 / scale_;
    return Sim3(s_inv, r_inv, -s_inv * (r_inv * translation_));
  }
  // (a_from_b * b_from_c) = a_from_c.
  Sim3 operator*(const Sim3& other) const {
    return Sim3(scale_ * other.scale_, rotation_ * other.rotation_,
                scale_ * (rotation_ * other.translation_) + translation_);
  }
  Eigen::Vector3d operator*(const Eigen::Vector3d& p_source) const {
    return scale_ * (rotation_ * p_source) + translation_;
  }

  // Adjoint: S Exp(xi) S^-1 = Exp(Adj * xi), for xi = [rho; phi; sigma]:
  // Adj = [s R, Hat(t) R, -t; 0, R, 0; 0, 0, 1].
  Matrix7d Adjoint() const {
    Matrix7d A = Matrix7d::Zero();
    const Eigen::Matrix3d R = rotation_.matrix();
    A.topLeftCorner<3, 3>() = scale_ * R;
    A.block<3, 3>(0, 3) = Hat(translation_) * R;
    A.block<3, 1>(0, 6) = -translation_;
    A.block<3, 3>(3, 3) = R;
    A(6, 6) = 1.0;
    return A;
  }

 private:
  double scale_ = 1.0;
  SO3 rotation_;
  Eigen::Vector3d translation_;
};

}  // namespace inspectmap
