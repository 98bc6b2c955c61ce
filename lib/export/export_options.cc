#include "export/export_options.h"

#include <cmath>

#include "util/error.h"

namespace inspectmap {
namespace {

bool IsRgb(const std::vector<double>& c) {
  if (c.size() != 3) return false;
  for (double x : c)
    if (!(x >= 0 && x <= 255)) return false;
  return true;
}

}  // namespace

void CloudOptions::Visit(OptionVisitor& v) {
  v.Field("source", &source, "map (map points) | depth (back-projected keyframe depth)");
  v.Field("depth_step", &depth_step, "depth: every n-th pixel in x and y");
  v.Field("min_depth_m", &min_depth_m, "depth: nearer pixels skipped [m]");
  v.Field("max_depth_m", &max_depth_m, "depth: farther pixels skipped [m]");
  v.Field("voxel_m", &voxel_m, "> 0: one point per voxel of this size [m]");
}
void CloudOptions::Check() const {
  CheckOption(source == "map" || source == "depth", "cloud.source", "must be map or depth");
  CheckOption(depth_step >= 1, "cloud.depth_step", "must be >= 1");
  CheckOption(min_depth_m >= 0, "cloud.min_depth_m", "must be >= 0");
  CheckOption(max_depth_m > min_depth_m, "cloud.max_depth_m", "must be > cloud.min_depth_m");
  CheckOption(voxel_m >= 0, "cloud.voxel_m", "must be >= 0");
}

void PlyOptions::Visit(OptionVisitor& v) {
  v.Field("binary", &binary, "binary_little_endian (true) or ascii (false)");
  v.Field("lines", &lines, "map lines as vertex pairs + edges");
  v.Field("trajectory", &trajectory, "the route as a polyline");
  v.Field("line_rgb", &line_rgb, "colour of line vertices [0..255]");
  v.Field("trajectory_rgb", &trajectory_rgb, "colour of route vertices [0..255]");
}
void PlyOptions::Check() const {
  CheckOption(IsRgb(line_rgb), "ply.line_rgb", "must be 3 numbers in [0, 255]");
  CheckOption(IsRgb(trajectory_rgb), "ply.trajectory_rgb", "must be 3 numbers in [0, 255]");
}

void PcdOptions::Visit(OptionVisitor& v) {
  v.Field("encoding", &encoding, "binary_compressed | binary | ascii");
}
void PcdOptions::Check() const {
  CheckOption(encoding == "binary_compressed" || encoding == "binary" || encoding == "ascii",
              "pcd.encoding", "must be binary_compressed, binary or ascii");
}

void ColmapOptions::Visit(OptionVisitor& v) {
  v.Field("text", &text, "write colmap/ (cameras.txt, images.txt, points3D.txt)");
  v.Field("binary", &binary, "write colmap_bin/ (cameras.bin, images.bin, points3D.bin)");
  v.Field("min_track_length", &min_track_length, "points with fewer observations are left out");
}
void ColmapOptions::Check() const {
  CheckOption(text || binary, "colmap.text", "or colmap.binary must be true");
  CheckOption(min_track_length >= 1, "colmap.min_track_length", "must be >= 1");
}

void OctomapOptions::Visit(OptionVisitor& v) {
  v.Field("resolution_m", &resolution_m, "leaf size [m]");
  v.Field("source", &source, "auto | depth | points");
  v.Field("pixel_step", &pixel_step, "depth: every n-th pixel in x and y");
  v.Field("min_depth_m", &min_depth_m, "depth: nearer pixels skipped [m]");
  v.Field("max_range_m", &max_range_m, "rays cut here, free space only beyond [m]; <= 0 none");
  v.Field("prob_hit", &prob_hit, "occupancy probability of an endpoint");
  v.Field("prob_miss", &prob_miss, "occupancy probability of a traversed cell");
  v.Field("discretize", &discretize, "merge endpoints per voxel before ray casting");
}
void OctomapOptions::Check() const {
  CheckOption(resolution_m >= 0.001 && resolution_m <= 10, "octomap.resolution_m",
              "must be in [0.001, 10] m");
  CheckOption(source == "auto" || source == "depth" || source == "points", "octomap.source",
              "must be auto, depth or points");
  CheckOption(pixel_step >= 1, "octomap.pixel_step", "must be >= 1");
  CheckOption(min_depth_m >= 0, "octomap.min_depth_m", "must be >= 0");
  CheckOption(prob_hit > 0.5 && prob_hit < 1, "octomap.prob_hit", "must be in (0.5, 1)");
  CheckOption(prob_miss > 0 && prob_miss < 0.5, "octomap.prob_miss", "must be in (0, 0.5)");
}

void GridOptions::Visit(OptionVisitor& v) {
  v.Field("resolution_m", &resolution_m, "cell size [m]; 0 = the OctoMap resolution");
  v.Field("z_min_m", &z_min_m, "height band bottom, map frame (up_axis) [m]");
  v.Field("z_max_m", &z_max_m, "height band top, map frame (up_axis) [m]");
  v.Field("occupied_thresh", &occupied_thresh, "map_server occupied_thresh (YAML)");
  v.Field("free_thresh", &free_thresh, "map_server free_thresh (YAML)");
  v.Field("margin_m", &margin_m, "border around known cells and the route [m]");
  v.Field("png_scale", &png_scale, "PNG pixels per cell");
  v.Field("draw_trajectory", &draw_trajectory, "draw the route over the PNG");
}
void GridOptions::Check() const {
  CheckOption(resolution_m == 0 || (resolution_m >= 0.001 && resolution_m <= 10),
              "grid.resolution_m", "must be 0 or in [0.001, 10] m");
  CheckOption(z_max_m > z_min_m, "grid.z_max_m", "must be > grid.z_min_m");
  CheckOption(free_thresh >= 0 && free_thresh < occupied_thresh && occupied_thresh <= 1,
              "grid.free_thresh", "must satisfy 0 <= free_thresh < occupied_thresh <= 1");
  CheckOption(margin_m >= 0, "grid.margin_m", "must be >= 0");
  CheckOption(png_scale >= 1 && png_scale <= 32, "grid.png_scale", "must be in [1, 32]");
}

void GeoOptions::Visit(OptionVisitor& v) {
  v.Field("anchor", &anchor,
          "[latitude_deg, longitude_deg, height_m, heading_deg] of the map origin");
  v.Field("kml_altitude_mode", &kml_altitude_mode, "clampToGround | absolute");
}
void GeoOptions::Check() const {
  CheckOption(anchor.empty() || anchor.size() == 4, "geo.anchor",
              "must be empty or [latitude_deg, longitude_deg, height_m, heading_deg]");
  if (anchor.size() == 4) {
    CheckOption(std::abs(anchor[0]) <= 90, "geo.anchor", "latitude must be in [-90, 90] deg");
    CheckOption(std::abs(anchor[1]) <= 360, "geo.anchor", "longitude must be in [-360, 360] deg");
    CheckOption(std::abs(anchor[3]) <= 360, "geo.anchor", "heading must be in [-360, 360] deg");
  }
  CheckOption(kml_altitude_mode == "clampToGround" || kml_altitude_mode == "absolute",
              "geo.kml_altitude_mode", "must be clampToGround or absolute");
}

void ExportOptions::Visit(OptionVisitor& v) {
  v.Field("up_axis", &up_axis, "world axis pointing up: z | -y");
  v.Field("image_root", &image_root, "folder relative image/depth paths start from");
  v.Section("cloud", &cloud);
  v.Section("ply", &ply);
  v.Section("pcd", &pcd);
  v.Section("colmap", &colmap);
  v.Section("octomap", &octomap);
  v.Section("grid", &grid);
  v.Section("geo", &geo);
}

void ExportOptions::Check() const {
  CheckOption(up_axis == "z" || up_axis == "-y", "up_axis", "must be z or -y");
  cloud.Check();
  ply.Check();
  pcd.Check();
  colmap.Check();
  octomap.Check();
  grid.Check();
  geo.Check();
}

Eigen::Matrix3d MapFrameFromWorld(const std::string& up_axis) {
  if (up_axis == "z") return Eigen::Matrix3d::Identity();
  if (up_axis == "-y") {
    Eigen::Matrix3d r;
    r << 1, 0, 0, 0, 0, 1, 0, -1, 0;
    return r;
  }
  throw InputError("unknown up_axis '" + up_axis + "' (expected z or -y)");
}

void ApplyExportOverrides(const std::vector<std::string>& overrides, ExportOptions* options) {
  // One at a time, so an error names the override it comes from; checked once at the
  // end, so overrides that only make sense together (z_min_m and z_max_m) work.
  for (const std::string& kv : overrides) {
    const auto reader = YamlOptionReader::FromString(OverridesToYaml({kv}), "--set " + kv);
    options->Visit(*reader);
    reader->Finish();
  }
  options->Check();
}

}  // namespace inspectmap
