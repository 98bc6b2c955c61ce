#include "export/map_cloud.h"

#include <cmath>
#include <opencv2/core.hpp>
#include <unordered_set>

#include "io/image_io.h"
#include "sensors/camera.h"
#include "util/error.h"
#include "util/prefetch.h"

namespace inspectmap {

std::filesystem::path ResolveMapPath(const Map& map, const ExportOptions& options,
                                     const std::string& path) {
  const std::filesystem::path p(path);
  if (p.empty() || p.is_absolute()) return p;
  std::vector<std::filesystem::path> roots;
  if (!options.image_root.empty()) roots.emplace_back(options.image_root);
  for (const char* key : {"image_root", "dataset"}) {
    const auto it = map.metadata.find(key);
    if (it != map.metadata.end() && !it->second.empty()) roots.emplace_back(it->second);
  }
  for (const auto& d : options.search_dirs) roots.push_back(d);
  std::error_code ec;
  for (const auto& root : roots)
    if (std::filesystem::exists(root / p, ec)) return root / p;
  return p;
}

std::vector<Eigen::Vector3d> RoutePositions(const Map& map, const Trajectory* trajectory) {
  std::vector<Eigen::Vector3d> route;
  if (trajectory && !trajectory->empty()) {
    for (const TrajectoryPose& p : trajectory->poses)
      route.push_back(p.world_from_body.translation());
    return route;
  }
  for (const MapKeyframe& k : map.keyframes) route.push_back(k.T_world_cam.translation());
  return route;
}

bool MapHasDepth(const Map& map) {
  for (const MapKeyframe& k : map.keyframes)
    if (!k.depth_path.empty()) return true;
  return false;
}

std::unique_ptr<CameraModel> MakeMapCameraModel(const MapCamera& c) {
  try {
    return MakeCameraModel(CameraModelTypeFromString(c.model), c.width, c.height, c.fx, c.fy, c.cx,
                           c.cy, c.distortion);
  } catch (const InputError& e) {
    throw InputError("map camera " + std::to_string(c.id) + ": " + e.message());
  }
}

// Rays (z = 1) of the sampled pixels of one camera; rays with z <= 0 (fisheye pixels
// at >= 90 deg) are marked invalid.
struct DepthBackProjector::Rays {
  int width = 0, height = 0, step = 1;
  std::vector<Eigen::Vector3d> ray;  // (y / step) * cols + x / step
  std::vector<uint8_t> valid;
  int cols = 0, rows = 0;
};

DepthBackProjector::DepthBackProjector(const Map& map, const ExportOptions& options)
    : map_(map), options_(options) {}
DepthBackProjector::~DepthBackProjector() = default;

const DepthBackProjector::Rays& DepthBackProjector::RaysFor(const MapCamera& camera, int step) {
  auto& slot = rays_[{camera.id, step}];
  if (slot) return *slot;
  const auto model = MakeMapCameraModel(camera);
  auto r = std::make_unique<Rays>();
  r->width = camera.width;
  r->height = camera.height;
  r->step = step;
  r->cols = (camera.width + step - 1) / step;
  r->rows = (camera.height + step - 1) / step;
  r->ray.resize(static_cast<size_t>(r->cols) * r->rows);
  r->valid.resize(r->ray.size());
  for (int y = 0; y < r->rows; ++y)
    for (int x = 0; x < r->cols; ++x) {
      const Eigen::Vector3d b = model->Unproject(Eigen::Vector2d(x * step, y * step));
      const size_t i = static_cast<size_t>(y) * r->cols + x;
      r->valid[i] = b.z() > 1e-6;
      r->ray[i] = r->valid[i] ? Eigen::Vector3d(b / b.z()) : Eigen::Vector3d::Zero();
    }
  slot = std::move(r);
  return *slot;
}

DepthScan DepthBackProjector::Scan(const MapKeyframe& kf, int step, double min_depth_m,
                                   double max_depth_m, bool colour) {
  DepthScan scan;
  scan.origin = kf.T_world_cam.translation();
  if (kf.depth_path.empty()) return scan;
  const MapCamera* camera = map_.FindCamera(kf.camera_id);
  if (!camera)
    throw InputError("keyframe " + std::to_string(kf.id) + " names a missing camera " +
                     std::to_string(kf.camera_id));
  const std::filesystem::path depth_file = ResolveMapPath(map_, options_, kf.depth_path);
  if (!(kf.depth_scale > 0))
    throw InputError(depth_file.string(), 0,
                     "keyframe " + std::to_string(kf.id) + " has depth_scale <= 0");
  const cv::Mat depth = LoadDepthMetres(depth_file, kf.depth_scale);
  if (depth.cols != camera->width || depth.rows != camera->height)
    throw InputError(depth_file.string(), 0,
                     "depth image is " + std::to_string(depth.cols) + "x" +
                         std::to_string(depth.rows) + " but camera " + std::to_string(camera->id) +
                         " is " + std::to_string(camera->width) + "x" +
                         std::to_string(camera->height));
  cv::Mat bgr;
  if (colour && !kf.image_path.empty()) {
    const std::filesystem::path image_file = ResolveMapPath(map_, options_, kf.image_path);
    bgr = LoadImage(image_file, ImageLoadMode::kColor);
    if (bgr.cols != depth.cols || bgr.rows != depth.rows)
      throw InputError(image_file.string(), 0, "colour image size differs from its depth image");
  }
  const Rays& rays = RaysFor(*camera, step);
  const Eigen::Matrix3d R = kf.T_world_cam.rotation().matrix();
  const Eigen::Vector3d t = kf.T_world_cam.translation();
  for (int y = 0; y < rays.rows; ++y) {
    const float* drow = depth.ptr<float>(y * step);
    const cv::Vec3b* crow = bgr.empty() ? nullptr : bgr.ptr<cv::Vec3b>(y * step);
    for (int x = 0; x < rays.cols; ++x) {
      ++scan.sampled_pixels;
      const double z = drow[x * step];
      if (!(z > 0) || z < min_depth_m || (max_depth_m > 0 && z > max_depth_m)) continue;
      const size_t i = static_cast<size_t>(y) * rays.cols + x;
      if (!rays.valid[i]) continue;
      scan.points.push_back(R * (rays.ray[i] * z) + t);
      if (colour) {
        if (crow) {
          const cv::Vec3b c = crow[x * step];
          scan.rgb.push_back({c[2], c[1], c[0]});
        } else {
          scan.rgb.push_back({128, 128, 128});
        }
      }
    }
  }
  return scan;
}

namespace {

struct VoxelKeyHash {
  size_t operator()(const Eigen::Vector3i& k) const {
    return (static_cast<size_t>(k.x()) * 73856093u) ^ (static_cast<size_t>(k.y()) * 19349663u) ^
           (static_cast<size_t>(k.z()) * 83492791u);
  }
};
struct VoxelKeyEq {
  bool operator()(const Eigen::Vector3i& a, const Eigen::Vector3i& b) const { return a == b; }
};

}  // namespace

std::vector<ColouredPoint> CollectCloud(const Map& map, const ExportOptions& options) {
  const CloudOptions& o = options.cloud;
  std::vector<ColouredPoint> cloud;
  if (o.source == "map") {
    cloud.reserve(map.points.size());
    for (const MapPoint& p : map.points) cloud.push_back({p.position, p.rgb});
  } else {
    // Scans read and back-projected on a second thread ahead, in keyframe order.
    DepthBackProjector projector(map, options);
    OrderedPrefetch<DepthScan> scans(static_cast<int64_t>(map.keyframes.size()), PrefetchDepth().load(),
                                     [&](int64_t k) {
                                       return projector.Scan(map.keyframes[static_cast<size_t>(k)], o.depth_step,
                                                             o.min_depth_m, o.max_depth_m, true);
                                     });
    for (size_t k = 0; k < map.keyframes.size(); ++k) {
      const DepthScan scan = scans.Next();
      for (size_t i = 0; i < scan.points.size(); ++i)
        cloud.push_back({scan.points[i], scan.rgb[i]});
    }
  }
  if (o.voxel_m > 0) {
    std::unordered_set<Eigen::Vector3i, VoxelKeyHash, VoxelKeyEq> seen;
    std::vector<ColouredPoint> kept;
    for (const ColouredPoint& p : cloud) {
      const Eigen::Vector3i key = (p.position / o.voxel_m).array().floor().cast<int>();
      if (seen.insert(key).second) kept.push_back(p);
    }
    cloud.swap(kept);
  }
  return cloud;
}

}  // namespace inspectmap
