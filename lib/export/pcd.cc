#include "export/pcd.h"

#include <pcl/io/pcd_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <unistd.h>

#include "util/atomic_file.h"
#include "util/error.h"

namespace inspectmap {

int64_t WritePcd(const std::filesystem::path& path, const std::vector<ColouredPoint>& points,
                 const PcdOptions& options) {
  std::error_code ec;
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path(), ec);
  if (points.empty()) {
    // PCL refuses to write an empty cloud; an empty PCD is still a valid file.
    AtomicFileWriter out(path);
    out.stream() << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\n"
                    "FIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 1\n"
                    "WIDTH 0\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 0\nDATA ascii\n";
    out.Commit();
    return 0;
  }
  pcl::PointCloud<pcl::PointXYZRGB> cloud;
  cloud.resize(points.size());
  cloud.width = static_cast<uint32_t>(points.size());
  cloud.height = 1;
  cloud.is_dense = true;
  for (size_t i = 0; i < points.size(); ++i) {
    pcl::PointXYZRGB& q = cloud[i];
    q.x = static_cast<float>(points[i].position.x());
    q.y = static_cast<float>(points[i].position.y());
    q.z = static_cast<float>(points[i].position.z());
    q.r = points[i].rgb[0];
    q.g = points[i].rgb[1];
    q.b = points[i].rgb[2];
  }
  std::filesystem::path temp = path;
  temp += ".tmp-" + std::to_string(::getpid());
  int rc = 0;
  try {
    if (options.encoding == "binary_compressed")
      rc = pcl::io::savePCDFileBinaryCompressed(temp.string(), cloud);
    else if (options.encoding == "binary")
      rc = pcl::io::savePCDFileBinary(temp.string(), cloud);
    else
      rc = pcl::io::savePCDFileASCII(temp.string(), cloud);
  } catch (const std::exception& e) {
    std::filesystem::remove(temp, ec);
    throw RuntimeError("cannot write " + path.string() + ": PCL: " + e.what());
  }
  if (rc != 0) {
    std::filesystem::remove(temp, ec);
    throw RuntimeError("cannot write " + path.string() + ": PCL returned " + std::to_string(rc));
  }
  std::filesystem::rename(temp, path, ec);
  if (ec) {
    std::filesystem::remove(temp, ec);
    throw RuntimeError("cannot rename " + temp.string() + " to " + path.string());
  }
  return static_cast<int64_t>(points.size());
}

}  // namespace inspectmap
