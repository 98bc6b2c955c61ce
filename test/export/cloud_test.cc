// PLY and PCD exports read back through PCL: the same point count, coordinates and
// colours; PLY also carries the map lines and the route as edges.
#include <gtest/gtest.h>
#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <tuple>

#include "export/export.h"
#include "export/map_cloud.h"
#include "export/ply.h"
#include "room_fixture.h"
#include "room_map.h"
#include "support/test_support.h"

namespace inspectmap {
namespace {

using test::TempDir;

std::string ReadFile(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

std::string Header(const std::filesystem::path& ply) {
  std::ifstream in(ply, std::ios::binary);
  std::string line, out;
  while (std::getline(in, line)) {
    out += line + "\n";
    if (line == "end_header") break;
  }
  return out;
}

class CloudExport : public test::RoomMapTest {};

void ExpectSameCloud(const pcl::PointCloud<pcl::PointXYZRGB>& cloud, const Map& map,
                     size_t offset = 0) {
  ASSERT_GE(cloud.size(), map.points.size() + offset);
  double max_err = 0;
  int colour_mismatch = 0;
  for (size_t i = 0; i < map.points.size(); ++i) {
    const pcl::PointXYZRGB& q = cloud[i + offset];
    const Eigen::Vector3d& p = map.points[i].position;
    max_err = std::max(max_err, (Eigen::Vector3d(q.x, q.y, q.z) - p).cwiseAbs().maxCoeff());
    colour_mismatch +=
        q.r != map.points[i].rgb[0] || q.g != map.points[i].rgb[1] || q.b != map.points[i].rgb[2];
  }
  EXPECT_LT(max_err, 5e-7);  // float precision at a few metres
  EXPECT_EQ(colour_mismatch, 0);
}

TEST_F(CloudExport, PlyBinaryAndAsciiReadBackThroughPcl) {
  ASSERT_GT(map_->points.size(), 300u);
  for (bool binary : {true, false}) {
    TempDir out;
    ExportOptions o;
    o.ply.binary = binary;
    const ExportReport r = ExportMap(*map_, {"ply"}, out.path(), o);
    const auto path = out / "map.ply";
    const std::string header = Header(path);
    EXPECT_NE(header.find(binary ? "format binary_little_endian 1.0" : "format ascii 1.0"),
              std::string::npos);
    const size_t n_points = map_->points.size();
    const size_t n_route = map_->keyframes.size();
    const size_t n_vertices = n_points + 2 * map_->lines.size() + n_route;
    EXPECT_NE(header.find("element vertex " + std::to_string(n_vertices) + "\n"),
              std::string::npos);
    EXPECT_NE(
        header.find("element edge " + std::to_string(map_->lines.size() + n_route - 1) + "\n"),
        std::string::npos)
        << header;
    EXPECT_EQ(r.cloud_points, static_cast<int64_t>(n_points));

    pcl::PointCloud<pcl::PointXYZRGB> cloud;
    ASSERT_EQ(pcl::io::loadPLYFile(path.string(), cloud), 0);
    ASSERT_EQ(cloud.size(), n_vertices);
    ExpectSameCloud(cloud, *map_);
    // Line endpoints, then the route (keyframe centres), in the configured colours.
    const pcl::PointXYZRGB& l0 = cloud[n_points];
    EXPECT_NEAR(l0.x, map_->lines[0].start.x(), 1e-6);
    EXPECT_NEAR(l0.z, map_->lines[0].start.z(), 1e-6);
    EXPECT_EQ(l0.r, 255);
    EXPECT_EQ(l0.g, 0);
    const pcl::PointXYZRGB& t0 = cloud[n_points + 2 * map_->lines.size()];
    EXPECT_NEAR(t0.x, map_->keyframes[0].T_world_cam.translation().x(), 1e-6);
    EXPECT_EQ(t0.g, 255);
  }
}

TEST_F(CloudExport, PlyEdgesJoinLinesAndRoute) {
  TempDir out;
  const std::vector<ColouredPoint> pts = {{{1, 2, 3}, {1, 2, 3}}};
  const std::vector<MapLine> lines = {{1, {0, 0, 0}, {1, 0, 0}}};
  const std::vector<Eigen::Vector3d> route = {{0, 0, 1}, {0, 1, 1}, {1, 1, 1}};
  PlyOptions o;
  o.binary = false;
  const PlyCounts c = WritePly(out / "t.ply", pts, lines, route, o);
  EXPECT_EQ(c.vertices, 6);
  EXPECT_EQ(c.edges, 3);
  const std::string text = ReadFile(out / "t.ply");
  const std::string body = text.substr(text.find("end_header\n") + 11);
  EXPECT_EQ(body,
            "1 2 3 1 2 3\n0 0 0 255 0 0\n1 0 0 255 0 0\n0 0 1 0 255 0\n0 1 1 0 255 0\n"
            "1 1 1 0 255 0\n1 2\n3 4\n4 5\n");
  o.lines = o.trajectory = false;
  EXPECT_EQ(WritePly(out / "u.ply", pts, lines, route, o).edges, 0);
  EXPECT_EQ(Header(out / "u.ply").find("element edge"), std::string::npos);
}

TEST_F(CloudExport, PcdEncodingsReadBackThroughPcl) {
  for (const char* encoding : {"binary_compressed", "binary", "ascii"}) {
    TempDir out;
    ExportOptions o;
    o.pcd.encoding = encoding;
    ExportMap(*map_, {"pcd"}, out.path(), o);
    std::ifstream in(out / "map.pcd");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_NE(text.find(std::string("DATA ") + encoding), std::string::npos) << encoding;
    pcl::PointCloud<pcl::PointXYZRGB> cloud;
    ASSERT_EQ(pcl::io::loadPCDFile((out / "map.pcd").string(), cloud), 0) << encoding;
    EXPECT_EQ(cloud.size(), map_->points.size());
    ExpectSameCloud(cloud, *map_);
  }
}

TEST_F(CloudExport, DenseCloudFromDepthLiesOnTheWalls) {
  TempDir out;
  ExportOptions o;
  o.cloud.source = "depth";
  o.cloud.depth_step = 4;
  o.cloud.max_depth_m = 10;
  const ExportReport r = ExportMap(*map_, {"pcd", "ply"}, out.path(), o);
  // Every 4th pixel of 160x120 (40 x 30) per keyframe, all inside the closed room.
  EXPECT_EQ(r.cloud_points, 40 * 30 * spec_->keyframes);
  pcl::PointCloud<pcl::PointXYZRGB> cloud;
  ASSERT_EQ(pcl::io::loadPCDFile((out / "map.pcd").string(), cloud), 0);
  ASSERT_EQ(static_cast<int64_t>(cloud.size()), r.cloud_points);
  double max_dist = 0;
  for (const auto& q : cloud)
    max_dist =
        std::max(max_dist, test::DistanceToRoomWalls(*spec_, Eigen::Vector3d(q.x, q.y, q.z)));
  EXPECT_LT(max_dist, 2e-4);  // depth quantisation 1/5000 m
  pcl::PointCloud<pcl::PointXYZRGB> ply;
  ASSERT_EQ(pcl::io::loadPLYFile((out / "map.ply").string(), ply), 0);
  EXPECT_EQ(static_cast<int64_t>(ply.size()), r.cloud_points +
                                                  2 * static_cast<int64_t>(map_->lines.size()) +
                                                  static_cast<int64_t>(map_->keyframes.size()));
  // Voxel thinning keeps one point per 20 cm voxel.
  o.cloud.voxel_m = 0.2;
  const std::vector<ColouredPoint> thin = CollectCloud(*map_, o);
  EXPECT_LT(thin.size(), cloud.size() / 2);
  EXPECT_GT(thin.size(), 300u);
  std::set<std::tuple<int, int, int>> voxels;
  for (const ColouredPoint& p : thin)
    voxels.insert({static_cast<int>(std::floor(p.position.x() / 0.2)),
                   static_cast<int>(std::floor(p.position.y() / 0.2)),
                   static_cast<int>(std::floor(p.position.z() / 0.2))});
  EXPECT_EQ(voxels.size(), thin.size());
}

TEST_F(CloudExport, EmptyCloudStillWritesValidFiles) {
  TempDir out;
  Map empty;
  ExportMap(empty, {"pcd", "ply"}, out.path(), ExportOptions{});
  pcl::PCLPointCloud2 blob;
  EXPECT_EQ(pcl::io::loadPCDFile((out / "map.pcd").string(), blob), 0);
  EXPECT_EQ(blob.width * blob.height, 0u);
  EXPECT_NE(Header(out / "map.ply").find("element vertex 0\n"), std::string::npos);
}

}  // namespace
}  // namespace inspectmap
