// The SE(3) pose parameter block shared by every inspectmap Ceres residual.
//
// Written for inspectmap (no Sophus/VINS code). A pose block is 7 doubles
//   x = [tx, ty, tz, qx, qy, qz, qw]
// holding target_from_source (usually world_from_body): translation [m], then the
// unit quaternion in Eigen's coefficient order (x, y, z, w). The tangent is the SE3
// tangent of geometry/se3.h, delta = [rho; phi] (translation part first), applied as a
// RIGHT perturbation:
//   Plus(x, delta) = x * Exp(delta),   Minus(y, x) = Log(x^-1 * y).
// To first order x * Exp(delta) = (R Exp(phi), t + R rho).
//
// Jacobian convention ("lifted" Jacobians): residuals on pose blocks write their
// Jacobian with respect to the minimal perturbation delta into the first 6 columns of
// the 7-column ambient Jacobian and zero into the last, and PlusJacobian() returns
// [I_6; 0]. Ceres multiplies the two (RightMultiplyByPlusJacobian) and so sees exactly
// the minimal Jacobian. The ambient Jacobian alone is therefore NOT d r / d x:
// ceres::GradientChecker and numeric differentiation in the ambient space do not apply;
// the tests differentiate through Plus() instead. Every residual in lib/optim on pose
// blocks follows this convention and must be used with SE3Manifold.
#pragma once

#include <ceres/manifold.h>

#include "geometry/se3.h"

namespace inspectmap {

inline constexpr int kPoseSize = 7;         // ambient size of a pose block
inline constexpr int kPoseTangentSize = 6;  // tangent size of a pose block

// Writes `pose` into the 7 doubles at `x`.
void PoseToParams(const SE3& pose, double* x);
// Reads the 7 doubles at `x` (the quaternion is normalised).
SE3 PoseFromParams(const double* x);

// A world point in a camera, for residuals on a (pose, point) block pair: p_c =
// T_wc^-1 p_w from the 7 pose doubles and the 3 point doubles; R_cw is returned too.
inline Eigen::Vector3d CameraPointFromParams(const double* pose, const double* point, Eigen::Matrix3d* R_cw) {
  const Eigen::Map<const Eigen::Vector3d> t_wc(pose);
  const Eigen::Quaterniond q_wc(pose[6], pose[3], pose[4], pose[5]);
  *R_cw = q_wc.normalized().toRotationMatrix().transpose();
  return *R_cw * (Eigen::Map<const Eigen::Vector3d>(point) - t_wc);
}

// The Jacobians of a 3-row residual on (pose, point) from J_c = d r / d p_c, as the
// residuals of this module write them: the pose block lifted (3x7, last column zero;
// p_c(T Exp(d)) = Exp(d)^-1 p_c ~ p_c - rho + [p_c]x phi), the point block 3x3. Either
// pointer of `jacobians` may be null.
inline void WritePosePointJacobians(const Eigen::Matrix3d& J_c, const Eigen::Vector3d& p_c,
                                    const Eigen::Matrix3d& R_cw, double** jacobians) {
  if (jacobians[0]) {
    Eigen::Map<Eigen::Matrix<double, 3, 7, Eigen::RowMajor>> J(jacobians[0]);
    J.leftCols<3>() = -J_c;
    J.middleCols<3>(3) = J_c * Hat(p_c);
    J.col(6).setZero();
  }
  if (jacobians[1]) {
    Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> J(jacobians[1]);
    J = J_c * R_cw;
  }
}

// The lifted Jacobians shared by the manifolds below: an ambient vector of kAmbient
// doubles whose first kTangent entries take the tangent's first-order change, so
// PlusJacobian is [I; 0] and MinusJacobian [I, 0]; Plus and Minus are the subclass's.
template <int kAmbient, int kTangent>
class LiftedManifold : public ceres::Manifold {
 public:
  int AmbientSize() const final { return kAmbient; }
  int TangentSize() const final { return kTangent; }
  bool PlusJacobian(const double* /*x*/, double* jacobian) const final {
    for (int r = 0; r < kAmbient; ++r)
      for (int c = 0; c < kTangent; ++c) jacobian[r * kTangent + c] = r == c ? 1.0 : 0.0;
    return true;
  }
  bool RightMultiplyByPlusJacobian(const double* /*x*/, int num_rows, const double* ambient_matrix,
                                   double* tangent_matrix) const final {
    for (int r = 0; r < num_rows; ++r)
      for (int c = 0; c < kTangent; ++c) tangent_matrix[r * kTangent + c] = ambient_matrix[r * kAmbient + c];
    return true;
  }
  bool MinusJacobian(const double* /*x*/, double* jacobian) const final {
    for (int r = 0; r < kTangent; ++r)
      for (int c = 0; c < kAmbient; ++c) jacobian[r * kAmbient + c] = r == c ? 1.0 : 0.0;
    return true;
  }
};

class SE3Manifold final : public LiftedManifold<kPoseSize, kPoseTangentSize> {
 public:
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
};

// The rotation half of a pose block on its own: the 4 quaternion doubles [qx, qy, qz,
// qw] (x + 3 of a pose block), perturbed on the right, Plus(q, phi) = q * Exp(phi), with
// lifted Jacobians ([I_3; 0], the pose convention above). With the translation x[0..3]
// as a Euclidean block beside it, a residual written for SE3Manifold keeps its rotation
// columns (x * Exp([0; phi]) = (R Exp(phi), t)), and its translation columns become
// d r / d t = (d r / d rho) R^T.
class RotationManifold final : public LiftedManifold<4, 3> {
 public:
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
};

}  // namespace inspectmap
