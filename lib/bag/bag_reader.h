// Reading recorded ROS bags: ROS 1 (.bag, through Debian's rosbag_storage), ROS 2
// sqlite3 (.db3, or its folder with metadata.yaml) and MCAP (.mcap, ROS 2's default
// storage since Iron; the format is open, https://mcap.dev/spec, and this reader is
// written for this project from the spec: records, chunks compressed with zstd or
// lz4, the summary section for the channel list and counts).
//
// A reader lists the topics (name, message type, serialization, count) and streams
// the raw serialized messages of chosen topics; ros_messages.h decodes them (ROS 1
// serialization through the ROS message headers, CDR for ROS 2). Messages come in
// the order of the file: record time for ROS 1 and .db3, chunk by chunk for MCAP
// (sorted by log time within a chunk).
//
// Bad input (not a bag, unknown storage, a damaged record) throws InputError naming
// the file (and the byte offset or record where known). A bag cut short while
// recording is read up to its last complete record (MCAP, ROS 1 chunks, sqlite pages
// as sqlite recovers them): ReadStats::truncated says so and how much was read.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "util/time.h"

namespace inspectmap {

enum class BagFormat { kRos1, kRos2Sqlite, kMcap };
// "ros1", "ros2-sqlite3", "mcap".
std::string ToString(BagFormat format);

enum class MessageEncoding { kRos1, kCdr };

struct BagTopic {
  std::string name;  // "/camera/image_raw"
  // The type as ROS 1 writes it, "sensor_msgs/Image" (ROS 2's "sensor_msgs/msg/Image"
  // is normalised to this).
  std::string type;
  MessageEncoding encoding = MessageEncoding::kRos1;
  size_t count = 0;  // messages (0 when the bag does not say and it was not scanned)
};

struct BagMessage {
  size_t topic = 0;         // index into BagReader::topics()
  TimeNs record_ns = 0;     // record (log) time
  std::span<const uint8_t> data;  // serialized message; valid during the callback only
};

struct BagReadStats {
  size_t messages = 0;        // passed to the callback
  uint64_t bytes_read = 0;    // of the file(s)
  uint64_t file_bytes = 0;
  bool truncated = false;     // the file ends inside a record
  std::string truncation;     // one sentence: where and how much was read
};

class BagReader {
 public:
  virtual ~BagReader() = default;
  // Opens a .bag, .db3 (or a rosbag2 folder holding metadata.yaml) or .mcap file,
  // chosen by the file's first bytes (and the folder layout).
  static std::unique_ptr<BagReader> Open(const std::filesystem::path& path);

  virtual BagFormat format() const = 0;
  const std::filesystem::path& path() const { return path_; }
  const std::vector<BagTopic>& topics() const { return topics_; }
  // "" or one sentence on what opening found wrong but could read around (a file cut
  // short: where it ends and how much of it was read).
  const std::string& note() const { return note_; }
  // Index of the topic named `name` (a leading '/' optional), or -1.
  int FindTopic(const std::string& name) const;
  // Calls `on_message` for each message of the chosen topics (indices into topics();
  // empty = all) until it returns false.
  virtual BagReadStats Read(const std::vector<size_t>& topics,
                            const std::function<bool(const BagMessage&)>& on_message) = 0;

 protected:
  explicit BagReader(std::filesystem::path path) : path_(std::move(path)) {}
  std::filesystem::path path_;
  std::vector<BagTopic> topics_;
  std::string note_;
};

// True for a .bag / .db3 / .mcap file or a folder holding metadata.yaml (by name, not
// content: Open checks the content).
bool LooksLikeBag(const std::filesystem::path& path);

// "format, N topics" then one line per topic: name, type, count, serialization.
std::string DescribeBag(const BagReader& bag);

// The ROS 1 name of a ROS 2 type: "pkg/msg/Name" -> "pkg/Name".
std::string NormaliseRosType(const std::string& type);

// Implementations (bag_reader.cc dispatches).
std::unique_ptr<BagReader> OpenRos1Bag(const std::filesystem::path& path);
std::unique_ptr<BagReader> OpenRos2SqliteBag(const std::filesystem::path& path);
std::unique_ptr<BagReader> OpenMcapBag(const std::filesystem::path& path);

}  // namespace inspectmap
