#include "bag/bag_reader.h"

#include <algorithm>
#include <fstream>

#include "util/error.h"

namespace inspectmap {

std::string ToString(BagFormat format) {
  switch (format) {
    case BagFormat::kRos1: return "ros1";
    case BagFormat::kRos2Sqlite: return "ros2-sqlite3";
    case BagFormat::kMcap: return "mcap";
  }
  return "?";
}

std::string NormaliseRosType(const std::string& type) {
  const size_t p = type.find("/msg/");
  return p == std::string::npos ? type : type.substr(0, p) + "/" + type.substr(p + 5);
}

int BagReader::FindTopic(const std::string& name) const {
  const std::string want = name.starts_with('/') ? name : "/" + name;
  for (size_t i = 0; i < topics_.size(); ++i) {
    const std::string& n = topics_[i].name;
    if (n == name || n == want || "/" + n == want) return static_cast<int>(i);
  }
  return -1;
}

bool LooksLikeBag(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    return std::filesystem::is_regular_file(path / "metadata.yaml", ec);
  const std::string ext = path.extension().string();
  return ext == ".bag" || ext == ".db3" || ext == ".mcap";
}

std::string DescribeBag(const BagReader& bag) {
  size_t width = 0, type_width = 0, total = 0;
  for (const BagTopic& t : bag.topics()) {
    width = std::max(width, t.name.size());
    type_width = std::max(type_width, t.type.size());
    total += t.count;
  }
  std::string out = bag.path().string() + ": " + ToString(bag.format()) + " bag, " +
                    std::to_string(bag.topics().size()) + " topics, " + std::to_string(total) +
                    " messages\n";
  if (!bag.note().empty()) out += "  note: " + bag.note() + "\n";
  for (const BagTopic& t : bag.topics()) {
    std::string line = "  " + t.name + std::string(width - t.name.size() + 2, ' ') + t.type +
                       std::string(type_width - t.type.size() + 2, ' ') +
                       std::to_string(t.count) + " msgs  " +
                       (t.encoding == MessageEncoding::kCdr ? "cdr" : "ros1");
    out += line + "\n";
  }
  return out;
}

namespace {

std::string FirstBytes(const std::filesystem::path& path, size_t n) {
  std::ifstream in(path, std::ios::binary);
  std::string s(n, '\0');
  in.read(s.data(), static_cast<std::streamsize>(n));
  s.resize(static_cast<size_t>(in.gcount()));
  return s;
}

}  // namespace

std::unique_ptr<BagReader> BagReader::Open(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    // A rosbag2 folder: metadata.yaml plus .db3 or .mcap files.
    for (const auto& e : std::filesystem::directory_iterator(path)) {
      if (e.path().extension() == ".mcap") return OpenMcapBag(path);
    }
    return OpenRos2SqliteBag(path);
  }
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError(path.string(), 0, "no such bag file");
  const std::string head = FirstBytes(path, 16);
  if (head.starts_with("#ROSBAG V2.0")) return OpenRos1Bag(path);
  if (head.starts_with("#ROSBAG V"))
    throw InputError(path.string(), 0, "ROS 1 bag version " + head.substr(9, 3) +
                                           " is not supported (only 2.0, ROS since 2010)");
  if (head.starts_with("\x89MCAP0\r\n")) return OpenMcapBag(path);
  if (head.starts_with(std::string("SQLite format 3\0", 16))) return OpenRos2SqliteBag(path);
  throw InputError(path.string(), 0,
                   "not a ROS bag: expected a ROS 1 .bag (#ROSBAG V2.0), a ROS 2 .db3 (sqlite3) "
                   "or an .mcap file");
}

}  // namespace inspectmap
