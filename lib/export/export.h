// One entry point for every map export (docs/exports.md): ExportMap writes the
// requested formats of a Map into a folder, each file (or COLMAP folder) atomically,
// so no partial output ever appears under its final name.
//
//   ply      map.ply          coloured points, map lines, route polyline
//   pcd      map.pcd          pcl::PointXYZRGB, binary compressed
//   colmap   colmap/          cameras.txt images.txt points3D.txt
//            colmap_bin/      cameras.bin images.bin points3D.bin
//   octomap  octomap.bt, octomap.ot
//   grid     grid.pgm, grid.yaml, grid.png   (ROS map_server; from the OctoMap)
//   geojson  route.geojson    route + footprint (needs geo.anchor)
//   kml      route.kml
// "all" selects every format (geojson and kml only when geo.anchor is set).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "export/colmap.h"
#include "export/export_options.h"
#include "export/geo.h"
#include "export/octomap_export.h"
#include "io/trajectory.h"
#include "map/map.h"

namespace inspectmap {

// The format names ExportMap accepts, in the order it writes them.
const std::vector<std::string>& ExportFormats();

// Splits "ply,pcd" (commas and/or repeated entries), lower-cases, expands "all",
// removes duplicates and checks every name: InputError listing the known ones.
std::vector<std::string> ParseExportFormats(const std::vector<std::string>& items,
                                            const ExportOptions& options);

struct ExportedFormat {
  std::string format;
  std::vector<std::filesystem::path> files;  // files or folders written
  double seconds = 0;                        // wall time (octomap includes the tree build)
  std::string summary;                       // one line, e.g. "20000 points, 3 lines"
};

struct ExportReport {
  std::vector<ExportedFormat> formats;
  int64_t cloud_points = 0;
  ColmapSummary colmap;
  OctomapStats octomap;
  int64_t grid_width = 0, grid_height = 0;
  int64_t grid_occupied = 0, grid_free = 0, grid_unknown = 0;
  GeoSummary geo;
};

// Writes `formats` (names as ExportFormats(), "all" allowed) of `map` into `out_dir`
// (created). The route is `trajectory` when given, else the keyframe positions;
// `more_routes` (other runs in the map's frame) are drawn over the grid too and widen it,
// and written as "route 1", ... in GeoJSON/KML.
// Everything is checked before the first file is written: the options, the format
// names, geo.anchor for geojson/kml, and the map (Validate). Throws InputError for bad
// input (missing depth images, ...), RuntimeError when writing fails.
// `progress` is told the depth scans inserted into the octree so far (octomap, grid).
ExportReport ExportMap(const Map& map, const std::vector<std::string>& formats,
                       const std::filesystem::path& out_dir, const ExportOptions& options,
                       const Trajectory* trajectory = nullptr,
                       const std::vector<Trajectory>& more_routes = {}, const ProgressFn& progress = {});

// A table of the formats, files, times and summaries (for the command line).
std::string FormatExportReport(const ExportReport& report);

}  // namespace inspectmap
