// Simulated worlds: textured primitives (quads, boxes, cylinders) with a BVH for
// nearest-hit ray casting, and the fast path for camera rays (all from one origin):
// cone culling of the primitives per image tile (CollectInCone) and 4-wide packet
// tests against the surviving candidates (OriginRays::Intersect4). Written by us (no
// Embree): the intersections are exact for the analytic boxes and cylinders, and the
// hits are the same as the BVH walk's (render_test.cc).
//
// World frame: z up [m], gravity -9.81 m/s^2 along z. A world is read from YAML:
//
//   name: corridor
//   light_direction: [0.3, 0.2, 1.0]   # optional; towards the light (world frame)
//   ambient: 0.55                      # optional; shading = ambient + (1-ambient)|n.l|
//   primitives:
//     - type: quad                     # a rectangle: corner + two orthogonal edges
//       origin: [x, y, z]              # [m]
//       u: [ux, uy, uz]                # edge 1 (its length is the width) [m]
//       v: [vx, vy, vz]                # edge 2 [m]
//       texture: {type: poster, scale: 1, color: [r, g, b], color2: [...],
//                 size: [w, h], detail: 0.12, seed: 4}
//                # or {type: image, file: textures/wall.png, scale: 2 (tile width [m])}
//                # (file relative to the world file)
//       repeat: {count: 10, step: [5, 0, 0]}   # optional: copies shifted by step [m]
//     - type: box                      # seen from outside, or from inside (a room)
//       center: [x, y, z]
//       size: [sx, sy, sz]             # full extents [m]
//       yaw_deg: 0                     # rotation about z
//       texture: {...}
//     - type: cylinder                 # side surface only (pipes, columns)
//       base: [x, y, z]
//       axis: [ax, ay, az]             # base -> top [m]
//       radius: 0.05                   # [m]
//       texture: {...}
//
//     - type: mesh                     # triangles from an OBJ or PLY file (sim/mesh.h)
//       file: meshes/cube.obj          # relative to the world file
//       transform: {scale: 1, rotation_deg: [roll, pitch, yaw], translation: [x, y, z]}
//                                      # optional; p_world = t + Rz Ry Rx (scale p_file)
//       texture: {...}                 # one texture for the whole mesh
//       repeat: {...}
//
// Surface coordinates for textures [m]: quad (along u, along v); box faces the two
// in-face local axes (x-y on top/bottom, x-z on +-y faces, y-z on +-x faces, measured
// from the face corner); cylinder (arc length, height along the axis); mesh triangles
// the two world axes other than the one closest to the normal (planar projection, so
// the texture runs on across neighbouring triangles).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "sim/texture.h"

namespace inspectmap::sim {

enum class PrimitiveType { kQuad, kBox, kCylinder, kTriangle };

struct Aabb {
  Eigen::Vector3d min = Eigen::Vector3d::Constant(1e300);
  Eigen::Vector3d max = Eigen::Vector3d::Constant(-1e300);
  void Extend(const Eigen::Vector3d& p) {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
  }
  void Extend(const Aabb& b) {
    min = min.cwiseMin(b.min);
    max = max.cwiseMax(b.max);
  }
};

struct Primitive {
  PrimitiveType type = PrimitiveType::kQuad;
  // Quad: origin, edge u, edge v. Box: center, half extents, yaw. Cylinder: base,
  // unit axis, length, radius. Triangle: vertex 0, edges u = p1 - p0, v = p2 - p0.
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d u = Eigen::Vector3d::UnitX();
  Eigen::Vector3d v = Eigen::Vector3d::UnitY();
  Eigen::Vector3d half = Eigen::Vector3d::Constant(0.5);
  double yaw_rad = 0;
  double length = 1;
  double radius = 0.05;
  Texture texture;
  // Filled by World::Build: world-frame bounds and cached terms of the intersection.
  Aabb bounds;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // quad: unit normal of u x v
  double u_len = 1, v_len = 1;                        // quad: edge lengths [m]
  double inv_u_len = 1, inv_v_len = 1;                // their inverses [1/m]
  double cos_yaw = 1, sin_yaw = 0;                    // box
};

// Where a ray hits the world.
struct Hit {
  double t = 0;                                      // distance along the unit ray [m]
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // unit surface normal, facing the ray
  double u = 0, v = 0;                               // surface coordinates [m]
  int primitive = -1;                                // index into World::primitives()
};

class World {
 public:
  std::string name;
  Eigen::Vector3d light_direction{0.3, 0.2, 1.0};  // towards the light (normalised by Build)
  double ambient = 0.55;                           // shading floor (0..1)
  // Mesh and texture image files of the world: the path as written in the YAML and
  // the resolved path.
  std::vector<std::pair<std::string, std::filesystem::path>> asset_files;

  // Adds a primitive (call Build() after the last one).
  void Add(const Primitive& p) { primitives_.push_back(p); }
  // Moves primitive `index` (as the world file lists them, repeats expanded) by `offset`
  // [m]: a world edit (an object moved between two runs). Call Build() afterwards.
  void Move(size_t index, const Eigen::Vector3d& offset) { primitives_.at(index).origin += offset; }
  // Computes bounds and the BVH. Must be called before Intersect().
  void Build();

  // Nearest hit of the ray origin + t * dir (dir unit) with t in (t_min, t_max).
  bool Intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double t_min,
                 double t_max, Hit* hit) const;
  // Shaded albedo at a hit (linear RGB 0..1): texture x (ambient + diffuse).
  // `cache` (optional, one per thread) only saves time.
  Eigen::Vector3f Shade(const Hit& hit, NoiseCache* cache = nullptr) const {
    const Rgb c = ShadeRgb(hit, cache);
    return {c.r, c.g, c.b};
  }
  Rgb ShadeRgb(const Hit& hit, NoiseCache* cache = nullptr) const {
    const Primitive& p = primitives_[hit.primitive];
    const float diffuse = static_cast<float>(std::abs(hit.normal.dot(light_direction)));
    const float a = static_cast<float>(ambient);
    const float k = a + (1.0f - a) * diffuse;
    const Rgb c = p.texture.Albedo(hit.u, hit.v, cache);
    return {c.r * k, c.g * k, c.b * k};
  }

  // Frustum culling for rays that share one origin (a camera's pixels). A candidate
  // is a primitive that may be the nearest hit of a ray from `origin` inside the convex
  // cone {d : planes[k] . d >= 0 for all k} (planes through the origin, inward normals,
  // unit length); `near` is a lower bound of its hit distances in the cone [m].
  struct Candidate {
    double near = 0;
    int primitive = -1;
  };
  // Appends every primitive not provably outside the cone (BVH walk with the AABB
  // test, then a per-primitive test on its corners), sorted by `near` (ties by index).
  // A long primitive's `near` is that of its nearest 1 m slab inside the cone; with four
  // planes, a quad that holds the whole cone drops every candidate beyond its farthest
  // hit. n_planes = 0: all primitives.
  void CollectInCone(const Eigen::Vector3d& origin, const Eigen::Vector3d* planes, int n_planes,
                     std::vector<Candidate>* out) const;

  const std::vector<Primitive>& primitives() const { return primitives_; }
  const Aabb& bounds() const { return bounds_; }

 private:
  struct Node {
    Aabb box;
    int left = -1, right = -1;  // children (inner node)
    int first = 0, count = 0;   // range in order_ (leaf when count > 0)
    int split_axis = 0;         // axis of the median split (children ordered along it)
  };
  friend class OriginRays;
  int BuildNode(int first, int count);
  // Nearest hit's surface details for primitive `best` at distance t (or false).
  bool Finish(int best, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double t,
              Hit* hit) const;
  std::vector<Primitive> primitives_;
  std::vector<int> order_;  // primitive indices, grouped by leaf
  std::vector<int> large_;  // primitives spanning much of the world (walls), tested first
  std::vector<Node> nodes_;
  Aabb bounds_;
};

// Many rays from one origin (a camera centre: all rays of one frame). The primitives
// are prepared relative to the origin once (the terms that do not depend on the
// direction), so a candidate test costs a few dot products and one division.
class OriginRays {
 public:
  OriginRays(const World& world, const Eigen::Vector3d& origin);
  const Eigen::Vector3d& origin() const { return origin_; }
  // World::CollectInCone from this origin.
  void CollectInCone(const Eigen::Vector3d* planes, int n_planes,
                     std::vector<World::Candidate>* out) const {
    world_.CollectInCone(origin_, planes, n_planes, out);
  }
  // World::Intersect for four rays at once (a packet of neighbouring pixels), restricted
  // to `candidates` (a CollectInCone list whose cone holds the rays, sorted by `near`):
  // the nearest primitive of each ray is found with 4-wide single-precision tests, its
  // surface details computed (in double) at that distance (relative error ~1e-7, more
  // at grazing incidence), and with `exact_t` the distance itself recomputed in double.
  // ok[i] = whether ray i hit.
  void Intersect4(const Eigen::Vector3d* dirs, double t_min, double t_max,
                  const World::Candidate* candidates, int count, bool exact_t, Hit* hits,
                  bool* ok) const;

 private:
  // Direction-independent terms. Quad: a = n, b = u/|u|^2, c = v/|v|^2, k = (r.n, r.b,
  // r.c) with r = quad origin - ray origin. Triangle: a = v x u, b = v x s, c = s x u,
  // k0 = v.c, k1 = 1e-14 |u| |v| (s = ray origin - p0). Cylinder: a = axis, b = the
  // radial part of s (s = ray origin - base), k = (s.axis, |b|^2 - r^2, length). Box: a =
  // the ray origin in the box frame, b = half extents, k = (cos, sin) of the yaw.
  struct Prepared {
    Eigen::Vector3d a, b, c;
    double k0 = 0, k1 = 0, k2 = 0;
    PrimitiveType type = PrimitiveType::kQuad;
  };
  // The same terms in single precision for the 4-wide tests.
  struct PreparedF {
    float a[3], b[3], c[3];
    float k0, k1, k2;
  };
  bool Test(const Prepared& p, const Eigen::Vector3d& d, double t_min, double t_max,
            double* t) const;
  const World& world_;
  Eigen::Vector3d origin_;
  std::vector<Prepared> prepared_;
  std::vector<PreparedF> prepared_f_;
};

// Ray-primitive intersection (nearest t in (t_min, t_max)); fills hit.t and, when
// `details`, the normal and u, v.
bool IntersectPrimitive(const Primitive& p, const Eigen::Vector3d& origin,
                        const Eigen::Vector3d& dir, double t_min, double t_max, Hit* hit,
                        bool details = true);

// Reads a world YAML file (format above). Throws InputError naming the file, the line
// and the bad key (for a bad mesh: the mesh file and its line).
World LoadWorld(const std::filesystem::path& path);
// Parses world YAML text; `origin` names it in errors, and mesh files are relative to
// its folder.
World ParseWorld(const std::string& yaml, const std::string& origin);

}  // namespace inspectmap::sim
