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

#include <yaml-cpp/yaml.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <stdexcept>
#include <vector>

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

// A mono8 sensor_msgs/Image of `g` in frame cam0.
sensor_msgs::Image MonoImage(const cv::Mat& g, int64_t stamp_ns) {
  sensor_msgs::Image im;
  im.header.stamp = Stamp(stamp_ns);
  im.header.frame_id = "cam0";
  im.height = static_cast<uint32_t>(g.rows);
  im.width = static_cast<uint32_t>(g.cols);
  im.encoding = "mono8";
  im.step = static_cast<uint32_t>(g.cols);
  im.data.assign(g.data, g.data + g.total());
  return im;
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

int64_t WriteLargeRos1Bag(const std::string& root, const std::string& path, int frames) {
  const std::string mav0 = root + "/mav0";
  std::vector<cv::Mat> images;
  {
    std::ifstream in(mav0 + "/cam0/data.csv");
    for (std::string line; std::getline(in, line);) {
      if (line.empty() || line[0] == '#') continue;
      if (line.back() == '\r') line.pop_back();
      images.push_back(cv::imread(mav0 + "/cam0/data/" + line.substr(line.find(',') + 1),
                                  cv::IMREAD_GRAYSCALE));
    }
  }
  std::vector<std::vector<double>> imu;
  {
    std::ifstream in(mav0 + "/imu0/data.csv");
    for (std::string line; std::getline(in, line);) {
      if (line.empty() || line[0] == '#') continue;
      std::vector<double> v;
      std::stringstream ss(line);
      for (std::string x; std::getline(ss, x, ',');) v.push_back(std::stod(x));
      imu.push_back(v);
    }
  }
  rosbag::Bag bag;
  bag.open(path, rosbag::bagmode::Write);
  const int64_t t0 = 1'600'000'000'000'000'000;
  size_t k = 0;
  for (int i = 0; i < frames; ++i) {
    const int64_t t = t0 + int64_t{50'000'000} * i;
    for (; t0 + int64_t{5'000'000} * static_cast<int64_t>(k) <= t; ++k) {
      const std::vector<double>& v = imu[k % imu.size()];
      sensor_msgs::Imu m;
      m.header.stamp = Stamp(t0 + int64_t{5'000'000} * static_cast<int64_t>(k));
      m.header.frame_id = "imu0";
      m.angular_velocity.x = v[1], m.angular_velocity.y = v[2], m.angular_velocity.z = v[3];
      m.linear_acceleration.x = v[4], m.linear_acceleration.y = v[5], m.linear_acceleration.z = v[6];
      bag.write("/imu0", m.header.stamp, m);
    }
    const sensor_msgs::Image im = MonoImage(images[static_cast<size_t>(i) % images.size()], t);
    bag.write("/cam0/image_raw", im.header.stamp, im);
    if (i == 0) {
      sensor_msgs::CameraInfo ci;
      ci.header = im.header;
      ci.width = im.width, ci.height = im.height;
      ci.distortion_model = "plumb_bob";
      ci.D = {-0.28, 0.07, 0, 0, 0};
      ci.K = {458.6, 0, 367.2, 0, 457.3, 248.4, 0, 0, 1};
      bag.write("/cam0/camera_info", im.header.stamp, ci);
    }
  }
  bag.close();
  std::ifstream f(path, std::ios::binary | std::ios::ate);
  return static_cast<int64_t>(f.tellg());
}

int WriteRos1BagFromEuroc(const std::string& root, const std::string& path, int max_frames,
                          const std::string& compression) {
  const std::string mav0 = root + "/mav0";
  const YAML::Node cam = YAML::LoadFile(mav0 + "/cam0/sensor.yaml");
  const auto k = cam["intrinsics"].as<std::vector<double>>();
  const auto d = cam["distortion_coefficients"].as<std::vector<double>>();
  const auto res = cam["resolution"].as<std::vector<int>>();
  const auto tbs = cam["T_BS"]["data"].as<std::vector<double>>();
  auto rows = [](const std::string& file) {
    std::vector<std::vector<std::string>> out;
    std::ifstream in(file);
    std::string line;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#') continue;
      if (line.back() == '\r') line.pop_back();
      std::vector<std::string> f;
      std::stringstream ss(line);
      std::string x;
      while (std::getline(ss, x, ',')) f.push_back(x);
      out.push_back(f);
    }
    return out;
  };
  rosbag::Bag bag;
  bag.open(path, rosbag::bagmode::Write);
  if (compression == "lz4") bag.setCompression(rosbag::compression::LZ4);
  const auto images = rows(mav0 + "/cam0/data.csv");
  const auto imu = rows(mav0 + "/imu0/data.csv");
  const int n = std::min<int>(max_frames, static_cast<int>(images.size()));
  const int64_t last = std::stoll(images[n - 1][0]);
  {
    // T_BS = body(imu0)_from_cam0, row-major 4x4.
    geometry_msgs::TransformStamped t;
    t.header.stamp = Stamp(std::stoll(images[0][0]));
    t.header.frame_id = "imu0";
    t.child_frame_id = "cam0";
    t.transform.translation.x = tbs[3], t.transform.translation.y = tbs[7],
    t.transform.translation.z = tbs[11];
    const double r00 = tbs[0], r01 = tbs[1], r02 = tbs[2], r10 = tbs[4], r11 = tbs[5],
                 r12 = tbs[6], r20 = tbs[8], r21 = tbs[9], r22 = tbs[10];
    // Rotation matrix -> quaternion (Shepperd).
    double qw, qx, qy, qz;
    const double tr = r00 + r11 + r22;
    if (tr > 0) {
      const double S = std::sqrt(tr + 1.0) * 2;
      qw = 0.25 * S, qx = (r21 - r12) / S, qy = (r02 - r20) / S, qz = (r10 - r01) / S;
    } else if (r00 > r11 && r00 > r22) {
      const double S = std::sqrt(1.0 + r00 - r11 - r22) * 2;
      qw = (r21 - r12) / S, qx = 0.25 * S, qy = (r01 + r10) / S, qz = (r02 + r20) / S;
    } else if (r11 > r22) {
      const double S = std::sqrt(1.0 + r11 - r00 - r22) * 2;
      qw = (r02 - r20) / S, qx = (r01 + r10) / S, qy = 0.25 * S, qz = (r12 + r21) / S;
    } else {
      const double S = std::sqrt(1.0 + r22 - r00 - r11) * 2;
      qw = (r10 - r01) / S, qx = (r02 + r20) / S, qy = (r12 + r21) / S, qz = 0.25 * S;
    }
    t.transform.rotation.x = qx, t.transform.rotation.y = qy, t.transform.rotation.z = qz,
    t.transform.rotation.w = qw;
    tf2_msgs::TFMessage st;
    st.transforms.push_back(t);
    bag.write("/tf_static", t.header.stamp, st);
  }
  size_t j = 0;
  for (int i = 0; i < n; ++i) {
    const int64_t t_img = std::stoll(images[i][0]);
    for (; j < imu.size() && std::stoll(imu[j][0]) <= std::max(t_img, i + 1 == n ? last : t_img); ++j) {
      sensor_msgs::Imu m;
      m.header.stamp = Stamp(std::stoll(imu[j][0]));
      m.header.frame_id = "imu0";
      m.angular_velocity.x = std::stod(imu[j][1]), m.angular_velocity.y = std::stod(imu[j][2]),
      m.angular_velocity.z = std::stod(imu[j][3]);
      m.linear_acceleration.x = std::stod(imu[j][4]), m.linear_acceleration.y = std::stod(imu[j][5]),
      m.linear_acceleration.z = std::stod(imu[j][6]);
      bag.write("/imu0", m.header.stamp, m);
    }
    const cv::Mat g = cv::imread(mav0 + "/cam0/data/" + images[i][1], cv::IMREAD_GRAYSCALE);
    if (g.empty()) throw std::runtime_error("cannot read " + images[i][1]);
    const sensor_msgs::Image im = MonoImage(g, t_img);
    bag.write("/cam0/image_raw", im.header.stamp, im);
    sensor_msgs::CameraInfo ci;
    ci.header = im.header;
    ci.height = static_cast<uint32_t>(res[1]);
    ci.width = static_cast<uint32_t>(res[0]);
    ci.distortion_model = "plumb_bob";
    ci.D = d;
    ci.D.resize(5, 0.0);
    ci.K = {k[0], 0, k[2], 0, k[1], k[3], 0, 0, 1};
    ci.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    ci.P = {k[0], 0, k[2], 0, 0, k[1], k[3], 0, 0, 0, 1, 0};
    bag.write("/cam0/camera_info", im.header.stamp, ci);
  }
  bag.close();
  return n;
}

}  // namespace inspectmap::test
