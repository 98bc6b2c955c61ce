#include "bag/ros_messages.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "bag/ros1_messages.h"
#include "util/error.h"

namespace inspectmap {
namespace {

// ---------------------------------------------------------------------------------
// ROS 1: through ros1_messages.h (C++17, the ROS message headers).

template <typename F>
auto Ros1(F decode) {
  try {
    return decode();
  } catch (const std::runtime_error& e) {
    throw InputError(e.what());
  }
}

RosHeader FromRos1(const ros1::Header& h) { return {h.stamp_ns, h.frame_id}; }

SE3 MakePose(double px, double py, double pz, double qx, double qy, double qz, double qw,
             bool* normalised, const char* type) {
  Eigen::Quaterniond q(qw, qx, qy, qz);
  const double n = q.norm();
  if (!std::isfinite(n) || !std::isfinite(px) || !std::isfinite(py) || !std::isfinite(pz))
    throw InputError(std::string("non-finite pose in a message of ") + type);
  if (n < 0.5)
    throw InputError(std::string("a message of ") + type + " has a quaternion of norm " +
                     std::to_string(n) + " (not a rotation)");
  if (std::abs(n - 1.0) > 1e-3) *normalised = true;
  return SE3(q.normalized(), Eigen::Vector3d(px, py, pz));
}

RosStampedPose FromRos1(const ros1::Pose& p, const char* type) {
  RosStampedPose out;
  out.header = FromRos1(p.header);
  out.child_frame_id = p.child_frame_id;
  out.pose = MakePose(p.p[0], p.p[1], p.p[2], p.q[0], p.q[1], p.q[2], p.q[3],
                      &out.quaternion_was_normalised, type);
  return out;
}

// ---------------------------------------------------------------------------------
// ROS 2: CDR.

class Cdr {
 public:
  Cdr(std::span<const uint8_t> data, const char* type) : d_(data), type_(type) {
    if (d_.size() < 4) Fail("shorter than its encapsulation header");
    if (d_[0] != 0x00 || (d_[1] != 0x01 && d_[1] != 0x00))
      Fail("encapsulation " + std::to_string(d_[0]) + "," + std::to_string(d_[1]) +
           " is not plain CDR");
    if (d_[1] == 0x00) Fail("big-endian CDR is not supported");
    pos_ = 4;
  }
  template <typename T>
  T Get() {
    Align(sizeof(T));
    Need(sizeof(T));
    T v;
    std::memcpy(&v, d_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  double F64() { return Get<double>(); }
  uint32_t U32() { return Get<uint32_t>(); }
  std::string String() {
    const uint32_t n = U32();
    Need(n);
    const char* p = reinterpret_cast<const char*>(d_.data() + pos_);
    pos_ += n;
    return std::string(p, n > 0 && p[n - 1] == '\0' ? n - 1 : n);
  }
  std::span<const uint8_t> Bytes() {
    const uint32_t n = U32();
    Need(n);
    std::span<const uint8_t> s = d_.subspan(pos_, n);
    pos_ += n;
    return s;
  }
  std::vector<double> F64Seq() {
    const uint32_t n = U32();
    std::vector<double> v(n);
    for (double& x : v) x = F64();
    return v;
  }
  RosHeader Header() {
    RosHeader h;
    const int32_t sec = Get<int32_t>();
    const uint32_t nsec = U32();
    h.stamp_ns = static_cast<TimeNs>(sec) * kNsPerSecond + nsec;
    h.frame_id = String();
    return h;
  }
  SE3 Pose(bool* normalised) {  // Point then Quaternion, or Vector3 then Quaternion
    double v[7];
    for (double& x : v) x = F64();
    return MakePose(v[0], v[1], v[2], v[3], v[4], v[5], v[6], normalised, type_);
  }
  Eigen::Vector3d Vec3() {
    Eigen::Vector3d v;
    for (int i = 0; i < 3; ++i) v[i] = F64();
    return v;
  }
  void SkipF64(int n) {
    for (int i = 0; i < n; ++i) F64();
  }
  [[noreturn]] void Fail(const std::string& what) const {
    throw InputError(std::string("damaged CDR message of ") + type_ + ": " + what);
  }

 private:
  void Align(size_t n) { pos_ = 4 + ((pos_ - 4 + n - 1) / n) * n; }
  void Need(size_t n) const {
    if (pos_ > d_.size() || n > d_.size() - pos_) Fail("too short");
  }
  std::span<const uint8_t> d_;
  const char* type_;
  size_t pos_ = 0;
};

RosStampedPose CdrTransformStamped(Cdr& c) {
  RosStampedPose out;
  out.header = c.Header();
  out.child_frame_id = c.String();
  out.pose = c.Pose(&out.quaternion_was_normalised);
  return out;
}

RosOdometry CdrOdometry(Cdr& c) {
  RosOdometry o;
  o.pose.header = c.Header();
  o.pose.child_frame_id = c.String();
  o.pose.pose = c.Pose(&o.pose.quaternion_was_normalised);
  c.SkipF64(36);
  o.linear_velocity = c.Vec3();
  o.angular_velocity = c.Vec3();
  return o;
}

RosOdometry Ros1Odometry(std::span<const uint8_t> data) {
  const ros1::Odometry m = Ros1([&] { return ros1::DecodeOdometry(data.data(), data.size()); });
  RosOdometry o;
  o.pose = FromRos1(m.pose, "nav_msgs/Odometry");
  o.linear_velocity = {m.v[0], m.v[1], m.v[2]};
  o.angular_velocity = {m.w[0], m.w[1], m.w[2]};
  return o;
}

}  // namespace

bool IsPoseType(const std::string& type) {
  return type == "geometry_msgs/PoseStamped" || type == "geometry_msgs/PoseWithCovarianceStamped" ||
         type == "geometry_msgs/TransformStamped" || type == "nav_msgs/Odometry" ||
         type == "tf2_msgs/TFMessage" || type == "tf/tfMessage";
}

std::vector<RosStampedPose> DecodePoses(const std::string& type, MessageEncoding encoding,
                                        std::span<const uint8_t> data) {
  if (!IsPoseType(type)) throw InputError("messages of " + type + " have no pose");
  const char* t = type.c_str();
  std::vector<RosStampedPose> out;
  if (encoding == MessageEncoding::kRos1) {
    for (const ros1::Pose& p : Ros1([&] { return ros1::DecodePoses(type, data.data(), data.size()); }))
      out.push_back(FromRos1(p, t));
    return out;
  }
  Cdr c(data, t);
  if (type == "geometry_msgs/PoseStamped" || type == "geometry_msgs/PoseWithCovarianceStamped") {
    RosStampedPose p;  // the covariance follows the pose
    p.header = c.Header();
    p.pose = c.Pose(&p.quaternion_was_normalised);
    out.push_back(p);
  } else if (type == "geometry_msgs/TransformStamped") {
    out.push_back(CdrTransformStamped(c));
  } else if (type == "nav_msgs/Odometry") {
    out.push_back(CdrOdometry(c).pose);
  } else {  // TFMessage
    const uint32_t n = c.U32();
    for (uint32_t i = 0; i < n; ++i) out.push_back(CdrTransformStamped(c));
  }
  return out;
}

RosOdometry DecodeOdometry(MessageEncoding encoding, std::span<const uint8_t> data) {
  if (encoding == MessageEncoding::kRos1) return Ros1Odometry(data);
  Cdr c(data, "nav_msgs/Odometry");
  return CdrOdometry(c);
}

RosImage DecodeImage(MessageEncoding encoding, std::span<const uint8_t> data) {
  RosImage im;
  if (encoding == MessageEncoding::kRos1) {
    const ros1::Image m = Ros1([&] { return ros1::DecodeImage(data.data(), data.size()); });
    im.header = FromRos1(m.header);
    im.height = m.height;
    im.width = m.width;
    im.encoding = m.encoding;
    im.big_endian = m.big_endian;
    im.step = m.step;
    im.data = data.last(m.data_size);  // the last field: point into the buffer
    return im;
  }
  Cdr c(data, "sensor_msgs/Image");
  im.header = c.Header();
  im.height = c.U32();
  im.width = c.U32();
  im.encoding = c.String();
  im.big_endian = c.Get<uint8_t>() != 0;
  im.step = c.U32();
  im.data = c.Bytes();
  return im;
}

RosCompressedImage DecodeCompressedImage(MessageEncoding encoding, std::span<const uint8_t> data) {
  RosCompressedImage im;
  if (encoding == MessageEncoding::kRos1) {
    const ros1::CompressedImage m =
        Ros1([&] { return ros1::DecodeCompressedImage(data.data(), data.size()); });
    im.header = FromRos1(m.header);
    im.format = m.format;
    im.data = data.last(m.data_size);
    return im;
  }
  Cdr c(data, "sensor_msgs/CompressedImage");
  im.header = c.Header();
  im.format = c.String();
  im.data = c.Bytes();
  return im;
}

RosImu DecodeImu(MessageEncoding encoding, std::span<const uint8_t> data) {
  RosImu imu;
  if (encoding == MessageEncoding::kRos1) {
    const ros1::Imu m = Ros1([&] { return ros1::DecodeImu(data.data(), data.size()); });
    imu.header = FromRos1(m.header);
    imu.orientation_xyzw = {m.q[0], m.q[1], m.q[2], m.q[3]};
    imu.angular_velocity = {m.w[0], m.w[1], m.w[2]};
    imu.linear_acceleration = {m.a[0], m.a[1], m.a[2]};
    return imu;
  }
  Cdr c(data, "sensor_msgs/Imu");
  imu.header = c.Header();
  for (int i = 0; i < 4; ++i) imu.orientation_xyzw[i] = c.F64();
  c.SkipF64(9);
  imu.angular_velocity = c.Vec3();
  c.SkipF64(9);
  imu.linear_acceleration = c.Vec3();
  return imu;
}

RosCameraInfo DecodeCameraInfo(MessageEncoding encoding, std::span<const uint8_t> data) {
  RosCameraInfo ci;
  if (encoding == MessageEncoding::kRos1) {
    const ros1::CameraInfo m =
        Ros1([&] { return ros1::DecodeCameraInfo(data.data(), data.size()); });
    ci.header = FromRos1(m.header);
    ci.height = m.height;
    ci.width = m.width;
    ci.distortion_model = m.distortion_model;
    ci.d = m.d;
    std::copy(m.k, m.k + 9, ci.k.begin());
    std::copy(m.r, m.r + 9, ci.r.begin());
    std::copy(m.p, m.p + 12, ci.p.begin());
    return ci;
  }
  Cdr c(data, "sensor_msgs/CameraInfo");
  ci.header = c.Header();
  ci.height = c.U32();
  ci.width = c.U32();
  ci.distortion_model = c.String();
  ci.d = c.F64Seq();
  for (double& x : ci.k) x = c.F64();
  for (double& x : ci.r) x = c.F64();
  for (double& x : ci.p) x = c.F64();
  return ci;
}

RosJointState DecodeJointState(MessageEncoding encoding, std::span<const uint8_t> data) {
  RosJointState js;
  if (encoding == MessageEncoding::kRos1) {
    const ros1::JointState m =
        Ros1([&] { return ros1::DecodeJointState(data.data(), data.size()); });
    js.header = FromRos1(m.header);
    js.name = m.name;
    js.position = m.position;
    js.velocity = m.velocity;
    js.effort = m.effort;
    return js;
  }
  Cdr c(data, "sensor_msgs/JointState");
  js.header = c.Header();
  const uint32_t n = c.U32();
  for (uint32_t i = 0; i < n; ++i) js.name.push_back(c.String());
  js.position = c.F64Seq();
  js.velocity = c.F64Seq();
  js.effort = c.F64Seq();
  return js;
}

}  // namespace inspectmap
