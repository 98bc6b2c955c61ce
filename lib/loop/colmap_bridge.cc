#include "loop/colmap_bridge.h"

#include <fmt/format.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

#include "export/colmap.h"
#include "export/export_options.h"
#include "export/map_cloud.h"
#include "sensors/camera.h"
#include "util/error.h"

namespace inspectmap {
namespace {

std::string Quote(const std::filesystem::path& p) { return fmt::format("'{}'", p.string()); }

void RunOrThrow(const std::string& command, const std::filesystem::path& log) {
  const int rc = std::system((command + " > " + Quote(log) + " 2>&1").c_str());
  if (rc != 0) {
    std::ifstream in(log);
    // The first line that says what went wrong (COLMAP aborts with a stack trace after it).
    std::string line, last;
    while (std::getline(in, line)) {
      if (line.empty() || line.rfind("    @", 0) == 0) continue;
      if (line.find("Assertion") != std::string::npos || line.find("Check failed") != std::string::npos ||
          line.find("rror") != std::string::npos) {
        last = line;
        break;
      }
      last = line;
    }
    throw RuntimeError(fmt::format("colmap failed (exit {}): {} (log: {})", rc, last, log.string()));
  }
}

}  // namespace

bool ColmapAvailable() { return std::system("command -v colmap > /dev/null 2>&1") == 0; }

double MapReprojectionError(const Map& map) {
  std::map<int, std::unique_ptr<CameraModel>> cams;
  for (const MapCamera& c : map.cameras) cams[c.id] = MakeMapCameraModel(c);
  std::map<int64_t, const MapKeyframe*> kfs;
  for (const MapKeyframe& k : map.keyframes) kfs[k.id] = &k;
  double sum = 0;
  int64_t n = 0;
  for (const MapPoint& p : map.points)
    for (const MapObservation& o : p.observations) {
      const MapKeyframe& k = *kfs.at(o.keyframe_id);
      Eigen::Vector2d uv;
      if (!cams.at(k.camera_id)->Project(k.T_world_cam.inverse() * p.position, &uv)) continue;
      const MapKeypoint& kp = k.keypoints[static_cast<size_t>(o.keypoint_index)];
      sum += (uv - Eigen::Vector2d(kp.u, kp.v)).norm();
      ++n;
    }
  return n ? sum / static_cast<double>(n) : 0.0;
}

ColmapBaResult ColmapBundleAdjust(Map* map, const std::filesystem::path& work_dir, int iterations) {
  ColmapBaResult out;
  if (!ColmapAvailable()) {
    out.message = "colmap not found on PATH (Debian package `colmap`): the COLMAP back end is skipped";
    return out;
  }
  std::filesystem::create_directories(work_dir);
  const auto in_dir = work_dir / "input", ba_dir = work_dir / "adjusted", txt_dir = work_dir / "adjusted_txt";
  std::filesystem::remove_all(ba_dir);
  std::filesystem::remove_all(txt_dir);
  std::filesystem::create_directories(ba_dir);
  std::filesystem::create_directories(txt_dir);
  ColmapOptions co;
  co.min_track_length = 2;  // COLMAP's BA asserts tracks of two or more
  const ColmapSummary summary = WriteColmapModel(*map, in_dir, /*binary=*/false, co);
  out.images = static_cast<int>(summary.images);
  out.points = static_cast<int>(summary.points);
  const auto t0 = std::chrono::steady_clock::now();
  RunOrThrow(fmt::format("colmap bundle_adjuster --input_path {} --output_path {} "
                         "--BundleAdjustment.max_num_iterations {} --BundleAdjustment.refine_focal_length 0 "
                         "--BundleAdjustment.refine_principal_point 0 --BundleAdjustment.refine_extra_params 0",
                         Quote(in_dir), Quote(ba_dir), iterations),
             work_dir / "bundle_adjuster.log");
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  RunOrThrow(fmt::format("colmap model_converter --input_path {} --output_path {} --output_type TXT", Quote(ba_dir),
                         Quote(txt_dir)),
             work_dir / "model_converter.log");

  // Read back: IMAGE_ID i + 1 is keyframe i, POINT3D_ID j + 1 the j-th exported point.
  Map result = *map;
  std::ifstream images(txt_dir / "images.txt");
  if (!images) throw RuntimeError((txt_dir / "images.txt").string() + ": COLMAP wrote no images.txt");
  std::string line;
  int64_t line_no = 0;
  bool expect_pose = true;
  int read_images = 0;
  while (std::getline(images, line)) {
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    if (!expect_pose) {  // the POINTS2D line
      expect_pose = true;
      continue;
    }
    expect_pose = false;
    std::istringstream s(line);
    int64_t id = 0, cam = 0;
    double qw, qx, qy, qz, tx, ty, tz;
    if (!(s >> id >> qw >> qx >> qy >> qz >> tx >> ty >> tz >> cam) || id < 1 ||
        id > static_cast<int64_t>(result.keyframes.size()))
      throw RuntimeError(fmt::format("{}:{}: cannot read the COLMAP image", (txt_dir / "images.txt").string(), line_no));
    const SE3 T_cw(Eigen::Quaterniond(qw, qx, qy, qz).normalized(), Eigen::Vector3d(tx, ty, tz));
    result.keyframes[static_cast<size_t>(id - 1)].T_world_cam = T_cw.inverse();
    ++read_images;
  }
  if (read_images != static_cast<int>(result.keyframes.size()))
    throw RuntimeError(fmt::format("COLMAP returned {} of {} images", read_images, result.keyframes.size()));
  std::vector<MapPoint*> exported;
  for (MapPoint& p : result.points)
    if (static_cast<int>(p.observations.size()) >= co.min_track_length) exported.push_back(&p);
  std::ifstream points(txt_dir / "points3D.txt");
  if (!points) throw RuntimeError((txt_dir / "points3D.txt").string() + ": COLMAP wrote no points3D.txt");
  line_no = 0;
  while (std::getline(points, line)) {
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    int64_t id = 0;
    double x, y, z;
    if (!(s >> id >> x >> y >> z) || id < 1 || id > static_cast<int64_t>(exported.size()))
      throw RuntimeError(fmt::format("{}:{}: cannot read the COLMAP point", (txt_dir / "points3D.txt").string(), line_no));
    exported[static_cast<size_t>(id - 1)]->position = Eigen::Vector3d(x, y, z);
  }
  *map = std::move(result);
  out.ran = true;
  return out;
}

}  // namespace inspectmap
