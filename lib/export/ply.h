// PLY export: coloured points, map line segments as edges, the route as a polyline.
//
// Vertices are float x y z (world frame [m]) and uchar red green blue, in this order:
// the cloud points, then two vertices per map line, then one per route position.
// `element edge` (int vertex1, int vertex2) joins each line's two vertices and
// consecutive route vertices. binary_little_endian or ascii (PlyOptions::binary).
// Written atomically.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "export/export_options.h"
#include "export/map_cloud.h"
#include "map/map.h"

namespace inspectmap {

struct PlyCounts {
  int64_t vertices = 0;
  int64_t edges = 0;
  int64_t points = 0;  // cloud vertices (the first `points` vertices)
};

PlyCounts WritePly(const std::filesystem::path& path, const std::vector<ColouredPoint>& points,
                   const std::vector<MapLine>& lines, const std::vector<Eigen::Vector3d>& route,
                   const PlyOptions& options);

}  // namespace inspectmap
