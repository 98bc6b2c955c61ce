// ROS 2 sqlite3 bags for the readers' tests: rosbag2's schema written through sqlite3,
// the messages in CDR (XCDR1 little endian) by CdrWriter.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace inspectmap::test {

class CdrWriter {
 public:
  CdrWriter() : b_{0x00, 0x01, 0x00, 0x00} {}
  template <typename T>
  void Put(T v) {
    while ((b_.size() - 4) % sizeof(T) != 0) b_.push_back(0);
    const auto* p = reinterpret_cast<const uint8_t*>(&v);
    b_.insert(b_.end(), p, p + sizeof(T));
  }
  void String(const std::string& s) {
    Put<uint32_t>(static_cast<uint32_t>(s.size() + 1));
    b_.insert(b_.end(), s.begin(), s.end());
    b_.push_back(0);
  }
  void Header(int64_t ns, const std::string& frame) {
    Put<int32_t>(static_cast<int32_t>(ns / 1'000'000'000));
    Put<uint32_t>(static_cast<uint32_t>(ns % 1'000'000'000));
    String(frame);
  }
  const std::vector<uint8_t>& bytes() const { return b_; }

 private:
  std::vector<uint8_t> b_;
};

// A rosbag2 sqlite3 file with /odom (Odometry), /imu (Imu), /cam (Image mono8 3x2 with
// an odd-length encoding string to exercise the alignment): `n` of each at the test
// poses' stamps (ros1_test_writer.h TestPoseAt), inserted newest first. Throws
// std::runtime_error when sqlite fails.
void WriteRos2TestBag(const std::filesystem::path& file, int n);

}  // namespace inspectmap::test
