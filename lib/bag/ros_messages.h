// Decoding the common ROS messages of a bag into plain structs, from ROS 1
// serialization (through the ROS message headers of Debian's ROS 1 packages and
// ros::serialization) or ROS 2 CDR (XCDR1 little endian, written for this project:
// the 4-byte encapsulation header, then each primitive aligned to its size from the
// start of the payload; strings with a uint32 length that counts the closing NUL;
// sequences with a uint32 count). ROS 2's Header has no seq; times are (int32 sec,
// uint32 nanosec).
//
// Every decoder throws InputError("... message of <type>: ...") for a message that
// is too short or has a bad encapsulation header; the caller adds file and topic.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "bag/bag_reader.h"
#include "geometry/se3.h"
#include "util/time.h"

namespace inspectmap {

struct RosHeader {
  TimeNs stamp_ns = 0;
  std::string frame_id;
};

// geometry_msgs PoseStamped / PoseWithCovarianceStamped / TransformStamped, nav_msgs
// Odometry (pose part) and each transform of a tf2_msgs TFMessage: parent_from_child.
struct RosStampedPose {
  RosHeader header;
  std::string child_frame_id;  // TransformStamped / Odometry / tf
  SE3 pose;
  bool quaternion_was_normalised = false;  // |q| off 1 by more than 1e-3
};

struct RosImage {
  RosHeader header;
  uint32_t height = 0, width = 0;
  std::string encoding;  // "mono8", "rgb8", "bgr8", "16UC1", "32FC1", ...
  bool big_endian = false;
  uint32_t step = 0;
  std::span<const uint8_t> data;  // into the message buffer
};

struct RosCompressedImage {
  RosHeader header;
  std::string format;  // "jpeg", "png", "rgb8; jpeg compressed bgr8", ...
  std::span<const uint8_t> data;
};

struct RosImu {
  RosHeader header;
  Eigen::Vector4d orientation_xyzw = Eigen::Vector4d::Zero();
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();     // [rad/s]
  Eigen::Vector3d linear_acceleration = Eigen::Vector3d::Zero();  // [m/s^2]
};

struct RosCameraInfo {
  RosHeader header;
  uint32_t height = 0, width = 0;
  std::string distortion_model;  // "plumb_bob", "rational_polynomial", "equidistant"
  std::vector<double> d;
  std::array<double, 9> k{};
  std::array<double, 9> r{};
  std::array<double, 12> p{};
};

struct RosJointState {
  RosHeader header;
  std::vector<std::string> name;
  std::vector<double> position, velocity, effort;
};

struct RosOdometry {
  RosStampedPose pose;
  Eigen::Vector3d linear_velocity = Eigen::Vector3d::Zero();   // in child frame [m/s]
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();  // [rad/s]
};

// Types with a pose, as `DecodePoses` reads them (ROS 1 names).
bool IsPoseType(const std::string& type);

// The poses of one message of a pose type (one for most, every transform for
// tf2_msgs/TFMessage). Throws InputError for other types.
std::vector<RosStampedPose> DecodePoses(const std::string& type, MessageEncoding encoding,
                                        std::span<const uint8_t> data);

RosImage DecodeImage(MessageEncoding encoding, std::span<const uint8_t> data);
RosCompressedImage DecodeCompressedImage(MessageEncoding encoding, std::span<const uint8_t> data);
RosImu DecodeImu(MessageEncoding encoding, std::span<const uint8_t> data);
RosCameraInfo DecodeCameraInfo(MessageEncoding encoding, std::span<const uint8_t> data);
RosJointState DecodeJointState(MessageEncoding encoding, std::span<const uint8_t> data);
RosOdometry DecodeOdometry(MessageEncoding encoding, std::span<const uint8_t> data);

}  // namespace inspectmap
