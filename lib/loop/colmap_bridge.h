// COLMAP as an alternative global-BA back end (issue 18): the map is exported as a
// COLMAP sparse model (export/colmap.h), Debian's `colmap bundle_adjuster` refines it
// (intrinsics held: focal length, principal point and distortion fixed, as our BA), the
// result is converted to text (`colmap model_converter`) and read back: keyframe poses
// and point positions replace the map's. COLMAP fixes the first image's pose and one
// coordinate of the second's position, so the result stays in the map's frame and scale.
// Written for inspectmap; COLMAP runs as a separate process (its library is not packaged).
#pragma once

#include <filesystem>
#include <string>

#include "map/map.h"

namespace inspectmap {

struct ColmapBaResult {
  bool ran = false;
  std::string message;  // why it did not run, or COLMAP's failure
  double seconds = 0;   // wall time of bundle_adjuster
  int images = 0, points = 0;
};

// True if `colmap` is on PATH.
bool ColmapAvailable();

// Refines `map` in place with `iterations` COLMAP BA iterations, working in `work_dir`
// (created; left for inspection). Returns ran = false with a message when colmap is
// absent; throws RuntimeError when COLMAP fails or its model cannot be read back (the
// map is then unchanged).
ColmapBaResult ColmapBundleAdjust(Map* map, const std::filesystem::path& work_dir, int iterations);

// Mean reprojection error of every observation of the map [px] (behind-camera ones
// skipped), through each keyframe's camera model.
double MapReprojectionError(const Map& map);

}  // namespace inspectmap
