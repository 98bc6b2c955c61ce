// Compiled as C++17 (see ros1_messages.h).
#include "bag/ros1_messages.h"

#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/Odometry.h>
#include <ros/serialization.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/JointState.h>
#include <tf2_msgs/TFMessage.h>

#include <algorithm>
#include <stdexcept>

namespace inspectmap::ros1 {
namespace {

template <typename Msg>
Msg Deserialize(const uint8_t* data, size_t size, const char* type) {
  Msg msg;
  try {
    ros::serialization::IStream in(const_cast<uint8_t*>(data), static_cast<uint32_t>(size));
    ros::serialization::deserialize(in, msg);
  } catch (const ros::Exception& e) {
    throw std::runtime_error(std::string("damaged ROS 1 message of ") + type + ": " + e.what());
  }
  return msg;
}

Header Convert(const std_msgs::Header& h) {
  return {static_cast<int64_t>(h.stamp.sec) * 1000000000 + h.stamp.nsec, h.frame_id};
}

Pose Convert(const std_msgs::Header& h, const geometry_msgs::Pose& p) {
  Pose out;
  out.header = Convert(h);
  out.p[0] = p.position.x, out.p[1] = p.position.y, out.p[2] = p.position.z;
  out.q[0] = p.orientation.x, out.q[1] = p.orientation.y, out.q[2] = p.orientation.z,
  out.q[3] = p.orientation.w;
  return out;
}

Pose Convert(const geometry_msgs::TransformStamped& t) {
  Pose out;
  out.header = Convert(t.header);
  out.child_frame_id = t.child_frame_id;
  const auto& v = t.transform.translation;
  const auto& q = t.transform.rotation;
  out.p[0] = v.x, out.p[1] = v.y, out.p[2] = v.z;
  out.q[0] = q.x, out.q[1] = q.y, out.q[2] = q.z, out.q[3] = q.w;
  return out;
}

}  // namespace

std::vector<Pose> DecodePoses(const std::string& type, const uint8_t* data, size_t size) {
  const char* t = type.c_str();
  if (type == "geometry_msgs/PoseStamped") {
    const auto m = Deserialize<geometry_msgs::PoseStamped>(data, size, t);
    return {Convert(m.header, m.pose)};
  }
  if (type == "geometry_msgs/PoseWithCovarianceStamped") {
    const auto m = Deserialize<geometry_msgs::PoseWithCovarianceStamped>(data, size, t);
    return {Convert(m.header, m.pose.pose)};
  }
  if (type == "geometry_msgs/TransformStamped")
    return {Convert(Deserialize<geometry_msgs::TransformStamped>(data, size, t))};
  if (type == "nav_msgs/Odometry") return {DecodeOdometry(data, size).pose};
  if (type == "tf2_msgs/TFMessage" || type == "tf/tfMessage") {
    std::vector<Pose> out;
    for (const auto& tr : Deserialize<tf2_msgs::TFMessage>(data, size, t).transforms)
      out.push_back(Convert(tr));
    return out;
  }
  throw std::runtime_error("messages of " + type + " have no pose");
}

Odometry DecodeOdometry(const uint8_t* data, size_t size) {
  const auto m = Deserialize<nav_msgs::Odometry>(data, size, "nav_msgs/Odometry");
  Odometry o;
  o.pose = Convert(m.header, m.pose.pose);
  o.pose.child_frame_id = m.child_frame_id;
  const auto& l = m.twist.twist.linear;
  const auto& a = m.twist.twist.angular;
  o.v[0] = l.x, o.v[1] = l.y, o.v[2] = l.z;
  o.w[0] = a.x, o.w[1] = a.y, o.w[2] = a.z;
  return o;
}

Image DecodeImage(const uint8_t* data, size_t size) {
  const auto m = Deserialize<sensor_msgs::Image>(data, size, "sensor_msgs/Image");
  Image im;
  im.header = Convert(m.header);
  im.height = m.height;
  im.width = m.width;
  im.encoding = m.encoding;
  im.big_endian = m.is_bigendian != 0;
  im.step = m.step;
  im.data_size = m.data.size();
  return im;
}

CompressedImage DecodeCompressedImage(const uint8_t* data, size_t size) {
  const auto m =
      Deserialize<sensor_msgs::CompressedImage>(data, size, "sensor_msgs/CompressedImage");
  CompressedImage im;
  im.header = Convert(m.header);
  im.format = m.format;
  im.data_size = m.data.size();
  return im;
}

Imu DecodeImu(const uint8_t* data, size_t size) {
  const auto m = Deserialize<sensor_msgs::Imu>(data, size, "sensor_msgs/Imu");
  Imu imu;
  imu.header = Convert(m.header);
  imu.q[0] = m.orientation.x, imu.q[1] = m.orientation.y, imu.q[2] = m.orientation.z,
  imu.q[3] = m.orientation.w;
  imu.w[0] = m.angular_velocity.x, imu.w[1] = m.angular_velocity.y,
  imu.w[2] = m.angular_velocity.z;
  imu.a[0] = m.linear_acceleration.x, imu.a[1] = m.linear_acceleration.y,
  imu.a[2] = m.linear_acceleration.z;
  return imu;
}

CameraInfo DecodeCameraInfo(const uint8_t* data, size_t size) {
  const auto m = Deserialize<sensor_msgs::CameraInfo>(data, size, "sensor_msgs/CameraInfo");
  CameraInfo ci;
  ci.header = Convert(m.header);
  ci.height = m.height;
  ci.width = m.width;
  ci.distortion_model = m.distortion_model;
  ci.d = m.D;
  std::copy(m.K.begin(), m.K.end(), ci.k);
  std::copy(m.R.begin(), m.R.end(), ci.r);
  std::copy(m.P.begin(), m.P.end(), ci.p);
  return ci;
}

JointState DecodeJointState(const uint8_t* data, size_t size) {
  const auto m = Deserialize<sensor_msgs::JointState>(data, size, "sensor_msgs/JointState");
  JointState js;
  js.header = Convert(m.header);
  js.name = m.name;
  js.position = m.position;
  js.velocity = m.velocity;
  js.effort = m.effort;
  return js;
}

}  // namespace inspectmap::ros1
