// Runs `inspectmap export` on a run folder holding a simulated room's map.bin and
// trajectory.txt: the default output folder, every format, the effective config (which
// reproduces the same outputs), and one-line errors with exit code 2 for a missing run
// or map, a corrupt map, unknown formats and bad options.
#include <gtest/gtest.h>

#include <fstream>

#include "cli_runner.h"
#include "io/trajectory.h"
#include "map/map.h"
#include "room_map.h"

namespace inspectmap {
namespace {

using test::CliResult;
using test::Lines;
using test::RunCli;
using test::TempDir;

// RUN/ with map.bin (image paths relative to RUN) and trajectory.txt (TUM, 12 poses).
std::filesystem::path MakeRun(const TempDir& dir) {
  const auto run = dir / "run";
  Map map = test::MakeRoomMap(run, test::RoomSpec{});
  map.metadata.clear();  // paths resolve against the run folder
  WriteMap(map, run / "map.bin");
  Trajectory t;
  for (int i = 0; i < 12; ++i) {
    TrajectoryPose p;
    p.t_ns = 1'000'000'000LL + i * 100'000'000LL;
    p.world_from_body = SE3(SO3(), Eigen::Vector3d(-1.0 + 0.2 * i, 0.1 * i, 1.2));
    t.poses.push_back(p);
  }
  WriteTrajectory(run / "trajectory.txt", t, TrajectoryFormat::kTum);
  return run;
}

TEST(ExportCli, WritesEveryFormatIntoRunExport) {
  TempDir dir;
  const auto run = MakeRun(dir);
  CliResult r =
      RunCli("export --run " + run.string() +
             " --to ply,lines,pcd,colmap --to octomap,grid,geojson,kml"
             " --set octomap.resolution_m=0.1 --set 'geo.anchor=[47.378177,8.540192,408,0]'");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("exported 8 keyframes"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("trajectory.txt"), std::string::npos) << r.out;
  const auto out = run / "export";
  for (const char* f : {"map.ply", "map.pcd", "colmap/cameras.txt", "colmap/images.txt",
                        "colmap/points3D.txt", "colmap_bin/cameras.bin", "colmap_bin/images.bin",
                        "colmap_bin/points3D.bin", "octomap.bt", "octomap.ot", "grid.pgm",
                        "grid.yaml", "grid.png", "route.geojson", "route.kml", "lines.ply", "lines.obj",
                        "config.yaml"})
    EXPECT_TRUE(std::filesystem::exists(out / f)) << f;
  for (const char* f : {"ply", "lines", "pcd", "colmap", "octomap", "grid", "geojson", "kml"})
    EXPECT_NE(r.out.find(std::string("  ") + f + " "), std::string::npos) << f << "\n" << r.out;
  // The route is the trajectory: 12 poses.
  EXPECT_NE(test::ReadText(out / "route.geojson").find("\"poses\": 12"), std::string::npos);
  // The effective config records the overrides and reproduces the outputs.
  const std::string config = test::ReadText(out / "config.yaml");
  EXPECT_EQ(config.rfind("export:\n", 0), 0u) << config;
  EXPECT_NE(config.find("resolution_m: 0.1"), std::string::npos) << config;
  r = RunCli("export --run " + run.string() + " --to grid,kml --config " +
             (out / "config.yaml").string() + " --out " + (dir / "again").string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(test::ReadText(dir / "again/grid.yaml"), test::ReadText(out / "grid.yaml"));
  EXPECT_EQ(test::ReadText(dir / "again/grid.pgm"), test::ReadText(out / "grid.pgm"));
  EXPECT_EQ(test::ReadText(dir / "again/route.kml"), test::ReadText(out / "route.kml"));
  EXPECT_FALSE(std::filesystem::exists(dir / "again/map.ply"));
}

TEST(ExportCli, BadInputIsOneLineAndExitTwo) {
  TempDir dir;
  const auto run = MakeRun(dir);
  auto expect_error = [&](const std::string& args, const std::string& text) {
    const CliResult r = RunCli("export " + args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.out;
    EXPECT_EQ(Lines(r.out), 1u) << args << "\n" << r.out;
    EXPECT_NE(r.out.find(text), std::string::npos) << args << "\n" << r.out;
  };
  const std::string ok = "--run " + run.string();
  expect_error("--run " + (dir / "nope").string() + " --to ply", "nope: run folder does not exist");
  std::filesystem::create_directories(dir / "empty");
  expect_error("--run " + (dir / "empty").string() + " --to ply",
               "empty/map.bin: map file does not exist");
  expect_error(ok + " --to ply,stl", "unknown export format 'stl'");
  expect_error(ok + " --to ply --set octomap.resolution_m=-1", "octomap.resolution_m");
  expect_error(ok + " --to ply --set octomap.resolutoin_m=0.1",
               "unknown option 'octomap.resolutoin_m'");
  expect_error(ok + " --to ply --set up_axis=x", "option 'up_axis'");
  expect_error(ok + " --to geojson", "geo.anchor");
  expect_error(ok + " --to ply --config " + (dir / "missing.yaml").string(), "missing.yaml");
  expect_error(ok, "--to");
  // A truncated map names the file and the byte offset.
  std::filesystem::create_directories(dir / "cut");
  {
    std::ifstream in(run / "map.bin", std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(dir / "cut/map.bin", std::ios::binary) << bytes.substr(0, bytes.size() / 3);
  }
  expect_error("--run " + (dir / "cut").string() + " --to ply", "cut/map.bin: at byte ");
  // Nothing was written by the failed runs.
  EXPECT_FALSE(std::filesystem::exists(run / "export"));
}

}  // namespace
}  // namespace inspectmap
