#include "export/export.h"

#include <octomap/OcTree.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <future>
#include <memory>
#include <utility>
#include <sstream>

#include "export/grid.h"
#include "export/map_cloud.h"
#include "export/pcd.h"
#include "export/ply.h"
#include "util/atomic_file.h"
#include "util/error.h"

namespace inspectmap {

const std::vector<std::string>& ExportFormats() {
  static const std::vector<std::string> formats = {"ply",  "lines",   "pcd", "colmap", "octomap",
                                                   "grid", "geojson", "kml"};
  return formats;
}

std::vector<std::string> ParseExportFormats(const std::vector<std::string>& items,
                                            const ExportOptions& options) {
  std::vector<std::string> wanted;
  for (const std::string& item : items) {
    std::stringstream ss(item);
    std::string name;
    while (std::getline(ss, name, ',')) {
      name.erase(0, name.find_first_not_of(" \t"));
      name.erase(name.find_last_not_of(" \t") + 1);
      if (name.empty()) continue;
      for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      if (name == "all") {
        for (const std::string& f : ExportFormats())
          if ((f != "geojson" && f != "kml") || options.geo.anchor.size() == 4) wanted.push_back(f);
        continue;
      }
      if (std::find(ExportFormats().begin(), ExportFormats().end(), name) ==
          ExportFormats().end()) {
        std::string known;
        for (const std::string& f : ExportFormats()) known += (known.empty() ? "" : ", ") + f;
        throw InputError("unknown export format '" + name + "' (known: " + known + ", all)");
      }
      wanted.push_back(name);
    }
  }
  if (wanted.empty())
    throw InputError(
        "no export format given (known: ply, lines, pcd, colmap, octomap, grid, geojson, kml, all)");
  // Canonical order, no duplicates.
  std::vector<std::string> out;
  for (const std::string& f : ExportFormats())
    if (std::find(wanted.begin(), wanted.end(), f) != wanted.end()) out.push_back(f);
  return out;
}

namespace {

using Clock = std::chrono::steady_clock;
double Since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string Fmt(const char* format, auto... args) {
  char buf[512];
  std::snprintf(buf, sizeof(buf), format, args...);
  return buf;
}

}  // namespace

ExportReport ExportMap(const Map& map, const std::vector<std::string>& formats_in,
                       const std::filesystem::path& out_dir, const ExportOptions& options,
                       const Trajectory* trajectory, const std::vector<Trajectory>& more_routes,
                       const ProgressFn& progress) {
  options.Check();
  const std::vector<std::string> formats = ParseExportFormats(formats_in, options);
  auto wants = [&](const char* f) {
    return std::find(formats.begin(), formats.end(), f) != formats.end();
  };
  if ((wants("geojson") || wants("kml")) && options.geo.anchor.size() != 4)
    throw InputError(
        "option 'geo.anchor' must be set for geojson/kml: [latitude_deg, longitude_deg, "
        "height_m, heading_deg] of the map origin (e.g. --set geo.anchor=[47.3769,8.5417,408,0])");
  map.Validate();
  if (wants("colmap")) (void)SummariseColmapModel(map, options.colmap);  // camera models, names

  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) throw RuntimeError("cannot create " + out_dir.string() + ": " + ec.message());

  ExportReport report;
  const std::vector<Eigen::Vector3d> route = RoutePositions(map, trajectory);
  // The octree (OctoMap insertion, the slowest export) is built on its own thread while
  // the other formats are written: the two share nothing but the read-only map, and
  // the formats are reported in their fixed order whatever finishes first.
  OctomapStats octomap_stats;
  std::future<std::pair<std::unique_ptr<octomap::OcTree>, double>> octree;
  if (wants("octomap") || wants("grid"))
    octree = std::async(std::launch::async, [&] {
      const auto t0 = Clock::now();
      std::unique_ptr<octomap::OcTree> tree = BuildOctree(map, options, &octomap_stats, progress);
      return std::make_pair(std::move(tree), Since(t0));
    });
  std::vector<ColouredPoint> cloud;
  double cloud_s = 0;
  if (wants("ply") || wants("pcd")) {
    const auto t0 = Clock::now();
    cloud = CollectCloud(map, options);
    cloud_s = Since(t0);
    report.cloud_points = static_cast<int64_t>(cloud.size());
  }
  if (wants("ply")) {
    const auto t0 = Clock::now();
    const auto path = out_dir / "map.ply";
    const PlyCounts c = WritePly(path, cloud, map.lines, route, options.ply);
    report.formats.push_back({"ply",
                              {path},
                              Since(t0) + cloud_s,
                              Fmt("%lld vertices (%lld points), %lld edges", (long long)c.vertices,
                                  (long long)c.points, (long long)c.edges)});
  }
  if (wants("lines")) {
    // The line map alone: PLY edges and OBJ "l" elements (MeshLab, CloudCompare, Blender).
    const auto t0 = Clock::now();
    const auto ply_path = out_dir / "lines.ply", obj_path = out_dir / "lines.obj";
    PlyOptions lo = options.ply;
    lo.lines = true;
    lo.trajectory = false;
    const PlyCounts c = WritePly(ply_path, {}, map.lines, {}, lo);
    std::ostringstream obj;
    obj << "# inspectmap line map: " << map.lines.size() << " segments (world frame, metres)\n";
    char buf[128];
    for (const MapLine& l : map.lines) {
      std::snprintf(buf, sizeof(buf), "v %.6f %.6f %.6f\nv %.6f %.6f %.6f\n", l.start.x(), l.start.y(), l.start.z(),
                    l.end.x(), l.end.y(), l.end.z());
      obj << buf;
    }
    for (size_t k = 0; k < map.lines.size(); ++k) obj << "l " << 2 * k + 1 << " " << 2 * k + 2 << "\n";
    WriteFileAtomic(obj_path, obj.str());
    report.formats.push_back({"lines",
                              {ply_path, obj_path},
                              Since(t0),
                              Fmt("%lld line segments", (long long)c.edges)});
  }
  if (wants("pcd")) {
    const auto t0 = Clock::now();
    const auto path = out_dir / "map.pcd";
    const int64_t n = WritePcd(path, cloud, options.pcd);
    report.formats.push_back({"pcd",
                              {path},
                              Since(t0) + cloud_s,
                              Fmt("%lld points (%s)", (long long)n, options.pcd.encoding.c_str())});
  }
  if (wants("colmap")) {
    const auto t0 = Clock::now();
    ExportedFormat f{"colmap", {}, 0, ""};
    if (options.colmap.text) {
      report.colmap = WriteColmapModel(map, out_dir / "colmap", false, options.colmap);
      f.files.push_back(out_dir / "colmap");
    }
    if (options.colmap.binary) {
      report.colmap = WriteColmapModel(map, out_dir / "colmap_bin", true, options.colmap);
      f.files.push_back(out_dir / "colmap_bin");
    }
    const ColmapSummary& s = report.colmap;
    f.summary = Fmt("%lld cameras, %lld images, %lld points, %lld observations, track %.3f",
                    (long long)s.cameras, (long long)s.images, (long long)s.points,
                    (long long)s.observations, s.mean_track_length);
    f.seconds = Since(t0);
    report.formats.push_back(f);
  }
  if (wants("octomap") || wants("grid")) {
    auto [tree, build_s] = octree.get();  // rethrows the build's error
    report.octomap = octomap_stats;
    if (wants("grid")) {
      const auto t1 = Clock::now();
      std::vector<std::vector<Eigen::Vector3d>> more;
      std::vector<Eigen::Vector3d> all = route;
      for (const Trajectory& t : more_routes) {
        more.emplace_back();
        for (const TrajectoryPose& p : t.poses) more.back().push_back(p.world_from_body.translation());
        all.insert(all.end(), more.back().begin(), more.back().end());
      }
      const OccupancyGrid grid = ProjectOctree(*tree, options, all);
      WriteGrid(grid, out_dir / "grid.pgm", out_dir / "grid.yaml", out_dir / "grid.png", route,
                options, more);
      report.grid_width = grid.width;
      report.grid_height = grid.height;
      report.grid_occupied = grid.Count(OccupancyGrid::kOccupied);
      report.grid_free = grid.Count(OccupancyGrid::kFree);
      report.grid_unknown = grid.Count(OccupancyGrid::kUnknown);
      report.formats.push_back(
          {"grid",
           {out_dir / "grid.pgm", out_dir / "grid.yaml", out_dir / "grid.png"},
           Since(t1) + (wants("octomap") ? 0.0 : build_s),
           Fmt("%dx%d cells of %.3f m: %lld occupied, %lld free, %lld unknown", grid.width,
               grid.height, grid.resolution, (long long)report.grid_occupied,
               (long long)report.grid_free, (long long)report.grid_unknown)});
    }
    if (wants("octomap")) {
      const auto t1 = Clock::now();
      WriteOctree(tree.get(), out_dir / "octomap.bt", out_dir / "octomap.ot", &report.octomap);
      const OctomapStats& s = report.octomap;
      report.formats.push_back(
          {"octomap",
           {out_dir / "octomap.bt", out_dir / "octomap.ot"},
           Since(t1) + build_s,
           Fmt("%lld scans (%s), %lld leaves, %lld occupied (%.3f m^3), resolution %.3f m",
               (long long)s.scans, s.source.c_str(), (long long)s.leaves,
               (long long)s.occupied_leaves, s.occupied_volume_m3, options.octomap.resolution_m)});
    }
  }
  if (wants("geojson") || wants("kml")) {
    const auto t0 = Clock::now();
    std::vector<Eigen::Vector3d> points;
    points.reserve(map.points.size());
    for (const MapPoint& p : map.points) points.push_back(p.position);
    GeoFeatures features = MakeGeoFeatures(route, points, options);
    for (const Trajectory& t : more_routes) {
      features.more_routes.emplace_back();
      for (const TrajectoryPose& p : t.poses) features.more_routes.back().push_back(p.world_from_body.translation());
    }
    for (const MapLine& l : map.lines) features.lines.emplace_back(l.start, l.end);
    features.summary.lines = static_cast<int64_t>(features.lines.size());
    report.geo = features.summary;
    const double prep_s = Since(t0);
    const std::string summary =
        Fmt("route %lld poses (%.1f m), footprint %lld corners (%.1f m^2)%s",
            (long long)features.summary.route_points, features.summary.route_length_m,
            (long long)features.summary.footprint_corners, features.summary.footprint_area_m2,
            features.lines.empty() ? "" : Fmt(", %lld lines (GeoJSON)", (long long)features.summary.lines).c_str());
    if (wants("geojson")) {
      const auto t1 = Clock::now();
      WriteGeoJson(out_dir / "route.geojson", features, options);
      report.formats.push_back(
          {"geojson", {out_dir / "route.geojson"}, Since(t1) + prep_s, summary});
    }
    if (wants("kml")) {
      const auto t1 = Clock::now();
      WriteKml(out_dir / "route.kml", features, options);
      report.formats.push_back({"kml", {out_dir / "route.kml"}, Since(t1) + prep_s, summary});
    }
  }
  return report;
}

std::string FormatExportReport(const ExportReport& report) {
  std::ostringstream out;
  for (const ExportedFormat& f : report.formats) {
    std::string files;
    for (const auto& p : f.files) files += (files.empty() ? "" : " ") + p.filename().string();
    out << Fmt("  %-8s %8.3f s  %-34s %s\n", f.format.c_str(), f.seconds, files.c_str(),
               f.summary.c_str());
  }
  return out.str();
}

}  // namespace inspectmap
