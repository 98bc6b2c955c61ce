// OpenCV RGB-D odometry peer: accuracy on the real fr1/xyz and fr1/desk slices and on a
// short simulated office_desk run (tolerances = measured value x 1.3, docs/baselines.md),
// lost-frame handling (black-out depth, unreadable and black images, re-anchoring),
// options and outputs.
#include "baselines/opencv_rgbd_odometry.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>

#include "eval/evaluate.h"
#include "io/dataset.h"
#include "sim/simulator.h"
#include "support/test_support.h"
#include "util/error.h"
#include "util/options.h"

namespace inspectmap {
namespace {

namespace fs = std::filesystem;
using test::SharedDataDir;

std::string ReadBytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

double Ate(const Dataset& dataset, const Trajectory& est) {
  EXPECT_TRUE(dataset.ground_truth().has_value());
  return Evaluate(*dataset.ground_truth(), est, EvalOptions{}).ate_trans_m.rmse;
}

OpenCvRgbdOdometryRun Odometry(const Dataset& d, const std::string& method,
                               OpenCvRgbdOdometryOptions o = {}) {
  o.method = method;
  return RunOpenCvRgbdOdometry(d, o, 0.02);
}

// ---------------------------------------------------------------- real TUM slices

struct RealCase {
  const char* sequence;
  const char* method;
  size_t pairs;
  double measured_ate_m;  // docs/baselines.md
};

class RealTum : public ::testing::TestWithParam<RealCase> {};

TEST_P(RealTum, AteWithinMeasuredTolerance) {
  const RealCase c = GetParam();
  const std::string rel = std::string("tum/rgbd_dataset_") + c.sequence;
  IM_REQUIRE_SHARED_DATA(rel);
  const auto d = OpenDataset(SharedDataDir() / rel);
  const OpenCvRgbdOdometryRun run = Odometry(*d, c.method);
  EXPECT_EQ(run.pairs, c.pairs);
  EXPECT_EQ(run.lost, 0u);
  EXPECT_EQ(run.trajectory.size(), c.pairs);
  const double ate = Ate(*d, run.trajectory);
  std::printf("%s %s: ATE %.5f m (measured %.5f), %.1f ms/frame\n", c.sequence, c.method, ate,
              c.measured_ate_m, run.odometry_ms_mean);
  EXPECT_LT(ate, c.measured_ate_m * 1.3);
  EXPECT_GT(ate, 0.0);
}

INSTANTIATE_TEST_SUITE_P(
    Slices, RealTum,
    ::testing::Values(RealCase{"freiburg1_xyz", "rgbd", 32, 0.005572},
                      RealCase{"freiburg1_xyz", "icp", 32, 0.005073},
                      RealCase{"freiburg1_xyz", "rgbdicp", 32, 0.006484},
                      RealCase{"freiburg1_desk", "rgbd", 9, 0.003930},
                      RealCase{"freiburg1_desk", "icp", 9, 0.001461},
                      RealCase{"freiburg1_desk", "rgbdicp", 9, 0.002788}),
    [](const auto& info) {
      return std::string(info.param.sequence).substr(10) + "_" + info.param.method;
    });

TEST(OpenCvRgbdOdometry, DeterministicAndUndistortionHelpsOnXyz) {
  IM_REQUIRE_SHARED_DATA("tum/rgbd_dataset_freiburg1_xyz");
  const auto d = OpenDataset(SharedDataDir() / "tum/rgbd_dataset_freiburg1_xyz");
  OpenCvRgbdOdometryOptions o;
  o.max_frames = 12;
  const auto a = Odometry(*d, "rgbd", o), b = Odometry(*d, "rgbd", o);
  ASSERT_EQ(a.trajectory.size(), 12u);
  ASSERT_EQ(b.trajectory.size(), 12u);
  for (size_t i = 0; i < a.trajectory.size(); ++i) {
    EXPECT_EQ(a.trajectory.poses[i].t_ns, b.trajectory.poses[i].t_ns);
    EXPECT_MATRIX_NEAR(a.trajectory.poses[i].world_from_body.matrix(),
                       b.trajectory.poses[i].world_from_body.matrix(), 0.0);
  }
  // The first pose is the origin; the stamps are the colour stamps.
  EXPECT_MATRIX_NEAR(a.trajectory.poses[0].world_from_body.matrix(),
                     Eigen::Matrix4d::Identity(), 0.0);
  EXPECT_EQ(a.trajectory.poses[0].t_ns, d->cameras()[0].records[0].t_ns);
  // fr1 has strong radial distortion: switching undistortion off changes the result
  // (and warns).
  o.undistort = false;
  const auto c = Odometry(*d, "rgbd", o);
  ASSERT_FALSE(c.warnings.empty());
  EXPECT_NE(c.warnings.back().find("distortion is ignored"), std::string::npos);
  EXPECT_GT((c.trajectory.poses.back().world_from_body.translation() -
             a.trajectory.poses.back().world_from_body.translation())
                .norm(),
            1e-5);
}

// ---------------------------------------------------------------- simulated run

// 3 s of the office_desk hand-held scenario, 640x480 at 15 Hz (45 frames, Kinect-like
// depth noise), simulated once for the suite.
class SimulatedDesk : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir();
    sim::ScenarioOptions s =
        sim::LoadScenario(fs::path(INSPECTMAP_CONFIGS_DIR) / "sim/office_desk_handheld.yaml");
    s.format = "tum";
    s.duration_s = 3.0;
    s.camera.rate_hz = 15;
    sim::Simulate(s, data());
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static fs::path data() { return dir_->path() / "desk"; }
  static std::unique_ptr<Dataset> Open(const fs::path& root) {
    DatasetOptions o;
    o.type = "tum";
    o.calibration = (root / "calibration.yaml").string();
    return OpenDataset(root, o);
  }
  // A copy of the simulated run to damage.
  static fs::path Copy(const test::TempDir& to) {
    const fs::path dst = to.path() / "desk";
    fs::copy(data(), dst, fs::copy_options::recursive);
    return dst;
  }
  static test::TempDir* dir_;
};
test::TempDir* SimulatedDesk::dir_ = nullptr;

TEST_F(SimulatedDesk, IcpAndRgbdAccuracy) {
  const auto d = Open(data());
  ASSERT_EQ(d->cameras()[0].records.size(), 45u);
  const auto icp = Odometry(*d, "icp");
  const auto rgbd = Odometry(*d, "rgbd");
  EXPECT_EQ(icp.lost, 0u);
  EXPECT_EQ(rgbd.lost, 0u);
  const double ate_icp = Ate(*d, icp.trajectory), ate_rgbd = Ate(*d, rgbd.trajectory);
  std::printf("simulated desk: ICP ATE %.5f m, RGBD ATE %.5f m\n", ate_icp, ate_rgbd);
  // Measured 0.01024 m (icp) and 0.08858 m (rgbd), docs/baselines.md.
  EXPECT_LT(ate_icp, 0.01024 * 1.3);
  EXPECT_LT(ate_rgbd, 0.08858 * 1.3);
  EXPECT_LT(ate_icp, ate_rgbd);
}

TEST_F(SimulatedDesk, BlackOutDepthFrameIsLostNotInvented) {
  test::TempDir tmp;
  const fs::path root = Copy(tmp);
  auto d = Open(root);
  const size_t k = 20;  // black out the depth partner of colour frame 20
  const auto pairs = d->AssociateRgbd(0.02);
  ASSERT_EQ(pairs.size(), 45u);
  const ImageRecord& depth_rec = d->depth()->records[pairs[k].depth_index];
  cv::imwrite(depth_rec.path.string(), cv::Mat(480, 640, CV_16UC1, cv::Scalar(0)));
  d = Open(root);
  const auto run = Odometry(*d, "icp");
  EXPECT_EQ(run.pairs, 45u);
  EXPECT_EQ(run.lost, 1u);
  EXPECT_EQ(run.reanchors, 0u);
  EXPECT_EQ(run.tracked, 44u);
  ASSERT_EQ(run.trajectory.size(), 44u);
  const TimeNs lost_t = d->cameras()[0].records[pairs[k].color_index].t_ns;
  for (const TrajectoryPose& p : run.trajectory.poses) EXPECT_NE(p.t_ns, lost_t);
  EXPECT_EQ(run.frames[k].status, OdometryFrameStatus::kLost);
  EXPECT_EQ(run.frames[k].reason, "no valid depth pixel");
  EXPECT_EQ(run.frames[k].valid_depth_pixels, 0);
  EXPECT_EQ(run.frames[k + 1].status, OdometryFrameStatus::kTracked);
  // The next frame is matched against the last good one: the chain holds.
  EXPECT_LT(Ate(*d, run.trajectory), 0.01024 * 1.3);
  const std::string csv = OdometryTimingCsv(run);
  EXPECT_NE(csv.find(",lost,0,"), std::string::npos) << csv;
}

TEST_F(SimulatedDesk, UnreadableAndBlackColourImagesAreLost) {
  test::TempDir tmp;
  const fs::path root = Copy(tmp);
  auto d = Open(root);
  const auto pairs = d->AssociateRgbd(0.02);
  // Frame 5: truncated PNG. Frame 30: an all-black colour image.
  const fs::path bad = d->cameras()[0].records[pairs[5].color_index].path;
  std::string bytes = ReadBytes(bad);
  test::WriteText(bad, bytes.substr(0, bytes.size() / 2));
  cv::imwrite(d->cameras()[0].records[pairs[30].color_index].path.string(),
              cv::Mat(480, 640, CV_8UC3, cv::Scalar(0, 0, 0)));
  d = Open(root);
  const auto run = Odometry(*d, "rgbd");
  EXPECT_EQ(run.frames[5].status, OdometryFrameStatus::kLost);
  EXPECT_NE(run.frames[5].reason.find("unreadable image"), std::string::npos) << run.frames[5].reason;
  EXPECT_NE(run.frames[5].reason.find("truncated PNG"), std::string::npos) << run.frames[5].reason;
  EXPECT_EQ(run.frames[30].status, OdometryFrameStatus::kLost) << run.frames[30].reason;
  EXPECT_NE(run.frames[30].reason.find("compute() failed"), std::string::npos)
      << run.frames[30].reason;
  EXPECT_EQ(run.frames[6].status, OdometryFrameStatus::kTracked);
  EXPECT_EQ(run.frames[31].status, OdometryFrameStatus::kTracked);
  EXPECT_EQ(run.lost, 2u);
  EXPECT_EQ(run.trajectory.size(), 43u);
}

TEST_F(SimulatedDesk, PersistentFailureReanchorsAfterMaxConsecutiveLost) {
  const auto d = Open(data());
  OpenCvRgbdOdometryOptions o;
  o.max_translation_m = 1e-6;  // every real motion is above the limit: compute() fails
  o.max_consecutive_lost = 3;
  const auto run = Odometry(*d, "icp", o);
  // Frame 0 is the origin; of frames 1..44 every 4th failure re-anchors.
  EXPECT_EQ(run.tracked, 1u);
  EXPECT_EQ(run.trajectory.size(), 1u);
  EXPECT_EQ(run.lost, 44u);
  EXPECT_EQ(run.reanchors, 11u);
  EXPECT_EQ(run.frames[1].status, OdometryFrameStatus::kLost);
  EXPECT_EQ(run.frames[4].status, OdometryFrameStatus::kReanchor);
  EXPECT_EQ(run.frames[8].status, OdometryFrameStatus::kReanchor);
  EXPECT_NE(run.frames[4].reason.find("re-anchored"), std::string::npos);
  // The summary lists every lost frame and cannot be evaluated on one pose.
  const std::string json = OdometrySummaryJson(run, o, &*d->ground_truth());
  EXPECT_NE(json.find("\"reanchors\": 11"), std::string::npos) << json;
  EXPECT_NE(json.find("\"error\""), std::string::npos) << json;
}

TEST_F(SimulatedDesk, WritesTheRunFiles) {
  const auto d = Open(data());
  OpenCvRgbdRunConfig config;
  config.opencv_rgbd.method = "icp";
  config.opencv_rgbd.max_frames = 40;  // the first ~25 are too collinear to align
  const auto run = RunOpenCvRgbdOdometry(*d, config.opencv_rgbd, 0.02);
  EXPECT_EQ(run.pairs, 40u);
  test::TempDir out;
  WriteOpenCvRgbdOdometryRun(out.path(), run, config, &*d->ground_truth());
  const Trajectory back = ReadTrajectory(out / "trajectory.txt");
  ASSERT_EQ(back.size(), 40u);
  EXPECT_EQ(back.poses[3].t_ns, run.trajectory.poses[3].t_ns);
  EXPECT_MATRIX_NEAR(back.poses[3].world_from_body.matrix(),
                     run.trajectory.poses[3].world_from_body.matrix(), 1e-12);
  // config.yaml reads back into the same options.
  OpenCvRgbdRunConfig again;
  ReadOptionsFile(out / "config.yaml", "", &again);
  EXPECT_EQ(again.opencv_rgbd.method, "icp");
  EXPECT_EQ(again.opencv_rgbd.max_frames, 40);
  EXPECT_EQ(again.opencv_rgbd.iteration_counts, config.opencv_rgbd.iteration_counts);
  std::ifstream csv(out / "timing.csv");
  std::string line;
  int lines = 0;
  while (std::getline(csv, line)) ++lines;
  EXPECT_EQ(lines, 41);
  std::ifstream js(out / "summary.json");
  const std::string json((std::istreambuf_iterator<char>(js)), std::istreambuf_iterator<char>());
  EXPECT_NE(json.find("\"ate_rmse_m\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"method\": \"icp\""), std::string::npos) << json;
}

// ---------------------------------------------------------------- options, bad input

TEST(OpenCvRgbdOdometryOptions, CheckNamesTheBadOption) {
  OpenCvRgbdOdometryOptions o;
  EXPECT_NO_THROW(o.Check());
  const auto expect_bad = [](OpenCvRgbdOdometryOptions bad, const std::string& name) {
    try {
      bad.Check();
      ADD_FAILURE() << "no error for " << name;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("'" + name + "'"), std::string::npos) << e.what();
    }
  };
  o.method = "dvo";
  expect_bad(o, "method");
  o = {};
  o.max_depth_m = 0.0;
  expect_bad(o, "max_depth_m");
  o = {};
  o.iteration_counts = {7, 7.5, 7, 10};
  expect_bad(o, "iteration_counts");
  o = {};
  o.min_gradient_magnitudes = {10, 10};
  expect_bad(o, "min_gradient_magnitudes");
  o = {};
  o.max_points_part = 1.5;
  expect_bad(o, "max_points_part");
  o = {};
  o.max_consecutive_lost = -1;
  expect_bad(o, "max_consecutive_lost");
  o = {};
  o.threads = 0;
  expect_bad(o, "threads");
}

TEST(OpenCvRgbdOdometry, NeedsADepthStream) {
  IM_REQUIRE_SHARED_DATA("euroc/V1_01_easy_first95");
  const auto d = OpenDataset(SharedDataDir() / "euroc/V1_01_easy_first95");
  try {
    RunOpenCvRgbdOdometry(*d, {}, 0.02);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no depth stream"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace inspectmap
