// OctoMap and occupancy-grid exports against a simulated room of known size: occupied
// voxels lie on the walls, the walls seen are occupied, the inside is free, the .bt/.ot
// files read back with the same leaves; the grid is occupied where the walls cross
// the height band and free inside, identically for a z-up and a -y-up world frame.
#include <gtest/gtest.h>
#include <octomap/AbstractOcTree.h>
#include <octomap/OcTree.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "export/export.h"
#include "export/grid.h"
#include "export/map_cloud.h"
#include "export/octomap_export.h"
#include "room_fixture.h"
#include "room_map.h"
#include "support/test_support.h"

namespace inspectmap {
namespace {

using test::TempDir;

// The test camera (160x120, f = 100 px) samples a wall 3 m away every 3 cm per pixel:
// every pixel is inserted so that the 5 cm voxels of the walls are all hit (the
// default step of 4 suits 640x480 cameras).
ExportOptions Dense() {
  ExportOptions o;
  o.octomap.pixel_step = 1;
  return o;
}

class RoomExport : public test::RoomMapTest {};

// Share of the occupied leaves whose centre is within `tol` of a wall.
double OccupiedOnWalls(const octomap::OcTree& tree, const test::RoomSpec& spec, double tol,
                       int64_t* occupied) {
  int64_t near = 0, n = 0;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    ++n;
    const octomap::point3d c = it.getCoordinate();
    near += test::DistanceToRoomWalls(spec, Eigen::Vector3d(c.x(), c.y(), c.z())) <= tol;
  }
  *occupied = n;
  return n ? double(near) / double(n) : 0.0;
}

TEST_F(RoomExport, OctreeFromDepthLiesOnTheWalls) {
  ExportOptions o = Dense();
  OctomapStats stats;
  const auto tree = BuildOctree(*map_, o, &stats);
  const double res = o.octomap.resolution_m;
  EXPECT_EQ(stats.source, "depth");
  EXPECT_EQ(stats.scans, spec_->keyframes);
  int64_t occupied = 0;
  const double on_walls = OccupiedOnWalls(*tree, *spec_, 1.5 * res, &occupied);
  EXPECT_GT(on_walls, 0.95);
  EXPECT_EQ(occupied, stats.occupied_leaves);
  // The walls' surface seen within max range: a lower bound on the occupied volume is
  // one voxel layer of the seen area. A pixel at depth z covers (z/f)^2 m^2 of a
  // fronto-parallel wall; the occupied volume must be about one voxel thick.
  double seen_area = 0;
  int64_t hits = 0, hit_occupied = 0;
  DepthBackProjector projector(*map_, o);
  for (const MapKeyframe& kf : map_->keyframes) {
    const DepthScan scan = projector.Scan(kf, 1, 0.1, o.octomap.max_range_m, false);
    for (size_t i = 0; i < scan.points.size(); i += 37) {
      const Eigen::Vector3d& p = scan.points[i];
      ++hits;
      const octomap::OcTreeNode* node = tree->search(p.x(), p.y(), p.z());
      hit_occupied += node && tree->isNodeOccupied(node);
    }
    for (const Eigen::Vector3d& p : scan.points) {
      const double z = (kf.T_world_cam.inverse() * p).z();
      seen_area += (z / spec_->f) * (z / spec_->f);
    }
  }
  EXPECT_GT(double(hit_occupied) / hits, 0.95) << hits << " sampled wall hits";
  // Overlap between keyframes and oblique walls make seen_area an over-estimate of
  // the distinct area; the voxel layer is at most ~2 voxels thick.
  EXPECT_GT(stats.occupied_volume_m3, 0.3 * seen_area * res);
  EXPECT_LT(stats.occupied_volume_m3, 2.0 * seen_area * res);
  std::printf(
      "octree: %lld leaves, %lld occupied (%.3f m^3), %.1f%% on the walls, %.1f%% of "
      "sampled wall hits occupied, seen area %.1f m^2\n",
      (long long)stats.leaves, (long long)occupied, stats.occupied_volume_m3, 100 * on_walls,
      100.0 * hit_occupied / hits, seen_area);

  // Inside: known and free around the cameras; outside the room: unknown.
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(0, 0, 1.2), Eigen::Vector3d(1.5, 0.5, 1.0),
                                   Eigen::Vector3d(-2.0, -1.0, 1.5)}) {
    const octomap::OcTreeNode* node = tree->search(p.x(), p.y(), p.z());
    ASSERT_NE(node, nullptr) << p.transpose();
    EXPECT_FALSE(tree->isNodeOccupied(node)) << p.transpose();
  }
  EXPECT_EQ(tree->search(3.5, 0.0, 1.0), nullptr);
  EXPECT_EQ(tree->search(0.0, 2.6, 1.0), nullptr);
}

TEST_F(RoomExport, OctreeFilesReadBack) {
  TempDir out;
  ExportOptions o = Dense();
  const ExportReport r = ExportMap(*map_, {"octomap"}, out.path(), o);
  ASSERT_EQ(r.formats.size(), 1u);
  EXPECT_TRUE(std::filesystem::exists(out / "octomap.bt"));
  EXPECT_TRUE(std::filesystem::exists(out / "octomap.ot"));
  // .bt: maximum likelihood, pruned: same leaves and occupied volume as reported.
  octomap::OcTree bt((out / "octomap.bt").string());
  EXPECT_EQ(static_cast<int64_t>(bt.getNumLeafNodes()), r.octomap.bt_leaves);
  EXPECT_DOUBLE_EQ(bt.getResolution(), o.octomap.resolution_m);
  OctomapStats bt_stats;
  CountOctree(bt, &bt_stats);
  EXPECT_NEAR(bt_stats.occupied_volume_m3, r.octomap.occupied_volume_m3, 1e-9);
  int64_t occupied = 0;
  EXPECT_GT(OccupiedOnWalls(bt, *spec_, 1.5 * o.octomap.resolution_m, &occupied), 0.95);
  // .ot: full probabilities, the leaves as built.
  std::unique_ptr<octomap::AbstractOcTree> any(
      octomap::AbstractOcTree::read((out / "octomap.ot").string()));
  ASSERT_NE(any, nullptr);
  auto* ot = dynamic_cast<octomap::OcTree*>(any.get());
  ASSERT_NE(ot, nullptr);
  EXPECT_EQ(static_cast<int64_t>(ot->getNumLeafNodes()), r.octomap.leaves);
  OctomapStats ot_stats;
  CountOctree(*ot, &ot_stats);
  EXPECT_EQ(ot_stats.occupied_leaves, r.octomap.occupied_leaves);
  EXPECT_NEAR(ot_stats.occupied_volume_m3, r.octomap.occupied_volume_m3, 1e-9);
  // Probabilities survive in .ot: some occupied leaves are not at the clamping bound.
  int not_clamped = 0;
  for (auto it = ot->begin_leafs(); it != ot->end_leafs(); ++it)
    not_clamped +=
        ot->isNodeOccupied(*it) && it->getLogOdds() < ot->getClampingThresMaxLog() - 1e-3;
  EXPECT_GT(not_clamped, 0);
  // No temporary files left.
  for (const auto& e : std::filesystem::directory_iterator(out.path()))
    EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << e.path();
}

TEST_F(RoomExport, OctreeFromMapPointsWithoutDepth) {
  Map m = *map_;
  for (MapKeyframe& kf : m.keyframes) kf.depth_path.clear();
  ExportOptions o = Dense();
  o.octomap.resolution_m = 0.1;
  OctomapStats stats;
  const auto tree = BuildOctree(m, o, &stats);
  EXPECT_EQ(stats.source, "points");
  int64_t observations = 0;
  for (const MapPoint& p : m.points) observations += static_cast<int64_t>(p.observations.size());
  EXPECT_EQ(stats.endpoints, observations);
  int64_t occupied = 0;
  EXPECT_GT(OccupiedOnWalls(*tree, *spec_, 1.5 * 0.1, &occupied), 0.95);
  EXPECT_GT(occupied, 100);
  const octomap::OcTreeNode* centre = tree->search(0.0, 0.0, 1.2);
  ASSERT_NE(centre, nullptr);
  EXPECT_FALSE(tree->isNodeOccupied(centre));
}

// Walls x = +-3, y = +-2 cross the band [0.3, 1.0]: cells on the wall lines are
// occupied, cells inside are free, cells outside unknown.
void CheckRoomGrid(const OccupancyGrid& g, const test::RoomSpec& spec) {
  const double hx = 0.5 * spec.size.x(), hy = 0.5 * spec.size.y();
  int wall = 0, wall_occupied = 0;
  auto occupied_near = [&](double x, double y) {
    // Either cell next to the wall line (walls lie on voxel boundaries).
    int cx, cy;
    bool occ = false;
    for (double dx : {-0.01, 0.01})
      for (double dy : {-0.01, 0.01})
        if (g.CellOf({x + dx, y + dy}, &cx, &cy)) occ |= g.at(cx, cy) == OccupancyGrid::kOccupied;
    return occ;
  };
  for (double t = -hx + 0.2; t <= hx - 0.2; t += 0.1)
    for (double y : {-hy, hy}) {
      ++wall;
      wall_occupied += occupied_near(t, y);
    }
  for (double t = -hy + 0.2; t <= hy - 0.2; t += 0.1)
    for (double x : {-hx, hx}) {
      ++wall;
      wall_occupied += occupied_near(x, t);
    }
  EXPECT_GT(double(wall_occupied) / wall, 0.95) << wall_occupied << " of " << wall;
  int inside = 0, inside_free = 0, inside_occupied = 0;
  for (double x = -hx + 0.3; x <= hx - 0.3; x += 0.1)
    for (double y = -hy + 0.3; y <= hy - 0.3; y += 0.1) {
      int cx, cy;
      ASSERT_TRUE(g.CellOf({x, y}, &cx, &cy));
      ++inside;
      inside_free += g.at(cx, cy) == OccupancyGrid::kFree;
      inside_occupied += g.at(cx, cy) == OccupancyGrid::kOccupied;
    }
  EXPECT_GT(double(inside_free) / inside, 0.95) << inside_free << " of " << inside;
  EXPECT_EQ(inside_occupied, 0);
  int cx, cy;
  for (const Eigen::Vector2d& p : {Eigen::Vector2d(hx + 0.3, 0), Eigen::Vector2d(0, -hy - 0.3)})
    if (g.CellOf(p, &cx, &cy)) {
      EXPECT_EQ(g.at(cx, cy), OccupancyGrid::kUnknown) << p.transpose();
    }
}

TEST_F(RoomExport, GridShowsTheWallsInTheBand) {
  ExportOptions o = Dense();
  o.grid.z_min_m = 0.3;
  o.grid.z_max_m = 1.0;
  const auto tree = BuildOctree(*map_, o, nullptr);
  const std::vector<Eigen::Vector3d> route = RoutePositions(*map_, nullptr);
  const OccupancyGrid g = ProjectOctree(*tree, o, route);
  EXPECT_DOUBLE_EQ(g.resolution, 0.05);
  // The grid covers the room plus the margin (0.5 m), on multiples of the resolution.
  EXPECT_NEAR(g.origin.x(), -3.55, 0.051);
  EXPECT_NEAR(g.origin.y(), -2.55, 0.051);
  EXPECT_NEAR(g.width * g.resolution, 7.1, 0.11);
  EXPECT_NEAR(g.height * g.resolution, 5.1, 0.11);
  CheckRoomGrid(g, *spec_);

  // A band above the ceiling: nothing known.
  ExportOptions high = o;
  high.grid.z_min_m = 3.2;
  high.grid.z_max_m = 4.0;
  const OccupancyGrid empty = ProjectOctree(*tree, high, {});
  EXPECT_EQ(empty.Count(OccupancyGrid::kOccupied) + empty.Count(OccupancyGrid::kFree), 0);
}

TEST_F(RoomExport, GridFilesFollowMapServer) {
  TempDir out;
  ExportOptions o = Dense();
  o.grid.z_min_m = 0.3;
  o.grid.z_max_m = 1.0;
  o.grid.png_scale = 3;
  const ExportReport r = ExportMap(*map_, {"grid"}, out.path(), o);
  ASSERT_EQ(r.formats.size(), 1u);
  EXPECT_FALSE(std::filesystem::exists(out / "octomap.bt"));  // grid alone writes no octree
  const YAML::Node y = YAML::LoadFile((out / "grid.yaml").string());
  EXPECT_EQ(y["image"].as<std::string>(), "grid.pgm");
  EXPECT_DOUBLE_EQ(y["resolution"].as<double>(), 0.05);
  ASSERT_EQ(y["origin"].size(), 3u);
  const double ox = y["origin"][0].as<double>(), oy = y["origin"][1].as<double>();
  EXPECT_DOUBLE_EQ(y["origin"][2].as<double>(), 0.0);
  EXPECT_EQ(y["negate"].as<int>(), 0);
  EXPECT_DOUBLE_EQ(y["occupied_thresh"].as<double>(), 0.65);
  EXPECT_DOUBLE_EQ(y["free_thresh"].as<double>(), 0.196);
  EXPECT_EQ(y["mode"].as<std::string>(), "trinary");

  // PGM: P5 header, rows top-down; pixel of world (x, y) = (col, H-1-row).
  std::ifstream pgm(out / "grid.pgm", std::ios::binary);
  std::string magic, comment;
  pgm >> magic;
  EXPECT_EQ(magic, "P5");
  pgm.get();
  std::getline(pgm, comment);
  EXPECT_EQ(comment[0], '#');
  int w = 0, h = 0, maxval = 0;
  pgm >> w >> h >> maxval;
  pgm.get();
  EXPECT_EQ(w, r.grid_width);
  EXPECT_EQ(h, r.grid_height);
  EXPECT_EQ(maxval, 255);
  std::vector<uint8_t> pixels(static_cast<size_t>(w) * h);
  pgm.read(reinterpret_cast<char*>(pixels.data()), static_cast<std::streamsize>(pixels.size()));
  ASSERT_TRUE(pgm);
  int64_t black = 0, white = 0, grey = 0;
  for (uint8_t p : pixels) {
    black += p == 0;
    white += p == 254;
    grey += p == 205;
  }
  EXPECT_EQ(black, r.grid_occupied);
  EXPECT_EQ(white, r.grid_free);
  EXPECT_EQ(grey, r.grid_unknown);
  EXPECT_EQ(black + white + grey, static_cast<int64_t>(pixels.size()));
  auto pixel = [&](double x, double yy) {
    const int col = static_cast<int>(std::floor((x - ox) / 0.05));
    const int row = h - 1 - static_cast<int>(std::floor((yy - oy) / 0.05));
    return pixels[static_cast<size_t>(row) * w + col];
  };
  EXPECT_EQ(pixel(0.0, 0.0), 254);                              // room centre: free
  EXPECT_EQ(pixel(3.4, 0.0), 205);                              // outside the +x wall: unknown
  EXPECT_TRUE(pixel(2.99, 0.3) == 0 || pixel(3.01, 0.3) == 0);  // +x wall
  EXPECT_TRUE(pixel(1.0, 1.99) == 0 || pixel(1.0, 2.01) == 0);  // +y wall: top part of the image

  const cv::Mat png = cv::imread((out / "grid.png").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(png.empty());
  EXPECT_EQ(png.cols, 3 * w);
  EXPECT_EQ(png.rows, 3 * h);
  // The route is drawn in red (BGR 0, 0, 220) between the keyframe positions.
  int red = 0;
  for (int yy = 0; yy < png.rows; ++yy)
    for (int x = 0; x < png.cols; ++x) {
      const cv::Vec3b c = png.at<cv::Vec3b>(yy, x);
      red += c[2] > 150 && c[1] < 80 && c[0] < 80;
    }
  EXPECT_GT(red, 50);
}

// Every PGM pixel is its grid cell, the first row being the largest y. Three keyframes
// see the room unevenly, so a flipped image could not pass.
TEST_F(RoomExport, PgmRowsRunFromLargestY) {
  Map part = *map_;
  part.keyframes.resize(3);
  part.points.clear();
  part.lines.clear();
  TempDir out;
  ExportOptions o = Dense();
  ExportMap(part, {"grid"}, out.path(), o);
  const OccupancyGrid g =
      ProjectOctree(*BuildOctree(part, o, nullptr), o, RoutePositions(part, nullptr));
  std::ifstream pgm(out / "grid.pgm", std::ios::binary);
  std::string magic, comment;
  int w = 0, h = 0, maxval = 0;
  pgm >> magic;
  pgm.get();
  std::getline(pgm, comment);
  pgm >> w >> h >> maxval;
  pgm.get();
  ASSERT_EQ(w, g.width);
  ASSERT_EQ(h, g.height);
  std::vector<uint8_t> pixels(static_cast<size_t>(w) * h);
  pgm.read(reinterpret_cast<char*>(pixels.data()), static_cast<std::streamsize>(pixels.size()));
  ASSERT_TRUE(pgm);
  int64_t mismatched = 0, asymmetric = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const int8_t c = g.at(x, y);
      const uint8_t expected = c == OccupancyGrid::kOccupied ? 0
                               : c == OccupancyGrid::kFree   ? 254
                                                             : 205;
      mismatched += pixels[static_cast<size_t>(h - 1 - y) * w + x] != expected;
      asymmetric += c != g.at(x, h - 1 - y);
    }
  EXPECT_EQ(mismatched, 0);
  EXPECT_GT(asymmetric, 100);
}

TEST(RoomExportFrames, MinusYUpGivesTheSameGrid) {
  TempDir dir;
  test::RoomSpec z_up;
  test::RoomSpec y_up = z_up;
  // Camera-world frame F with -y up: F = Rx(+90 deg) * world (world z -> F -y).
  y_up.frame_from_world = SE3(SO3::Exp(Eigen::Vector3d(M_PI / 2, 0, 0)), Eigen::Vector3d::Zero());
  ASSERT_NEAR((y_up.frame_from_world * Eigen::Vector3d::UnitZ()).y(), -1.0, 1e-12);
  const Map a = test::MakeRoomMap(dir / "a", z_up);
  const Map b = test::MakeRoomMap(dir / "b", y_up);
  ExportOptions oa = Dense();
  oa.grid.z_min_m = 0.3;
  oa.grid.z_max_m = 1.0;
  ExportOptions ob = oa;
  ob.up_axis = "-y";
  const OccupancyGrid ga =
      ProjectOctree(*BuildOctree(a, oa, nullptr), oa, RoutePositions(a, nullptr));
  const OccupancyGrid gb =
      ProjectOctree(*BuildOctree(b, ob, nullptr), ob, RoutePositions(b, nullptr));
  CheckRoomGrid(gb, y_up);
  ASSERT_EQ(ga.width, gb.width);
  ASSERT_EQ(ga.height, gb.height);
  EXPECT_NEAR(ga.origin.x(), gb.origin.x(), 1e-9);
  EXPECT_NEAR(ga.origin.y(), gb.origin.y(), 1e-9);
  int64_t same = 0;
  for (size_t i = 0; i < ga.cells.size(); ++i) same += ga.cells[i] == gb.cells[i];
  EXPECT_GT(double(same) / ga.cells.size(), 0.99);
  // Three keyframes see the room unevenly (no mirror symmetry): a sign error in the
  // -y mapping would mirror the grid.
  auto first3 = [](Map m) {
    m.keyframes.resize(3);
    m.points.clear();
    m.lines.clear();
    return m;
  };
  const Map a3 = first3(a), b3 = first3(b);
  const OccupancyGrid ha =
      ProjectOctree(*BuildOctree(a3, oa, nullptr), oa, RoutePositions(a3, nullptr));
  const OccupancyGrid hb =
      ProjectOctree(*BuildOctree(b3, ob, nullptr), ob, RoutePositions(b3, nullptr));
  ASSERT_EQ(ha.cells.size(), hb.cells.size());
  int64_t same3 = 0, mirrored = 0;
  for (int y = 0; y < ha.height; ++y)
    for (int x = 0; x < ha.width; ++x) {
      same3 += ha.at(x, y) == hb.at(x, y);
      mirrored += ha.at(x, y) == hb.at(x, ha.height - 1 - y);
    }
  EXPECT_GT(double(same3) / ha.cells.size(), 0.99);
  EXPECT_LT(double(mirrored) / ha.cells.size(), 0.98);
  std::printf("3 keyframes: z-up vs -y-up grid %.2f%% equal, vs its mirror image %.2f%%\n",
              100.0 * same3 / ha.cells.size(), 100.0 * mirrored / ha.cells.size());
  // Without up_axis "-y" the same map gives a vertical slice instead: not the room.
  const OccupancyGrid wrong = ProjectOctree(*BuildOctree(b, oa, nullptr), oa, {});
  EXPECT_NE(wrong.width * wrong.height, ga.width * ga.height);
}

}  // namespace
}  // namespace inspectmap
