// Localisation in a saved map (lib/localise) on simulated revisits: the office desk
// mapped by one hand-held RGB-D run, then another path over the desk (darker, stronger
// exposure swing, two objects moved) localised in that map. Both ground truths are in the
// simulator's world frame, so the localised poses are judged with the mapping run's one
// alignment. Also: a run of another place (0 % localised, no poses), frames without
// odometry, unreadable images, another camera, and `inspectmap localise` end to end.
#include "localise/localise.h"

#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <optional>

#include "cli_runner.h"
#include "eval/evaluate.h"
#include "export/map_cloud.h"
#include "sim/simulator.h"
#include "slam/slam_run.h"
#include "support/test_support.h"
#include "util/error.h"

namespace inspectmap {
namespace {

namespace fs = std::filesystem;

fs::path SourceDir() { return fs::path(INSPECTMAP_SOURCE_DIR); }

class Revisit : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir();
    sim::ScenarioOptions m = sim::LoadScenario(SourceDir() / "configs/sim/office_desk_handheld.yaml");
    m.duration_s = 4.0;
    sim::Simulate(m, dir_->path() / "map");
    // The revisit scenario (exposure, moved objects) on a short path over the part of the
    // desk the 4 s map saw, in the other direction.
    sim::ScenarioOptions r = sim::LoadScenario(SourceDir() / "configs/sim/office_desk_revisit.yaml");
    r.trajectory.waypoints = {-0.2, -0.75, 1.45, 80, -0.7, -0.55, 1.45, 65, -0.4, -0.65, 1.5, 75, -0.1, -0.7, 1.45, 85};
    r.duration_s = 3.0;
    sim::Simulate(r, dir_->path() / "revisit");
    const auto ds = OpenDataset(dir_->path() / "map");
    map_run_ = new SlamRunResult(RunSlam(*ds, SlamRunOptions::ForSystem(DepthSource::kDepthImage)));
    // The mapping run's alignment to the world (its ground truth), used for the revisit.
    EvalOptions eo;
    eo.align = "se3";
    map_alignment_ = new Sim3(Evaluate(ReadTrajectory(dir_->path() / "map/groundtruth.txt"),
                                       ToTrajectory(map_run_->trajectory), eo)
                                  .ref_from_est);
  }
  static void TearDownTestSuite() {
    delete map_run_;
    delete map_alignment_;
    delete dir_;
  }

  struct Localised {
    LocaliseResult result;
    double ate_m = 1e9;  // with the mapping run's alignment
  };
  // Localises `run` in `map`, with the RGB-D odometry of `odometry_run` (none: nullopt).
  static Localised Run(const fs::path& run, const std::optional<fs::path>& odometry_run, const Map& map,
                       LocaliseOptions o = {}) {
    const auto ds = OpenDataset(run);
    Trajectory odometry;
    const bool with_odometry = odometry_run.has_value();
    if (with_odometry)
      odometry = ToTrajectory(
          RunSlam(*OpenDataset(*odometry_run), SlamRunOptions::ForSystem(DepthSource::kDepthImage)).trajectory);
    std::vector<std::string> log;
    LoadedMap loaded = LoadMapForMatching(map, {}, &log);
    LocaliseInput in;
    in.camera = ds->rig().cameras.front().camera.get();
    in.body_from_camera = ds->rig().cameras.front().body_from_camera;
    in.odometry = with_odometry ? &odometry : nullptr;
    Localised out;
    out.result = Localise(&loaded, ListLocaliseFrames(*ds, true, 0.02), in, o);
    const Trajectory t = LocalisedTrajectory(out.result);
    if (t.size() >= 3) {
      EvalOptions eo;
      eo.align = "fixed";
      const Eigen::Quaterniond q = map_alignment_->quaternion();
      const Eigen::Vector3d p = map_alignment_->translation();
      eo.fixed_alignment = {p.x(), p.y(), p.z(), q.x(), q.y(), q.z(), q.w(), map_alignment_->scale()};
      out.ate_m = Evaluate(ReadTrajectory(run / "groundtruth.txt"), t, eo).ate_trans_m.rmse;
    }
    return out;
  }

  static test::TempDir* dir_;
  static SlamRunResult* map_run_;
  static Sim3* map_alignment_;
};
test::TempDir* Revisit::dir_ = nullptr;
SlamRunResult* Revisit::map_run_ = nullptr;
Sim3* Revisit::map_alignment_ = nullptr;

TEST_F(Revisit, LocalisesEveryFrameOfAnotherPathInTheMapsFrame) {
  ASSERT_GT(map_run_->tracked, 100);
  const Localised l = Run(dir_->path() / "revisit", dir_->path() / "revisit", map_run_->map);
  const LocaliseStats& s = l.result.stats;
  std::printf("revisit: %lld of %lld localised (%lld tracked), first after %.2f s, ATE %.4f m\n",
              static_cast<long long>(s.localised), static_cast<long long>(s.frames),
              static_cast<long long>(s.tracked), s.first_localised_s, l.ate_m);
  EXPECT_EQ(s.frames, 91);
  EXPECT_GE(s.localised_ratio, 0.95) << s.localised << " of " << s.frames;
  EXPECT_EQ(s.lost, 0);
  EXPECT_GE(s.first_localised_s, 0.0);
  EXPECT_LE(s.first_localised_s, 1.0);
  // The map's own error (~1 mm) plus the localisation's: measured 0.0012 m.
  EXPECT_LT(l.ate_m, 0.004);
  for (const LocalisedFrame& f : l.result.frames) {
    if (f.status == LocaliseStatus::kLocalised) {
      EXPECT_GE(f.inliers, 30);
    }
  }
}

TEST_F(Revisit, OdometryCarriesFramesTheMapCannotPlaceAndIsReattached) {
  // Frames 30..49 of a copy blanked (uniform grey: nothing to match) while the odometry
  // comes from the original images: an exact odometry span inside the run.
  test::TempDir t;
  fs::copy(dir_->path() / "revisit", t.path() / "run", fs::copy_options::recursive);
  std::vector<fs::path> rgb;
  for (const auto& e : fs::directory_iterator(t.path() / "run/rgb")) rgb.push_back(e.path());
  std::sort(rgb.begin(), rgb.end());
  const cv::Mat grey(480, 640, CV_8UC3, cv::Scalar(128, 128, 128));
  for (int k = 30; k < 50; ++k) cv::imwrite(rgb[static_cast<size_t>(k)].string(), grey);
  const Localised none = Run(t.path() / "run", std::nullopt, map_run_->map);
  const Localised odo = Run(t.path() / "run", dir_->path() / "revisit", map_run_->map);
  std::printf("blanked 30..49: without odometry %lld localised, %lld lost; with odometry %lld localised, "
              "%lld odometry, %zu spans, ATE %.4f m\n",
              static_cast<long long>(none.result.stats.localised), static_cast<long long>(none.result.stats.lost),
              static_cast<long long>(odo.result.stats.localised), static_cast<long long>(odo.result.stats.odometry),
              odo.result.spans.size(), odo.ate_m);
  // Without odometry: the blanked frames are lost, never posed otherwise.
  EXPECT_EQ(none.result.stats.odometry, 0);
  EXPECT_EQ(none.result.stats.lost, 20);
  EXPECT_EQ(LocalisedTrajectory(none.result).size(), static_cast<size_t>(none.result.stats.localised));
  // With odometry they are posed (status odometry, the span corrected at both ends).
  EXPECT_EQ(odo.result.stats.lost, 0);
  EXPECT_EQ(odo.result.stats.odometry, 20);
  for (int k = 30; k < 50; ++k) {
    EXPECT_EQ(odo.result.frames[static_cast<size_t>(k)].status, LocaliseStatus::kOdometry) << k;
    EXPECT_EQ(odo.result.frames[static_cast<size_t>(k)].how, "corrected") << k;
  }
  ASSERT_EQ(odo.result.spans.size(), 1u);
  EXPECT_EQ(odo.result.spans[0].first_index, 30);
  EXPECT_EQ(odo.result.spans[0].last_index, 49);
  EXPECT_TRUE(odo.result.spans[0].reattached);
  EXPECT_LT(odo.result.spans[0].correction_m, 0.05);
  EXPECT_LT(odo.ate_m, 0.004);  // measured 0.0012 m
}

TEST_F(Revisit, AnotherPlaceIsNotLocalised) {
  // A map of the corridor: the desk revisit must find nothing in it.
  test::TempDir t;
  sim::ScenarioOptions c = sim::LoadScenario(SourceDir() / "configs/sim/corridor_robot.yaml");
  c.duration_s = 6.0;
  c.camera.rate_hz = 5;
  sim::Simulate(c, t.path() / "corridor");
  const auto ds = OpenDataset(t.path() / "corridor");
  const SlamRunResult corridor = RunSlam(*ds, SlamRunOptions::ForSystem(DepthSource::kDepthImage));
  ASSERT_GT(corridor.map.points.size(), 100u);
  const Localised l = Run(dir_->path() / "revisit", dir_->path() / "revisit", corridor.map);
  EXPECT_EQ(l.result.stats.localised, 0);
  EXPECT_EQ(l.result.stats.odometry, 0);  // no anchor: no made-up poses
  EXPECT_EQ(l.result.stats.lost, l.result.stats.frames);
  EXPECT_TRUE(LocalisedTrajectory(l.result).empty());
  // The command line: one error line, exit 1; the run folder says 0 % and holds no pose.
  const SlamRunOptions so = SlamRunOptions::ForSystem(DepthSource::kDepthImage);
  fs::create_directories(t.path() / "corridor_run");
  WriteSlamRun(corridor, so, t.path() / "corridor_run");
  const test::CliResult r = test::RunCli("localise --quiet --system none --map " + (t.path() / "corridor_run").string() +
                                         " --dataset " + (dir_->path() / "revisit").string() + " --out " +
                                         (t.path() / "loc").string());
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("error: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("0 % localised"), std::string::npos) << r.out;
  const std::string traj = test::ReadText(t.path() / "loc/trajectory.txt");
  EXPECT_EQ(std::count(traj.begin(), traj.end(), '\n'), std::count(traj.begin(), traj.end(), '#')) << traj;
  EXPECT_NE(test::ReadText(t.path() / "loc/summary.json").find("\"localised\": 0"), std::string::npos);
}

TEST_F(Revisit, UnreadableFramesAreCountedAndLost) {
  test::TempDir t;
  fs::copy(dir_->path() / "revisit", t.path() / "run", fs::copy_options::recursive);
  // Truncate the 10th colour image.
  std::vector<fs::path> rgb;
  for (const auto& e : fs::directory_iterator(t.path() / "run/rgb")) rgb.push_back(e.path());
  std::sort(rgb.begin(), rgb.end());
  fs::resize_file(rgb[10], 100);
  const Localised l = Run(t.path() / "run", std::nullopt, map_run_->map);
  EXPECT_EQ(l.result.stats.unreadable, 1);
  EXPECT_EQ(l.result.frames[10].status, LocaliseStatus::kLost);
  EXPECT_NE(l.result.frames[10].note.find(rgb[10].filename().string()), std::string::npos) << l.result.frames[10].note;
  EXPECT_GE(l.result.stats.localised, l.result.stats.frames - 3);
}

TEST(Localise, AnotherCameraIsNamedInAWarning) {
  MapCamera m;
  m.model = "pinhole";
  m.width = 640, m.height = 480, m.fx = 517.3, m.fy = 516.5, m.cx = 318.6, m.cy = 255.3;
  const auto same = MakeMapCameraModel(m);
  EXPECT_TRUE(CompareCameras(m, *same).empty());
  MapCamera other = m;
  other.fx = other.fy = 400;
  const auto different = MakeMapCameraModel(other);
  const std::vector<std::string> w = CompareCameras(m, *different);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("517.30"), std::string::npos) << w[0];
  EXPECT_NE(w[0].find("400.00"), std::string::npos) << w[0];
  // A stereo map's rectified pinhole camera: compared by image size only.
  EXPECT_TRUE(CompareCameras(other, *same, /*map_rectified=*/true).empty());
  other.width = 320;
  EXPECT_EQ(CompareCameras(other, *same, true).size(), 1u);
}

// The keyframes of the areas the map lacks (odometry spans), moved into the map's frame
// with their frame's final pose and kept apart with the points they see.
TEST(Localise, ExtensionHoldsTheOdometrySpansKeyframesInTheMapsFrame) {
  Map odo_map;
  odo_map.cameras.push_back(MapCamera{0, "pinhole", 640, 480, 500, 500, 320, 240, {}});
  Trajectory odo;
  LocaliseResult result;
  const SE3 C(SO3::Exp(Eigen::Vector3d(0, 0, 0.3)), Eigen::Vector3d(1, 2, 0));  // map_from_odometry
  for (int k = 0; k < 3; ++k) {
    MapKeyframe kf;
    kf.id = k;
    kf.t_ns = (k + 1) * 1'000'000'000LL;
    kf.T_world_cam = SE3(SO3(), Eigen::Vector3d(k, 0, 0));
    kf.keypoints.push_back(MapKeypoint{100, 100, 2.0f, 0, k});  // point k, seen by keyframe k alone
    kf.keypoints.push_back(MapKeypoint{200, 100, 2.0f, 0, 10});  // point 10, seen by all
    odo_map.keyframes.push_back(kf);
    MapPoint p;
    p.id = k;
    p.position = Eigen::Vector3d(k, 0, 2);
    p.observations.push_back({k, 0});
    odo_map.points.push_back(p);
    TrajectoryPose tp;
    tp.t_ns = kf.t_ns;
    tp.world_from_body = kf.T_world_cam;
    odo.poses.push_back(tp);
    LocalisedFrame f;
    f.index = k;
    f.t_ns = kf.t_ns;
    f.status = k == 1 ? LocaliseStatus::kOdometry : LocaliseStatus::kLocalised;
    f.T_map_body = C * tp.world_from_body;
    result.frames.push_back(f);
  }
  MapPoint shared;
  shared.id = 10;
  shared.position = Eigen::Vector3d(1, 1, 3);
  for (int k = 0; k < 3; ++k) shared.observations.push_back({k, 1});
  odo_map.points.push_back(shared);
  ASSERT_NO_THROW(odo_map.Validate());
  const Map ext = ExtensionMap(result, odo_map, odo, false);
  ASSERT_EQ(ext.keyframes.size(), 1u);
  EXPECT_EQ(ext.keyframes[0].id, 1);
  EXPECT_MATRIX_NEAR(ext.keyframes[0].T_world_cam.matrix(), (C * odo_map.keyframes[1].T_world_cam).matrix(), 1e-12);
  ASSERT_EQ(ext.points.size(), 2u);  // point 1 and the shared point 10, seen from keyframe 1 only
  for (const MapPoint& p : ext.points) {
    ASSERT_EQ(p.observations.size(), 1u);
    EXPECT_EQ(p.observations[0].keyframe_id, 1);
  }
  EXPECT_MATRIX_NEAR(ext.points[0].position, C * Eigen::Vector3d(1, 0, 2), 1e-12);
  EXPECT_NO_THROW(ext.Validate());
  EXPECT_TRUE(ExtensionMap(result, odo_map, odo, /*monocular=*/true).keyframes.empty());
}

TEST(Localise, OptionsAreChecked) {
  LocaliseOptions o;
  EXPECT_NO_THROW(o.Check());
  o.track_min_inliers = 3;
  EXPECT_THROW(o.Check(), InputError);
  o = LocaliseOptions{};
  o.odometry_scale = "guess";
  EXPECT_THROW(o.Check(), InputError);
  o = LocaliseOptions{};
  o.verify.ratio = 0;
  try {
    o.Check();
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("verify.ratio"), std::string::npos) << e.what();
  }
}

TEST_F(Revisit, CommandLineWritesTheRunAndFailsOnAnotherPlaceOrABadMap) {
  test::TempDir t;
  // The mapping run as `inspectmap track` writes it.
  const fs::path map_dir = t.path() / "map_run";
  WriteSlamRun(*map_run_, SlamRunOptions::ForSystem(DepthSource::kDepthImage), (fs::create_directories(map_dir), map_dir));
  const fs::path out = t.path() / "loc";
  test::CliResult r = test::RunCli("localise --quiet --map " + map_dir.string() + " --dataset " +
                                   (dir_->path() / "revisit").string() + " --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  for (const char* f : {"trajectory.txt", "frames.csv", "summary.json", "manifest.json", "config.yaml", "log.txt",
                        "odometry/trajectory.txt"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  const std::string manifest = test::ReadText(out / "manifest.json");
  EXPECT_NE(manifest.find("\"sha256\""), std::string::npos);
  EXPECT_NE(test::ReadText(out / "frames.csv").find(",localised,tracked,"), std::string::npos);
  // A truncated map: one line naming the file, exit 2, nothing written.
  const fs::path bad = t.path() / "bad_map";
  fs::create_directories(bad);
  fs::copy_file(map_dir / "map.bin", bad / "map.bin");
  fs::resize_file(bad / "map.bin", fs::file_size(bad / "map.bin") / 2);
  r = test::RunCli("localise --quiet --map " + bad.string() + " --dataset " + (dir_->path() / "revisit").string() +
                   " --out " + (t.path() / "loc2").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_EQ(test::Lines(r.out), 1u) << r.out;
  EXPECT_NE(r.out.find((bad / "map.bin").string()), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(t.path() / "loc2"));
}

// A stereo run in a stereo map: 4 s of the real V1_01 motion in the vicon room mapped by
// stereo, the same seconds flown again at another exposure (seed 2) localised with
// stereo odometry, once through the left images alone (the default) and once rectified
// and row-matched (stereo_depth): both localise the frames, within 2 cm of the truth.
TEST(Localise, StereoRunsInAStereoMap) {
  IM_REQUIRE_SHARED_DATA("euroc/groundtruth/V1_01_easy.txt");
  test::TempDir t;
  sim::ScenarioOptions o = sim::LoadScenario(SourceDir() / "configs/sim/vicon_room_stereo.yaml");
  o.trajectory.replay_file = (test::SharedDataDir() / "euroc/groundtruth/V1_01_easy.txt").string();
  o.duration_s = 4.0;
  o.trajectory.replay_start_s = 12.0;
  sim::Simulate(o, t.path() / "map_ds");
  o.seed = 2;
  o.render.brightness = 0.85;
  sim::Simulate(o, t.path() / "new_ds");
  const fs::path map_run = t.path() / "map_run";
  ASSERT_EQ(test::RunCli("track --quiet --system stereo --dataset " + (t.path() / "map_ds").string() + " --out " +
                         map_run.string())
                .code,
            0);
  const auto gt = [&](const char* ds) {
    return ReadTrajectory(t.path() / ds / "mav0/state_groundtruth_estimate0/data.csv");
  };
  EvalOptions se3;
  se3.align = "se3";
  const Sim3 world_from_map = Evaluate(gt("map_ds"), ReadTrajectory(map_run / "trajectory.txt"), se3).ref_from_est;
  EvalOptions fixed;
  fixed.align = "fixed";
  const Eigen::Quaterniond q = world_from_map.quaternion();
  const Eigen::Vector3d tr = world_from_map.translation();
  fixed.fixed_alignment = {tr.x(), tr.y(), tr.z(), q.x(), q.y(), q.z(), q.w()};
  for (const bool depth : {false, true}) {
    const fs::path out = t.path() / (depth ? "loc_depth" : "loc");
    const test::CliResult r =
        test::RunCli("localise --quiet --system stereo --map " + map_run.string() + " --dataset " +
                     (t.path() / "new_ds").string() + " --out " + out.string() +
                     (depth ? " --set stereo_depth=true" : ""));
    ASSERT_EQ(r.code, 0) << r.out;
    const std::string log = test::ReadText(out / "log.txt");
    EXPECT_EQ(log.find("stereo: rectified") != std::string::npos, depth) << log;
    const Trajectory est = ReadTrajectory(out / "trajectory.txt");
    const double ate = Evaluate(gt("new_ds"), est, fixed).ate_trans_m.rmse;
    const std::string frames = test::ReadText(out / "frames.csv");
    size_t localised = 0;
    for (size_t p = frames.find(",localised,"); p != std::string::npos; p = frames.find(",localised,", p + 1)) ++localised;
    std::printf("stereo in a stereo map (stereo_depth %d): %zu of %zu frames localised, ATE %.4f m\n", depth,
                localised, est.size(), ate);
    EXPECT_GE(localised, est.size() * 8 / 10);
    EXPECT_LT(ate, 0.02);
  }
}

}  // namespace
}  // namespace inspectmap
