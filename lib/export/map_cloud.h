// What the exporters share: resolving the keyframes' image/depth paths, the route,
// back-projecting keyframe depth into the world frame, and the coloured point cloud
// that PLY and PCD carry. Eigen only; OpenCV stays in the .cc.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "export/export_options.h"
#include "io/trajectory.h"
#include "map/map.h"

namespace inspectmap {

class CameraModel;

struct ColouredPoint {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // world [m]
  std::array<uint8_t, 3> rgb = {128, 128, 128};
};

// A keyframe path as stored in the map, resolved: absolute paths as they are;
// relative ones against options.image_root, the map's metadata "image_root" and
// "dataset", then options.search_dirs, the first under which the file exists
// (else the path as given, so the error names it).
std::filesystem::path ResolveMapPath(const Map& map, const ExportOptions& options,
                                     const std::string& path);

// The route: the trajectory's positions when given and non-empty, else the keyframe
// camera centres in time order. World frame [m].
std::vector<Eigen::Vector3d> RoutePositions(const Map& map, const Trajectory* trajectory);

// One keyframe's depth, back-projected through its camera model.
struct DepthScan {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  // camera centre, world [m]
  std::vector<Eigen::Vector3d> points;               // world [m]
  std::vector<std::array<uint8_t, 3>> rgb;           // per point, when colour was asked
  int64_t sampled_pixels = 0;                        // pixels looked at
};

// Back-projects keyframe depth images (z along the optical axis, PNG units /
// depth_scale) with the rays of each camera cached per pixel step.
class DepthBackProjector {
 public:
  DepthBackProjector(const Map& map, const ExportOptions& options);
  ~DepthBackProjector();
  // Every step-th pixel (x, y multiples of step) with min_depth <= z <= max_depth
  // (max_depth <= 0: no limit). `colour` also loads the colour image (grey 128 when
  // the keyframe has none). Throws InputError naming a missing or bad image. Not
  // thread-safe (the ray cache): one thread scans at a time.
  DepthScan Scan(const MapKeyframe& keyframe, int step, double min_depth_m, double max_depth_m,
                 bool colour);

 private:
  struct Rays;
  const Rays& RaysFor(const MapCamera& camera, int step);
  const Map& map_;
  const ExportOptions& options_;
  std::map<std::pair<int, int>, std::unique_ptr<Rays>> rays_;
};

// True if any keyframe lists a depth image.
bool MapHasDepth(const Map& map);

// The points PLY and PCD carry (options.cloud): the map points, or the back-projected
// keyframe depth, optionally thinned to one point per voxel.
std::vector<ColouredPoint> CollectCloud(const Map& map, const ExportOptions& options);

// A camera model for a map camera (sensors/camera.h). Throws InputError naming the
// camera for bad parameters.
std::unique_ptr<CameraModel> MakeMapCameraModel(const MapCamera& camera);

}  // namespace inspectmap
