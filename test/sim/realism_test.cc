// Tracker realism of the simulator: FAST corners and LSD segments per image and KLT
// track survival on simulated vicon_room (EuRoC-like) and office_desk (TUM-like)
// frames, against the same measurements on the real EuRoC V1_01_easy and TUM fr1
// slices in the shared data (docs/simulation.md, "Tracker realism").
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "features/line_detector.h"
#include "features/point_tracker.h"
#include "sim/random.h"
#include "sim/render.h"
#include "sim/simulator.h"
#include "sim/world.h"
#include "sim_test_util.h"
#include "support/test_support.h"

namespace inspectmap::sim {
namespace {

struct TrackerNumbers {
  double fast = 0;      // FAST corners per image (threshold 20, NMS)
  double lsd = 0;       // LSD segments per image (LineDetector defaults, all kept)
  double survival = 0;  // fraction of KLT tracks surviving a frame
  double length = 0;    // mean KLT track length at the last frame [frames]
};

TrackerNumbers Measure(const std::vector<cv::Mat>& gray) {
  TrackerNumbers n;
  LineDetectorOptions lo;
  lo.describe = false;
  lo.max_lines = 0;
  LineDetector lines(lo);
  PointTracker tracker{PointTrackerOptions{}};
  double tracked = 0, before = 0;
  size_t live = 0;
  for (const cv::Mat& g : gray) {
    std::vector<cv::KeyPoint> kps;
    cv::FAST(g, kps, 20, true);
    n.fast += static_cast<double>(kps.size());
    n.lsd += static_cast<double>(lines.Detect(g).lines.size());
    const auto& tracks = tracker.Track(g);
    if (tracker.frames() > 1) {
      tracked += tracker.last_stats().tracked;
      before += static_cast<double>(live);
    }
    live = tracks.size();
  }
  n.fast /= static_cast<double>(gray.size());
  n.lsd /= static_cast<double>(gray.size());
  n.survival = before > 0 ? tracked / before : 0;
  for (const PointTrack& t : tracker.tracks()) n.length += t.length;
  if (!tracker.tracks().empty()) n.length /= static_cast<double>(tracker.tracks().size());
  return n;
}

// `count` consecutive grey images of a folder (sorted by name), from index `first`.
std::vector<cv::Mat> ReadFolder(const std::filesystem::path& dir, int first, int count) {
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().extension() == ".png") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  std::vector<cv::Mat> out;
  for (int i = first; i < first + count && i < static_cast<int>(files.size()); ++i)
    out.push_back(cv::imread(files[i].string(), cv::IMREAD_GRAYSCALE));
  return out;
}

// cam0 images of a shipped scenario at t0 + k / rate, t0 = fraction x duration +
// offset [s], rendered as `Simulate` does.
std::vector<cv::Mat> RenderScenario(const std::string& scenario, double t0_fraction,
                                    double t0_offset_s, int count) {
  ScenarioOptions o = LoadScenario(test::ConfigsDir() / "sim" / scenario);
  // The shipped replay scenario finds the EuRoC ground truth relative to the source
  // tree; a test reads it from the shared data folder wherever that is.
  if (o.trajectory.profile == "replay")
    o.trajectory.replay_file = (::inspectmap::test::SharedDataDir() / "euroc/groundtruth/V1_01_easy.txt").string();
  const World world = LoadWorld(o.world);
  const auto motion = MakeMotion(o.trajectory, o.duration_s, static_cast<uint64_t>(o.seed));
  const SensorRig rig = MakeSimRig(o);
  const CameraRays rays = MakeCameraRays(*rig.cameras[0].camera, o.render);
  const double t0 = t0_fraction * motion->duration() + t0_offset_s;
  std::vector<cv::Mat> out;
  for (int k = 0; k < count; ++k) {
    const double t = t0 + k / o.camera.rate_hz;
    const SE3 pose = motion->At(t).world_from_body * rig.cameras[0].body_from_camera;
    Frame f;
    RenderFrame(world, rays, pose, o.render.GainAt(t), o.render, !o.noise_free,
                HashKeys(static_cast<uint64_t>(o.seed), 3, 0, k), false, &f);
    cv::Mat g(f.height, f.width, CV_8U);
    for (int y = 0; y < f.height; ++y)
      for (int x = 0; x < f.width; ++x) g.at<uint8_t>(y, x) = f.Gray(x, y);
    out.push_back(g);
  }
  return out;
}

void Print(const char* name, const TrackerNumbers& n) {
  std::printf("%-28s FAST %7.1f  LSD %6.1f  KLT survival %.3f  length %.2f\n", name, n.fast, n.lsd,
              n.survival, n.length);
}

// Simulated within [0.5, 2] x the real value (survival: the loss rate 1 - s within
// [0.5, 2] x, or both losses below 2 %).
void ExpectComparable(const TrackerNumbers& sim, const TrackerNumbers& real) {
  EXPECT_GE(sim.fast, 0.5 * real.fast);
  EXPECT_LE(sim.fast, 2.0 * real.fast);
  EXPECT_GE(sim.lsd, 0.5 * real.lsd);
  EXPECT_LE(sim.lsd, 2.0 * real.lsd);
  EXPECT_GE(sim.length, 0.5 * real.length);
  EXPECT_LE(sim.length, 2.0 * real.length);
  const double ls = 1 - sim.survival, lr = 1 - real.survival;
  if (ls > 0.02 || lr > 0.02) {
    EXPECT_GE(ls, 0.5 * lr);
    EXPECT_LE(ls, 2.0 * lr);
  }
}

constexpr int kFrames = 12;    // EuRoC window (20 Hz)
constexpr int kTumFrames = 9;  // TUM window (30 Hz; the fr1/desk slice has 9 frames)

TEST(Realism, ViconRoomLikeEuroc) {
  IM_REQUIRE_SHARED_DATA("euroc/V1_01_easy_first95");
  IM_REQUIRE_SHARED_DATA("euroc/groundtruth/V1_01_easy.txt");
  // Frames 40.. of V1_01_easy (1403715275.262 s). The MAV sits still on the ground in
  // this slice, so KLT here checks that noise and exposure swing do not break static
  // tracks; FAST and LSD compare texture. The replay scenario flies the same ground
  // truth, which starts at 1403715274.302 s: frame 40 is at t = 0.960 s.
  const TrackerNumbers real = Measure(ReadFolder(
      inspectmap::test::SharedDataDir() / "euroc/V1_01_easy_first95/mav0/cam0/data", 40, kFrames));
  const TrackerNumbers sim = Measure(RenderScenario("vicon_room_replay.yaml", 0, 0.960, kFrames));
  Print("EuRoC V1_01_easy cam0", real);
  Print("sim vicon_room_replay", sim);
  ExpectComparable(sim, real);
  // The same world in flight (vicon_room_mav, mid-run, ~1 m/s): no real counterpart in
  // the shared data; tracks must still last (TUM fr1/desk, hand-held, keeps 95 %).
  const TrackerNumbers flying = Measure(RenderScenario("vicon_room_mav.yaml", 0.4, 0, kFrames));
  Print("sim vicon_room_mav (flying)", flying);
  EXPECT_GE(flying.survival, 0.85);
  EXPECT_GE(flying.fast, 0.5 * real.fast);
  EXPECT_GE(flying.lsd, 0.5 * real.lsd);
}

TEST(Realism, OfficeDeskLikeTum) {
  IM_REQUIRE_SHARED_DATA("tum/rgbd_dataset_freiburg1_xyz");
  IM_REQUIRE_SHARED_DATA("tum/rgbd_dataset_freiburg1_desk");
  const TrackerNumbers xyz = Measure(ReadFolder(
      inspectmap::test::SharedDataDir() / "tum/rgbd_dataset_freiburg1_xyz/rgb", 0, kTumFrames));
  const TrackerNumbers desk = Measure(ReadFolder(
      inspectmap::test::SharedDataDir() / "tum/rgbd_dataset_freiburg1_desk/rgb", 0, kTumFrames));
  const TrackerNumbers sim =
      Measure(RenderScenario("office_desk_handheld.yaml", 0.4, 0, kTumFrames));
  Print("TUM fr1/xyz rgb", xyz);
  Print("TUM fr1/desk rgb", desk);
  Print("sim office_desk_handheld", sim);
  // Against the mean of the two real slices (desk moves faster, xyz slower).
  TrackerNumbers real;
  real.fast = 0.5 * (xyz.fast + desk.fast);
  real.lsd = 0.5 * (xyz.lsd + desk.lsd);
  real.survival = 0.5 * (xyz.survival + desk.survival);
  real.length = 0.5 * (xyz.length + desk.length);
  ExpectComparable(sim, real);
}

}  // namespace
}  // namespace inspectmap::sim
