// ExportMap as a whole: format names, every output of "all" in one folder, the checks
// made before any file is written, atomic outputs, and the options (YAML, --set).
#include "export/export.h"

#include <gtest/gtest.h>

#include <fstream>

#include "room_map.h"
#include "support/test_support.h"
#include "util/options.h"

namespace inspectmap {
namespace {

using test::TempDir;

std::vector<std::string> Listing(const std::filesystem::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir))
    names.push_back(std::filesystem::relative(e.path(), dir).string());
  std::sort(names.begin(), names.end());
  return names;
}

TEST(ExportFormats, Parsing) {
  ExportOptions o;
  EXPECT_EQ(ParseExportFormats({"pcd,ply", "PLY"}, o), (std::vector<std::string>{"ply", "pcd"}));
  EXPECT_EQ(ParseExportFormats({"all"}, o),
            (std::vector<std::string>{"ply", "lines", "pcd", "colmap", "octomap", "grid"}));
  o.geo.anchor = {1, 2, 3, 4};
  EXPECT_EQ(ParseExportFormats({"all"}, o).size(), 8u);
  try {
    ParseExportFormats({"ply,obj"}, o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown export format 'obj' (known: ply, lines, pcd, colmap"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(ParseExportFormats({""}, o), InputError);
}

TEST(ExportMap, AllFormatsInOneFolder) {
  TempDir dir;
  test::RoomSpec spec;
  const Map map = test::MakeRoomMap(dir / "room", spec);
  ExportOptions o;
  o.geo.anchor = {47.378177, 8.540192, 408.0, 15.0};
  // A trajectory denser than the keyframes becomes the route.
  Trajectory traj;
  for (int i = 0; i < 20; ++i) {
    TrajectoryPose p;
    p.t_ns = i * 100'000'000LL;
    p.world_from_body = SE3(SO3(), Eigen::Vector3d(0.1 * i - 1, 0.05 * i, 1.2));
    traj.poses.push_back(p);
  }
  const ExportReport r = ExportMap(map, {"all"}, dir / "export", o, &traj);
  EXPECT_EQ(Listing(dir / "export"),
            (std::vector<std::string>{"colmap", "colmap/cameras.txt", "colmap/images.txt",
                                      "colmap/points3D.txt", "colmap_bin", "colmap_bin/cameras.bin",
                                      "colmap_bin/images.bin", "colmap_bin/points3D.bin",
                                      "grid.pgm", "grid.png", "grid.yaml", "lines.obj", "lines.ply",
                                      "map.pcd", "map.ply", "octomap.bt", "octomap.ot", "route.geojson",
                                      "route.kml"}));
  ASSERT_EQ(r.formats.size(), 8u);
  for (const ExportedFormat& f : r.formats) {
    EXPECT_GE(f.seconds, 0) << f.format;
    EXPECT_FALSE(f.summary.empty()) << f.format;
  }
  EXPECT_EQ(r.geo.route_points, 20);
  EXPECT_NEAR(r.geo.route_length_m, 19 * std::hypot(0.1, 0.05), 1e-9);
  const std::string table = FormatExportReport(r);
  EXPECT_NE(table.find("octomap.bt octomap.ot"), std::string::npos) << table;
  // Exporting again replaces the outputs in place (same listing, no temporaries).
  ExportMap(map, {"all"}, dir / "export", o, &traj);
  EXPECT_EQ(Listing(dir / "export").size(), 19u);
}

// Another run's route in the map's frame (a run localised in it, or merged): drawn over
// the grid, which widens to hold it, and written to GeoJSON/KML as "route 1".
TEST(ExportMap, OtherRoutesJoinTheGridAndGeoJson) {
  TempDir dir;
  const Map map = test::MakeRoomMap(dir / "room", test::RoomSpec{});
  ExportOptions o;
  o.geo.anchor = {47.378177, 8.540192, 408.0, 15.0};
  Trajectory other;
  for (int i = 0; i < 10; ++i) {
    TrajectoryPose p;
    p.t_ns = i * 100'000'000LL;
    p.world_from_body = SE3(SO3(), Eigen::Vector3d(0.5 * i, 6.0, 1.2));  // beyond the room's far wall
    other.poses.push_back(p);
  }
  const ExportReport alone = ExportMap(map, {"grid", "geojson", "kml"}, dir / "a", o);
  const ExportReport both = ExportMap(map, {"grid", "geojson", "kml"}, dir / "b", o, nullptr, {other});
  EXPECT_GT(both.grid_width * both.grid_height, alone.grid_width * alone.grid_height);
  EXPECT_EQ(test::ReadText(dir / "a/route.geojson").find("route 1"), std::string::npos);
  EXPECT_NE(test::ReadText(dir / "b/route.geojson").find("\"route 1\""), std::string::npos);
  EXPECT_NE(test::ReadText(dir / "b/route.kml").find("<name>route 1</name>"), std::string::npos);
}

TEST(ExportMap, BadInputIsFoundBeforeAnythingIsWritten) {
  TempDir dir;
  const Map map = test::MakeRoomMap(dir / "room", test::RoomSpec{});
  // A missing depth image: the error names the file; the formats before it are
  // complete, nothing partial or temporary is left.
  Map broken = map;
  broken.keyframes[3].depth_path = "depth/missing.png";
  try {
    ExportMap(broken, {"ply", "octomap"}, dir / "out", ExportOptions{});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.png"), std::string::npos) << e.what();
  }
  EXPECT_EQ(Listing(dir / "out"), std::vector<std::string>{"map.ply"});
  // Bad options, bad formats and an invalid map are rejected before any output.
  ExportOptions bad;
  bad.octomap.resolution_m = 0;
  EXPECT_THROW(ExportMap(map, {"ply"}, dir / "out2", bad), InputError);
  EXPECT_THROW(ExportMap(map, {"ply", "stl"}, dir / "out2", ExportOptions{}), InputError);
  Map invalid = map;
  invalid.points[0].observations[0].keyframe_id = 9999;
  EXPECT_THROW(ExportMap(invalid, {"ply"}, dir / "out2", ExportOptions{}), RuntimeError);
  EXPECT_FALSE(std::filesystem::exists(dir / "out2"));
}

TEST(ExportMap, RelativePathsAreResolved) {
  TempDir dir;
  Map map = test::MakeRoomMap(dir / "room", test::RoomSpec{});
  map.metadata.erase("dataset");
  ExportOptions o;
  o.octomap.resolution_m = 0.2;
  EXPECT_THROW(ExportMap(map, {"octomap"}, dir / "a", o), InputError);
  o.image_root = (dir / "room").string();
  EXPECT_NO_THROW(ExportMap(map, {"octomap"}, dir / "b", o));
  o.image_root.clear();
  o.search_dirs = {dir / "nowhere", dir / "room"};
  EXPECT_NO_THROW(ExportMap(map, {"octomap"}, dir / "c", o));
}

TEST(ExportOptions, YamlRoundTripAndOverrides) {
  ExportOptions o;
  ApplyExportOverrides({"octomap.resolution_m=0.1", "grid.z_min_m=2", "grid.z_max_m=3",
                        "geo.anchor=[47.1, 8.2, 400, 10]", "up_axis=-y", "ply.binary=false"},
                       &o);
  EXPECT_EQ(o.octomap.resolution_m, 0.1);
  EXPECT_EQ(o.grid.z_min_m, 2);  // checked after all overrides (z_min > old z_max)
  EXPECT_EQ(o.geo.anchor, (std::vector<double>{47.1, 8.2, 400, 10}));
  EXPECT_EQ(o.up_axis, "-y");
  EXPECT_FALSE(o.ply.binary);
  // The effective config reads back to the same options.
  TempDir dir;
  test::WriteText(dir / "export.yaml", OptionsToYaml(o));
  ExportOptions r;
  ReadOptionsFile(dir / "export.yaml", "", &r);
  EXPECT_EQ(OptionsToYaml(r), OptionsToYaml(o));
  // Errors name the override.
  auto error_of = [](const std::vector<std::string>& kv) {
    ExportOptions x;
    try {
      ApplyExportOverrides(kv, &x);
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error_of({"octomap.resolutoin_m=0.1"}).find("unknown option 'octomap.resolutoin_m'"),
            std::string::npos);
  EXPECT_NE(error_of({"octomap.resolution_m=fine"}).find("octomap.resolution_m"),
            std::string::npos);
  EXPECT_NE(error_of({"up_axis=x"}).find("up_axis"), std::string::npos);
  EXPECT_NE(error_of({"grid.z_max_m=-1"}).find("grid.z_max_m"), std::string::npos);
  EXPECT_NE(error_of({"noequals"}).find("key=value"), std::string::npos);
}

}  // namespace
}  // namespace inspectmap

namespace inspectmap {
namespace {

TEST(ExportMap, LineMapAsPlyEdgesAndObjLines) {
  TempDir dir;
  Map map;
  map.lines = {{0, {0, 0, 0}, {1, 0, 0}}, {1, {0, 1, 2}, {0, 1, 3.5}}};
  const ExportReport r = ExportMap(map, {"lines"}, dir / "export", ExportOptions{});
  ASSERT_EQ(r.formats.size(), 1u);
  EXPECT_EQ(r.formats[0].summary, "2 line segments");
  const std::string obj = test::ReadText(dir / "export/lines.obj");
  EXPECT_NE(obj.find("v 0.000000 1.000000 3.500000\nl 1 2\nl 3 4\n"), std::string::npos) << obj;
  const std::string ply = test::ReadText(dir / "export/lines.ply");
  EXPECT_NE(ply.find("element vertex 4"), std::string::npos);
  EXPECT_NE(ply.find("element edge 2"), std::string::npos);
}

}  // namespace
}  // namespace inspectmap
