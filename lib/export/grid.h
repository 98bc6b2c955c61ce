// 2-D occupancy grid of the route in the ROS map_server format, projected from the
// OctoMap over a height band of the map frame (ExportOptions::up_axis):
//   cell occupied  if an occupied leaf overlaps the cell and the band,
//        free      if free leaves overlap it in the band and no occupied one does,
//        unknown   otherwise.
// Files: PGM (P5, 8 bit; occupied 0, free 254, unknown 205; first row = largest map
// y), YAML (image, resolution, origin [x, y, yaw] of the lower-left pixel corner in the
// map frame, negate 0, occupied_thresh, free_thresh, mode trinary), and a PNG (the grid
// scaled by png_scale with the route drawn over it) for a person. All atomic.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "export/export_options.h"

namespace octomap {
class OcTree;
}

namespace inspectmap {

struct OccupancyGrid {
  enum Cell : int8_t { kUnknown = -1, kFree = 0, kOccupied = 100 };
  int width = 0, height = 0;  // cells
  double resolution = 0.05;   // [m]
  Eigen::Vector2d origin =
      Eigen::Vector2d::Zero();  // map-frame x, y of cell (0, 0)'s low corner [m]
  std::vector<int8_t> cells;    // row-major, row 0 = lowest y (ROS OccupancyGrid order)

  int8_t at(int x, int y) const { return cells[static_cast<size_t>(y) * width + x]; }
  // Cell of a map-frame position; false outside.
  bool CellOf(const Eigen::Vector2d& p, int* x, int* y) const;
  int64_t Count(int8_t value) const;
};

// Projects the tree (world frame) into the map frame over [z_min_m, z_max_m]; the
// grid covers the known cells in the band and the route, plus margin_m.
OccupancyGrid ProjectOctree(const octomap::OcTree& tree, const ExportOptions& options,
                            const std::vector<Eigen::Vector3d>& route_world);

// Writes <stem>.pgm, <stem>.yaml (image: <stem>.pgm) and, if png_path is not empty,
// the PNG with the route (world frame; drawn when options.grid.draw_trajectory) and
// `more_routes` (other runs in the same frame, e.g. one localised in the map), each in
// its own colour (blue, magenta, orange, ...).
void WriteGrid(const OccupancyGrid& grid, const std::filesystem::path& pgm_path,
               const std::filesystem::path& yaml_path, const std::filesystem::path& png_path,
               const std::vector<Eigen::Vector3d>& route_world, const ExportOptions& options,
               const std::vector<std::vector<Eigen::Vector3d>>& more_routes = {});

}  // namespace inspectmap
