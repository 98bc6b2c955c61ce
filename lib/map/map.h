// The keyframe map a tracking run produces and every export reads.
//
// A Map holds keyframes (pose, camera, the image/depth files they came from and
// their keypoints) and 3-D points (position, colour, descriptor, observations).
// Poses are T_world_cam (camera-to-world, camera frame x right, y down, z forward),
// positions in metres in the world frame. Serialised in a versioned little-endian
// binary file (`map.bin`, docs/formats.md "Map file"); reading checks the magic,
// the version and every count, and names the file and the byte offset of what is
// wrong.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "geometry/se3.h"
#include "util/time.h"

namespace inspectmap {

// Pinhole intrinsics plus the distortion of the camera model that made the images.
struct MapCamera {
  int id = 0;
  std::string model = "pinhole";  // sensors/camera.h names: pinhole | radtan | equidistant
  int width = 0, height = 0;      // [px]
  double fx = 0, fy = 0, cx = 0, cy = 0;  // [px]
  std::vector<double> distortion;         // as sensors/camera.h
};

// One keypoint of a keyframe and the map point it observes (-1: none).
struct MapKeypoint {
  float u = 0, v = 0;   // pixel (OpenCV convention, (0,0) = centre of top-left pixel)
  float depth_m = 0;    // measured depth, 0 if none [m]
  int octave = 0;       // pyramid level
  int64_t point_id = -1;
};

struct MapKeyframe {
  int64_t id = 0;
  TimeNs t_ns = 0;
  int camera_id = 0;
  SE3 T_world_cam;
  std::string image_path;  // colour image (as given by the data set; may be relative)
  std::string depth_path;  // depth image, empty if none
  double depth_scale = 5000.0;  // depth PNG units per metre
  std::vector<MapKeypoint> keypoints;
  // ORB descriptor of each keypoint (version 2; empty: none, e.g. the VIO's FAST tracks
  // or a version-1 file), for place recognition and localisation in the map.
  std::vector<std::array<uint8_t, 32>> descriptors;
  // A relative-pose constraint to an earlier keyframe (version 2; RGB-D: the dense depth
  // alignment, rgbd/dense_depth.h) that a global BA keeps; -1: none.
  int64_t constraint_reference = -1;
  SE3 reference_from_this;
  Eigen::Matrix<double, 6, 6> constraint_information = Eigen::Matrix<double, 6, 6>::Zero();  // [rho; phi]
};

struct MapObservation {
  int64_t keyframe_id = 0;
  int32_t keypoint_index = 0;  // into MapKeyframe::keypoints
};

struct MapPoint {
  int64_t id = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // world [m]
  std::array<uint8_t, 3> rgb = {128, 128, 128};
  std::array<uint8_t, 32> descriptor{};  // ORB (256 bits)
  double error_px = 0;                   // mean reprojection error of its observations
  std::vector<MapObservation> observations;
};

// A 3-D line segment (point-line systems); endpoints in the world frame [m].
struct MapLine {
  int64_t id = 0;
  Eigen::Vector3d start = Eigen::Vector3d::Zero();
  Eigen::Vector3d end = Eigen::Vector3d::Zero();
};

struct Map {
  std::vector<MapCamera> cameras;
  std::vector<MapKeyframe> keyframes;  // ordered by time
  std::vector<MapPoint> points;        // ordered by id
  std::vector<MapLine> lines;
  // Free-form provenance (e.g. "dataset" -> path, "config_hash" -> hex).
  std::map<std::string, std::string> metadata;

  const MapCamera* FindCamera(int id) const;
  const MapKeyframe* FindKeyframe(int64_t id) const;
  // Throws RuntimeError if ids repeat, observations name missing keyframes or
  // keypoints, or keyframes name missing cameras.
  void Validate() const;
};

// Current binary version written by WriteMap.
constexpr uint32_t kMapFileVersion = 2;  // 2: keypoint descriptors, keyframe constraints

// Writes atomically (temporary name, then rename). Throws RuntimeError on I/O failure.
void WriteMap(const Map& map, const std::filesystem::path& path);
// Throws InputError (file, byte offset, what) for a missing, truncated or corrupt
// file, a wrong magic or an unsupported version.
Map ReadMap(const std::filesystem::path& path);

}  // namespace inspectmap
