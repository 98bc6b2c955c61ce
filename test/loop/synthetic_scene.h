// Synthetic keyframe maps with exact truth for the refine tests and benchmark: a camera
// circling a room (points on its walls, random ORB-like descriptors) with growing
// odometry drift; each later lap's points are duplicates of the first lap's, as a
// tracker without loop closure makes them.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <random>
#include <vector>

#include "geometry/sim3.h"
#include "map/map.h"

namespace inspectmap {

constexpr int64_t kDuplicate = 1'000'000;  // later laps' point ids: id + lap * kDuplicate


struct Scene {
  Map map;
  std::vector<SE3> truth;  // T_world_cam per keyframe
};

inline SE3 LookOutward(double theta, double radius) {
  const Eigen::Vector3d z(std::cos(theta), std::sin(theta), 0), y(0, 0, -1);
  Eigen::Matrix3d R;
  R.col(0) = y.cross(z);
  R.col(1) = y;
  R.col(2) = z;
  return SE3(Eigen::Quaterniond(R), Eigen::Vector3d(radius * std::cos(theta), radius * std::sin(theta), 1.5));
}

struct SceneOptions {
  int keyframes = 72;        // along the circle
  int per_lap = 60;          // keyframes per lap
  int points = 6000;         // on the walls
  double room_m = 12;        // side of the square room
  int max_observations = 0;  // per keyframe, about this many by point index (0: every visible point)
  // The second lap's keypoints keep their descriptors but sit at shuffled pixels (BoW
  // matches, geometry does not).
  bool aliased = false;
  // Monocular: no keypoint depths, the map's system "mono", and the odometry's scale
  // drifting by this much per keyframe (1 + scale_drift k).
  bool mono = false;
  double scale_drift = 0;
};

// `keyframes` along a circle of radius 3 m looking outward; odometry drift growing with
// the keyframe index (yaw 0.002 rad and (8, -4, 1) mm per keyframe).
inline Scene MakeSyntheticScene(const SceneOptions& so) {
  const int keyframes = so.keyframes, kPerLap = so.per_lap;
  const bool aliased = so.aliased;
  std::mt19937 rng(3);
  std::normal_distribution<double> px(0, 0.5);
  std::uniform_real_distribution<double> u01(0, 1);
  // Points on the four walls of a square room, 0..3 m high.
  std::vector<Eigen::Vector3d> world;
  std::vector<std::array<uint8_t, 32>> desc;
  const double half = so.room_m / 2;
  for (int i = 0; i < so.points; ++i) {
    const double s = so.room_m * u01(rng) - half, h = 3 * u01(rng);
    const int wall = i % 4;
    world.emplace_back(wall == 0 ? half : wall == 1 ? -half : s, wall == 2 ? half : wall == 3 ? -half : s, h);
    std::array<uint8_t, 32> d;
    for (auto& b : d) b = static_cast<uint8_t>(rng());
    desc.push_back(d);
  }
  Scene sc;
  MapCamera cam;
  cam.width = 640, cam.height = 480, cam.fx = cam.fy = 400, cam.cx = 320, cam.cy = 240;
  sc.map.cameras.push_back(cam);
  sc.map.metadata["system"] = so.mono ? "mono" : "rgbd";
  std::map<int64_t, MapPoint> points;
  for (int k = 0; k < keyframes; ++k) {
    const SE3 T = LookOutward(2 * M_PI * k / kPerLap, 3.0);
    sc.truth.push_back(T);
    // Odometry drift growing along the run: yaw and a sideways translation.
    const SE3 se3_drift =
        SE3::Exp((SE3::Tangent() << 0.008 * k, -0.004 * k, 0.001 * k, 0, 0, 0.002 * k).finished());
    const Sim3 drift(1.0 + so.scale_drift * k, se3_drift.rotation(), se3_drift.translation());
    MapKeyframe kf;
    kf.id = k;
    kf.t_ns = static_cast<int64_t>(k) * 1'000'000'000LL;
    const Sim3 drifted = drift * Sim3(T);
    kf.T_world_cam = SE3(drifted.rotation(), drifted.translation());
    std::vector<int> visible;
    for (int i = 0; i < static_cast<int>(world.size()); ++i) {
      const Eigen::Vector3d pc = T.inverse() * world[static_cast<size_t>(i)];
      if (pc.z() < 0.3) continue;
      const double u = cam.fx * pc.x() / pc.z() + cam.cx, v = cam.fy * pc.y() / pc.z() + cam.cy;
      if (u < 5 || v < 5 || u > cam.width - 5 || v > cam.height - 5) continue;
      visible.push_back(i);
    }
    if (so.max_observations > 0 && static_cast<int>(visible.size()) > so.max_observations) {
      // One in `stride` points by a hash of its index: a revisit of the same place sees the
      // same points (a plain i % stride would empty a wall: wall = i % 4).
      const int stride = (static_cast<int>(visible.size()) + so.max_observations - 1) / so.max_observations;
      std::vector<int> kept;
      for (int i : visible)
        if (((static_cast<uint32_t>(i) * 2654435761u) >> 16) % static_cast<uint32_t>(stride) == 0) kept.push_back(i);
      visible = std::move(kept);
    }
    for (int i : visible) {
      const Eigen::Vector3d pc = T.inverse() * world[static_cast<size_t>(i)];
      const double u = cam.fx * pc.x() / pc.z() + cam.cx, v = cam.fy * pc.y() / pc.z() + cam.cy;
      MapKeypoint kp;
      kp.u = static_cast<float>(u + px(rng));
      kp.v = static_cast<float>(v + px(rng));
      kp.depth_m = so.mono ? 0.0f : static_cast<float>(pc.z());
      const int64_t id = k >= kPerLap ? i + kDuplicate * (k / kPerLap) : i;
      kp.point_id = id;
      std::array<uint8_t, 32> d = desc[static_cast<size_t>(i)];
      for (int f = 0; f < 3; ++f) {
        const int bit = static_cast<int>(rng() % 256);
        d[static_cast<size_t>(bit / 8)] ^= static_cast<uint8_t>(1u << (bit % 8));
      }
      auto [it, fresh] = points.try_emplace(id);
      if (fresh) {
        it->second.id = id;
        it->second.position = drift * world[static_cast<size_t>(i)];  // seen first from here
        it->second.descriptor = desc[static_cast<size_t>(i)];
      }
      it->second.observations.push_back({kf.id, static_cast<int32_t>(kf.keypoints.size())});
      kf.keypoints.push_back(kp);
      kf.descriptors.push_back(d);
    }
    if (aliased && k >= kPerLap) {
      std::vector<std::pair<float, float>> uv;
      for (const MapKeypoint& kp : kf.keypoints) uv.emplace_back(kp.u, kp.v);
      std::shuffle(uv.begin(), uv.end(), rng);
      for (size_t j = 0; j < uv.size(); ++j) kf.keypoints[j].u = uv[j].first, kf.keypoints[j].v = uv[j].second;
    }
    sc.map.keyframes.push_back(std::move(kf));
  }
  for (auto& [id, p] : points) sc.map.points.push_back(std::move(p));
  sc.map.Validate();
  return sc;
}

}  // namespace inspectmap
