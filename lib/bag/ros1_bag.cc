// ROS 1 bags through rosbag_storage (Debian's librosbag-storage-dev).
#include <rosbag/bag.h>
#include <rosbag/exceptions.h>
#include <rosbag/query.h>
#include <rosbag/view.h>

#include <map>

#include "bag/bag_reader.h"
#include "util/error.h"

namespace inspectmap {
namespace {

class Ros1Bag final : public BagReader {
 public:
  explicit Ros1Bag(const std::filesystem::path& path) : BagReader(path) {
    try {
      bag_.open(path.string(), rosbag::bagmode::Read);
    } catch (const rosbag::BagUnindexedException&) {
      throw InputError(path.string(), 0,
                       "the bag has no index (recording was cut short?); `rosbag reindex` "
                       "it first");
    } catch (const rosbag::BagException& e) {
      throw InputError(path.string(), 0, std::string("cannot read the ROS 1 bag: ") + e.what());
    }
    rosbag::View view(bag_);
    std::map<std::string, size_t> index;
    for (const rosbag::ConnectionInfo* c : view.getConnections()) {
      if (index.count(c->topic)) continue;
      index[c->topic] = topics_.size();
      topics_.push_back({c->topic, c->datatype, MessageEncoding::kRos1, 0});
    }
    for (const auto& [name, i] : index) {
      rosbag::View one(bag_, rosbag::TopicQuery(name));
      topics_[i].count = one.size();
    }
  }

  BagFormat format() const override { return BagFormat::kRos1; }

  BagReadStats Read(const std::vector<size_t>& chosen,
                    const std::function<bool(const BagMessage&)>& on_message) override {
    std::vector<std::string> names;
    for (size_t i : chosen) names.push_back(topics_.at(i).name);
    if (chosen.empty())
      for (const BagTopic& t : topics_) names.push_back(t.name);
    std::map<std::string, size_t> index;
    for (size_t i = 0; i < topics_.size(); ++i) index[topics_[i].name] = i;
    BagReadStats stats;
    stats.file_bytes = std::filesystem::file_size(path_);
    std::vector<uint8_t> buffer;
    try {
      rosbag::View view(bag_, rosbag::TopicQuery(names));
      for (const rosbag::MessageInstance& m : view) {
        buffer.resize(m.size());
        ros::serialization::OStream out(buffer.data(), static_cast<uint32_t>(buffer.size()));
        m.write(out);
        BagMessage msg;
        msg.topic = index.at(m.getTopic());
        msg.record_ns = static_cast<TimeNs>(m.getTime().toNSec());
        msg.data = buffer;
        ++stats.messages;
        if (!on_message(msg)) break;
      }
    } catch (const rosbag::BagException& e) {
      throw InputError(path_.string(), 0,
                       "damaged ROS 1 bag after " + std::to_string(stats.messages) +
                           " messages: " + e.what());
    }
    stats.bytes_read = stats.file_bytes;
    return stats;
  }

 private:
  rosbag::Bag bag_;
};

}  // namespace

std::unique_ptr<BagReader> OpenRos1Bag(const std::filesystem::path& path) {
  return std::make_unique<Ros1Bag>(path);
}

}  // namespace inspectmap
