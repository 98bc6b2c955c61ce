// ROS 1 message decoding through the ROS message headers (Debian's lib*-msgs-dev) and
// ros::serialization. Those headers use std::allocator<void>::rebind, which C++20
// removed, so ros1_messages.cc is compiled as C++17 and this header (its interface to
// ros_messages.cc) uses only C++17. Failures throw std::runtime_error.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace inspectmap::ros1 {

struct Header {
  int64_t stamp_ns = 0;
  std::string frame_id;
};

struct Pose {
  Header header;
  std::string child_frame_id;
  double p[3] = {0, 0, 0};
  double q[4] = {0, 0, 0, 1};  // x, y, z, w
};

// PoseStamped, PoseWithCovarianceStamped, TransformStamped, Odometry, TFMessage.
std::vector<Pose> DecodePoses(const std::string& type, const uint8_t* data, size_t size);

struct Odometry {
  Pose pose;
  double v[3] = {0, 0, 0}, w[3] = {0, 0, 0};
};
Odometry DecodeOdometry(const uint8_t* data, size_t size);

// The pixel / byte payload is the message's last field: its last data_size bytes.
struct Image {
  Header header;
  uint32_t height = 0, width = 0;
  std::string encoding;
  bool big_endian = false;
  uint32_t step = 0;
  size_t data_size = 0;
};
Image DecodeImage(const uint8_t* data, size_t size);

struct CompressedImage {
  Header header;
  std::string format;
  size_t data_size = 0;
};
CompressedImage DecodeCompressedImage(const uint8_t* data, size_t size);

struct Imu {
  Header header;
  double q[4] = {0, 0, 0, 1}, w[3] = {0, 0, 0}, a[3] = {0, 0, 0};
};
Imu DecodeImu(const uint8_t* data, size_t size);

struct CameraInfo {
  Header header;
  uint32_t height = 0, width = 0;
  std::string distortion_model;
  std::vector<double> d;
  double k[9] = {}, r[9] = {}, p[12] = {};
};
CameraInfo DecodeCameraInfo(const uint8_t* data, size_t size);

struct JointState {
  Header header;
  std::vector<std::string> name;
  std::vector<double> position, velocity, effort;
};
JointState DecodeJointState(const uint8_t* data, size_t size);

}  // namespace inspectmap::ros1
