// Geo-referenced exports against known coordinates: a map point 100 m north of the
// anchor lands where GeographicLib's geodesic Direct problem puts it, headings turn
// the map clockwise, the -y up frame maps like z up, and the GeoJSON/KML files carry
// the route and the convex-hull footprint.
#include "export/geo.h"

#include <gtest/gtest.h>

#include <GeographicLib/Geodesic.hpp>
#include <fstream>
#include <nlohmann/json.hpp>

#include "export/export.h"
#include "support/test_support.h"

namespace inspectmap {
namespace {

using test::TempDir;

std::string ReadFile(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// Zurich main station (approximately). The geodesic comparisons use an anchor on the
// ellipsoid (height 0): at height h the local plane lies above the ellipsoid and a
// horizontal distance d spans only d R / (R + h) of ellipsoid (6.4e-5 relative at
// 408 m, 5.8e-8 deg per 100 m), which is right but not what Direct computes.
constexpr double kLat = 47.378177, kLon = 8.540192, kHeight = 0.0;
constexpr double kTolDeg = 1e-9;  // ~0.1 mm

ExportOptions Anchored(double heading_deg, const std::string& up = "z", double height = kHeight) {
  ExportOptions o;
  o.up_axis = up;
  o.geo.anchor = {kLat, kLon, height, heading_deg};
  return o;
}

// Where the geodesic from the anchor with azimuth `azi` (clockwise from north) ends
// after `s` metres.
void Direct(double azi, double s, double* lat, double* lon) {
  GeographicLib::Geodesic::WGS84().Direct(kLat, kLon, azi, s, *lat, *lon);
}

TEST(Geo, HundredMetresNorthAndEast) {
  double lat, lon;
  const GeoConverter z0(Anchored(0));
  // Map +y is north at heading 0.
  Direct(0, 100, &lat, &lon);
  GeoPoint g = z0.ToGeo({0, 100, 0});
  EXPECT_NEAR(g.latitude_deg, lat, kTolDeg);
  EXPECT_NEAR(g.longitude_deg, lon, kTolDeg);
  // 100 m along the tangent plane rises above the ellipsoid by ~ d^2 / 2R = 0.8 mm.
  EXPECT_NEAR(g.height_m, kHeight + 100.0 * 100.0 / (2 * 6.371e6), 1e-4);
  // Map +x is east.
  Direct(90, 100, &lat, &lon);
  g = z0.ToGeo({100, 0, 0});
  EXPECT_NEAR(g.latitude_deg, lat, kTolDeg);
  EXPECT_NEAR(g.longitude_deg, lon, kTolDeg);
  // The anchor itself, and up is up.
  g = z0.ToGeo({0, 0, 25});
  EXPECT_NEAR(g.latitude_deg, kLat, 1e-12);
  EXPECT_NEAR(g.longitude_deg, kLon, 1e-12);
  EXPECT_NEAR(g.height_m, kHeight + 25, 1e-6);
}

TEST(Geo, AnchorAboveTheEllipsoid) {
  // 100 m north of an anchor at 408 m: within 1e-7 deg of the geodesic end, and exactly
  // where the geodesic of 100 R / (R + h) ends (R: meridian radius of curvature).
  const GeoConverter c(Anchored(0, "z", 408.0));
  double lat, lon;
  Direct(0, 100, &lat, &lon);
  const GeoPoint g = c.ToGeo({0, 100, 0});
  EXPECT_NEAR(g.latitude_deg, lat, 1e-7);
  EXPECT_GT(std::abs(g.latitude_deg - lat), 1e-8);  // the height effect is there
  const double a = 6378137.0, e2 = 0.00669437999014;
  const double sphi = std::sin(kLat * M_PI / 180);
  const double M = a * (1 - e2) / std::pow(1 - e2 * sphi * sphi, 1.5);
  Direct(0, 100 * M / (M + 408.0), &lat, &lon);
  EXPECT_NEAR(g.latitude_deg, lat, 1e-9);
}

TEST(Geo, HeadingRotatesTheMapClockwise) {
  double lat, lon;
  // Heading 90: map +y points east, map +x south.
  const GeoConverter h90(Anchored(90));
  Direct(90, 100, &lat, &lon);
  GeoPoint g = h90.ToGeo({0, 100, 0});
  EXPECT_NEAR(g.latitude_deg, lat, kTolDeg);
  EXPECT_NEAR(g.longitude_deg, lon, kTolDeg);
  Direct(180, 100, &lat, &lon);
  g = h90.ToGeo({100, 0, 0});
  EXPECT_NEAR(g.latitude_deg, lat, kTolDeg);
  EXPECT_NEAR(g.longitude_deg, lon, kTolDeg);
  // Heading 30: map +y at bearing 30, 250 m.
  const GeoConverter h30(Anchored(30));
  Direct(30, 250, &lat, &lon);
  g = h30.ToGeo({0, 250, 0});
  EXPECT_NEAR(g.latitude_deg, lat, kTolDeg);
  EXPECT_NEAR(g.longitude_deg, lon, kTolDeg);
  const Eigen::Vector3d enu = h30.ToEnu({0, 250, 0});
  EXPECT_NEAR(enu.x(), 250 * std::sin(M_PI / 6), 1e-9);
  EXPECT_NEAR(enu.y(), 250 * std::cos(M_PI / 6), 1e-9);
}

TEST(Geo, MinusYUpFrame) {
  // Camera-world frame: -y up, z forward = north at heading 0, x east.
  const GeoConverter c(Anchored(0, "-y"));
  double lat, lon;
  Direct(0, 100, &lat, &lon);
  GeoPoint g = c.ToGeo({0, 0, 100});
  EXPECT_NEAR(g.latitude_deg, lat, kTolDeg);
  EXPECT_NEAR(g.longitude_deg, lon, kTolDeg);
  g = c.ToGeo({0, -10, 0});  // -y is up
  EXPECT_NEAR(g.height_m, kHeight + 10, 1e-6);
  Direct(90, 100, &lat, &lon);
  g = c.ToGeo({100, 0, 0});
  EXPECT_NEAR(g.longitude_deg, lon, kTolDeg);
}

TEST(Geo, MissingAnchorIsAnInputError) {
  EXPECT_THROW(GeoConverter(ExportOptions{}), InputError);
  TempDir dir;
  try {
    ExportMap(Map{}, {"geojson"}, dir.path(), ExportOptions{});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("geo.anchor"), std::string::npos);
  }
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
  ExportOptions bad = Anchored(0);
  bad.geo.anchor[0] = 91;
  EXPECT_THROW(bad.Check(), InputError);
}

TEST(Geo, ConvexHull) {
  const std::vector<Eigen::Vector2d> hull =
      ConvexHull({{0, 0}, {2, 0}, {2, 1}, {0, 1}, {1, 0.5}, {1, 0}, {0.5, 0.9}, {2, 0.5}, {0, 0}});
  ASSERT_EQ(hull.size(), 4u);  // collinear and inner points dropped
  EXPECT_EQ(hull[0], Eigen::Vector2d(0, 0));
  EXPECT_EQ(hull[1], Eigen::Vector2d(2, 0));  // counter-clockwise
  EXPECT_EQ(hull[2], Eigen::Vector2d(2, 1));
  EXPECT_EQ(hull[3], Eigen::Vector2d(0, 1));
  EXPECT_EQ(ConvexHull({{0, 0}, {1, 1}}).size(), 2u);
}

Map SquareMap() {
  Map m;
  MapCamera c;
  c.id = 0;
  c.width = 10;
  c.height = 10;
  c.fx = c.fy = 10;
  m.cameras.push_back(c);
  // Points on a 40 m x 20 m rectangle (x east, y north) plus inner points.
  int id = 1;
  for (double x = 0; x <= 40; x += 10)
    for (double y = 0; y <= 20; y += 5) {
      MapPoint p;
      p.id = id++;
      p.position = {x, y, 1.0};
      m.points.push_back(p);
    }
  for (int k = 0; k < 3; ++k) {
    MapKeyframe kf;
    kf.id = k;
    kf.camera_id = 0;
    kf.T_world_cam = SE3(SO3(), Eigen::Vector3d(10.0 * k, 10.0, 1.5));
    m.keyframes.push_back(kf);
  }
  return m;
}

TEST(Geo, GeoJsonAndKmlFiles) {
  TempDir dir;
  const Map map = SquareMap();
  const ExportOptions o = Anchored(0);
  const ExportReport r = ExportMap(map, {"geojson", "kml"}, dir.path(), o);
  EXPECT_EQ(r.geo.route_points, 3);
  EXPECT_NEAR(r.geo.route_length_m, 20, 1e-12);
  EXPECT_EQ(r.geo.footprint_corners, 4);
  EXPECT_NEAR(r.geo.footprint_area_m2, 800, 1e-9);

  std::ifstream in(dir / "route.geojson");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["type"], "FeatureCollection");
  ASSERT_EQ(j["features"].size(), 2u);
  const auto& route = j["features"][0]["geometry"];
  EXPECT_EQ(route["type"], "LineString");
  ASSERT_EQ(route["coordinates"].size(), 3u);
  // Keyframe 2 at (20, 10): 10 m north then 20 m east, up 1.5 m; [lon, lat, height].
  const GeoConverter geo(o);
  const GeoPoint k2 = geo.ToGeo({20, 10, 1.5});
  EXPECT_NEAR(route["coordinates"][2][0].get<double>(), k2.longitude_deg, 1e-12);
  EXPECT_NEAR(route["coordinates"][2][1].get<double>(), k2.latitude_deg, 1e-12);
  EXPECT_NEAR(route["coordinates"][2][2].get<double>(), kHeight + 1.5, 1e-3);
  const auto& poly = j["features"][1]["geometry"];
  EXPECT_EQ(poly["type"], "Polygon");
  const auto& ring = poly["coordinates"][0];
  ASSERT_EQ(ring.size(), 5u);  // 4 corners, closed
  EXPECT_EQ(ring[0], ring[4]);
  // The north-east corner (40, 20) is 20 m north of the anchor's latitude.
  double lat, lon;
  GeographicLib::Geodesic::WGS84().Direct(kLat, kLon, 0, 20, lat, lon);
  bool found_ne = false;
  for (const auto& p : ring)
    found_ne |= std::abs(p[1].get<double>() - lat) < 1e-7 && p[0].get<double>() > kLon + 1e-4;
  EXPECT_TRUE(found_ne);
  // Counter-clockwise ring in lon/lat (RFC 7946 right-hand rule): positive signed area.
  double area = 0;
  for (size_t i = 0; i + 1 < ring.size(); ++i)
    area += ring[i][0].get<double>() * ring[i + 1][1].get<double>() -
            ring[i + 1][0].get<double>() * ring[i][1].get<double>();
  EXPECT_GT(area, 0);

  const std::string kml = ReadFile(dir / "route.kml");
  EXPECT_NE(kml.find("<kml xmlns=\"http://www.opengis.net/kml/2.2\">"), std::string::npos);
  EXPECT_NE(kml.find("<LineString>"), std::string::npos);
  EXPECT_NE(kml.find("<Polygon>"), std::string::npos);
  EXPECT_NE(kml.find("<altitudeMode>clampToGround</altitudeMode>"), std::string::npos);
  char expected[64];
  std::snprintf(expected, sizeof(expected), "%.10f,%.10f,", k2.longitude_deg, k2.latitude_deg);
  EXPECT_NE(kml.find(expected), std::string::npos) << expected;
}

}  // namespace
}  // namespace inspectmap

namespace inspectmap {
namespace {

TEST(Geo, MapLinesBecomeAMultiLineString) {
  TempDir dir;
  Map map = SquareMap();
  map.lines = {{0, {0, 0, 1}, {10, 0, 1}}, {1, {20, 0, 0}, {20, 0, 3}}};
  const ExportOptions o = Anchored(0);
  const ExportReport r = ExportMap(map, {"geojson"}, dir.path(), o);
  EXPECT_EQ(r.geo.lines, 2);
  std::ifstream in(dir / "route.geojson");
  const nlohmann::json j = nlohmann::json::parse(in);
  ASSERT_EQ(j["features"].size(), 3u);
  const auto& lines = j["features"][2];
  EXPECT_EQ(lines["properties"]["name"], "map lines");
  EXPECT_EQ(lines["geometry"]["type"], "MultiLineString");
  ASSERT_EQ(lines["geometry"]["coordinates"].size(), 2u);
  const GeoConverter geo(o);
  const GeoPoint top = geo.ToGeo({20, 0, 3});
  EXPECT_NEAR(lines["geometry"]["coordinates"][1][1][1].get<double>(), top.latitude_deg, 1e-12);
  EXPECT_NEAR(lines["geometry"]["coordinates"][1][1][2].get<double>(), top.height_m, 1e-9);
}

}  // namespace
}  // namespace inspectmap
