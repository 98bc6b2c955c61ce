#include "sim/world.h"

#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>
#include <set>

#ifdef INSPECTMAP_SIM_TBB
#include <tbb/parallel_for.h>
#endif

#include "sim/mesh.h"
#include "util/error.h"

namespace inspectmap::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

bool RayBox(const Aabb& b, const Eigen::Vector3d& o, const Eigen::Vector3d& inv_dir, double t_min,
            double t_max) {
  for (int i = 0; i < 3; ++i) {
    double t0 = (b.min[i] - o[i]) * inv_dir[i];
    double t1 = (b.max[i] - o[i]) * inv_dir[i];
    if (t0 > t1) std::swap(t0, t1);
    t_min = std::max(t_min, t0);
    t_max = std::min(t_max, t1);
    if (t_max < t_min) return false;
  }
  return true;
}

}  // namespace

bool IntersectPrimitive(const Primitive& p, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                        double t_min, double t_max, Hit* hit, bool details) {
  switch (p.type) {
    case PrimitiveType::kQuad: {
      const Eigen::Vector3d& n = p.normal;
      const double denom = d.dot(n);
      if (std::abs(denom) < 1e-12) return false;
      const double t = (p.origin - o).dot(n) / denom;
      if (t <= t_min || t >= t_max) return false;
      const Eigen::Vector3d q = o + t * d - p.origin;
      const double a = q.dot(p.u) / (p.u_len * p.u_len), b = q.dot(p.v) / (p.v_len * p.v_len);
      if (a < 0 || a > 1 || b < 0 || b > 1) return false;
      hit->t = t;
      if (!details) return true;
      hit->normal = denom < 0 ? n : Eigen::Vector3d(-n);
      hit->u = a * p.u_len;
      hit->v = b * p.v_len;
      return true;
    }
    case PrimitiveType::kBox: {
      const double c = p.cos_yaw, s = p.sin_yaw;
      const Eigen::Vector3d r = o - p.origin;
      // Ray in the box frame (rotation by -yaw about z).
      const Eigen::Vector3d lo(c * r.x() + s * r.y(), -s * r.x() + c * r.y(), r.z());
      const Eigen::Vector3d ld(c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z());
      double t0 = -1e300, t1 = 1e300;
      int a0 = 0, a1 = 0;
      for (int i = 0; i < 3; ++i) {
        if (std::abs(ld[i]) < 1e-15) {
          if (std::abs(lo[i]) > p.half[i]) return false;
          continue;
        }
        double ta = (-p.half[i] - lo[i]) / ld[i], tb = (p.half[i] - lo[i]) / ld[i];
        if (ta > tb) std::swap(ta, tb);
        if (ta > t0) {
          t0 = ta;
          a0 = i;
        }
        if (tb < t1) {
          t1 = tb;
          a1 = i;
        }
      }
      if (t0 > t1) return false;
      double t;
      int axis;
      if (t0 > t_min) {
        t = t0;
        axis = a0;
      } else {
        t = t1;
        axis = a1;
      }  // ray starts inside: the far face (a room's walls)
      if (t <= t_min || t >= t_max) return false;
      hit->t = t;
      if (!details) return true;
      const Eigen::Vector3d lp = lo + t * ld;
      Eigen::Vector3d ln = Eigen::Vector3d::Zero();
      ln[axis] = lp[axis] > 0 ? 1.0 : -1.0;
      if (ln.dot(ld) > 0) ln = -ln;
      hit->t = t;
      hit->normal = Eigen::Vector3d(c * ln.x() - s * ln.y(), s * ln.x() + c * ln.y(), ln.z());
      const int i1 = axis == 0 ? 1 : 0, i2 = axis == 2 ? 1 : 2;
      hit->u = lp[i1] + p.half[i1];
      hit->v = lp[i2] + p.half[i2];
      return true;
    }
    case PrimitiveType::kCylinder: {
      const Eigen::Vector3d& a = p.u;  // unit axis
      const Eigen::Vector3d r = o - p.origin;
      const Eigen::Vector3d dp = d - d.dot(a) * a, rp = r - r.dot(a) * a;
      const double A = dp.squaredNorm(), B = 2 * dp.dot(rp),
                   C = rp.squaredNorm() - p.radius * p.radius;
      if (A < 1e-15) return false;
      const double disc = B * B - 4 * A * C;
      if (disc < 0) return false;
      const double sq = std::sqrt(disc);
      for (double t : {(-B - sq) / (2 * A), (-B + sq) / (2 * A)}) {
        if (t <= t_min || t >= t_max) continue;
        const Eigen::Vector3d q = r + t * d;
        const double h = q.dot(a);
        if (h < 0 || h > p.length) continue;
        hit->t = t;
        if (!details) return true;
        Eigen::Vector3d n = (q - h * a) / p.radius;
        if (n.dot(d) > 0) n = -n;
        // Arc length from a reference direction perpendicular to the axis.
        const Eigen::Vector3d ref = std::abs(a.z()) < 0.9
                                        ? a.cross(Eigen::Vector3d::UnitZ()).normalized()
                                        : a.cross(Eigen::Vector3d::UnitX()).normalized();
        const Eigen::Vector3d radial = q - h * a;
        const double ang = std::atan2(a.cross(ref).dot(radial), ref.dot(radial));
        hit->t = t;
        hit->normal = n;
        hit->u = (ang + kPi) * p.radius;
        hit->v = h;
        return true;
      }
      return false;
    }
    case PrimitiveType::kTriangle: {  // Moeller-Trumbore
      const Eigen::Vector3d pv = d.cross(p.v);
      const double det = p.u.dot(pv);
      if (std::abs(det) < 1e-14 * p.u_len * p.v_len) return false;
      const double inv = 1.0 / det;
      const Eigen::Vector3d s = o - p.origin;
      const double a = s.dot(pv) * inv;
      if (a < 0 || a > 1) return false;
      const Eigen::Vector3d q = s.cross(p.u);
      const double b = d.dot(q) * inv;
      if (b < 0 || a + b > 1) return false;
      const double t = p.v.dot(q) * inv;
      if (t <= t_min || t >= t_max) return false;
      hit->t = t;
      if (!details) return true;
      hit->normal = d.dot(p.normal) < 0 ? p.normal : Eigen::Vector3d(-p.normal);
      const Eigen::Vector3d x = o + t * d;
      int axis = 0;
      p.normal.cwiseAbs().maxCoeff(&axis);
      hit->u = x[axis == 0 ? 1 : 0];
      hit->v = x[axis == 2 ? 1 : 2];
      return true;
    }
  }
  return false;
}

void World::Build() {
  light_direction.normalize();
  bounds_ = Aabb();
  for (Primitive& p : primitives_) {
    p.bounds = Aabb();
    p.normal = p.u.cross(p.v).normalized();
    p.u_len = p.u.norm();
    p.v_len = p.v.norm();
    p.inv_u_len = 1.0 / p.u_len;
    p.inv_v_len = 1.0 / p.v_len;
    p.cos_yaw = std::cos(p.yaw_rad);
    p.sin_yaw = std::sin(p.yaw_rad);
    switch (p.type) {
      case PrimitiveType::kQuad:
        for (double a : {0.0, 1.0})
          for (double b : {0.0, 1.0}) p.bounds.Extend(p.origin + a * p.u + b * p.v);
        break;
      case PrimitiveType::kBox: {
        const double c = std::cos(p.yaw_rad), s = std::sin(p.yaw_rad);
        for (double x : {-1.0, 1.0})
          for (double y : {-1.0, 1.0})
            for (double z : {-1.0, 1.0}) {
              const Eigen::Vector3d l(x * p.half.x(), y * p.half.y(), z * p.half.z());
              p.bounds.Extend(p.origin +
                              Eigen::Vector3d(c * l.x() - s * l.y(), s * l.x() + c * l.y(), l.z()));
            }
        break;
      }
      case PrimitiveType::kTriangle:
        p.bounds.Extend(p.origin);
        p.bounds.Extend(p.origin + p.u);
        p.bounds.Extend(p.origin + p.v);
        break;
      case PrimitiveType::kCylinder: {
        const Eigen::Vector3d r = Eigen::Vector3d::Constant(p.radius);
        p.bounds.Extend(p.origin - r);
        p.bounds.Extend(p.origin + r);
        p.bounds.Extend(p.origin + p.length * p.u - r);
        p.bounds.Extend(p.origin + p.length * p.u + r);
        break;
      }
    }
    p.bounds.min.array() -= 1e-6;  // flat quads get a non-degenerate box
    p.bounds.max.array() += 1e-6;
    bounds_.Extend(p.bounds);
  }
  // Texture lattice tables over each primitive's surface coordinates (not for mesh
  // triangles: many small tables; those hash, with the renderer's NoiseCache).
  constexpr size_t kMaxTableEntries = size_t{1} << 22;  // per layer (8 MB)
  auto build_tables = [&](Primitive& p) {
    double u1 = 0, v1 = 0;
    switch (p.type) {
      case PrimitiveType::kQuad:
        u1 = p.u_len, v1 = p.v_len;
        break;
      case PrimitiveType::kBox:
        u1 = 2 * std::max(p.half.x(), p.half.y()), v1 = 2 * std::max(p.half.y(), p.half.z());
        break;
      case PrimitiveType::kCylinder:
        u1 = 2 * kPi * p.radius, v1 = p.length;
        break;
      case PrimitiveType::kTriangle:
        return;
    }
    p.texture.BuildTables(0, u1, 0, v1, kMaxTableEntries);
  };
#ifdef INSPECTMAP_SIM_TBB
  tbb::parallel_for(size_t{0}, primitives_.size(), [&](size_t i) { build_tables(primitives_[i]); });
#else
  for (Primitive& p : primitives_) build_tables(p);
#endif
  // Walls, floors and long pipes would inflate every BVH node: test them first (they
  // bound t for the BVH walk) and keep the BVH for the compact clutter.
  order_.clear();
  large_.clear();
  const double diag = (bounds_.max - bounds_.min).norm();
  for (size_t i = 0; i < primitives_.size(); ++i) {
    const Aabb& b = primitives_[i].bounds;
    ((b.max - b.min).norm() > 0.3 * diag ? large_ : order_).push_back(static_cast<int>(i));
  }
  nodes_.clear();
  if (!order_.empty()) BuildNode(0, static_cast<int>(order_.size()));
}

int World::BuildNode(int first, int count) {
  const int index = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  Aabb box, centers;
  for (int i = first; i < first + count; ++i) {
    box.Extend(primitives_[order_[i]].bounds);
    centers.Extend(0.5 * (primitives_[order_[i]].bounds.min + primitives_[order_[i]].bounds.max));
  }
  nodes_[index].box = box;
  if (count <= 2) {
    nodes_[index].first = first;
    nodes_[index].count = count;
    return index;
  }
  int axis = 0;
  (centers.max - centers.min).maxCoeff(&axis);
  const int mid = first + count / 2;
  std::nth_element(
      order_.begin() + first, order_.begin() + mid, order_.begin() + first + count,
      [&](int a, int b) {
        const double ca = primitives_[a].bounds.min[axis] + primitives_[a].bounds.max[axis];
        const double cb = primitives_[b].bounds.min[axis] + primitives_[b].bounds.max[axis];
        return ca < cb || (ca == cb && a < b);
      });
  const int left = BuildNode(first, mid - first);
  const int right = BuildNode(mid, first + count - mid);
  nodes_[index].left = left;
  nodes_[index].right = right;
  nodes_[index].split_axis = axis;
  return index;
}

bool World::Intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double t_min,
                      double t_max, Hit* hit) const {
  int best = -1;
  Hit h;
  for (int i : large_) {
    if (IntersectPrimitive(primitives_[i], origin, dir, t_min, t_max, &h, false)) {
      best = i;
      t_max = h.t;
    }
  }
  if (nodes_.empty()) return Finish(best, origin, dir, t_max, hit);
  const Eigen::Vector3d inv(1.0 / dir.x(), 1.0 / dir.y(), 1.0 / dir.z());
  int stack[64];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& n = nodes_[stack[--top]];
    if (!RayBox(n.box, origin, inv, t_min, t_max)) continue;
    if (n.count > 0) {
      for (int i = n.first; i < n.first + n.count; ++i) {
        if (IntersectPrimitive(primitives_[order_[i]], origin, dir, t_min, t_max, &h, false)) {
          best = order_[i];
          t_max = h.t;
        }
      }
    } else {
      // Near child last (popped first) so t_max shrinks early.
      const bool left_first = dir[n.split_axis] >= 0;
      stack[top++] = left_first ? n.right : n.left;
      stack[top++] = left_first ? n.left : n.right;
    }
  }
  return Finish(best, origin, dir, t_max, hit);
}

namespace {

// Surface details (normal facing the ray, u, v) of the ray's hit at distance t, as
// IntersectPrimitive computes them (a box: the face the hit point lies on).
void SurfaceAt(const Primitive& p, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t,
               Hit* hit) {
  hit->t = t;
  switch (p.type) {
    case PrimitiveType::kQuad: {
      const Eigen::Vector3d q = o + t * d - p.origin;
      hit->normal = d.dot(p.normal) < 0 ? p.normal : Eigen::Vector3d(-p.normal);
      hit->u = q.dot(p.u) * p.inv_u_len;
      hit->v = q.dot(p.v) * p.inv_v_len;
      return;
    }
    case PrimitiveType::kBox: {
      const double c = p.cos_yaw, s = p.sin_yaw;
      const Eigen::Vector3d r = o - p.origin;
      const Eigen::Vector3d lo(c * r.x() + s * r.y(), -s * r.x() + c * r.y(), r.z());
      const Eigen::Vector3d ld(c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z());
      const Eigen::Vector3d lp = lo + t * ld;
      // The face: the largest |lp| / half, the first of equals (as maxCoeff). (The
      // normal is built from its components: an indexed store into a zero vector
      // stalled the load of the whole vector.)
      const double q0 = std::abs(lp.x()) / p.half.x(), q1 = std::abs(lp.y()) / p.half.y(),
                   q2 = std::abs(lp.z()) / p.half.z();
      int axis = 0;
      double q = q0;
      if (q1 > q) {
        axis = 1;
        q = q1;
      }
      if (q2 > q) axis = 2;
      const double sign = lp[axis] > 0 ? 1.0 : -1.0;
      Eigen::Vector3d ln(axis == 0 ? sign : 0.0, axis == 1 ? sign : 0.0, axis == 2 ? sign : 0.0);
      if (ln.dot(ld) > 0) ln = -ln;
      hit->normal = Eigen::Vector3d(c * ln.x() - s * ln.y(), s * ln.x() + c * ln.y(), ln.z());
      const int i1 = axis == 0 ? 1 : 0, i2 = axis == 2 ? 1 : 2;
      hit->u = lp[i1] + p.half[i1];
      hit->v = lp[i2] + p.half[i2];
      return;
    }
    case PrimitiveType::kCylinder: {
      const Eigen::Vector3d& a = p.u;
      const Eigen::Vector3d q = o - p.origin + t * d;
      const double h = q.dot(a);
      const Eigen::Vector3d radial = q - h * a;
      Eigen::Vector3d n = radial / p.radius;
      if (n.dot(d) > 0) n = -n;
      const Eigen::Vector3d ref = std::abs(a.z()) < 0.9
                                      ? a.cross(Eigen::Vector3d::UnitZ()).normalized()
                                      : a.cross(Eigen::Vector3d::UnitX()).normalized();
      const double ang = std::atan2(a.cross(ref).dot(radial), ref.dot(radial));
      hit->normal = n;
      hit->u = (ang + kPi) * p.radius;
      hit->v = h;
      return;
    }
    case PrimitiveType::kTriangle: {
      hit->normal = d.dot(p.normal) < 0 ? p.normal : Eigen::Vector3d(-p.normal);
      const Eigen::Vector3d x = o + t * d;
      int axis = 0;
      p.normal.cwiseAbs().maxCoeff(&axis);
      hit->u = x[axis == 0 ? 1 : 0];
      hit->v = x[axis == 2 ? 1 : 2];
      return;
    }
  }
}

}  // namespace

// Surface details (normal, u, v) only for the nearest primitive.
bool World::Finish(int best, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                   double t, Hit* hit) const {
  if (best < 0) return false;
  SurfaceAt(primitives_[best], origin, dir, t, hit);
  hit->primitive = best;
  return true;
}

namespace {

// True if every point p[0..n) lies outside (by more than `margin` [m]) of one plane
// through `o` (inward unit normals).
bool OutsideCone(const Eigen::Vector3d* pts, int n, double margin, const Eigen::Vector3d& o,
                 const Eigen::Vector3d* planes, int n_planes) {
  for (int k = 0; k < n_planes; ++k) {
    bool all_out = true;
    for (int i = 0; i < n && all_out; ++i) all_out = planes[k].dot(pts[i] - o) < -margin;
    if (all_out) return true;
  }
  return false;
}

// Convex hull points of a primitive (a cylinder: its axis end points, radius as margin).
int HullPoints(const Primitive& p, Eigen::Vector3d* pts, double* margin) {
  *margin = 1e-9;
  switch (p.type) {
    case PrimitiveType::kQuad:
      pts[0] = p.origin;
      pts[1] = p.origin + p.u;
      pts[2] = p.origin + p.v;
      pts[3] = p.origin + p.u + p.v;
      return 4;
    case PrimitiveType::kTriangle:
      pts[0] = p.origin;
      pts[1] = p.origin + p.u;
      pts[2] = p.origin + p.v;
      return 3;
    case PrimitiveType::kCylinder:
      pts[0] = p.origin;
      pts[1] = p.origin + p.length * p.u;
      *margin = p.radius * (1 + 1e-9) + 1e-9;
      return 2;
    case PrimitiveType::kBox: {
      int n = 0;
      for (double x : {-1.0, 1.0})
        for (double y : {-1.0, 1.0})
          for (double z : {-1.0, 1.0}) {
            const Eigen::Vector3d l(x * p.half.x(), y * p.half.y(), z * p.half.z());
            pts[n++] = p.origin + Eigen::Vector3d(p.cos_yaw * l.x() - p.sin_yaw * l.y(),
                                                  p.sin_yaw * l.x() + p.cos_yaw * l.y(), l.z());
          }
      return n;
    }
  }
  return 0;
}

// True if the box lies outside one of the planes (its corner farthest along the
// normal is outside).
bool BoxOutsideCone(const Aabb& b, const Eigen::Vector3d& o, const Eigen::Vector3d* planes,
                    int n_planes) {
  for (int k = 0; k < n_planes; ++k) {
    const Eigen::Vector3d& n = planes[k];
    const Eigen::Vector3d far(n.x() >= 0 ? b.max.x() : b.min.x(), n.y() >= 0 ? b.max.y() : b.min.y(),
                              n.z() >= 0 ? b.max.z() : b.min.z());
    if (n.dot(far - o) < -1e-9) return true;
  }
  return false;
}

double DistanceToBox(const Aabb& b, const Eigen::Vector3d& o) {
  return (b.min - o).cwiseMax(o - b.max).cwiseMax(0.0).norm();
}

}  // namespace

namespace {

// The four edge rays of a cone of four planes given in cyclic order (adjacent planes
// meet along an edge). False if the planes do not form such a cone.
bool ConeEdges(const Eigen::Vector3d* planes, Eigen::Vector3d* edges) {
  for (int k = 0; k < 4; ++k) {
    Eigen::Vector3d e = planes[k].cross(planes[(k + 1) % 4]);
    const double len = e.norm();
    if (!(len > 1e-12)) return false;
    e /= len;
    if (planes[(k + 2) % 4].dot(e) + planes[(k + 3) % 4].dot(e) < 0) e = -e;
    for (int j = 0; j < 4; ++j)
      if (planes[j].dot(e) < -1e-12) return false;
    edges[k] = e;
  }
  return true;
}

// If the quad holds the hits of all four edge rays (so, being convex, the hit of every
// ray of the cone), the largest of those distances (which bounds every ray's hit:
// distance is convex over the cone's cross-section); else infinity.
double QuadCoversCone(const Primitive& p, const Eigen::Vector3d& o, const Eigen::Vector3d* edges) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const Eigen::Vector3d r = p.origin - o;
  const double k = r.dot(p.normal);
  if (std::abs(k) < 1e-3) return kInf;  // (nearly) in the plane
  double far = 0;
  for (int i = 0; i < 4; ++i) {
    const double denom = edges[i].dot(p.normal);
    if (denom == 0) return kInf;
    const double t = k / denom;
    if (!(t > 0)) return kInf;
    const Eigen::Vector3d q = t * edges[i] - r;
    const double a = q.dot(p.u) / (p.u_len * p.u_len), b = q.dot(p.v) / (p.v_len * p.v_len);
    if (!(a > 1e-9 && a < 1 - 1e-9 && b > 1e-9 && b < 1 - 1e-9)) return kInf;
    far = std::max(far, t);
  }
  return far * (1 + 1e-9) + 1e-9;
}

}  // namespace

void World::CollectInCone(const Eigen::Vector3d& origin, const Eigen::Vector3d* planes,
                          int n_planes, std::vector<Candidate>* out) const {
  constexpr double kSlab = 1.0;  // [m]
  const size_t first = out->size();
  // Occlusion: once a quad is known to cover the whole cone within distance `occluded`,
  // nothing farther can be the nearest hit of any of its rays.
  Eigen::Vector3d edges[4];
  const bool have_edges = n_planes == 4 && ConeEdges(planes, edges);
  double occluded = std::numeric_limits<double>::infinity();
  // Long primitives (walls, pipes, trays) are cut into slabs of their box along its
  // longest axis, so that only the part inside the cone counts: its nearest slab is
  // the candidate's `near` (and none inside: culled).
  auto near_in_cone = [&](const Aabb& box) {
    int axis = 0;
    (box.max - box.min).maxCoeff(&axis);
    if (box.max[axis] - box.min[axis] <= kSlab) return DistanceToBox(box, origin);
    double best = std::numeric_limits<double>::infinity();
    Aabb stack[48];
    int top = 0;
    stack[top++] = box;
    while (top > 0) {
      const Aabb b = stack[--top];
      if (BoxOutsideCone(b, origin, planes, n_planes)) continue;
      const double d = DistanceToBox(b, origin);
      if (d >= best) continue;
      if (b.max[axis] - b.min[axis] <= kSlab || top + 2 > 48) {
        best = d;
        continue;
      }
      const double mid = 0.5 * (b.min[axis] + b.max[axis]);
      Aabb lo = b, hi = b;
      lo.max[axis] = mid;
      hi.min[axis] = mid;
      // Nearer half last (popped first).
      const bool lo_nearer = std::abs(origin[axis] - b.min[axis]) < std::abs(origin[axis] - b.max[axis]);
      stack[top++] = lo_nearer ? hi : lo;
      stack[top++] = lo_nearer ? lo : hi;
    }
    return best;
  };
  auto consider = [&](int i) {
    const Primitive& p = primitives_[i];
    if (BoxOutsideCone(p.bounds, origin, planes, n_planes)) return;
    const double near = near_in_cone(p.bounds);
    if (!(near <= occluded)) return;  // also: no slab inside the cone
    Eigen::Vector3d pts[8];
    double margin;
    const int n = HullPoints(p, pts, &margin);
    if (OutsideCone(pts, n, margin, origin, planes, n_planes)) return;
    out->push_back({near, i});
    if (have_edges && p.type == PrimitiveType::kQuad)
      occluded = std::min(occluded, QuadCoversCone(p, origin, edges));
  };
  for (int i : large_) consider(i);
  if (!nodes_.empty()) {
    int stack[64];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const Node& n = nodes_[stack[--top]];
      if (BoxOutsideCone(n.box, origin, planes, n_planes)) continue;
      if (DistanceToBox(n.box, origin) > occluded) continue;
      if (n.count > 0) {
        for (int i = n.first; i < n.first + n.count; ++i) consider(order_[i]);
      } else {
        stack[top++] = n.right;
        stack[top++] = n.left;
      }
    }
  }
  out->erase(std::remove_if(out->begin() + static_cast<std::ptrdiff_t>(first), out->end(),
                            [&](const Candidate& c) { return c.near > occluded; }),
             out->end());
  std::sort(out->begin() + static_cast<std::ptrdiff_t>(first), out->end(),
            [](const Candidate& a, const Candidate& b) {
              return a.near < b.near || (a.near == b.near && a.primitive < b.primitive);
            });
}

OriginRays::OriginRays(const World& world, const Eigen::Vector3d& origin)
    : world_(world), origin_(origin), prepared_(world.primitives_.size()) {
  for (size_t i = 0; i < prepared_.size(); ++i) {
    const Primitive& p = world.primitives_[i];
    Prepared& q = prepared_[i];
    q.type = p.type;
    switch (p.type) {
      case PrimitiveType::kQuad: {
        const Eigen::Vector3d r = p.origin - origin;
        q.a = p.normal;
        q.b = p.u / (p.u_len * p.u_len);
        q.c = p.v / (p.v_len * p.v_len);
        q.k0 = r.dot(q.a);
        q.k1 = r.dot(q.b);
        q.k2 = r.dot(q.c);
        break;
      }
      case PrimitiveType::kTriangle: {
        const Eigen::Vector3d s = origin - p.origin;
        q.a = p.v.cross(p.u);
        q.b = p.v.cross(s);
        q.c = s.cross(p.u);
        q.k0 = p.v.dot(q.c);
        q.k1 = 1e-14 * p.u_len * p.v_len;
        break;
      }
      case PrimitiveType::kCylinder: {
        const Eigen::Vector3d s = origin - p.origin;
        q.a = p.u;
        q.k0 = s.dot(p.u);
        q.b = s - q.k0 * p.u;
        q.k1 = q.b.squaredNorm() - p.radius * p.radius;
        q.k2 = p.length;
        break;
      }
      case PrimitiveType::kBox: {
        const double c = p.cos_yaw, sn = p.sin_yaw;
        const Eigen::Vector3d r = origin - p.origin;
        q.a = Eigen::Vector3d(c * r.x() + sn * r.y(), -sn * r.x() + c * r.y(), r.z());
        q.b = p.half;
        q.k0 = c;
        q.k1 = sn;
        break;
      }
    }
  }
  prepared_f_.resize(prepared_.size());
  for (size_t i = 0; i < prepared_.size(); ++i) {
    const Prepared& q = prepared_[i];
    PreparedF& f = prepared_f_[i];
    for (int k = 0; k < 3; ++k) {
      f.a[k] = static_cast<float>(q.a[k]);
      f.b[k] = static_cast<float>(q.b[k]);
      f.c[k] = static_cast<float>(q.c[k]);
    }
    f.k0 = static_cast<float>(q.k0);
    f.k1 = static_cast<float>(q.k1);
    f.k2 = static_cast<float>(q.k2);
  }
}

// IntersectPrimitive (without details) with the prepared terms.
inline bool OriginRays::Test(const Prepared& p, const Eigen::Vector3d& d, double t_min,
                             double t_max, double* t_out) const {
  switch (p.type) {
    case PrimitiveType::kQuad: {
      const double denom = d.dot(p.a);
      if (std::abs(denom) < 1e-12) return false;
      const double t = p.k0 / denom;
      if (t <= t_min || t >= t_max) return false;
      const double a = t * d.dot(p.b) - p.k1;
      if (a < 0 || a > 1) return false;
      const double b = t * d.dot(p.c) - p.k2;
      if (b < 0 || b > 1) return false;
      *t_out = t;
      return true;
    }
    case PrimitiveType::kTriangle: {
      const double det = d.dot(p.a);
      if (std::abs(det) < p.k1) return false;
      const double inv = 1.0 / det;
      const double a = d.dot(p.b) * inv;
      if (a < 0 || a > 1) return false;
      const double b = d.dot(p.c) * inv;
      if (b < 0 || a + b > 1) return false;
      const double t = p.k0 * inv;
      if (t <= t_min || t >= t_max) return false;
      *t_out = t;
      return true;
    }
    case PrimitiveType::kCylinder: {
      const double da = d.dot(p.a);
      const Eigen::Vector3d dp = d - da * p.a;
      const double A = dp.squaredNorm(), B = 2 * dp.dot(p.b), C = p.k1;
      if (A < 1e-15) return false;
      const double disc = B * B - 4 * A * C;
      if (disc < 0) return false;
      const double sq = std::sqrt(disc);
      for (double t : {(-B - sq) / (2 * A), (-B + sq) / (2 * A)}) {
        if (t <= t_min || t >= t_max) continue;
        const double h = p.k0 + t * da;
        if (h < 0 || h > p.k2) continue;
        *t_out = t;
        return true;
      }
      return false;
    }
    case PrimitiveType::kBox: {
      const double c = p.k0, s = p.k1;
      const Eigen::Vector3d& lo = p.a;
      const Eigen::Vector3d ld(c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z());
      double t0 = -1e300, t1 = 1e300;
      for (int i = 0; i < 3; ++i) {
        if (std::abs(ld[i]) < 1e-15) {
          if (std::abs(lo[i]) > p.b[i]) return false;
          continue;
        }
        const double inv = 1.0 / ld[i];
        double ta = (-p.b[i] - lo[i]) * inv, tb = (p.b[i] - lo[i]) * inv;
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
      }
      if (t0 > t1) return false;
      const double t = t0 > t_min ? t0 : t1;  // inside: the far face (a room's walls)
      if (t <= t_min || t >= t_max) return false;
      *t_out = t;
      return true;
    }
  }
  return false;
}

namespace {

// 4-wide single precision (GCC/Clang vector extensions: SSE on x86-64, NEON on arm).
typedef float V4f __attribute__((vector_size(16)));
typedef int32_t V4i __attribute__((vector_size(16)));

inline V4f Splat(float x) { return V4f{x, x, x, x}; }
inline V4f Select(V4i m, V4f a, V4f b) { return m ? a : b; }
inline V4f Min(V4f a, V4f b) { return a < b ? a : b; }
inline V4f Max(V4f a, V4f b) { return a > b ? a : b; }
inline V4f Abs(V4f a) { return a < 0 ? -a : a; }
inline V4f Sqrt(V4f a) {
  V4f r = a;
  for (int i = 0; i < 4; ++i) r[i] = std::sqrt(a[i]);
  return r;
}
inline V4f Dot(const V4f* d, const float* v) { return d[0] * v[0] + d[1] * v[1] + d[2] * v[2]; }

}  // namespace

void OriginRays::Intersect4(const Eigen::Vector3d* dirs, double t_min, double t_max,
                            const World::Candidate* candidates, int count, bool exact_t,
                            Hit* hits, bool* ok) const {
  V4f d[3];
  for (int k = 0; k < 3; ++k)
    d[k] = V4f{static_cast<float>(dirs[0][k]), static_cast<float>(dirs[1][k]),
               static_cast<float>(dirs[2][k]), static_cast<float>(dirs[3][k])};
  const V4f lo = Splat(static_cast<float>(t_min));
  const V4f zero = Splat(0.0f), one = Splat(1.0f);
  const V4f inf = Splat(std::numeric_limits<float>::infinity());
  V4f best_t = Splat(static_cast<float>(t_max));
  V4i best = V4i{-1, -1, -1, -1};
  for (int i = 0; i < count; ++i) {
    const World::Candidate& cand = candidates[i];
    const float far = std::max(std::max(best_t[0], best_t[1]), std::max(best_t[2], best_t[3]));
    if (cand.near >= far) break;  // sorted: nothing further is nearer for any ray
    const PreparedF& p = prepared_f_[cand.primitive];
    V4i m;
    V4f t;
    switch (prepared_[cand.primitive].type) {
      case PrimitiveType::kQuad: {
        t = p.k0 / Dot(d, p.a);
        const V4f a = t * Dot(d, p.b) - p.k1, b = t * Dot(d, p.c) - p.k2;
        m = (t > lo) & (t < best_t) & (a >= zero) & (a <= one) & (b >= zero) & (b <= one);
        break;
      }
      case PrimitiveType::kTriangle: {
        const V4f det = Dot(d, p.a);
        const V4f inv = one / det;
        const V4f a = Dot(d, p.b) * inv, b = Dot(d, p.c) * inv;
        t = p.k0 * inv;
        m = (Abs(det) >= Splat(p.k1)) & (a >= zero) & (a <= one) & (b >= zero) &
            (a + b <= one) & (t > lo) & (t < best_t);
        break;
      }
      case PrimitiveType::kCylinder: {
        const V4f da = Dot(d, p.a);
        const V4f dp[3] = {d[0] - da * p.a[0], d[1] - da * p.a[1], d[2] - da * p.a[2]};
        const V4f A = dp[0] * dp[0] + dp[1] * dp[1] + dp[2] * dp[2];
        const V4f B = 2.0f * Dot(dp, p.b);
        const V4f disc = B * B - 4.0f * A * p.k1;
        const V4f sq = Sqrt(Max(disc, zero));
        // Roots without cancellation: q = -(B + sign(B) sq) / 2, roots q / A and C / q.
        const V4f q = -0.5f * (B + Select(B < zero, -sq, sq));
        const V4f ra = q / A, rb = Splat(p.k1) / q;
        const V4f t1 = Min(ra, rb), t2 = Max(ra, rb);
        const V4f h1 = p.k0 + t1 * da, h2 = p.k0 + t2 * da;
        const V4i ok1 = (t1 > lo) & (t1 < best_t) & (h1 >= zero) & (h1 <= Splat(p.k2));
        const V4i ok2 = (t2 > lo) & (t2 < best_t) & (h2 >= zero) & (h2 <= Splat(p.k2));
        t = Select(ok1, t1, t2);
        m = (A >= Splat(1e-15f)) & (disc >= zero) & (ok1 | ok2);
        break;
      }
      case PrimitiveType::kBox: {
        const float c = p.k0, s = p.k1;
        const V4f ld[3] = {c * d[0] + s * d[1], c * d[1] - s * d[0], d[2]};
        V4f t0 = -inf, t1 = inf;
        for (int k = 0; k < 3; ++k) {
          const V4i flat = Abs(ld[k]) < Splat(1e-30f);
          const V4f inv = one / Select(flat, one, ld[k]);
          const V4f ta = (-p.b[k] - p.a[k]) * inv, tb = (p.b[k] - p.a[k]) * inv;
          const bool inside = std::abs(p.a[k]) <= p.b[k];
          t0 = Max(t0, Select(flat, inside ? -inf : inf, Min(ta, tb)));
          t1 = Min(t1, Select(flat, inside ? inf : -inf, Max(ta, tb)));
        }
        t = Select(t0 > lo, t0, t1);  // inside: the far face (a room's walls)
        m = (t0 <= t1) & (t > lo) & (t < best_t);
        break;
      }
      default:
        continue;
    }
    best_t = Select(m, t, best_t);
    best = m ? V4i{cand.primitive, cand.primitive, cand.primitive, cand.primitive} : best;
  }
  for (int k = 0; k < 4; ++k) {
    ok[k] = best[k] >= 0;
    if (!ok[k]) continue;
    // Surface details at the single-precision distance (so the colour does not depend
    // on exact_t), then the distance in double (kept single where the double test
    // rejects the ray, just off an edge).
    world_.Finish(best[k], origin_, dirs[k], best_t[k], &hits[k]);
    double t;
    if (exact_t && Test(prepared_[best[k]], dirs[k], t_min, t_max, &t)) hits[k].t = t;
  }
}

// ---- YAML -------------------------------------------------------------------

namespace {

class Parser {
 public:
  explicit Parser(std::string origin)
      : origin_(std::move(origin)), dir_(std::filesystem::path(origin_).parent_path()) {}
  [[noreturn]] void Fail(const YAML::Node& n, const std::string& msg) const {
    const YAML::Mark m = n.Mark();
    throw InputError(origin_, m.line >= 0 ? m.line + 1 : 0, msg);
  }
  void CheckKeys(const YAML::Node& map, const std::set<std::string>& allowed,
                 const std::string& where) const {
    if (!map.IsMap()) Fail(map, where + " must be a mapping");
    for (const auto& kv : map) {
      const std::string k = kv.first.as<std::string>();
      if (!allowed.count(k)) Fail(kv.first, "unknown key '" + k + "' in " + where);
    }
  }
  double Num(const YAML::Node& n, const std::string& key) const {
    try {
      const double v = n.as<double>();
      if (!std::isfinite(v)) Fail(n, "key '" + key + "' must be finite");
      return v;
    } catch (const YAML::Exception&) {
      Fail(n, "key '" + key + "' must be a number");
    }
  }
  Eigen::VectorXd Vec(const YAML::Node& map, const std::string& key, int size, bool required,
                      const Eigen::VectorXd& fallback = {}) const {
    const YAML::Node n = map[key];
    if (!n) {
      if (required) Fail(map, "missing key '" + key + "'");
      return fallback;
    }
    if (!n.IsSequence() || static_cast<int>(n.size()) != size)
      Fail(n, "key '" + key + "' must be a list of " + std::to_string(size) + " numbers");
    Eigen::VectorXd v(size);
    for (int i = 0; i < size; ++i) v[i] = Num(n[i], key);
    return v;
  }
  double Scalar(const YAML::Node& map, const std::string& key, bool required,
                double fallback) const {
    const YAML::Node n = map[key];
    if (!n) {
      if (required) Fail(map, "missing key '" + key + "'");
      return fallback;
    }
    return Num(n, key);
  }

  Texture ParseTexture(const YAML::Node& n, World* world) const {
    Texture t;
    if (!n) return t;
    CheckKeys(n, {"type", "scale", "color", "color2", "size", "detail", "seed", "file"}, "texture");
    if (n["type"]) {
      try {
        t.type = TextureTypeFromString(n["type"].as<std::string>());
      } catch (const InputError& e) {
        Fail(n["type"], e.message());
      }
    }
    t.scale = Scalar(n, "scale", false, t.scale);
    if (!(t.scale > 0)) Fail(n["scale"], "key 'scale' must be > 0");
    t.color = Vec(n, "color", 3, false, t.color.cast<double>()).cast<float>();
    t.color2 = Vec(n, "color2", 3, false, t.color2.cast<double>()).cast<float>();
    t.size = Vec(n, "size", 2, false, t.size);
    t.detail = Scalar(n, "detail", false, t.detail);
    const double seed = Scalar(n, "seed", false, static_cast<double>(t.seed));
    // A whole number >= 0 (fuzz finding: -3 was cast to an unsigned seed).
    if (!(seed >= 0 && seed <= 9007199254740992.0 && seed == std::floor(seed)))
      Fail(n["seed"], "key 'seed' must be a whole number >= 0");
    t.seed = static_cast<uint64_t>(seed);
    if (t.type == TextureType::kImage) {
      if (!n["file"]) Fail(n, "an image texture needs a 'file'");
      const std::string written = n["file"].as<std::string>();
      std::filesystem::path file(written);
      if (file.is_relative()) file = dir_ / file;
      t.image = LoadTextureImage(file);  // InputError names the image file
      if (world) world->asset_files.emplace_back(written, file);
    } else if (n["file"]) {
      Fail(n["file"], "key 'file' is only for texture type 'image'");
    }
    return t;
  }

  void ParsePrimitive(const YAML::Node& n, uint64_t index, World* world) const {
    if (!n.IsMap() || !n["type"]) Fail(n, "a primitive needs a 'type' (quad, box, cylinder, mesh)");
    const std::string type = n["type"].as<std::string>();
    Primitive p;
    std::vector<Primitive> triangles;  // mesh
    if (type == "mesh") {
      CheckKeys(n, {"type", "file", "transform", "texture", "repeat"}, "mesh");
      if (!n["file"]) Fail(n, "missing key 'file'");
      const std::string written = n["file"].as<std::string>();
      std::filesystem::path file(written);
      if (file.is_relative()) file = dir_ / file;
      double scale = 1;
      Eigen::Vector3d rpy = Eigen::Vector3d::Zero(), translation = Eigen::Vector3d::Zero();
      if (const YAML::Node t = n["transform"]) {
        CheckKeys(t, {"scale", "rotation_deg", "translation"}, "transform");
        scale = Scalar(t, "scale", false, 1.0);
        if (!(scale > 0)) Fail(t["scale"], "key 'scale' must be > 0");
        rpy = Vec(t, "rotation_deg", 3, false, rpy) * (kPi / 180.0);
        translation = Vec(t, "translation", 3, false, translation);
      }
      const Eigen::Matrix3d R = (Eigen::AngleAxisd(rpy[2], Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(rpy[1], Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(rpy[0], Eigen::Vector3d::UnitX()))
                                    .toRotationMatrix();
      const TriangleMesh mesh = LoadMesh(file);  // InputError names the mesh file:line
      world->asset_files.emplace_back(written, file);
      for (const Eigen::Vector3i& f : mesh.faces) {
        Primitive tri;
        tri.type = PrimitiveType::kTriangle;
        const Eigen::Vector3d p0 = translation + R * (scale * mesh.vertices[f[0]]);
        tri.origin = p0;
        tri.u = translation + R * (scale * mesh.vertices[f[1]]) - p0;
        tri.v = translation + R * (scale * mesh.vertices[f[2]]) - p0;
        if (tri.u.cross(tri.v).norm() <= 1e-14 * (tri.u.squaredNorm() + tri.v.squaredNorm()))
          continue;  // degenerate (zero-area) triangle
        triangles.push_back(tri);
      }
      if (triangles.empty()) Fail(n["file"], "mesh '" + written + "' has only degenerate faces");
    } else if (type == "quad") {
      CheckKeys(n, {"type", "origin", "u", "v", "texture", "repeat"}, "quad");
      p.type = PrimitiveType::kQuad;
      p.origin = Vec(n, "origin", 3, true);
      p.u = Vec(n, "u", 3, true);
      p.v = Vec(n, "v", 3, true);
      if (p.u.norm() <= 0 || p.v.norm() <= 0 ||
          std::abs(p.u.normalized().dot(p.v.normalized())) > 1e-6)
        Fail(n, "quad edges 'u' and 'v' must be non-zero and orthogonal");
    } else if (type == "box") {
      CheckKeys(n, {"type", "center", "size", "yaw_deg", "texture", "repeat"}, "box");
      p.type = PrimitiveType::kBox;
      p.origin = Vec(n, "center", 3, true);
      p.half = 0.5 * Vec(n, "size", 3, true);
      if (p.half.minCoeff() <= 0) Fail(n["size"], "box 'size' must be > 0");
      p.yaw_rad = Scalar(n, "yaw_deg", false, 0.0) * kPi / 180.0;
    } else if (type == "cylinder") {
      CheckKeys(n, {"type", "base", "axis", "radius", "texture", "repeat"}, "cylinder");
      p.type = PrimitiveType::kCylinder;
      p.origin = Vec(n, "base", 3, true);
      const Eigen::Vector3d axis = Vec(n, "axis", 3, true);
      p.length = axis.norm();
      if (p.length <= 0) Fail(n["axis"], "cylinder 'axis' must be non-zero");
      p.u = axis / p.length;
      p.radius = Scalar(n, "radius", true, 0);
      if (p.radius <= 0) Fail(n["radius"], "cylinder 'radius' must be > 0");
    } else {
      Fail(n["type"], "unknown primitive type '" + type + "' (quad, box, cylinder, mesh)");
    }
    if (triangles.empty()) triangles.push_back(p);
    p.texture = ParseTexture(n["texture"], world);
    if (!n["texture"] || !n["texture"]["seed"]) p.texture.seed = 1000 + index;
    int count = 1;
    Eigen::Vector3d step = Eigen::Vector3d::Zero();
    if (const YAML::Node r = n["repeat"]) {
      CheckKeys(r, {"count", "step"}, "repeat");
      const double c = Scalar(r, "count", true, 1);
      if (!(c >= 1 && c <= 100000)) Fail(r["count"], "repeat 'count' must be in 1..100000");
      count = static_cast<int>(c);
      step = Vec(r, "step", 3, true);
    }
    for (int i = 0; i < count; ++i)
      for (const Primitive& shape : triangles) {
        Primitive q = shape;
        q.texture = p.texture;
        q.origin += i * step;
        q.texture.seed = p.texture.seed * 1315423911ull + static_cast<uint64_t>(i);
        world->Add(q);
      }
  }

 private:
  std::string origin_;
  std::filesystem::path dir_;
};

}  // namespace

static World ParseWorldNode(const YAML::Node& root, const std::string& origin);

World ParseWorld(const std::string& yaml, const std::string& origin) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::ParserException& e) {
    throw InputError(origin, e.mark.line + 1, "invalid YAML: " + e.msg);
  }
  try {
    return ParseWorldNode(root, origin);
  } catch (const YAML::Exception& e) {  // e.g. a list where a name was expected
    throw InputError(origin, e.mark.line + 1, std::string("bad world YAML: ") + e.msg);
  }
}

static World ParseWorldNode(const YAML::Node& root, const std::string& origin) {
  Parser parser(origin);
  parser.CheckKeys(root, {"name", "light_direction", "ambient", "primitives"}, "world");
  World world;
  if (root["name"]) world.name = root["name"].as<std::string>();
  world.light_direction = parser.Vec(root, "light_direction", 3, false, world.light_direction);
  world.ambient = parser.Scalar(root, "ambient", false, world.ambient);
  const YAML::Node prims = root["primitives"];
  if (!prims || !prims.IsSequence() || prims.size() == 0)
    parser.Fail(root, "a world needs a non-empty list 'primitives'");
  uint64_t index = 0;
  for (const auto& n : prims) parser.ParsePrimitive(n, index++, &world);
  world.Build();
  return world;
}

World LoadWorld(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError(path.string(), 0, "world file does not exist");
  std::ifstream in(path);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return ParseWorld(text, path.string());
}

}  // namespace inspectmap::sim
