// The bag readers (ROS 1 through rosbag_storage, ROS 2 sqlite3, MCAP), the message
// decoders and trajectories from bags: on bags written by the real ROS 1 API, on ROS 2
// sqlite3 bags written here through sqlite3 with CDR messages, and on the real bags in
// ../shared/data/rosbag.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "bag/bag_reader.h"
#include "bag/bag_trajectory.h"
#include "bag/ros_messages.h"
#include "ros1_test_writer.h"
#include "ros2_test_writer.h"
#include "support/test_support.h"
#include "util/error.h"

namespace inspectmap {
namespace {

using test::SharedDataDir;
using test::CdrWriter;
using test::TestPoseAt;
using test::WriteRos2TestBag;

bool Contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

void ExpectTestPose(const TrajectoryPose& got, int i, double tol = 1e-12) {
  const test::TestPose want = TestPoseAt(i);
  EXPECT_EQ(got.t_ns, want.stamp_ns) << i;
  EXPECT_NEAR(got.world_from_body.translation().x(), want.p[0], tol) << i;
  EXPECT_NEAR(got.world_from_body.translation().y(), want.p[1], tol) << i;
  EXPECT_NEAR(got.world_from_body.translation().z(), want.p[2], tol) << i;
  const Eigen::Quaterniond q = got.world_from_body.quaternion();
  EXPECT_NEAR(std::abs(q.dot(Eigen::Quaterniond(want.q[3], want.q[0], want.q[1], want.q[2]))), 1.0,
              tol)
      << i;
}

// ---------------------------------------------------------------------------------
// ROS 1, written by rosbag::Bag.

class Ros1Bag : public ::testing::TestWithParam<std::string> {};

TEST_P(Ros1Bag, TopicsMessagesAndPosesAsWritten) {
  test::TempDir dir;
  const std::filesystem::path file = dir / "test.bag";
  test::WriteRos1TestBag(file.string(), 30, GetParam());
  auto bag = BagReader::Open(file);
  EXPECT_EQ(bag->format(), BagFormat::kRos1);
  ASSERT_GE(bag->FindTopic("/pose"), 0);
  const BagTopic& pose = bag->topics()[static_cast<size_t>(bag->FindTopic("pose"))];
  EXPECT_EQ(pose.type, "geometry_msgs/PoseStamped");
  EXPECT_EQ(pose.count, 30u);
  EXPECT_EQ(bag->topics().size(), 9u);
  EXPECT_TRUE(Contains(DescribeBag(*bag), "/joints")) << DescribeBag(*bag);

  for (const char* topic : {"/pose", "/odom", "/ts"}) {
    TrajectoryReadInfo info;
    const Trajectory t = LoadTrajectory(file.string() + ":" + topic, {}, &info);
    ASSERT_EQ(t.size(), 30u) << topic;
    for (int i = 0; i < 30; ++i) ExpectTestPose(t.poses[i], i);
    EXPECT_TRUE(info.warnings.empty());
  }
  // tf: world->base_link directly, and world->camera through the static link.
  const Trajectory base = LoadTrajectory(file.string() + ":/tf:world.base_link");
  ASSERT_EQ(base.size(), 30u);
  for (int i = 0; i < 30; ++i) ExpectTestPose(base.poses[i], i);
  const Trajectory cam = LoadTrajectory(file.string() + ":/tf:world.camera");
  ASSERT_EQ(cam.size(), 30u);
  const Eigen::Vector3d forward = base.poses[7].world_from_body * Eigen::Vector3d(0.1, 0, 0);
  EXPECT_LT((cam.poses[7].world_from_body.translation() - forward).norm(), 1e-12);
  // The inverse direction, static links only: base_link in camera, one pose.
  const Trajectory inv = LoadTrajectory(file.string() + ":/tf:camera.base_link");
  ASSERT_EQ(inv.size(), 1u);
  EXPECT_LT((inv.poses[0].world_from_body.translation() - Eigen::Vector3d(-0.1, 0, 0)).norm(),
            1e-12);

  // Every other message type decodes to what was written.
  size_t images = 0, imus = 0, infos = 0, joints = 0;
  std::vector<size_t> topics;
  for (const char* t : {"/cam", "/imu", "/cam_info", "/joints"})
    topics.push_back(static_cast<size_t>(bag->FindTopic(t)));
  const BagReadStats stats = bag->Read(topics, [&](const BagMessage& m) {
    const BagTopic& t = bag->topics()[m.topic];
    if (t.name == "/cam") {
      const RosImage im = DecodeImage(t.encoding, m.data);
      EXPECT_EQ(im.width, 4u);
      EXPECT_EQ(im.encoding, "mono8");
      EXPECT_EQ(im.header.stamp_ns, TestPoseAt(static_cast<int>(images)).stamp_ns);
      EXPECT_EQ(im.data.size(), 12u);
      EXPECT_EQ(im.data[5], images + 5);
      ++images;
    } else if (t.name == "/imu") {
      const RosImu imu = DecodeImu(t.encoding, m.data);
      EXPECT_DOUBLE_EQ(imu.angular_velocity.x(), 0.01 * static_cast<double>(imus));
      EXPECT_DOUBLE_EQ(imu.linear_acceleration.z(), 9.81);
      ++imus;
    } else if (t.name == "/cam_info") {
      const RosCameraInfo ci = DecodeCameraInfo(t.encoding, m.data);
      EXPECT_EQ(ci.distortion_model, "plumb_bob");
      EXPECT_EQ(ci.d.size(), 5u);
      EXPECT_DOUBLE_EQ(ci.k[2], 1.5);
      EXPECT_DOUBLE_EQ(ci.p[6], 1.0);
      ++infos;
    } else {
      const RosJointState js = DecodeJointState(t.encoding, m.data);
      EXPECT_EQ(js.name.size(), 2u);
      if (js.name.size() == 2 && js.position.size() == 2) {
        EXPECT_EQ(js.name[1], "right_wheel");
        EXPECT_DOUBLE_EQ(js.position[1], 0.2 * static_cast<double>(joints));
      }
      ++joints;
    }
    return true;
  });
  EXPECT_EQ(images, 30u);
  EXPECT_EQ(imus, 30u);
  EXPECT_EQ(infos, 1u);
  EXPECT_EQ(joints, 30u);
  EXPECT_EQ(stats.messages, 91u);
  EXPECT_FALSE(stats.truncated);
}

INSTANTIATE_TEST_SUITE_P(Compression, Ros1Bag, ::testing::Values("none", "lz4", "bz2"));

TEST(Ros1BagOrder, PosesAreSortedByHeaderStampAndRepeatsDropped) {
  test::TempDir dir;
  const std::filesystem::path file = dir / "shuffled.bag";
  test::WriteRos1TestBag(file.string(), 10, "none", /*shuffle=*/true);
  const Trajectory t = LoadTrajectory(file.string() + ":/pose");
  ASSERT_EQ(t.size(), 10u);
  for (int i = 0; i < 10; ++i) ExpectTestPose(t.poses[i], i);
}

// ---------------------------------------------------------------------------------
// ROS 2 sqlite3, written here in rosbag2's schema with CDR messages.

TEST(Ros2SqliteBag, CdrMessagesInTimeOrder) {
  test::TempDir dir;
  const std::filesystem::path file = dir / "test.db3";
  WriteRos2TestBag(file, 12);
  auto bag = BagReader::Open(file);
  EXPECT_EQ(bag->format(), BagFormat::kRos2Sqlite);
  ASSERT_EQ(bag->topics().size(), 3u);
  EXPECT_EQ(bag->topics()[0].type, "nav_msgs/Odometry");
  EXPECT_EQ(bag->topics()[2].count, 12u);
  const Trajectory t = LoadTrajectory(file.string() + ":/odom");
  ASSERT_EQ(t.size(), 12u);
  for (int i = 0; i < 12; ++i) ExpectTestPose(t.poses[i], i);
  int imu = 0, cam = 0;
  TimeNs last = 0;
  bag->Read({}, [&](const BagMessage& m) {
    EXPECT_GE(m.record_ns, last);
    last = m.record_ns;
    const BagTopic& topic = bag->topics()[m.topic];
    if (topic.name == "/imu") {
      const RosImu r = DecodeImu(topic.encoding, m.data);
      EXPECT_EQ(r.header.frame_id, "imu_link_x");
      EXPECT_DOUBLE_EQ(r.angular_velocity.x(), 0.01 * imu);
      EXPECT_DOUBLE_EQ(r.linear_acceleration.z(), 9.81);
      ++imu;
    } else if (topic.name == "/cam") {
      const RosImage r = DecodeImage(topic.encoding, m.data);
      EXPECT_EQ(r.width, 3u);
      EXPECT_EQ(r.height, 2u);
      EXPECT_EQ(r.step, 3u);
      EXPECT_EQ(r.data.size(), 6u);
      if (r.data.size() == 6) EXPECT_EQ(r.data[4], 10 * cam + 4);
      ++cam;
    } else {
      const RosOdometry o = DecodeOdometry(topic.encoding, m.data);
      EXPECT_DOUBLE_EQ(o.linear_velocity.x(), 0.5);
      EXPECT_DOUBLE_EQ(o.angular_velocity.z(), 0.2);
      EXPECT_EQ(o.pose.child_frame_id, "base_link");
    }
    return true;
  });
  EXPECT_EQ(imu, 12);
  EXPECT_EQ(cam, 12);
}

TEST(Ros2Cdr, ShortOrForeignMessagesAreInputErrors) {
  CdrWriter w;
  w.Header(5, "x");
  std::vector<uint8_t> bytes = w.bytes();
  EXPECT_TRUE(Contains(test::ErrorOf<InputError>([&] { DecodeImu(MessageEncoding::kCdr, bytes); }),
                       "damaged CDR message of sensor_msgs/Imu: too short"));
  bytes[1] = 0x00;  // big endian
  EXPECT_TRUE(Contains(test::ErrorOf<InputError>([&] { DecodeImu(MessageEncoding::kCdr, bytes); }),
                       "big-endian"));
  EXPECT_TRUE(Contains(test::ErrorOf<InputError>([&] {
                         DecodePoses("sensor_msgs/Imu", MessageEncoding::kCdr, w.bytes());
                       }),
                       "have no pose"));
  const std::vector<uint8_t> junk(7, 0xff);
  EXPECT_TRUE(Contains(
      test::ErrorOf<InputError>([&] { DecodePoses("geometry_msgs/PoseStamped", MessageEncoding::kRos1, junk); }),
      "damaged ROS 1 message of geometry_msgs/PoseStamped"));
}

// ---------------------------------------------------------------------------------
// The real bags (evo's test data).

TEST(RealBags, Ros1ExampleMatchesPythonRosbag) {
  IM_REQUIRE_SHARED_DATA("rosbag/ROS_example.bag");
  const std::string bag = (SharedDataDir() / "rosbag/ROS_example.bag").string();
  auto reader = BagReader::Open(bag);
  ASSERT_EQ(reader->topics().size(), 3u);
  EXPECT_EQ(reader->topics()[reader->FindTopic("groundtruth")].count, 12765u);
  EXPECT_EQ(reader->topics()[reader->FindTopic("ORB-SLAM")].count, 8362u);
  EXPECT_EQ(reader->topics()[reader->FindTopic("S-PTAM")].count, 5439u);
  const Trajectory gt = LoadTrajectory(bag + ":/groundtruth");
  ASSERT_EQ(gt.size(), 12765u);
  // The first and last poses as Debian's python3-rosbag (a separate reader) gives them.
  EXPECT_EQ(gt.poses.front().t_ns, 1502792570'283404827);
  EXPECT_NEAR(gt.poses.front().world_from_body.translation().y(), -0.017759814556852271, 1e-15);
  EXPECT_NEAR(gt.poses.front().world_from_body.quaternion().w(), 0.99999263889110979, 1e-12);
  EXPECT_EQ(gt.poses.back().t_ns, 1502793459'302349567);
  EXPECT_NEAR(gt.poses.back().world_from_body.translation().z(), 32.783932900251884, 1e-12);
  const Trajectory orb = LoadTrajectory(bag + ":/ORB-SLAM");
  EXPECT_EQ(orb.poses.front().t_ns, 1502792579'827646017);
  EXPECT_EQ(orb.size(), 8362u);
}

// The same tf recording as a ROS 1 bag and as a ROS 2 sqlite3 bag.
TEST(RealBags, TfFromRos1AndRos2AreTheSame) {
  IM_REQUIRE_SHARED_DATA("rosbag/tf_example");
  const std::filesystem::path d = SharedDataDir() / "rosbag";
  auto ros2 = BagReader::Open(d / "tf_example");
  EXPECT_EQ(ros2->format(), BagFormat::kRos2Sqlite);
  EXPECT_EQ(ros2->topics()[ros2->FindTopic("/tf")].count, 517u);
  const Trajectory a = LoadTrajectory((d / "tf_example.bag").string() + ":/tf:odom.base_link");
  const Trajectory b = LoadTrajectory((d / "tf_example").string() + ":/tf:odom.base_link");
  const Trajectory c =
      LoadTrajectory((d / "tf_example/tf_example.db3").string() + ":/tf:odom.base_link");
  ASSERT_EQ(a.size(), 517u);
  ASSERT_EQ(b.size(), 517u);
  ASSERT_EQ(c.size(), 517u);
  double path = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a.poses[i].t_ns, b.poses[i].t_ns);
    EXPECT_EQ(a.poses[i].world_from_body.translation(), b.poses[i].world_from_body.translation());
    EXPECT_EQ(b.poses[i].world_from_body.translation(), c.poses[i].world_from_body.translation());
    if (i > 0)
      path += (a.poses[i].world_from_body.translation() -
               a.poses[i - 1].world_from_body.translation())
                  .norm();
  }
  EXPECT_NEAR(path, 4.0, 0.01);  // the robot's 4 m
  // odom -> base_link goes through the static base_footprint -> base_link link (the
  // identity in this recording).
  const Trajectory fp = LoadTrajectory((d / "tf_example.bag").string() + ":/tf:odom.base_footprint");
  ASSERT_EQ(fp.size(), 517u);
  EXPECT_EQ(fp.poses[10].world_from_body.translation(), a.poses[10].world_from_body.translation());
}

// MCAP with zstd chunks: nav2's odometry as nav_msgs/Odometry equals its tf.
TEST(RealBags, McapOdometryEqualsItsTf) {
  IM_REQUIRE_SHARED_DATA("rosbag/nav2_turtlebot.mcap");
  const std::string f = (SharedDataDir() / "rosbag/nav2_turtlebot.mcap").string();
  auto bag = BagReader::Open(f);
  EXPECT_EQ(bag->format(), BagFormat::kMcap);
  ASSERT_EQ(bag->topics().size(), 4u);
  EXPECT_EQ(bag->topics()[bag->FindTopic("/tf")].count, 5422u);
  EXPECT_EQ(bag->topics()[bag->FindTopic("/amcl_pose")].type,
            "geometry_msgs/PoseWithCovarianceStamped");
  const Trajectory odom = LoadTrajectory(f + ":/odom");
  const Trajectory tf = LoadTrajectory(f + ":/tf:odom.base_footprint");
  ASSERT_EQ(odom.size(), 2639u);
  ASSERT_EQ(tf.size(), odom.size());
  for (size_t i = 0; i < odom.size(); i += 97) {
    EXPECT_EQ(odom.poses[i].t_ns, tf.poses[i].t_ns);
    EXPECT_LT((odom.poses[i].world_from_body.translation() - tf.poses[i].world_from_body.translation())
                  .norm(),
              1e-9);
  }
  // amcl in the map frame: map -> base_link through amcl's map -> odom on /tf.
  const Trajectory amcl = LoadTrajectory(f + ":/amcl_pose");
  EXPECT_EQ(amcl.size(), 135u);
  const Trajectory map = LoadTrajectory(f + ":/tf:map.base_link");
  EXPECT_GT(map.size(), 2000u);
}

// Cut short while recording: read up to the last complete record, say so.
TEST(RealBags, TruncatedMcapIsReadUpToItsLastCompleteRecord) {
  IM_REQUIRE_SHARED_DATA("rosbag/nav2_turtlebot.mcap");
  const std::filesystem::path src = SharedDataDir() / "rosbag/nav2_turtlebot.mcap";
  test::TempDir dir;
  std::ifstream in(src, std::ios::binary);
  const std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // Without its footer the reader scans; the data records all precede the summary.
  const std::string head = all.substr(0, all.size() - 30);
  test::WriteText(dir / "cut_footer.mcap", head);
  auto bag = BagReader::Open(dir / "cut_footer.mcap");
  EXPECT_EQ(bag->topics()[bag->FindTopic("/odom")].count, 2639u);
  // Cut inside the first chunk: nothing complete, said in one sentence.
  test::WriteText(dir / "cut.mcap", all.substr(0, 5000));
  auto cut = BagReader::Open(dir / "cut.mcap");
  EXPECT_TRUE(cut->topics().empty());
  EXPECT_TRUE(Contains(cut->note(), "the file ends inside a record at byte")) << cut->note();
  const BagReadStats stats = cut->Read({}, [](const BagMessage&) { return true; });
  EXPECT_TRUE(stats.truncated);
  EXPECT_EQ(stats.messages, 0u);
  EXPECT_TRUE(Contains(test::ErrorOf<InputError>([&] { LoadTrajectory((dir / "cut.mcap").string() + ":/odom"); }),
                       "the file ends inside a record"));
}

TEST(BagBadInput, OneLineErrorsNamingTheBag) {
  test::TempDir dir;
  test::WriteText(dir / "x.bag", "hello, not a bag\n");
  EXPECT_TRUE(Contains(test::ErrorOf<InputError>([&] { BagReader::Open(dir / "x.bag"); }),
                       "x.bag: not a ROS bag"));
  test::WriteText(dir / "old.bag", "#ROSBAG V1.2\n");
  EXPECT_TRUE(Contains(test::ErrorOf<InputError>([&] { BagReader::Open(dir / "old.bag"); }),
                       "version 1.2 is not supported"));
  const std::filesystem::path file = dir / "t.bag";
  test::WriteRos1TestBag(file.string(), 5, "none");
  const std::string f = file.string();
  const std::string nope = test::ErrorOf<InputError>([&] { LoadTrajectory(f + ":/nope"); });
  EXPECT_TRUE(Contains(nope, "t.bag: no topic /nope; topics with poses: ")) << nope;
  EXPECT_TRUE(Contains(nope, "/pose (geometry_msgs/PoseStamped, 5)")) << nope;
  EXPECT_TRUE(Contains(test::ErrorOf<InputError>([&] { LoadTrajectory(f + ":/imu"); }),
                       "topic /imu is sensor_msgs/Imu, which has no pose"));
  EXPECT_TRUE(Contains(test::ErrorOf<InputError>([&] { LoadTrajectory(f + ":/tf"); }),
                       "read tf as BAG:/tf:PARENT.CHILD"));
  EXPECT_TRUE(Contains(test::ErrorOf<InputError>([&] { LoadTrajectory(f + ":/tf:world.moon"); }),
                       "frames 'world' and 'moon' are not connected; links: "));
  EXPECT_TRUE(Contains(test::ErrorOf<InputError>([&] { LoadTrajectory(f + ":/tf:world"); }),
                       "a tf trajectory is BAG:/tf:PARENT.CHILD"));
  // A path that is not an existing file is not a bag spec: the plain reader answers.
  EXPECT_FALSE(ParseBagTrajectorySpec((dir / "missing.bag").string() + ":/pose"));
}

// Cut short while recording (no index, no trailing connection records): every complete
// chunk is read, and the reader says how much.
TEST(Ros1BagCut, ReadUpToTheLastCompleteChunk) {
  for (const std::string compression : {"none", "lz4", "bz2"}) {
    test::TempDir dir;
    const std::filesystem::path file = dir / "t.bag";
    test::WriteRos1TestBag(file.string(), 200, compression);
    std::ifstream in(file, std::ios::binary);
    const std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    test::WriteText(dir / "cut.bag", all.substr(0, all.size() / 2));
    auto bag = BagReader::Open(dir / "cut.bag");
    EXPECT_TRUE(Contains(bag->note(), "has no index")) << compression << ": " << bag->note();
    const int pose = bag->FindTopic("/pose");
    ASSERT_GE(pose, 0) << compression;
    const size_t n = bag->topics()[static_cast<size_t>(pose)].count;
    EXPECT_GT(n, 40u) << compression;
    EXPECT_LT(n, 200u) << compression;
    const Trajectory t = LoadTrajectory((dir / "cut.bag").string() + ":/pose");
    ASSERT_EQ(t.size(), n);
    for (size_t i = 0; i < n; i += 7) ExpectTestPose(t.poses[i], static_cast<int>(i));
    const BagReadStats st = bag->Read({}, [](const BagMessage&) { return true; });
    EXPECT_TRUE(st.truncated);
    EXPECT_LT(st.bytes_read, st.file_bytes);
    EXPECT_GT(st.bytes_read, st.file_bytes / 3);
  }
}

}  // namespace
}  // namespace inspectmap
