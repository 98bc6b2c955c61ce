// Writes ROS 1 bags with the real ROS 1 API (rosbag_storage's Bag::write and the ROS
// message classes), for the readers' tests. C++17 (the ROS message headers), hence a
// plain interface.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>

namespace inspectmap::test {

// Pose i of the test trajectories: stamp 100 s + 0.1 s * i, a rising circle, yaw 0.1 i.
struct TestPose {
  int64_t stamp_ns;
  double p[3];
  double q[4];  // x y z w
};
inline TestPose TestPoseAt(int i) {
  const double yaw = 0.1 * i;
  return {100'000'000'000 + 100'000'000LL * i,
          {std::cos(yaw), std::sin(yaw), 0.01 * i},
          {0, 0, std::sin(yaw / 2), std::cos(yaw / 2)}};
}

// A bag with `n` messages on each of: /pose (geometry_msgs/PoseStamped), /odom
// (nav_msgs/Odometry, child base_link, twist (0.5, 0, 0) / (0, 0, 0.2)), /ts
// (geometry_msgs/TransformStamped), /tf (world->base_link, the test poses) and
// /tf_static (base_link->camera: 0.1 m forward, once), /imu (sensor_msgs/Imu: gyro
// (0.01 i, 0, 0), accel (0, 0, 9.81)), /cam (sensor_msgs/Image mono8 4x3, pixel value
// = i + row * 4 + col), /cam_info (one sensor_msgs/CameraInfo 4x3, fx 2), /joints
// (sensor_msgs/JointState left/right wheel positions 0.1 i / 0.2 i). Record time =
// header stamp, except /pose whose messages 3 and 4 swap their record times (out of
// order) when `shuffle` is set. `compression`: "none", "lz4" or "bz2".
void WriteRos1TestBag(const std::string& path, int n, const std::string& compression,
                      bool shuffle = false);

// A EuRoC folder (mav0/cam0 images + sensor.yaml, imu0/data.csv) as a ROS 1 bag the
// way a recorder writes one: /cam0/image_raw (sensor_msgs/Image mono8, frame cam0),
// /cam0/camera_info (every frame), /imu0 (sensor_msgs/Imu, frame imu0), /tf_static
// imu0 -> cam0 from cam0's T_BS. At most `max_frames` images (and the IMU up to the
// last one). Returns the number of images written.
int WriteRos1BagFromEuroc(const std::string& euroc_root, const std::string& path, int max_frames,
                          const std::string& compression);

// For benchmarks: `frames` images at 20 Hz cycling through the EuRoC slice's cam0
// images (new stamps), with its IMU rows cycled at 200 Hz, plus the CameraInfo.
// Returns the file's size in bytes.
int64_t WriteLargeRos1Bag(const std::string& euroc_root, const std::string& path, int frames);

}  // namespace inspectmap::test
