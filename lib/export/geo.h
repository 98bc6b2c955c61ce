// Geo-referenced route and map footprint: GeoJSON (RFC 7946) and KML 2.2, through
// GeographicLib::LocalCartesian (WGS84).
//
// Convention (docs/exports.md): a world point p goes to the map frame m = R p
// (MapFrameFromWorld(up_axis)), then to east-north-up at the anchor by the heading h
// (compass sense, clockwise seen from above):
//   east  =  cos(h) m.x + sin(h) m.y
//   north = -sin(h) m.x + cos(h) m.y
//   up    =  m.z
// so at heading 0 map x is east and map y north; map +y points at bearing h. Then
// LocalCartesian(lat0, lon0, h0).Reverse(east, north, up) gives latitude, longitude
// and the ellipsoidal height.
//
// Features: the route (LineString; a Point for one pose) and the footprint, the
// convex hull of the map points' horizontal (map x, y) projection (Polygon,
// counter-clockwise, closed; left out with fewer than 3 hull corners).
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <vector>

#include "export/export_options.h"

namespace inspectmap {

struct GeoPoint {
  double latitude_deg = 0;
  double longitude_deg = 0;
  double height_m = 0;  // above the WGS84 ellipsoid
};

// Converts world points with options.geo.anchor (which must be set: InputError
// otherwise) and options.up_axis.
class GeoConverter {
 public:
  explicit GeoConverter(const ExportOptions& options);
  ~GeoConverter();
  GeoConverter(const GeoConverter&) = delete;
  GeoConverter& operator=(const GeoConverter&) = delete;
  GeoPoint ToGeo(const Eigen::Vector3d& p_world) const;
  // East-north-up of a world point at the anchor [m].
  Eigen::Vector3d ToEnu(const Eigen::Vector3d& p_world) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Convex hull (Andrew's monotone chain), counter-clockwise, without repeating the first
// corner; collinear points dropped.
std::vector<Eigen::Vector2d> ConvexHull(std::vector<Eigen::Vector2d> points);

struct GeoSummary {
  int64_t route_points = 0;
  int64_t footprint_corners = 0;  // 0 = no polygon
  double route_length_m = 0;
  double footprint_area_m2 = 0;
  int64_t lines = 0;  // map line segments (GeoJSON MultiLineString "map lines")
};

// What both files carry, in world coordinates.
struct GeoFeatures {
  std::vector<Eigen::Vector3d> route;      // world [m]
  std::vector<Eigen::Vector3d> footprint;  // hull corners at the height of the map origin
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> lines;  // map line segments, world [m]
  // Other runs' routes in the same frame (export --route), written as "route 1", ... [m].
  std::vector<std::vector<Eigen::Vector3d>> more_routes;
  GeoSummary summary;
};
GeoFeatures MakeGeoFeatures(const std::vector<Eigen::Vector3d>& route_world,
                            const std::vector<Eigen::Vector3d>& map_points_world,
                            const ExportOptions& options);

void WriteGeoJson(const std::filesystem::path& path, const GeoFeatures& features,
                  const ExportOptions& options);
void WriteKml(const std::filesystem::path& path, const GeoFeatures& features,
              const ExportOptions& options);

}  // namespace inspectmap
