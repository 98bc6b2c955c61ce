#include "export/octomap_export.h"

#include <octomap/OcTree.h>

#include <unordered_map>
#include <vector>

#include "export/map_cloud.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/prefetch.h"

namespace inspectmap {

std::unique_ptr<octomap::OcTree> BuildOctree(const Map& map, const ExportOptions& options,
                                             OctomapStats* stats, const ProgressFn& progress) {
  const OctomapOptions& o = options.octomap;
  auto tree = std::make_unique<octomap::OcTree>(o.resolution_m);
  tree->setProbHit(o.prob_hit);
  tree->setProbMiss(o.prob_miss);
  OctomapStats s;
  const bool use_depth = o.source == "depth" || (o.source == "auto" && MapHasDepth(map));
  s.source = use_depth ? "depth" : "points";
  const double max_range = o.max_range_m > 0 ? o.max_range_m : -1.0;
  if (use_depth) {
    // The scans are read and back-projected on a second thread ahead of the insertion
    // (util/prefetch.h), in keyframe order: the tree is the same either way.
    DepthBackProjector projector(map, options);
    std::vector<const MapKeyframe*> with_depth;
    for (const MapKeyframe& kf : map.keyframes)
      if (!kf.depth_path.empty()) with_depth.push_back(&kf);
    OrderedPrefetch<DepthScan> scans(static_cast<int64_t>(with_depth.size()), PrefetchDepth().load(),
                                     [&](int64_t k) {
                                       return projector.Scan(*with_depth[static_cast<size_t>(k)], o.pixel_step,
                                                             o.min_depth_m, 0.0, false);
                                     });
    for (size_t k = 0; k < with_depth.size(); ++k) {
      // Every measured depth is inserted; rays longer than max_range are cut there and
      // only clear free space (insertPointCloud's maxrange).
      const DepthScan scan = scans.Next();
      octomap::Pointcloud cloud;
      cloud.reserve(scan.points.size());
      for (const Eigen::Vector3d& p : scan.points)
        cloud.push_back(static_cast<float>(p.x()), static_cast<float>(p.y()),
                        static_cast<float>(p.z()));
      const octomap::point3d origin(static_cast<float>(scan.origin.x()),
                                    static_cast<float>(scan.origin.y()),
                                    static_cast<float>(scan.origin.z()));
      tree->insertPointCloud(cloud, origin, max_range, /*lazy_eval=*/true, o.discretize);
      if (progress) progress(static_cast<int64_t>(k + 1), static_cast<int64_t>(with_depth.size()));
      ++s.scans;
      s.endpoints += static_cast<int64_t>(cloud.size());
    }
  } else {
    std::unordered_map<int64_t, octomap::Pointcloud> per_keyframe;
    for (const MapPoint& p : map.points)
      for (const MapObservation& ob : p.observations)
        per_keyframe[ob.keyframe_id].push_back(static_cast<float>(p.position.x()),
                                               static_cast<float>(p.position.y()),
                                               static_cast<float>(p.position.z()));
    for (const MapKeyframe& kf : map.keyframes) {
      const auto it = per_keyframe.find(kf.id);
      if (it == per_keyframe.end()) continue;
      const Eigen::Vector3d c = kf.T_world_cam.translation();
      tree->insertPointCloud(it->second,
                             octomap::point3d(static_cast<float>(c.x()), static_cast<float>(c.y()),
                                              static_cast<float>(c.z())),
                             max_range, /*lazy_eval=*/true, o.discretize);
      ++s.scans;
      s.endpoints += static_cast<int64_t>(it->second.size());
    }
  }
  tree->updateInnerOccupancy();
  tree->prune();
  CountOctree(*tree, &s);
  if (stats) *stats = s;
  return tree;
}

void CountOctree(const octomap::OcTree& tree, OctomapStats* s) {
  s->leaves = s->occupied_leaves = s->free_leaves = 0;
  s->occupied_volume_m3 = s->free_volume_m3 = 0;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    ++s->leaves;
    const double size = it.getSize();
    if (tree.isNodeOccupied(*it)) {
      ++s->occupied_leaves;
      s->occupied_volume_m3 += size * size * size;
    } else {
      ++s->free_leaves;
      s->free_volume_m3 += size * size * size;
    }
  }
}

void WriteOctree(octomap::OcTree* tree, const std::filesystem::path& bt_path,
                 const std::filesystem::path& ot_path, OctomapStats* stats) {
  if (!ot_path.empty()) {
    AtomicFileWriter out(ot_path, /*binary=*/true);
    if (!tree->write(out.stream()))
      throw RuntimeError("OctoMap failed to write " + ot_path.string());
    out.Commit();
  }
  if (!bt_path.empty()) {
    AtomicFileWriter out(bt_path, /*binary=*/true);
    if (!tree->writeBinary(out.stream()))
      throw RuntimeError("OctoMap failed to write " + bt_path.string());
    out.Commit();
    if (stats) stats->bt_leaves = static_cast<int64_t>(tree->getNumLeafNodes());
  }
}

}  // namespace inspectmap
