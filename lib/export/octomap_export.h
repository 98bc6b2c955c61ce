// OctoMap export: an octomap::OcTree built by inserting every keyframe's depth
// (subsampled by pixel_step, rays cut at max_range_m) as a point cloud with ray
// casting from the camera centre (OcTree::insertPointCloud), or, without depth, each
// keyframe's observed map points; written as .bt (writeBinary: maximum likelihood,
// pruned) and .ot (write: full probabilities), each to a temporary name then renamed.
// The tree is in the map's world frame.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

#include "export/export_options.h"
#include "map/map.h"
#include "util/progress.h"

namespace octomap {
class OcTree;
}

namespace inspectmap {

struct OctomapStats {
  std::string source;     // "depth" or "points"
  int64_t scans = 0;      // keyframes inserted
  int64_t endpoints = 0;  // points inserted
  int64_t leaves = 0;     // leaf nodes of the probabilistic tree (.ot)
  int64_t occupied_leaves = 0;
  int64_t free_leaves = 0;
  double occupied_volume_m3 = 0;
  double free_volume_m3 = 0;
  int64_t bt_leaves = 0;  // leaves of the maximum-likelihood, pruned tree (.bt)
};

// Builds the tree (options.octomap). Throws InputError for missing depth images.
// `progress` is told the scans inserted so far.
std::unique_ptr<octomap::OcTree> BuildOctree(const Map& map, const ExportOptions& options,
                                             OctomapStats* stats, const ProgressFn& progress = {});

// Leaf counts and volumes of a tree.
void CountOctree(const octomap::OcTree& tree, OctomapStats* stats);

// Writes `ot_path` (if not empty) from the tree as it is, then `bt_path` (if not
// empty), which turns the tree into its maximum-likelihood, pruned form.
void WriteOctree(octomap::OcTree* tree, const std::filesystem::path& bt_path,
                 const std::filesystem::path& ot_path, OctomapStats* stats);

}  // namespace inspectmap
