#include "geometry/triangulation.h"

#include <Eigen/SVD>
#include <cmath>

namespace inspectmap {
namespace {

// True when p_world lies more than min_depth in front of both cameras.
bool InFrontOfBoth(const SE3& cam1_from_world, const SE3& cam2_from_world,
                   const Eigen::Vector3d& p_world, double min_depth) {
  return (cam1_from_world * p_world).z() > min_depth &&
         (cam2_from_world * p_world).z() > min_depth;
}

bool AllFinite(const SE3& a, const SE3& b, const Eigen::Vector2d& x1, const Eigen::Vector2d& x2) {
  return a.matrix().allFinite() && b.matrix().allFinite() && x1.allFinite() && x2.allFinite();
}

}  // namespace

std::optional<Eigen::Vector3d> TriangulateDlt(const SE3& cam1_from_world,
                                              const SE3& cam2_from_world,
                                              const Eigen::Vector2d& x1,
                                              const Eigen::Vector2d& x2, double min_depth) {
  if (!AllFinite(cam1_from_world, cam2_from_world, x1, x2)) return std::nullopt;
  const Eigen::Matrix<double, 3, 4> P1 = cam1_from_world.matrix3x4();
  const Eigen::Matrix<double, 3, 4> P2 = cam2_from_world.matrix3x4();
  Eigen::Matrix4d A;
  A.row(0) = x1.x() * P1.row(2) - P1.row(0);
  A.row(1) = x1.y() * P1.row(2) - P1.row(1);
  A.row(2) = x2.x() * P2.row(2) - P2.row(0);
  A.row(3) = x2.y() * P2.row(2) - P2.row(1);
  const Eigen::JacobiSVD<Eigen::Matrix4d> svd(A, Eigen::ComputeFullV);
  const Eigen::Vector4d X = svd.matrixV().col(3);
  // w ~ 0: the rays meet at infinity.
  if (!(std::abs(X[3]) > 1e-12 * X.head<3>().norm())) return std::nullopt;
  const Eigen::Vector3d p_world = X.head<3>() / X[3];
  if (!InFrontOfBoth(cam1_from_world, cam2_from_world, p_world, min_depth)) return std::nullopt;
  return p_world;
}

std::optional<Eigen::Vector3d> TriangulateMidpoint(const SE3& cam1_from_world,
                                                   const SE3& cam2_from_world,
                                                   const Eigen::Vector2d& x1,
                                                   const Eigen::Vector2d& x2, double min_depth) {
  if (!AllFinite(cam1_from_world, cam2_from_world, x1, x2)) return std::nullopt;
  const SE3 world_from_cam1 = cam1_from_world.inverse();
  const SE3 world_from_cam2 = cam2_from_world.inverse();
  // Rays c_i + lambda_i d_i; with d_i = R_i^T [x_i; 1], lambda_i is the depth.
  const Eigen::Vector3d c1 = world_from_cam1.translation();
  const Eigen::Vector3d c2 = world_from_cam2.translation();
  const Eigen::Vector3d d1 = world_from_cam1.rotation() * x1.homogeneous();
  const Eigen::Vector3d d2 = world_from_cam2.rotation() * x2.homogeneous();
  // Normal equations of min |c1 + l1 d1 - c2 - l2 d2|^2; det = |d1 x d2|^2.
  const double a = d1.squaredNorm(), b = d1.dot(d2), c = d2.squaredNorm();
  const double det = a * c - b * b;
  if (!(det > 1e-12 * a * c)) return std::nullopt;  // rays parallel within ~1e-6 rad
  const Eigen::Vector3d dc = c2 - c1;
  const double l1 = (c * d1.dot(dc) - b * d2.dot(dc)) / det;
  const double l2 = (b * d1.dot(dc) - a * d2.dot(dc)) / det;
  if (l1 <= min_depth || l2 <= min_depth) return std::nullopt;
  const Eigen::Vector3d p_world = 0.5 * ((c1 + l1 * d1) + (c2 + l2 * d2));
  if (!InFrontOfBoth(cam1_from_world, cam2_from_world, p_world, min_depth)) return std::nullopt;
  return p_world;
}

double TriangulationAngle(const SE3& cam1_from_world, const SE3& cam2_from_world,
                          const Eigen::Vector3d& p_world) {
  const Eigen::Vector3d r1 = cam1_from_world.inverse().translation() - p_world;
  const Eigen::Vector3d r2 = cam2_from_world.inverse().translation() - p_world;
  return std::atan2(r1.cross(r2).norm(), r1.dot(r2));
}

}  // namespace inspectmap
