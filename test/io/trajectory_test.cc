#include "io/trajectory.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "support/test_support.h"
#include "util/error.h"
#include "util/text_file.h"

namespace inspectmap {
namespace {

using test::SharedDataDir;

Eigen::Quaterniond Q(double w, double x, double y, double z) {
  return Eigen::Quaterniond(w, x, y, z).normalized();
}

// Same rotation (q and -q are equal).
void ExpectSameRotation(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b, double tol) {
  EXPECT_NEAR(std::abs(a.dot(b)), 1.0, tol) << a.coeffs().transpose() << " vs "
                                            << b.coeffs().transpose();
  EXPECT_MATRIX_NEAR(a.toRotationMatrix(), b.toRotationMatrix(), tol);
}

// Runs `read` and returns the InputError it throws (fails the test if none).
template <typename F>
InputError ExpectInputError(F read) {
  try {
    read();
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError thrown";
  return InputError("none");
}

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// ---------------------------------------------------------------------------------
// Real files

TEST(TrajectoryReal, EurocGroundTruthInTumFormat) {
  IM_REQUIRE_SHARED_DATA("euroc/groundtruth/V1_01_easy.txt");
  TrajectoryReadInfo info;
  const Trajectory traj =
      ReadTrajectory(SharedDataDir() / "euroc/groundtruth/V1_01_easy.txt", {}, &info);
  EXPECT_EQ(info.format, TrajectoryFormat::kTum);
  EXPECT_EQ(info.time_unit, TimeUnit::kSeconds);
  ASSERT_EQ(traj.size(), 28712u);  // 28713 lines, one '#' header
  // "1403715274.30214 0.878612 2.142470 0.947262 -0.828459 -0.058956 -0.553641 0.060514"
  EXPECT_EQ(traj.start_ns(), 1403715274302140000);
  EXPECT_EQ(traj.end_ns(), 1403715417857140000);
  const SE3& first = traj.poses.front().world_from_body;
  EXPECT_DOUBLE_EQ(first.translation().x(), 0.878612);
  EXPECT_DOUBLE_EQ(first.translation().y(), 2.142470);
  EXPECT_DOUBLE_EQ(first.translation().z(), 0.947262);
  ExpectSameRotation(first.quaternion(), Q(0.060514, -0.828459, -0.058956, -0.553641), 1e-12);
  EXPECT_EQ(traj.poses[1].t_ns - traj.poses[0].t_ns, 5'000'000);  // 200 Hz
  EXPECT_FALSE(traj.poses[0].velocity_in_world.has_value());
  EXPECT_NEAR(traj.duration_s(), 143.555, 1e-9);
}

TEST(TrajectoryReal, TumFr1XyzGroundTruth) {
  IM_REQUIRE_SHARED_DATA("tum/rgbd_dataset_freiburg1_xyz/groundtruth.txt");
  TrajectoryReadInfo info;
  const Trajectory traj = ReadTrajectory(
      SharedDataDir() / "tum/rgbd_dataset_freiburg1_xyz/groundtruth.txt", {}, &info);
  EXPECT_EQ(info.format, TrajectoryFormat::kTum);
  EXPECT_EQ(info.time_unit, TimeUnit::kSeconds);
  EXPECT_EQ(info.producer, "TUM RGB-D ground truth");
  ASSERT_EQ(traj.size(), 3000u);
  // "1305031098.6659 1.3563 0.6305 1.6380 0.6132 0.5962 -0.3311 -0.3986"
  EXPECT_EQ(traj.start_ns(), 1305031098665900000);
  EXPECT_EQ(traj.end_ns(), 1305031128755500000);
  const SE3& first = traj.poses.front().world_from_body;
  EXPECT_DOUBLE_EQ(first.translation().x(), 1.3563);
  EXPECT_DOUBLE_EQ(first.translation().y(), 0.6305);
  EXPECT_DOUBLE_EQ(first.translation().z(), 1.6380);
  ExpectSameRotation(first.quaternion(), Q(-0.3986, 0.6132, 0.5962, -0.3311), 1e-12);
}

TEST(TrajectoryReal, EurocCsvWithVelocityAndBiases) {
  const std::string rel = "euroc/V1_02_medium_imu_gt_slice/mav0/gt0/data.csv";
  IM_REQUIRE_SHARED_DATA(rel);
  TrajectoryReadInfo info;
  const Trajectory traj = ReadTrajectory(SharedDataDir() / rel, {}, &info);
  EXPECT_EQ(info.format, TrajectoryFormat::kEuroc);
  EXPECT_EQ(info.time_unit, TimeUnit::kNanoseconds);
  EXPECT_EQ(info.producer, "EuRoC ground truth");
  ASSERT_EQ(traj.size(), 3340u);
  // 1403715524922140000,0.515292,1.996597,0.971028,0.161869,0.790012,-0.205215,0.554587,
  // -0.006748,-0.01478,-0.00455,-0.002153,0.020744,0.075806,-0.013337,0.103464,0.093086
  const TrajectoryPose& p = traj.poses.front();
  EXPECT_EQ(p.t_ns, 1403715524922140000);
  EXPECT_EQ(traj.end_ns(), 1403715608397140000);
  EXPECT_MATRIX_NEAR(p.world_from_body.translation(), Eigen::Vector3d(0.515292, 1.996597, 0.971028),
                     0.0);
  ExpectSameRotation(p.world_from_body.quaternion(), Q(0.161869, 0.790012, -0.205215, 0.554587),
                     1e-12);
  ASSERT_TRUE(p.velocity_in_world && p.gyro_bias && p.accel_bias);
  EXPECT_MATRIX_NEAR(*p.velocity_in_world, Eigen::Vector3d(-0.006748, -0.01478, -0.00455), 0.0);
  EXPECT_MATRIX_NEAR(*p.gyro_bias, Eigen::Vector3d(-0.002153, 0.020744, 0.075806), 0.0);
  EXPECT_MATRIX_NEAR(*p.accel_bias, Eigen::Vector3d(-0.013337, 0.103464, 0.093086), 0.0);
  EXPECT_EQ(traj.poses[1].t_ns - p.t_ns, 25'000'000);  // every 5th row of 200 Hz
}

TEST(TrajectoryReal, KittiPosesWithTimes) {
  IM_REQUIRE_SHARED_DATA("kitti/07_first160/poses_07_first160_from_egusa.txt");
  const auto dir = SharedDataDir() / "kitti/07_first160";
  TrajectoryReadOptions options;
  options.kitti_times_file = dir / "times.txt";
  TrajectoryReadInfo info;
  const Trajectory traj = ReadTrajectory(dir / "poses_07_first160_from_egusa.txt", options, &info);
  EXPECT_EQ(info.format, TrajectoryFormat::kKitti);
  ASSERT_EQ(traj.size(), 160u);
  const SE3& first = traj.poses.front().world_from_body;
  EXPECT_LT(first.translation().norm(), 1e-12);
  EXPECT_LT(first.rotation().angle(), 1e-9);
  // Last line: ... -7.696463e+01 ... 9.352274e-01 ... 1.568785e+01
  EXPECT_MATRIX_NEAR(traj.poses.back().world_from_body.translation(),
                     Eigen::Vector3d(-76.96463, 0.9352274, 15.68785), 1e-12);
  EXPECT_EQ(traj.start_ns(), 0);
  EXPECT_EQ(traj.poses[1].t_ns, 103875200);   // times.txt line 2: 1.038752e-01
  EXPECT_EQ(traj.end_ns(), 16533760000);      // times.txt line 160: 1.653376e+01
  EXPECT_NEAR(traj.path_length_m(), 90.6, 0.5);  // per the data README

  // Without times.txt: frame index * period.
  const Trajectory by_index = ReadTrajectory(dir / "poses_07_first160_from_egusa.txt");
  ASSERT_EQ(by_index.size(), 160u);
  EXPECT_EQ(by_index.poses[159].t_ns, 159 * 100'000'000LL);
}

TEST(TrajectoryReal, OrbSlam3Outputs) {
  const std::string fr1 = "baselines/orbslam3/tum_fr1_xyz_first37_rgbd";
  const std::string cam_rel = fr1 + "/CameraTrajectory.txt";
  IM_REQUIRE_SHARED_DATA(cam_rel);
  TrajectoryReadInfo info;
  const Trajectory cam = ReadTrajectory(SharedDataDir() / fr1 / "CameraTrajectory.txt", {}, &info);
  EXPECT_EQ(cam.size(), 32u);
  EXPECT_EQ(info.format, TrajectoryFormat::kTum);
  EXPECT_EQ(info.time_unit, TimeUnit::kSeconds);
  EXPECT_EQ(info.producer, "ORB-SLAM3 CameraTrajectory");
  EXPECT_EQ(info.description, "TUM (t tx ty tz qx qy qz qw), seconds, 32 poses");
  EXPECT_EQ(cam.start_ns(), 1305031102175304000);
  EXPECT_EQ(cam.end_ns(), 1305031103375327000);
  ExpectSameRotation(cam.poses[1].world_from_body.quaternion(),
                     Q(0.999992549, -0.001925371, -0.003037859, -0.001393904), 1e-12);

  const Trajectory kf = ReadTrajectory(SharedDataDir() / fr1 / "KeyFrameTrajectory.txt", {}, &info);
  EXPECT_EQ(kf.size(), 6u);
  EXPECT_EQ(info.producer, "ORB-SLAM3 KeyFrameTrajectory");

  const std::string kitti = "baselines/orbslam3/kitti_07_first160_mono/KeyFrameTrajectory.txt";
  IM_REQUIRE_SHARED_DATA(kitti);
  const Trajectory kkf = ReadTrajectory(SharedDataDir() / kitti, {}, &info);
  EXPECT_EQ(kkf.size(), 71u);
  EXPECT_EQ(info.time_unit, TimeUnit::kSeconds);  // stamps from times.txt, start at 0
  EXPECT_EQ(kkf.start_ns(), 0);
  EXPECT_EQ(kkf.end_ns(), 16533760000);
}

// ---------------------------------------------------------------------------------
// Synthetic round trips

Trajectory MakeTrajectory(int n, bool inertial, TimeNs t0, TimeNs step) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Trajectory traj;
  for (int i = 0; i < n; ++i) {
    TrajectoryPose p;
    p.t_ns = t0 + i * step + (i % 3);  // odd ns
    const Eigen::Vector3d phi(u(rng) * 3.0, u(rng) * 3.0, u(rng) * 3.0);
    p.world_from_body = SE3(SO3::Exp(phi), Eigen::Vector3d(u(rng) * 100, u(rng), u(rng) * 1e-3));
    if (inertial) {
      p.velocity_in_world = Eigen::Vector3d(u(rng), u(rng), u(rng));
      p.gyro_bias = Eigen::Vector3d(u(rng), u(rng), u(rng)) * 1e-3;
      p.accel_bias = Eigen::Vector3d(u(rng), u(rng), u(rng)) * 1e-2;
    }
    traj.poses.push_back(p);
  }
  return traj;
}

void ExpectSameTrajectory(const Trajectory& a, const Trajectory& b, bool times, bool inertial) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    if (times) {
      EXPECT_EQ(a.poses[i].t_ns, b.poses[i].t_ns) << i;
    }
    EXPECT_MATRIX_NEAR(a.poses[i].world_from_body.translation(),
                       b.poses[i].world_from_body.translation(), 1e-9);
    ExpectSameRotation(a.poses[i].world_from_body.quaternion(),
                       b.poses[i].world_from_body.quaternion(), 1e-9);
    ASSERT_EQ(b.poses[i].velocity_in_world.has_value(), inertial);
    if (inertial) {
      EXPECT_MATRIX_NEAR(*a.poses[i].velocity_in_world, *b.poses[i].velocity_in_world, 0.0);
      EXPECT_MATRIX_NEAR(*a.poses[i].gyro_bias, *b.poses[i].gyro_bias, 0.0);
      EXPECT_MATRIX_NEAR(*a.poses[i].accel_bias, *b.poses[i].accel_bias, 0.0);
    }
  }
}

TEST(TrajectoryRoundTrip, EveryFormat) {
  test::TempDir dir;
  struct Case {
    TrajectoryFormat format;
    const char* name;
    bool inertial;
    TimeUnit unit;
  };
  const Case cases[] = {
      {TrajectoryFormat::kTum, "a.txt", false, TimeUnit::kSeconds},
      {TrajectoryFormat::kEuroc, "b.csv", true, TimeUnit::kNanoseconds},
      {TrajectoryFormat::kEuroc, "c.csv", false, TimeUnit::kNanoseconds},
      {TrajectoryFormat::kKittiTimed, "d.txt", false, TimeUnit::kSeconds},
  };
  const Trajectory traj = MakeTrajectory(50, true, 1403715274302140123, 5'000'017);
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    Trajectory in = traj;
    if (!c.inertial)
      for (auto& p : in.poses) p.velocity_in_world.reset();
    WriteTrajectory(dir / c.name, in, c.format);
    TrajectoryReadInfo info;
    const Trajectory out = ReadTrajectory(dir / c.name, {}, &info);
    EXPECT_EQ(info.format, c.format);
    EXPECT_EQ(info.time_unit, c.unit);
    ExpectSameTrajectory(in, out, true, c.inertial);
  }
  // No temporary file left behind.
  for (const auto& entry : std::filesystem::directory_iterator(dir.path()))
    EXPECT_FALSE(Contains(entry.path().filename().string(), ".tmp-")) << entry.path();
}

TEST(TrajectoryRoundTrip, KittiWithPeriod) {
  test::TempDir dir;
  Trajectory traj = MakeTrajectory(20, false, 0, 0);
  for (size_t i = 0; i < traj.size(); ++i) traj.poses[i].t_ns = i * 50'000'000LL;
  WriteTrajectory(dir / "00.txt", traj, TrajectoryFormat::kKitti);
  std::ifstream in(dir / "00.txt");
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(SplitFields(line).size(), 12u);
  TrajectoryReadOptions options;
  options.kitti_period_s = 0.05;
  TrajectoryReadInfo info;
  const Trajectory out = ReadTrajectory(dir / "00.txt", options, &info);
  EXPECT_EQ(info.format, TrajectoryFormat::kKitti);
  EXPECT_EQ(info.producer, "KITTI odometry poses");
  ExpectSameTrajectory(traj, out, true, false);
}

TEST(TrajectoryRoundTrip, AutoFormatFromExtension) {
  test::TempDir dir;
  const Trajectory traj = MakeTrajectory(3, false, 5, 1000);
  WriteTrajectory(dir / "t.csv", traj, TrajectoryFormat::kAuto);
  WriteTrajectory(dir / "t.txt", traj, TrajectoryFormat::kAuto);
  TrajectoryReadInfo info;
  ReadTrajectory(dir / "t.csv", {}, &info);
  EXPECT_EQ(info.format, TrajectoryFormat::kEuroc);
  EXPECT_EQ(info.time_unit, TimeUnit::kNanoseconds);  // integer stamps in a csv
  const Trajectory back = ReadTrajectory(dir / "t.txt", {}, &info);  // "0.000000005 ..."
  EXPECT_EQ(info.format, TrajectoryFormat::kTum);
  EXPECT_EQ(info.time_unit, TimeUnit::kSeconds);
  ExpectSameTrajectory(traj, back, true, false);
}

// ---------------------------------------------------------------------------------
// Time units

TEST(TrajectoryTimeUnit, OrbSlam3EurocModeIsNanoseconds) {
  test::TempDir dir;
  // As ORB-SLAM3 SaveTrajectoryEuRoC writes it: `fixed << setprecision(6) << 1e9*t`.
  test::WriteText(dir / "f_dataset-MH01_mono.txt",
                  "1403636580838555648.000000 0.000000000 0.000000000 0.000000000 "
                  "0.000000000 0.000000000 0.000000000 1.000000000\n"
                  "1403636580888555520.000000 0.001 -0.002 0.003 0.0 0.0 0.0998334 0.9950042\n");
  TrajectoryReadInfo info;
  Trajectory t = ReadTrajectory(dir / "f_dataset-MH01_mono.txt", {}, &info);
  EXPECT_EQ(info.format, TrajectoryFormat::kTum);
  EXPECT_EQ(info.time_unit, TimeUnit::kNanoseconds);
  EXPECT_EQ(info.producer, "ORB-SLAM3 EuRoC-mode frame trajectory (f_*.txt)");
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t.poses[0].t_ns, 1403636580838555648);
  EXPECT_EQ(t.poses[1].t_ns, 1403636580888555520);

  // Plain integers, and e-notation (through double) in a keyframe file.
  test::WriteText(dir / "kf_dataset-MH01_mono.txt",
                  "1403636580838555648 0 0 0 0 0 0 1\n"
                  "1.40363658088856e+18 0 0 0 0 0 0 1\n"
                  "1403636580938555648.5 0 0 0 0 0 0 1\n");
  t = ReadTrajectory(dir / "kf_dataset-MH01_mono.txt", {}, &info);
  EXPECT_EQ(info.time_unit, TimeUnit::kNanoseconds);
  EXPECT_EQ(info.producer, "ORB-SLAM3 EuRoC-mode keyframe trajectory (kf_*.txt)");
  ASSERT_EQ(t.size(), 3u);
  EXPECT_EQ(t.poses[0].t_ns, 1403636580838555648);
  EXPECT_EQ(t.poses[1].t_ns, std::llround(1.40363658088856e+18));
  EXPECT_EQ(t.poses[2].t_ns, 1403636580938555649);  // .5 rounds up
}

TEST(TrajectoryTimeUnit, ExplicitUnitOverridesDetection) {
  test::TempDir dir;
  test::WriteText(dir / "rel.txt", "0 0 0 0 0 0 0 1\n5000000 1 0 0 0 0 0 1\n");
  TrajectoryReadOptions options;
  TrajectoryReadInfo info;
  EXPECT_EQ(ReadTrajectory(dir / "rel.txt", options, &info).end_ns(), 5000000 * kNsPerSecond);
  EXPECT_EQ(info.time_unit, TimeUnit::kSeconds);
  options.time_unit = TimeUnit::kNanoseconds;
  EXPECT_EQ(ReadTrajectory(dir / "rel.txt", options, &info).end_ns(), 5000000);
  EXPECT_EQ(info.time_unit, TimeUnit::kNanoseconds);
}

TEST(TrajectoryTimeUnit, SecondsParsedExactly) {
  test::TempDir dir;
  test::WriteText(dir / "s.txt", "1305031102.175304123 0 0 0 0 0 0 1\n1.5e9 0 0 0 0 0 0 1\n");
  const Trajectory t = ReadTrajectory(dir / "s.txt");
  EXPECT_EQ(t.poses[0].t_ns, 1305031102175304123);
  EXPECT_EQ(t.poses[1].t_ns, 1500000000LL * kNsPerSecond);
}

TEST(TrajectoryFormats, HeaderWithoutHashAndCsvWithoutVelocity) {
  test::TempDir dir;
  test::WriteText(dir / "h.csv",
                  "timestamp,x,y,z,qw,qx,qy,qz\n100,1,2,3,1,0,0,0\n200,1,2,3,0,1,0,0\n");
  TrajectoryReadInfo info;
  const Trajectory t = ReadTrajectory(dir / "h.csv", {}, &info);
  EXPECT_EQ(info.format, TrajectoryFormat::kEuroc);
  EXPECT_EQ(info.time_unit, TimeUnit::kNanoseconds);
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t.poses[1].t_ns, 200);
  ExpectSameRotation(t.poses[1].world_from_body.quaternion(), Q(0, 1, 0, 0), 0.0);
}

TEST(TrajectoryFormats, CommaSeparatedTumByHeader) {
  test::TempDir dir;
  const std::string row = "1.5,1,2,3,0,0,0.6,0.8\n";
  test::WriteText(dir / "a.csv", "timestamp,tx,ty,tz,qx,qy,qz,qw\n" + row);
  test::WriteText(dir / "b.csv", "# t [s], x, y, z, q_x, q_y, q_z, q_w\n" + row);
  test::WriteText(dir / "c.csv", "#timestamp [ns],p_RS_R_x [m],p_RS_R_y [m],p_RS_R_z [m],"
                                 "q_RS_w [],q_RS_x [],q_RS_y [],q_RS_z []\n15,1,2,3,0.8,0,0,0.6\n");
  TrajectoryReadInfo info;
  for (const char* name : {"a.csv", "b.csv", "c.csv"}) {
    SCOPED_TRACE(name);
    const Trajectory t = ReadTrajectory(dir / name, {}, &info);
    EXPECT_EQ(info.format, name[0] == 'c' ? TrajectoryFormat::kEuroc : TrajectoryFormat::kTum);
    ExpectSameRotation(t.poses[0].world_from_body.quaternion(), Q(0.8, 0, 0, 0.6), 1e-15);
  }
  EXPECT_EQ(ReadTrajectory(dir / "a.csv").start_ns(), 1'500'000'000);
}

TEST(TrajectoryFormats, Names) {
  for (auto f : {TrajectoryFormat::kAuto, TrajectoryFormat::kTum, TrajectoryFormat::kEuroc,
                 TrajectoryFormat::kKitti, TrajectoryFormat::kKittiTimed})
    EXPECT_EQ(TrajectoryFormatFromString(ToString(f)), f);
  EXPECT_EQ(ToString(TrajectoryFormat::kKittiTimed), "kitti-timed");
  EXPECT_EQ(TrajectoryFormatFromString("TUM"), TrajectoryFormat::kTum);
  EXPECT_THROW(TrajectoryFormatFromString("bag"), InputError);
  for (auto u : {TimeUnit::kAuto, TimeUnit::kSeconds, TimeUnit::kNanoseconds})
    EXPECT_EQ(TimeUnitFromString(ToString(u)), u);
  EXPECT_EQ(TimeUnitFromString("ns"), TimeUnit::kNanoseconds);
  EXPECT_THROW(TimeUnitFromString("ms"), InputError);
}

// ---------------------------------------------------------------------------------
// Bad input

struct BadCase {
  const char* name;
  const char* content;
  int64_t line;
  const char* message_part;
};

TEST(TrajectoryBadInput, ErrorsNameFileAndLine) {
  const BadCase cases[] = {
      {"mixed_columns.txt", "# c\n1 0 0 0 0 0 0 1\n2 0 0 0 0 0 1\n", 3, "expected 8 columns"},
      {"nan.txt", "1 0 0 0 0 0 0 1\n2 nan 0 0 0 0 0 1\n", 2, "not finite"},
      {"inf.txt", "1 0 0 0 0 0 0 1\n2 0 0 0 0 0 0 1\n3 0 0 inf 0 0 0 1\n", 3, "not finite"},
      {"nan_time.txt", "1 0 0 0 0 0 0 1\nnan 0 0 0 0 0 0 1\n", 2, "not finite"},
      {"text.txt", "1 0 0 0 0 0 0 1\n2 0 zero 0 0 0 0 1\n", 2, "not a number"},
      {"backwards.txt", "1 0 0 0 0 0 0 1\n2 0 0 0 0 0 0 1\n\n1.5 0 0 0 0 0 0 1\n", 4,
       "goes backwards"},
      {"duplicate.txt", "1 0 0 0 0 0 0 1\n1.000000000 0 0 0 0 0 0 1\n", 2, "duplicate"},
      {"quat.txt", "1 0 0 0 0 0 0 1\n2 0 0 0 0 0 0 0.5\n", 2, "quaternion norm"},
      {"zero_quat.txt", "1 0 0 0 0 0 0 0\n", 1, "quaternion norm"},
      {"empty.txt", "# only a comment\n\n", 0, "no poses"},
      {"five.txt", "1 2 3 4 5\n", 1, "cannot tell the trajectory format"},
      {"csv_cols.csv", "1,2,3,4,5,6,7,8,9\n", 1, "EuRoC csv has 8, 11 or 17"},
      {"csv_mixed.csv", "1,0,0,0,1,0,0,0\n2,0,0,0,1,0,0,0,0,0,0\n", 2, "expected 8 columns"},
      {"csv_quat.csv", "1,0,0,0,2,0,0,0\n", 1, "quaternion norm"},
      {"kitti_rot.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n2 0 0 0 0 1 0 0 0 0 1 0\n", 2,
       "not a rotation"},
      {"kitti_timed.txt", "0 1 0 0 0 0 1 0 0 0 0 1 0\n0 1 0 0 0 0 1 0 0 0 0 1 0\n", 2,
       "duplicate"},
  };
  test::TempDir dir;
  for (const BadCase& c : cases) {
    SCOPED_TRACE(c.name);
    test::WriteText(dir / c.name, c.content);
    const InputError e = ExpectInputError([&] { ReadTrajectory(dir / c.name); });
    EXPECT_EQ(e.line(), c.line) << e.what();
    const std::string where =
        (dir / c.name).string() + (c.line > 0 ? ":" + std::to_string(c.line) : "") + ": ";
    EXPECT_TRUE(Contains(e.what(), where)) << e.what();
    EXPECT_TRUE(Contains(e.message(), c.message_part)) << e.what();
  }
}

TEST(TrajectoryBadInput, MissingFileAndDirectory) {
  test::TempDir dir;
  EXPECT_THROW(ReadTrajectory(dir / "nope.txt"), InputError);
  EXPECT_THROW(ReadTrajectory(dir.path()), InputError);
}

TEST(TrajectoryBadInput, ForcedFormatWithWrongColumns) {
  test::TempDir dir;
  test::WriteText(dir / "tum.txt", "1 0 0 0 0 0 0 1\n");
  TrajectoryReadOptions options;
  options.format = TrajectoryFormat::kKittiTimed;
  const InputError e = ExpectInputError([&] { ReadTrajectory(dir / "tum.txt", options); });
  EXPECT_EQ(e.line(), 1);
  EXPECT_TRUE(Contains(e.message(), "expected 13 columns (kitti-timed)")) << e.what();
}

TEST(TrajectoryBadInput, KittiTimesFileTooShort) {
  test::TempDir dir;
  test::WriteText(dir / "poses.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 1 0 1 0 0 0 0 1 0\n");
  test::WriteText(dir / "times.txt", "0.0\n");
  TrajectoryReadOptions options;
  options.kitti_times_file = dir / "times.txt";
  const InputError e = ExpectInputError([&] { ReadTrajectory(dir / "poses.txt", options); });
  EXPECT_EQ(e.file(), (dir / "times.txt").string());
  EXPECT_TRUE(Contains(e.message(), "has 1 times but the poses file has 2 poses")) << e.what();

  test::WriteText(dir / "times.txt", "0.0\n0.1 x\n");
  const InputError e2 = ExpectInputError([&] { ReadTrajectory(dir / "poses.txt", options); });
  EXPECT_EQ(e2.line(), 2);
  EXPECT_EQ(e2.file(), (dir / "times.txt").string());
}

TEST(TrajectoryBadInput, NonMonotonicAllowedWhenNotRequired) {
  test::TempDir dir;
  test::WriteText(dir / "t.txt", "2 2 0 0 0 0 0 1\n1 1 0 0 0 0 0 1\n3 3 0 0 0 0 0 1\n");
  TrajectoryReadOptions options;
  options.require_monotonic = false;
  const Trajectory t = ReadTrajectory(dir / "t.txt", options);
  ASSERT_EQ(t.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(t.poses[i].t_ns, (i + 1) * kNsPerSecond);
    EXPECT_EQ(t.poses[i].world_from_body.translation().x(), i + 1);
  }
}

TEST(TrajectoryFormats, SlightlyNonUnitQuaternionIsNormalised) {
  test::TempDir dir;
  test::WriteText(dir / "q.txt", "1 0 0 0 0 0 0.1 1.04\n");
  const Trajectory t = ReadTrajectory(dir / "q.txt");
  EXPECT_NEAR(t.poses[0].world_from_body.quaternion().norm(), 1.0, 1e-15);
  ExpectSameRotation(t.poses[0].world_from_body.quaternion(), Q(1.04, 0, 0, 0.1), 1e-15);
}

// ---------------------------------------------------------------------------------
// Queries

TEST(TrajectoryQueries, PoseAtInterpolates) {
  Trajectory traj;
  EXPECT_FALSE(traj.PoseAt(0).has_value());
  const double half_pi = M_PI / 2.0;
  traj.poses.push_back({1'000'000'000, SE3(), {}, {}, {}});
  traj.poses.push_back({2'000'000'000,
                        SE3(SO3::Exp(Eigen::Vector3d(0, 0, half_pi)), Eigen::Vector3d(2, 0, 0)),
                        {}, {}, {}});
  traj.poses.push_back({4'000'000'000,
                        SE3(SO3::Exp(Eigen::Vector3d(0, 0, half_pi)), Eigen::Vector3d(2, 4, 0)),
                        {}, {}, {}});
  EXPECT_EQ(traj.duration_s(), 3.0);
  EXPECT_DOUBLE_EQ(traj.path_length_m(), 6.0);

  EXPECT_FALSE(traj.PoseAt(999'999'999).has_value());
  EXPECT_FALSE(traj.PoseAt(4'000'000'001).has_value());
  ASSERT_TRUE(traj.PoseAt(1'000'000'000).has_value());
  EXPECT_LT(traj.PoseAt(1'000'000'000)->translation().norm(), 1e-15);
  EXPECT_MATRIX_NEAR(traj.PoseAt(4'000'000'000)->translation(), Eigen::Vector3d(2, 4, 0), 0.0);

  const auto quarter = traj.PoseAt(1'250'000'000);
  ASSERT_TRUE(quarter.has_value());
  EXPECT_MATRIX_NEAR(quarter->translation(), Eigen::Vector3d(0.5, 0, 0), 1e-12);
  EXPECT_MATRIX_NEAR(quarter->rotation().Log(), Eigen::Vector3d(0, 0, half_pi / 4), 1e-12);

  const auto second_segment = traj.PoseAt(3'000'000'000);
  EXPECT_MATRIX_NEAR(second_segment->translation(), Eigen::Vector3d(2, 2, 0), 1e-12);
  EXPECT_MATRIX_NEAR(second_segment->rotation().Log(), Eigen::Vector3d(0, 0, half_pi), 1e-12);
}

TEST(TrajectoryQueries, PoseAtTakesTheShortRotationPath) {
  Trajectory traj;
  // Same rotation written with opposite quaternion signs must not spin the long way.
  const Eigen::Quaterniond qa(SO3::Exp(Eigen::Vector3d(0, 0, 0.2)).quaternion());
  Eigen::Quaterniond qb(SO3::Exp(Eigen::Vector3d(0, 0, 0.4)).quaternion());
  qb.coeffs() = -qb.coeffs();
  traj.poses.push_back({0, SE3(qa, Eigen::Vector3d::Zero()), {}, {}, {}});
  traj.poses.push_back({10, SE3(qb, Eigen::Vector3d::Zero()), {}, {}, {}});
  EXPECT_NEAR(traj.PoseAt(5)->rotation().angle(), 0.3, 1e-12);
}

// ORB-SLAM3 writes the frames after its last tracked one with that frame's stamp.
TEST(TrajectoryOrbSlam3, RepeatedStampsAreDroppedWithAWarningInItsFilesOnly) {
  test::TempDir dir;
  const std::string text =
      "1.0 0 0 0 0 0 0 1\n2.0 1 0 0 0 0 0 1\n3.0 2 0 0 0 0 0 1\n3.0 2 0 0 0 0 0 1\n"
      "3.0 2 0 0 0 0 0 1\n4.0 3 0 0 0 0 0 1\n4.0 9 0 0 0 0 0 1\n";
  test::WriteText(dir / "f_corr.txt", text);
  test::WriteText(dir / "est.txt", text);
  TrajectoryReadInfo info;
  const Trajectory t = ReadTrajectory(dir / "f_corr.txt", {}, &info);
  ASSERT_EQ(t.size(), 4u);
  EXPECT_EQ(t.poses[3].world_from_body.translation().x(), 3);  // the first of a stamp
  ASSERT_EQ(info.warnings.size(), 2u);
  EXPECT_TRUE(Contains(info.warnings[0], "f_corr.txt: lines 4-5 repeat the stamp 3.000000000 s "
                                         "of line 3: 2 poses dropped (ORB-SLAM3"))
      << info.warnings[0];
  EXPECT_TRUE(Contains(info.warnings[1], "line 7 repeats the stamp 4.000000000 s of line 6: 1 pose "
                                         "dropped"))
      << info.warnings[1];

  // Any other file: an error naming both lines, unless asked to drop.
  const InputError e = ExpectInputError([&] { ReadTrajectory(dir / "est.txt"); });
  EXPECT_EQ(e.line(), 4);
  EXPECT_TRUE(Contains(e.message(), "duplicate timestamp 3.000000000 s (also at line 3"))
      << e.what();
  TrajectoryReadOptions drop;
  drop.duplicates = DuplicateStampsFromString("drop");
  EXPECT_EQ(ReadTrajectory(dir / "est.txt", drop).size(), 4u);
  TrajectoryReadOptions strict;
  strict.duplicates = DuplicateStamps::kError;
  EXPECT_EQ(ExpectInputError([&] { ReadTrajectory(dir / "f_corr.txt", strict); }).line(), 4);
  EXPECT_THROW(DuplicateStampsFromString("keep"), InputError);
}

TEST(TrajectoryOrbSlam3, TheCorridorRunAsWritten) {
  IM_REQUIRE_SHARED_DATA("baselines/orbslam3/sim_corridor_robot_mono/f_corr.txt");
  TrajectoryReadInfo info;
  const Trajectory t = ReadTrajectory(
      SharedDataDir() / "baselines/orbslam3/sim_corridor_robot_mono/f_corr.txt", {}, &info);
  EXPECT_EQ(t.size(), 1510u);
  ASSERT_EQ(info.warnings.size(), 1u);
  EXPECT_TRUE(Contains(info.warnings[0], "lines 1511-1549 repeat the stamp 1600000207.867706368 s "
                                         "of line 1510: 39 poses dropped"))
      << info.warnings[0];
  EXPECT_EQ(info.map_starts, std::vector<size_t>{0});
}

// Each map of ORB-SLAM3's atlas starts at the exact identity.
TEST(TrajectoryOrbSlam3, AtlasMapsStartAtTheIdentity) {
  test::TempDir dir;
  const std::string text =
      "1.0 0.000000000 0.000000000 0.000000000 -0.000000000 -0.000000000 -0.000000000 1.000000000\n"
      "2.0 0.1 0 0 0 0 0 1\n3.0 0.2 0 0 0 0 0 1\n"
      "5.0 0.000000000 0.000000000 0.000000000 -0.000000000 -0.000000000 -0.000000000 1.000000000\n"
      "6.0 0.3 0 0 0 0 0 1\n7.0 0.0000001 0 0 0 0 0 1\n";
  test::WriteText(dir / "KeyFrameTrajectory.txt", text);
  test::WriteText(dir / "other.txt", text);
  TrajectoryReadInfo info;
  ReadTrajectory(dir / "KeyFrameTrajectory.txt", {}, &info);
  EXPECT_EQ(info.map_starts, (std::vector<size_t>{0, 3}));  // 1e-7 m is not the identity
  ASSERT_EQ(info.warnings.size(), 1u);
  EXPECT_TRUE(Contains(info.warnings[0], "2 maps of ORB-SLAM3's atlas (each starts at the "
                                         "identity pose: lines 1 4)"))
      << info.warnings[0];
  ReadTrajectory(dir / "other.txt", {}, &info);  // not ORB-SLAM3's: one trajectory
  EXPECT_EQ(info.map_starts, std::vector<size_t>{0});
  EXPECT_TRUE(info.warnings.empty());
}

}  // namespace
}  // namespace inspectmap
