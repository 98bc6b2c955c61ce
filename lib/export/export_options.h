// Options of the map exports (`inspectmap export`, docs/exports.md): one struct per
// format, gathered in ExportOptions (the `export:` section of a config file).
//
// Frames: the map's world frame is kept as it is in PLY, PCD, COLMAP and OctoMap. The
// 2-D grid and the geo-referenced route need to know which world axis points up:
// `up_axis` "z" (gravity-aligned worlds: the map frame is the world frame) or "-y"
// (camera-started worlds, first camera's y down: map x = world x, map y = world z,
// map up = -world y). MapFrameFromWorld() gives that rotation.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "util/options.h"

namespace inspectmap {

// Which points PLY and PCD carry.
struct CloudOptions {
  // "map": the map points (position, colour); "depth": every depth_step-th pixel of
  // every keyframe depth image back-projected and coloured from its colour image.
  std::string source = "map";
  int depth_step = 8;        // pixel step in x and y for source "depth"
  double min_depth_m = 0.1;  // nearer depth pixels are skipped [m]
  double max_depth_m = 5.0;  // farther depth pixels are skipped [m]
  double voxel_m = 0.0;      // > 0: keep the first point of each voxel of this size [m]

  void Visit(OptionVisitor& v);
  void Check() const;
};

struct PlyOptions {
  bool binary = true;                                // binary_little_endian (true) or ascii (false)
  bool lines = true;                                 // map lines as two vertices and an edge each
  bool trajectory = true;                            // the route as a polyline (vertices + edges)
  std::vector<double> line_rgb = {255, 0, 0};        // colour of line vertices (0..255)
  std::vector<double> trajectory_rgb = {0, 255, 0};  // colour of route vertices (0..255)

  void Visit(OptionVisitor& v);
  void Check() const;
};

struct PcdOptions {
  // "binary_compressed" (pcl::io::savePCDFileBinaryCompressed), "binary" or "ascii".
  std::string encoding = "binary_compressed";

  void Visit(OptionVisitor& v);
  void Check() const;
};

struct ColmapOptions {
  bool text = true;    // colmap/ with cameras.txt, images.txt, points3D.txt
  bool binary = true;  // colmap_bin/ with cameras.bin, images.bin, points3D.bin
  // Points observed by fewer keyframes are left out (COLMAP needs >= 1 observation).
  int min_track_length = 1;

  void Visit(OptionVisitor& v);
  void Check() const;
};

struct OctomapOptions {
  double resolution_m = 0.05;  // leaf size [m]
  // "auto": keyframe depth when any keyframe has a depth image, else the map points;
  // "depth"; "points": each keyframe's observed map points, cast from its centre.
  std::string source = "auto";
  int pixel_step = 4;        // depth subsampling: every n-th pixel in x and y
  double min_depth_m = 0.1;  // nearer depth pixels are skipped [m]
  double max_range_m = 5.0;  // rays are cut here (free space only beyond) [m]; <= 0: none
  double prob_hit = 0.7;     // occupancy probability of an endpoint
  double prob_miss = 0.4;    // occupancy probability of a traversed cell
  bool discretize = true;    // merge endpoints in one voxel before ray casting (faster)

  void Visit(OptionVisitor& v);
  void Check() const;
};

struct GridOptions {
  double resolution_m = 0.0;  // cell size [m]; 0 = the OctoMap resolution
  // Height band in the map frame (up_axis), e.g. a ground robot's body [m].
  double z_min_m = 0.1;
  double z_max_m = 1.0;
  double occupied_thresh = 0.65;  // written to the YAML (map_server trinary)
  double free_thresh = 0.196;     // written to the YAML
  double margin_m = 0.5;          // border around the known cells and the route [m]
  int png_scale = 4;              // PNG pixels per grid cell
  bool draw_trajectory = true;    // route over the PNG

  void Visit(OptionVisitor& v);
  void Check() const;
};

struct GeoOptions {
  // Geo anchor of the map origin: latitude [deg], longitude [deg], ellipsoidal height
  // [m] and heading [deg]. Heading rotates the map clockwise seen from above: map +y
  // points at compass bearing `heading`, map +x at bearing heading + 90 (heading 0:
  // x east, y north). Required by geojson and kml.
  std::vector<double> anchor;
  // KML altitudeMode: "clampToGround" (default; heights ignored by viewers) or
  // "absolute" (KML heights are above sea level, ours above the ellipsoid).
  std::string kml_altitude_mode = "clampToGround";

  void Visit(OptionVisitor& v);
  void Check() const;
};

struct ExportOptions {
  std::string up_axis = "z";  // "z" or "-y": the world axis pointing up (grid, geo)
  // Folder that relative keyframe image/depth paths are relative to ("" = try the map's
  // metadata "image_root" and "dataset", then the caller's folders).
  std::string image_root;
  CloudOptions cloud;
  PlyOptions ply;
  PcdOptions pcd;
  ColmapOptions colmap;
  OctomapOptions octomap;
  GridOptions grid;
  GeoOptions geo;

  // Not an option (not in YAML): folders tried last for relative paths; the command
  // line adds the run folder.
  std::vector<std::filesystem::path> search_dirs;

  void Visit(OptionVisitor& v);
  void Check() const;
};

// Rotation map_from_world for `up_axis` ("z": identity; "-y": rows (1 0 0), (0 0 1),
// (0 -1 0)). Throws InputError for another name.
Eigen::Matrix3d MapFrameFromWorld(const std::string& up_axis);

// Applies "--set key=value" overrides, e.g. "octomap.resolution_m=0.1",
// "geo.anchor=[47.37, 8.54, 400, 0]": the value is YAML; the key is the dotted path.
// An unknown key or a bad value is an InputError naming the override; runs Check().
void ApplyExportOverrides(const std::vector<std::string>& overrides, ExportOptions* options);

}  // namespace inspectmap
