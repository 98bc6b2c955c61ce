#include "export/geo.h"

#include <GeographicLib/LocalCartesian.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

#include "util/atomic_file.h"
#include "util/error.h"

namespace inspectmap {

struct GeoConverter::Impl {
  GeographicLib::LocalCartesian enu;
  Eigen::Matrix3d map_from_world;
  double cos_h = 1, sin_h = 0;
};

GeoConverter::GeoConverter(const ExportOptions& options) : impl_(std::make_unique<Impl>()) {
  const std::vector<double>& a = options.geo.anchor;
  if (a.size() != 4) {
    throw InputError(
        "option 'geo.anchor' must be set for geojson/kml: [latitude_deg, longitude_deg, "
        "height_m, heading_deg] of the map origin (e.g. --set geo.anchor=[47.3769,8.5417,408,0])");
  }
  impl_->enu.Reset(a[0], a[1], a[2]);
  impl_->map_from_world = MapFrameFromWorld(options.up_axis);
  const double h = a[3] * M_PI / 180.0;
  impl_->cos_h = std::cos(h);
  impl_->sin_h = std::sin(h);
}

GeoConverter::~GeoConverter() = default;

Eigen::Vector3d GeoConverter::ToEnu(const Eigen::Vector3d& p_world) const {
  const Eigen::Vector3d m = impl_->map_from_world * p_world;
  return {impl_->cos_h * m.x() + impl_->sin_h * m.y(), -impl_->sin_h * m.x() + impl_->cos_h * m.y(),
          m.z()};
}

GeoPoint GeoConverter::ToGeo(const Eigen::Vector3d& p_world) const {
  const Eigen::Vector3d e = ToEnu(p_world);
  GeoPoint g;
  impl_->enu.Reverse(e.x(), e.y(), e.z(), g.latitude_deg, g.longitude_deg, g.height_m);
  return g;
}

std::vector<Eigen::Vector2d> ConvexHull(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3) return p;
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<Eigen::Vector2d> h(2 * p.size());
  size_t k = 0;
  for (size_t i = 0; i < p.size(); ++i) {  // lower hull
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (size_t i = p.size() - 1, t = k + 1; i-- > 0;) {  // upper hull
    while (k >= t && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  h.resize(k - 1);
  return h;
}

GeoFeatures MakeGeoFeatures(const std::vector<Eigen::Vector3d>& route_world,
                            const std::vector<Eigen::Vector3d>& map_points_world,
                            const ExportOptions& options) {
  GeoFeatures f;
  f.route = route_world;
  f.summary.route_points = static_cast<int64_t>(route_world.size());
  for (size_t i = 1; i < route_world.size(); ++i)
    f.summary.route_length_m += (route_world[i] - route_world[i - 1]).norm();
  const Eigen::Matrix3d R = MapFrameFromWorld(options.up_axis);
  std::vector<Eigen::Vector2d> flat;
  flat.reserve(map_points_world.size());
  for (const Eigen::Vector3d& p : map_points_world) flat.push_back((R * p).head<2>());
  const std::vector<Eigen::Vector2d> hull = ConvexHull(std::move(flat));
  if (hull.size() >= 3) {
    for (const Eigen::Vector2d& q : hull)
      f.footprint.push_back(R.transpose() * Eigen::Vector3d(q.x(), q.y(), 0.0));
    double area = 0;
    for (size_t i = 0; i < hull.size(); ++i) {
      const Eigen::Vector2d& a = hull[i];
      const Eigen::Vector2d& b = hull[(i + 1) % hull.size()];
      area += a.x() * b.y() - b.x() * a.y();
    }
    f.summary.footprint_area_m2 = 0.5 * area;
    f.summary.footprint_corners = static_cast<int64_t>(hull.size());
  }
  return f;
}

namespace {

nlohmann::json Position(const GeoPoint& g) {
  // RFC 7946: [longitude, latitude, height], at full double precision.
  return nlohmann::json::array({g.longitude_deg, g.latitude_deg, g.height_m});
}

}  // namespace

void WriteGeoJson(const std::filesystem::path& path, const GeoFeatures& f,
                  const ExportOptions& options) {
  const GeoConverter geo(options);
  nlohmann::json features = nlohmann::json::array();
  if (!f.route.empty()) {
    nlohmann::json coords = nlohmann::json::array();
    for (const Eigen::Vector3d& p : f.route) coords.push_back(Position(geo.ToGeo(p)));
    nlohmann::json geometry = f.route.size() == 1
                                  ? nlohmann::json{{"type", "Point"}, {"coordinates", coords[0]}}
                                  : nlohmann::json{{"type", "LineString"}, {"coordinates", coords}};
    features.push_back({{"type", "Feature"},
                        {"properties",
                         {{"name", "route"},
                          {"poses", f.summary.route_points},
                          {"length_m", f.summary.route_length_m}}},
                        {"geometry", geometry}});
  }
  for (size_t r = 0; r < f.more_routes.size(); ++r) {
    if (f.more_routes[r].size() < 2) continue;
    nlohmann::json coords = nlohmann::json::array();
    double length = 0;
    for (size_t i = 0; i < f.more_routes[r].size(); ++i) {
      coords.push_back(Position(geo.ToGeo(f.more_routes[r][i])));
      if (i > 0) length += (f.more_routes[r][i] - f.more_routes[r][i - 1]).norm();
    }
    features.push_back({{"type", "Feature"},
                        {"properties",
                         {{"name", "route " + std::to_string(r + 1)},
                          {"poses", f.more_routes[r].size()},
                          {"length_m", length}}},
                        {"geometry", {{"type", "LineString"}, {"coordinates", coords}}}});
  }
  if (!f.footprint.empty()) {
    nlohmann::json ring = nlohmann::json::array();
    for (const Eigen::Vector3d& p : f.footprint) ring.push_back(Position(geo.ToGeo(p)));
    ring.push_back(ring[0]);  // closed
    features.push_back({{"type", "Feature"},
                        {"properties",
                         {{"name", "map footprint"},
                          {"area_m2", f.summary.footprint_area_m2},
                          {"corners", f.summary.footprint_corners}}},
                        {"geometry", {{"type", "Polygon"}, {"coordinates", {ring}}}}});
  }
  if (!f.lines.empty()) {
    // The line map (point-line systems): one MultiLineString of two-point LineStrings.
    nlohmann::json strings = nlohmann::json::array();
    for (const auto& [a, b] : f.lines) strings.push_back({Position(geo.ToGeo(a)), Position(geo.ToGeo(b))});
    features.push_back({{"type", "Feature"},
                        {"properties", {{"name", "map lines"}, {"segments", f.lines.size()}}},
                        {"geometry", {{"type", "MultiLineString"}, {"coordinates", strings}}}});
  }
  const std::vector<double>& a = options.geo.anchor;
  nlohmann::json doc = {{"type", "FeatureCollection"},
                        {"properties",
                         {{"generator", "inspectmap export"},
                          {"anchor",
                           {{"latitude_deg", a[0]},
                            {"longitude_deg", a[1]},
                            {"height_m", a[2]},
                            {"heading_deg", a[3]}}},
                          {"up_axis", options.up_axis}}},
                        {"features", features}};
  WriteFileAtomic(path, doc.dump(1) + "\n");
}

namespace {

std::string KmlCoordinates(const GeoConverter& geo, const std::vector<Eigen::Vector3d>& pts,
                           bool close) {
  std::string out;
  char buf[96];
  for (size_t i = 0; i < pts.size() + (close ? 1 : 0); ++i) {
    const GeoPoint g = geo.ToGeo(pts[i % pts.size()]);
    std::snprintf(buf, sizeof(buf), "%s%.10f,%.10f,%.4f", i ? " " : "", g.longitude_deg,
                  g.latitude_deg, g.height_m);
    out += buf;
  }
  return out;
}

}  // namespace

void WriteKml(const std::filesystem::path& path, const GeoFeatures& f,
              const ExportOptions& options) {
  const GeoConverter geo(options);
  const std::string& mode = options.geo.kml_altitude_mode;
  std::ostringstream k;
  k << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
       "<kml xmlns=\"http://www.opengis.net/kml/2.2\">\n<Document>\n"
       "  <name>inspectmap route</name>\n"
       "  <Style "
       "id=\"route\"><LineStyle><color>ff0000ff</color><width>3</width></LineStyle></Style>\n"
       "  <Style id=\"footprint\"><LineStyle><color>ffff8800</color><width>2</width></LineStyle>"
       "<PolyStyle><color>40ff8800</color></PolyStyle></Style>\n";
  if (!f.route.empty()) {
    k << "  <Placemark>\n    <name>route</name>\n    <description>" << f.summary.route_points
      << " poses, " << f.summary.route_length_m << " m</description>\n"
      << "    <styleUrl>#route</styleUrl>\n";
    if (f.route.size() == 1)
      k << "    <Point><altitudeMode>" << mode << "</altitudeMode><coordinates>"
        << KmlCoordinates(geo, f.route, false) << "</coordinates></Point>\n";
    else
      k << "    <LineString><tessellate>1</tessellate><altitudeMode>" << mode
        << "</altitudeMode><coordinates>" << KmlCoordinates(geo, f.route, false)
        << "</coordinates></LineString>\n";
    k << "  </Placemark>\n";
  }
  for (size_t r = 0; r < f.more_routes.size(); ++r) {
    if (f.more_routes[r].size() < 2) continue;
    k << "  <Placemark>\n    <name>route " << r + 1 << "</name>\n    <styleUrl>#route</styleUrl>\n"
      << "    <LineString><tessellate>1</tessellate><altitudeMode>" << mode << "</altitudeMode><coordinates>"
      << KmlCoordinates(geo, f.more_routes[r], false) << "</coordinates></LineString>\n  </Placemark>\n";
  }
  if (!f.footprint.empty()) {
    k << "  <Placemark>\n    <name>map footprint</name>\n    <description>"
      << f.summary.footprint_area_m2 << " m^2</description>\n"
      << "    <styleUrl>#footprint</styleUrl>\n"
      << "    <Polygon><altitudeMode>" << mode
      << "</altitudeMode><outerBoundaryIs><LinearRing><coordinates>"
      << KmlCoordinates(geo, f.footprint, true)
      << "</coordinates></LinearRing></outerBoundaryIs></Polygon>\n  </Placemark>\n";
  }
  k << "</Document>\n</kml>\n";
  WriteFileAtomic(path, k.str());
}

}  // namespace inspectmap
