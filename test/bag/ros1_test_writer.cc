// Compiled as C++17 (the ROS 1 message headers).
#include "ros1_test_writer.h"

#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/JointState.h>
#include <tf2_msgs/TFMessage.h>

#include <stdexcept>

namespace inspectmap::test {
namespace {

ros::Time Stamp(int64_t ns) {
  ros::Time t;
  t.fromNSec(static_cast<uint64_t>(ns));
  return t;
}

geometry_msgs::Pose PoseMsg(const TestPose& p) {
  geometry_msgs::Pose m;
  m.position.x = p.p[0], m.position.y = p.p[1], m.position.z = p.p[2];
  m.orientation.x = p.q[0], m.orientation.y = p.q[1], m.orientation.z = p.q[2],
  m.orientation.w = p.q[3];
  return m;
}

geometry_msgs::TransformStamped TransformMsg(const TestPose& p, const std::string& parent,
                                             const std::string& child) {
  geometry_msgs::TransformStamped m;
  m.header.stamp = Stamp(p.stamp_ns);
  m.header.frame_id = parent;
  m.child_frame_id = child;
  m.transform.translation.x = p.p[0], m.transform.translation.y = p.p[1],
  m.transform.translation.z = p.p[2];
  m.transform.rotation.x = p.q[0], m.transform.rotation.y = p.q[1],
  m.transform.rotation.z = p.q[2], m.transform.rotation.w = p.q[3];
  return m;
}

}  // namespace

void WriteRos1TestBag(const std::string& path, int n, const std::string& compression,
                      bool shuffle) {
  rosbag::Bag bag;
  bag.open(path, rosbag::bagmode::Write);
  if (compression == "lz4") {
    bag.setCompression(rosbag::compression::LZ4);
  } else if (compression == "bz2") {
    bag.setCompression(rosbag::compression::BZ2);
  } else if (compression != "none") {
    throw std::invalid_argument("compression " + compression);
  }
  bag.setChunkThreshold(4096);  // several chunks even for small bags
  {
    tf2_msgs::TFMessage st;
    TestPose cam{TestPoseAt(0).stamp_ns, {0.1, 0, 0}, {0, 0, 0, 1}};
    st.transforms.push_back(TransformMsg(cam, "base_link", "camera"));
    bag.write("/tf_static", Stamp(cam.stamp_ns), st);
    sensor_msgs::CameraInfo ci;
    ci.header.stamp = Stamp(cam.stamp_ns);
    ci.header.frame_id = "camera";
    ci.height = 3;
    ci.width = 4;
    ci.distortion_model = "plumb_bob";
    ci.D = {0.1, -0.01, 0, 0, 0};
    ci.K = {2, 0, 1.5, 0, 2, 1, 0, 0, 1};
    ci.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    ci.P = {2, 0, 1.5, 0, 0, 2, 1, 0, 0, 0, 1, 0};
    bag.write("/cam_info", Stamp(cam.stamp_ns), ci);
  }
  for (int i = 0; i < n; ++i) {
    const TestPose p = TestPoseAt(i);
    const ros::Time t = Stamp(p.stamp_ns);
    geometry_msgs::PoseStamped ps;
    ps.header.stamp = t;
    ps.header.seq = static_cast<uint32_t>(i);
    ps.header.frame_id = "world";
    ps.pose = PoseMsg(p);
    int record = i;
    if (shuffle && (i == 3 || i == 4)) record = 7 - i;
    bag.write("/pose", Stamp(TestPoseAt(record).stamp_ns), ps);

    nav_msgs::Odometry od;
    od.header = ps.header;
    od.child_frame_id = "base_link";
    od.pose.pose = ps.pose;
    od.twist.twist.linear.x = 0.5;
    od.twist.twist.angular.z = 0.2;
    bag.write("/odom", t, od);

    bag.write("/ts", t, TransformMsg(p, "world", "base_link"));
    tf2_msgs::TFMessage tf;
    tf.transforms.push_back(TransformMsg(p, "world", "base_link"));
    bag.write("/tf", t, tf);

    sensor_msgs::Imu imu;
    imu.header.stamp = t;
    imu.angular_velocity.x = 0.01 * i;
    imu.linear_acceleration.z = 9.81;
    bag.write("/imu", t, imu);

    sensor_msgs::Image im;
    im.header.stamp = t;
    im.header.frame_id = "camera";
    im.height = 3;
    im.width = 4;
    im.encoding = "mono8";
    im.step = 4;
    for (int k = 0; k < 12; ++k) im.data.push_back(static_cast<uint8_t>(i + k));
    bag.write("/cam", t, im);

    sensor_msgs::JointState js;
    js.header.stamp = t;
    js.name = {"left_wheel", "right_wheel"};
    js.position = {0.1 * i, 0.2 * i};
    bag.write("/joints", t, js);
  }
  bag.close();
}

}  // namespace inspectmap::test
