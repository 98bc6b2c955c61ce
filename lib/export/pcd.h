// PCD export through PCL: the coloured cloud as pcl::PointXYZRGB (world frame [m]),
// binary compressed by default (pcl::io::savePCDFileBinaryCompressed). PCL writes to a
// temporary name that is renamed when complete. PCL stays in the .cc.
#pragma once

#include <filesystem>
#include <vector>

#include "export/export_options.h"
#include "export/map_cloud.h"

namespace inspectmap {

// Returns the number of points written. Throws RuntimeError if PCL fails.
int64_t WritePcd(const std::filesystem::path& path, const std::vector<ColouredPoint>& points,
                 const PcdOptions& options);

}  // namespace inspectmap
