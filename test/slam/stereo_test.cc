// The stereo system end to end: a simulated EuRoC-layout run in the vicon room
// replaying the real V1_01_easy motion (exact ground truth), the real EuRoC V1_01
// slice (the MAV stands still: the estimate must too), and bad stereo input.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "eval/evaluate.h"
#include "io/dataset.h"
#include "io/trajectory.h"
#include "sim/simulator.h"
#include "slam/slam_run.h"
#include "support/test_support.h"

namespace inspectmap {
namespace {

namespace fs = std::filesystem;

fs::path SourceDir() { return fs::path(INSPECTMAP_SOURCE_DIR); }

double AteRmse(const Trajectory& ref, const SlamRunResult& r, const std::string& align = "se3") {
  EvalOptions eo;
  eo.align = align;
  eo.interpolate_ref = true;
  return Evaluate(ref, ToTrajectory(r.trajectory), eo).ate_trans_m.rmse;
}

// 6 s of the real V1_01_easy motion from 10 s in (the MAV is flying), rendered once.
class SimulatedViconStereo : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir();
    if (!fs::exists(test::SharedDataDir() / "euroc/groundtruth/V1_01_easy.txt")) return;  // SetUp() skips
    sim::ScenarioOptions o = sim::LoadScenario(SourceDir() / "configs/sim/vicon_room_stereo.yaml");
    // The real motion from the shared data (wherever it is; the scenario's relative path
    // assumes ../shared/data beside the source tree).
    o.trajectory.replay_file = (test::SharedDataDir() / "euroc/groundtruth/V1_01_easy.txt").string();
    o.duration_s = 6.0;
    o.trajectory.replay_start_s = 10.0;
    sim::Simulate(o, dir_->path() / "run");
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  void SetUp() override { IM_REQUIRE_SHARED_DATA("euroc/groundtruth/V1_01_easy.txt"); }
  fs::path Copy(const std::string& name) const {
    const fs::path out = tmp_.path() / name;
    fs::copy(dir_->path() / "run", out, fs::copy_options::recursive);
    return out;
  }
  static fs::path Run() { return dir_->path() / "run"; }
  static Trajectory GroundTruth() {
    return OpenDataset(Run())->ground_truth().value();
  }
  static test::TempDir* dir_;
  test::TempDir tmp_;
};
test::TempDir* SimulatedViconStereo::dir_ = nullptr;

TEST_F(SimulatedViconStereo, AutoPicksStereoAndTracksEveryFrame) {
  const auto ds = OpenDataset(Run());
  EXPECT_EQ(ResolveSystem(*ds, "auto"), DepthSource::kStereo);
  const SlamRunResult r = RunSlam(*ds, SlamRunOptions::ForSystem(DepthSource::kStereo));
  EXPECT_EQ(r.system, DepthSource::kStereo);
  EXPECT_EQ(r.pairs, 121);
  EXPECT_EQ(r.tracked, 121);
  EXPECT_EQ(r.lost, 0);
  EXPECT_NEAR(r.baseline_m, 0.11, 1e-6);
  EXPECT_NO_THROW(r.map.Validate());
  int with_depth = 0;
  for (const FrameResult& f : r.frames) with_depth += f.features_with_depth;
  const double ate = AteRmse(GroundTruth(), r);
  std::printf("simulated vicon stereo (V1_01 motion, 6 s): ATE %.4f m, %zu keyframes, %zu points, "
              "%.0f stereo matches per frame\n",
              ate, r.map.keyframes.size(), r.map.points.size(), with_depth / 121.0);
  EXPECT_GT(with_depth / 121.0, 300);
  EXPECT_LT(ate, 0.006);  // measured 0.0031 (issue goal: 0.02 on a 30 s replay)
}

TEST_F(SimulatedViconStereo, Deterministic) {
  const auto ds = OpenDataset(Run());
  SlamRunOptions o = SlamRunOptions::ForSystem(DepthSource::kStereo);
  o.max_frames = 40;
  const SlamRunResult a = RunSlam(*ds, o), b = RunSlam(*ds, o);
  ASSERT_EQ(a.trajectory.size(), b.trajectory.size());
  for (size_t i = 0; i < a.trajectory.size(); ++i) {
    EXPECT_EQ(a.trajectory[i].T_wc.translation(), b.trajectory[i].T_wc.translation());
    EXPECT_EQ(a.trajectory[i].T_wc.quaternion().coeffs(), b.trajectory[i].T_wc.quaternion().coeffs());
  }
}

TEST_F(SimulatedViconStereo, UnpairedImagesAreCountedAndLogged) {
  const fs::path run = Copy("unpaired");
  // Drop 3 right images from the index and shift one left stamp off its partner.
  const fs::path csv = run / "mav0/cam1/data.csv";
  std::ifstream in(csv);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  in.close();
  std::ofstream out(csv, std::ios::trunc);
  int data = 0;
  for (const std::string& l : lines) {
    if (!l.empty() && l[0] != '#') {
      ++data;
      if (data == 10 || data == 11 || data == 12) continue;
    }
    out << l << "\n";
  }
  out.close();
  const auto ds = OpenDataset(run);
  SlamRunOptions o = SlamRunOptions::ForSystem(DepthSource::kStereo);
  o.max_frames = 30;
  const SlamRunResult r = RunSlam(*ds, o);
  EXPECT_EQ(r.unpaired, 3);
  EXPECT_EQ(r.pairs, 118);
  bool logged = false;
  for (const std::string& l : r.log) logged |= l.find("3 of 121 left and 118 right images have no partner") != std::string::npos;
  EXPECT_TRUE(logged);
  EXPECT_EQ(r.tracked, 30);
}

// One right image of another size (a truncated or swapped file): that frame is skipped
// and logged with the file and both sizes, the run goes on.
TEST_F(SimulatedViconStereo, RightImageOfAnotherSizeSkipsItsFrame) {
  const fs::path run = Copy("right_size");
  std::vector<fs::path> right;
  for (const auto& e : fs::directory_iterator(run / "mav0/cam1/data")) right.push_back(e.path());
  std::sort(right.begin(), right.end());
  ASSERT_GT(right.size(), 12u);
  const cv::Mat img = cv::imread(right[10].string(), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(img.empty());
  cv::imwrite(right[10].string(), img(cv::Rect(0, 0, img.cols / 2, img.rows)).clone());
  const auto ds = OpenDataset(run);
  SlamRunOptions o = SlamRunOptions::ForSystem(DepthSource::kStereo);
  o.max_frames = 30;
  const SlamRunResult r = RunSlam(*ds, o);
  EXPECT_EQ(r.unreadable, 1);
  EXPECT_EQ(r.tracked, 29);
  bool logged = false;
  for (const std::string& l : r.log)
    logged |= l.find("frame 10 ") != std::string::npos && l.find("skipped") != std::string::npos &&
              l.find(right[10].filename().string()) != std::string::npos &&
              l.find("right image is " + std::to_string(img.cols / 2) + "x" + std::to_string(img.rows)) !=
                  std::string::npos;
  EXPECT_TRUE(logged);
}

TEST_F(SimulatedViconStereo, MissingSecondCameraIsOneClearError) {
  const fs::path run = Copy("nocam1");
  fs::remove_all(run / "mav0/cam1");
  const auto ds = OpenDataset(run);
  EXPECT_EQ(ResolveSystem(*ds, "auto"), DepthSource::kMono);
  try {
    RunSlam(*ds, SlamRunOptions::ForSystem(DepthSource::kStereo));
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("stereo tracking needs two calibrated cameras"), std::string::npos)
        << e.what();
  }
}

TEST_F(SimulatedViconStereo, CamerasOfDifferentSizesCannotBeRectified) {
  const fs::path run = Copy("badcalib");
  const fs::path yaml = run / "mav0/cam1/sensor.yaml";
  std::ifstream in(yaml);
  std::string text((std::istreambuf_iterator<char>(in)), {});
  in.close();
  const size_t at = text.find("resolution: [752, 480]");
  ASSERT_NE(at, std::string::npos) << text;
  text.replace(at, 22, "resolution: [640, 480]");
  std::ofstream(yaml, std::ios::trunc) << text;
  const auto ds = OpenDataset(run);
  EXPECT_THROW(RunSlam(*ds, SlamRunOptions::ForSystem(DepthSource::kStereo)), InputError);
}

// The real EuRoC V1_01_easy slice: 95 stereo frames while the MAV stands on the floor.
TEST(StereoRun, RealEurocV101StaticSliceHoldsStill) {
  IM_REQUIRE_SHARED_DATA("euroc/V1_01_easy_first95");
  const auto ds = OpenDataset(test::SharedDataDir() / "euroc/V1_01_easy_first95");
  const SlamRunResult r = RunSlam(*ds, SlamRunOptions::ForSystem(DepthSource::kStereo));
  EXPECT_EQ(r.system, DepthSource::kStereo);
  EXPECT_EQ(r.pairs, 95);  // cam1 lists 99 rows, 4 of them absent: 95 pairs
  EXPECT_EQ(r.tracked, r.pairs);
  ASSERT_FALSE(r.trajectory.empty());
  double max_t = 0, max_deg = 0;
  const SE3 first_inv = r.trajectory.front().T_wc.inverse();
  for (const StampedPose& p : r.trajectory) {
    const SE3 d = first_inv * p.T_wc;
    max_t = std::max(max_t, d.translation().norm());
    max_deg = std::max(max_deg, d.rotation().Log().norm() * 180.0 / M_PI);
  }
  std::printf("real EuRoC V1_01 static slice, stereo: largest motion %.4f m, %.3f deg over %zu frames\n",
              max_t, max_deg, r.trajectory.size());
  EXPECT_LT(max_t, 0.006);  // measured 0.0030 (issue bound 0.01)
  EXPECT_LT(max_deg, 0.3);  // measured 0.18 (issue bound 0.5)
}

}  // namespace
}  // namespace inspectmap
