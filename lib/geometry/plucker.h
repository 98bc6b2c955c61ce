// 3-D lines in Plücker coordinates L = (n, v): v the direction, n = p x v the moment for
// any point p on the line (n . v = 0), homogeneous (L and s L are the same line), and
// their orthonormal representation (U, W) in SO(3) x SO(2) (Bartoli & Sturm, CVIU 2005):
//   U = [n/|n|, v/|v|, (n x v)/|n x v|],  W = [w1 -w2; w2 w1], (w1, w2) = (|n|, |v|) / |L|,
// which gives the minimal 4-DoF update used by the line landmarks (optim/line_residual.h).
// Written for inspectmap (PL-VIO's formulation, He et al. Sensors 2018; no PL-VIO code).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <optional>

#include "geometry/se3.h"

namespace inspectmap {

struct PluckerLine {
  Eigen::Vector3d n = Eigen::Vector3d::UnitX();  // moment
  Eigen::Vector3d v = Eigen::Vector3d::UnitZ();  // direction

  // The line through p and q (p != q), normalised.
  static PluckerLine Through(const Eigen::Vector3d& p, const Eigen::Vector3d& q) {
    PluckerLine l;
    l.v = q - p;
    l.n = p.cross(l.v);
    return l.Normalised();
  }
  // |n|^2 + |v|^2 = 1 (the scale the orthonormal representation uses).
  PluckerLine Normalised() const {
    const double s = std::sqrt(n.squaredNorm() + v.squaredNorm());
    return {n / s, v / s};
  }
  // Distance of the line from the origin [m].
  double DistanceFromOrigin() const { return n.norm() / v.norm(); }
  // The point of the line closest to the origin.
  Eigen::Vector3d ClosestPointToOrigin() const { return v.cross(n) / v.squaredNorm(); }
  // target_from_source applied to the line: n' = R n + t x (R v), v' = R v.
  PluckerLine Transformed(const SE3& T) const {
    const Eigen::Vector3d Rv = T.rotation() * v;
    return {T.rotation() * n + T.translation().cross(Rv), Rv};
  }
  // Projection of the point p onto the line.
  Eigen::Vector3d Project(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d d = v.normalized();
    const Eigen::Vector3d c = ClosestPointToOrigin();
    return c + d * d.dot(p - c);
  }
};

// The orthonormal representation of a line (n . v = 0 assumed; a line through the origin
// gets an arbitrary first axis orthogonal to v).
struct OrthonormalLine {
  Eigen::Matrix3d U = Eigen::Matrix3d::Identity();
  double w1 = 0, w2 = 1;  // cos / sin of the SO(2) part

  static OrthonormalLine From(const PluckerLine& l) {
    OrthonormalLine o;
    const double nn = l.n.norm(), vn = l.v.norm(), s = std::sqrt(nn * nn + vn * vn);
    const Eigen::Vector3d u2 = l.v / vn;
    Eigen::Vector3d u1;
    if (nn > 1e-12 * s) {
      u1 = l.n / nn;
      u1 = (u1 - u2 * u2.dot(u1)).normalized();  // re-orthogonalise against rounding
    } else {
      u1 = u2.unitOrthogonal();
    }
    o.U.col(0) = u1;
    o.U.col(1) = u2;
    o.U.col(2) = u1.cross(u2);
    o.w1 = nn / s;
    o.w2 = vn / s;
    return o;
  }
  PluckerLine ToPlucker() const { return {w1 * U.col(0), w2 * U.col(1)}; }
};

// The line two planes meet in; plane k is {x : a_k . x + d_k = 0}. Empty when the planes
// are (nearly) parallel: the angle between their normals below min_angle_rad.
inline std::optional<PluckerLine> IntersectPlanes(const Eigen::Vector4d& p1, const Eigen::Vector4d& p2,
                                                  double min_angle_rad) {
  const Eigen::Vector3d a1 = p1.head<3>(), a2 = p2.head<3>();
  const Eigen::Vector3d v = a1.cross(a2);
  if (v.norm() < std::sin(min_angle_rad) * a1.norm() * a2.norm()) return std::nullopt;
  PluckerLine l{p1(3) * a2 - p2(3) * a1, v};
  return l.Normalised();
}

// The plane through a camera centre and an observed segment: endpoints s, e in
// normalised image coordinates of the camera world_from_camera; returned in the world.
inline Eigen::Vector4d BackProjectSegment(const SE3& world_from_camera, const Eigen::Vector2d& s,
                                          const Eigen::Vector2d& e) {
  const Eigen::Vector3d a_c = Eigen::Vector3d(s.x(), s.y(), 1).cross(Eigen::Vector3d(e.x(), e.y(), 1)).normalized();
  const Eigen::Vector3d a_w = world_from_camera.rotation() * a_c;
  Eigen::Vector4d plane;
  plane << a_w, -a_w.dot(world_from_camera.translation());
  return plane;
}

}  // namespace inspectmap
