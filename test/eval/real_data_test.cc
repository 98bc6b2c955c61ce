// Evaluation on the shared real data: ORB-SLAM3 baselines against the numbers their
// README gives (TUM evaluate_ate / Sim(3)), and a real EuRoC ground truth against
// itself perturbed by known transforms, written in every trajectory format.
#include <gtest/gtest.h>

#include "eval/evaluate.h"
#include "support/test_support.h"

namespace inspectmap {
namespace {

using test::SharedDataDir;

TEST(RealData, OrbSlam3TumFr1XyzMatchesEvaluateAte) {
  IM_REQUIRE_SHARED_DATA("baselines/orbslam3/tum_fr1_xyz_first37_rgbd");
  const Trajectory ref =
      ReadTrajectory(SharedDataDir() / "tum/rgbd_dataset_freiburg1_xyz/groundtruth.txt");
  const Trajectory est = ReadTrajectory(
      SharedDataDir() / "baselines/orbslam3/tum_fr1_xyz_first37_rgbd/CameraTrajectory.txt");
  EvalOptions o;  // se3, 0.02 s: evaluate_ate.py's defaults
  const EvalResult r = Evaluate(ref, est, o);
  EXPECT_EQ(r.matched, 32u);
  // The README's number, to its printed precision ...
  EXPECT_NEAR(r.ate_trans_m.rmse, 0.0054, 0.00005);
  // ... and to 9 digits as printed by a numpy transcription of evaluate_ate.py's steps
  // (associate, Horn align, rmse/mean/median/std/min/max).
  EXPECT_NEAR(r.ate_trans_m.rmse, 0.005412250, 1e-9);
  EXPECT_NEAR(r.ate_trans_m.mean, 0.004940511, 1e-9);
  EXPECT_NEAR(r.ate_trans_m.median, 0.004613639, 1e-9);
  EXPECT_NEAR(r.ate_trans_m.std, 0.002209933, 1e-9);
  EXPECT_NEAR(r.ate_trans_m.min, 0.000849123, 1e-9);
  EXPECT_NEAR(r.ate_trans_m.max, 0.009768948, 1e-9);
  // RPE at 1 frame over all pairs (evo_rpe --delta 1 --all_pairs definition).
  ASSERT_EQ(r.rpe.size(), 1u);
  EXPECT_EQ(r.rpe[0].pairs.size(), 31u);
  EXPECT_NEAR(r.rpe[0].trans_m.rmse, 0.005390014, 1e-9);
  EXPECT_NEAR(r.rpe[0].rot_deg.rmse, 0.412526356, 1e-8);
  EXPECT_NEAR(r.completeness, 0.04, 0.002);  // 1.2 s of the 30 s ground truth

  // The 6-keyframe file reads and evaluates too.
  const Trajectory kf = ReadTrajectory(
      SharedDataDir() / "baselines/orbslam3/tum_fr1_xyz_first37_rgbd/KeyFrameTrajectory.txt");
  EXPECT_EQ(Evaluate(ref, kf, o).matched, kf.size());
}

TEST(RealData, OrbSlam3KittiMonoSim3) {
  IM_REQUIRE_SHARED_DATA("baselines/orbslam3/kitti_07_first160_mono");
  TrajectoryReadOptions ro;
  ro.kitti_times_file = SharedDataDir() / "kitti/07_first160/times.txt";
  const Trajectory ref =
      ReadTrajectory(SharedDataDir() / "kitti/07_first160/poses_07_first160_from_egusa.txt", ro);
  const Trajectory est = ReadTrajectory(
      SharedDataDir() / "baselines/orbslam3/kitti_07_first160_mono/KeyFrameTrajectory.txt");
  EvalOptions o;
  o.align = "sim3";
  const EvalResult r = Evaluate(ref, est, o);
  EXPECT_EQ(r.matched, 71u);
  EXPECT_NEAR(r.ate_trans_m.rmse, 0.325, 0.0005);
  EXPECT_NEAR(r.scale, 8.68, 0.005);
  EXPECT_FALSE(r.drift.available());  // 90.6 m < 100 m: n/a
  EXPECT_NEAR(r.ref_path_length_m, 90.6, 0.5);
  // Without scale the monocular estimate is far off.
  o.align = "se3";
  EXPECT_GT(Evaluate(ref, est, o).ate_trans_m.rmse, 5.0);
}

class EurocSelf : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = SharedDataDir() / "euroc/groundtruth/V1_01_easy.txt";
    if (!std::filesystem::exists(path_)) {
      if (test::SharedDataRequired()) FAIL() << "missing " << path_;
      GTEST_SKIP() << "missing " << path_;
    }
    ref_ = ReadTrajectory(path_);
  }
  // The ground truth expressed in another world: est = S^-1 * ref.
  Trajectory Perturbed(const Sim3& ref_from_est) const {
    Trajectory est = ref_;
    const Sim3 inv = ref_from_est.inverse();
    for (TrajectoryPose& p : est.poses) {
      p.world_from_body =
          SE3(inv.rotation() * p.world_from_body.rotation(), inv * p.world_from_body.translation());
      p.velocity_in_world.reset();
      p.gyro_bias.reset();
      p.accel_bias.reset();
    }
    return est;
  }
  std::filesystem::path path_;
  Trajectory ref_;
};

TEST_F(EurocSelf, KnownSim3AndSe3ComeBackExactlyInEveryFormat) {
  const Sim3 S(0.37, SO3::Exp(Eigen::Vector3d(0.4, -1.0, 2.2)), Eigen::Vector3d(12, -4, 1.5));
  const Trajectory est = Perturbed(S);
  test::TempDir dir;
  struct Case {
    const char* file;
    TrajectoryFormat format;
  };
  for (const Case& c :
       {Case{"est.txt", TrajectoryFormat::kTum}, Case{"est.csv", TrajectoryFormat::kEuroc},
        Case{"est.kitti13", TrajectoryFormat::kKittiTimed},
        Case{"est.kitti", TrajectoryFormat::kKitti}}) {
    SCOPED_TRACE(c.file);
    WriteTrajectory(dir / c.file, est, c.format);
    TrajectoryReadOptions ro;
    if (c.format == TrajectoryFormat::kKitti) {
      std::string times;
      for (const TrajectoryPose& p : est.poses) times += FormatSeconds(p.t_ns) + "\n";
      test::WriteText(dir / "times.txt", times);
      ro.kitti_times_file = dir / "times.txt";
    }
    const Trajectory back = ReadTrajectory(dir / c.file, ro);
    EvalOptions o;
    o.align = "sim3";
    const EvalResult r = Evaluate(ref_, back, o);
    EXPECT_EQ(r.matched, ref_.size());
    EXPECT_NEAR(r.scale, 0.37, 1e-9);
    EXPECT_MATRIX_NEAR(r.ref_from_est.matrix(), S.matrix(), 1e-7);
    EXPECT_LT(r.ate_trans_m.max, 1e-6);
    EXPECT_LT(r.ate_rot_deg.max, 1e-4);
    EXPECT_LT(r.rpe[0].trans_m.max, 1e-6);
  }
  // SE(3): a rigid perturbation with scale exactly 1.
  const Sim3 R(1.0, S.rotation(), S.translation());
  EvalOptions o;
  const EvalResult r = Evaluate(ref_, Perturbed(R), o);
  EXPECT_DOUBLE_EQ(r.scale, 1.0);
  EXPECT_MATRIX_NEAR(r.ref_from_est.matrix(), R.matrix(), 1e-9);
  EXPECT_LT(r.ate_trans_m.max, 1e-9);
  EXPECT_NEAR(r.completeness, 1.0, 1e-12);
}

TEST_F(EurocSelf, PosYawAndDriftAndInterpolation) {
  const Sim3 Y(1.0, SO3::Exp(Eigen::Vector3d(0, 0, 0.9)), Eigen::Vector3d(-3, 2, 0.25));
  EvalOptions o;
  o.align = "posyaw";
  o.rpe_unit = "metres";
  o.rpe_deltas = {1, 5};
  o.drift_lengths_m = {10, 20};
  const EvalResult r = Evaluate(ref_, Perturbed(Y), o);
  EXPECT_MATRIX_NEAR(r.ref_from_est.matrix(), Y.matrix(), 1e-9);
  EXPECT_LT(r.ate_trans_m.max, 1e-9);
  EXPECT_GT(r.rpe[1].pairs.size(), 1000u);
  EXPECT_LT(r.rpe[1].trans_m.max, 1e-9);
  EXPECT_TRUE(r.drift.available());
  EXPECT_LT(r.drift.trans_percent, 1e-7);

  // Estimate stamped 2.5 ms after every ground-truth stamp, at the interpolated pose:
  // nearest association is off by 2.5 ms of motion; interpolation is exact.
  Trajectory shifted;
  for (size_t i = 0; i + 1 < ref_.size(); ++i) {
    const TimeNs t = ref_.poses[i].t_ns + 2'500'000;
    shifted.poses.push_back({t, *ref_.PoseAt(t), {}, {}, {}});
  }
  EvalOptions n;
  n.align = "none";
  const EvalResult nearest = Evaluate(ref_, shifted, n);
  n.interpolate_ref = true;
  const EvalResult interp = Evaluate(ref_, shifted, n);
  EXPECT_EQ(interp.matched, shifted.size());
  EXPECT_LT(interp.ate_trans_m.max, 1e-9);
  EXPECT_GT(nearest.ate_trans_m.mean, 100 * interp.ate_trans_m.mean + 1e-5);
}

}  // namespace
}  // namespace inspectmap
