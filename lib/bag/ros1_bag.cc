// ROS 1 bags through rosbag_storage (Debian's librosbag-storage-dev). A bag without
// its index (recording cut short: the index and the connection records are written at
// the end) is read by a record walker of our own (format 2.0, wiki.ros.org/Bags/Format/2.0):
// every complete chunk (none, bz2 through libbz2, lz4 through Debian's roslz4) up to
// the first damaged or missing byte.
#include <bzlib.h>
#include <roslz4/lz4s.h>
#include <rosbag/bag.h>
#include <rosbag/exceptions.h>
#include <rosbag/query.h>
#include <rosbag/view.h>

#include <cstring>
#include <fstream>
#include <map>
#include <set>

#include "bag/bag_reader.h"
#include "util/error.h"

namespace inspectmap {
namespace {

// Records of an unindexed bag: header fields (name=value) and data.
struct Record {
  std::map<std::string, std::string> fields;
  const uint8_t* data = nullptr;
  uint32_t size = 0;
  uint8_t op() const {
    const auto it = fields.find("op");
    return it == fields.end() || it->second.size() != 1 ? 0 : static_cast<uint8_t>(it->second[0]);
  }
  uint32_t U32(const std::string& k) const {
    uint32_t v = 0;
    const auto it = fields.find(k);
    if (it != fields.end() && it->second.size() >= 4) std::memcpy(&v, it->second.data(), 4);
    return v;
  }
};

// Reads the record at p (bounded by end); false when incomplete.
bool NextRecord(const uint8_t*& p, const uint8_t* end, Record* r) {
  auto u32 = [](const uint8_t* q) {
    uint32_t v;
    std::memcpy(&v, q, 4);
    return v;
  };
  if (end - p < 4) return false;
  const uint32_t hlen = u32(p);
  if (static_cast<uint64_t>(end - p) < 8ull + hlen) return false;
  const uint8_t* h = p + 4;
  const uint8_t* hend = h + hlen;
  r->fields.clear();
  while (h < hend) {
    if (hend - h < 4) return false;
    const uint32_t flen = u32(h);
    h += 4;
    if (static_cast<uint64_t>(hend - h) < flen) return false;
    const std::string field(reinterpret_cast<const char*>(h), flen);
    h += flen;
    const size_t eq = field.find('=');
    if (eq == std::string::npos) return false;
    r->fields[field.substr(0, eq)] = field.substr(eq + 1);
  }
  const uint32_t dlen = u32(hend);
  if (static_cast<uint64_t>(end - hend - 4) < dlen) return false;
  r->data = hend + 4;
  r->size = dlen;
  p = hend + 4 + dlen;
  return true;
}

// A bag cut short while recording: walked chunk by chunk.
class Ros1UnindexedBag final : public BagReader {
 public:
  explicit Ros1UnindexedBag(const std::filesystem::path& path) : BagReader(path) {
    std::ifstream in(path, std::ios::binary);
    bytes_.assign(std::istreambuf_iterator<char>(in), {});
    Walk(nullptr, nullptr);  // connections (topics) and counts
  }
  BagFormat format() const override { return BagFormat::kRos1; }
  BagReadStats Read(const std::vector<size_t>& chosen,
                    const std::function<bool(const BagMessage&)>& on_message) override {
    std::vector<bool> want(topics_.size(), chosen.empty());
    for (size_t i : chosen) want.at(i) = true;
    BagReadStats stats;
    Walk(&want, [&](const BagMessage& m) {
      ++stats.messages;
      return on_message(m);
    }, &stats);
    return stats;
  }

 private:
  void Walk(const std::vector<bool>* want, const std::function<bool(const BagMessage&)>& emit,
            BagReadStats* stats = nullptr) {
    const uint8_t* begin = reinterpret_cast<const uint8_t*>(bytes_.data());
    const uint8_t* end = begin + bytes_.size();
    const uint8_t* p = begin + 13;  // "#ROSBAG V2.0\n"
    const uint8_t* last_complete = p;
    std::vector<char> chunk;
    bool stop = false;
    if (want == nullptr) {
      for (BagTopic& t : topics_) t.count = 0;
    }
    auto connection = [&](const Record& r) {
      const uint32_t conn = r.U32("conn");
      if (conn_topic_.count(conn)) return;
      Record d;  // the data is a header: topic, type, md5sum, message_definition
      const uint8_t* q = r.data - 4;  // reuse NextRecord on (len, fields) + an empty data
      std::vector<uint8_t> buf(q, r.data + r.size);
      std::memcpy(buf.data(), &r.size, 4);
      buf.insert(buf.end(), 4, 0);
      const uint8_t* b = buf.data();
      std::string type;
      if (NextRecord(b, buf.data() + buf.size(), &d)) type = d.fields["type"];
      const std::string topic = r.fields.count("topic") ? r.fields.at("topic") : d.fields["topic"];
      size_t index = topics_.size();
      for (size_t i = 0; i < topics_.size(); ++i)
        if (topics_[i].name == topic) index = i;
      if (index == topics_.size()) topics_.push_back({topic, type, MessageEncoding::kRos1, 0});
      conn_topic_[conn] = index;
    };
    auto message = [&](const Record& r) {
      const auto it = conn_topic_.find(r.U32("conn"));
      if (it == conn_topic_.end()) return;
      if (want == nullptr) {
        ++topics_[it->second].count;
        return;
      }
      if (!(*want)[it->second] || stop) return;
      uint32_t t[2] = {0, 0};
      const auto tf = r.fields.find("time");
      if (tf != r.fields.end() && tf->second.size() == 8) std::memcpy(t, tf->second.data(), 8);
      BagMessage m;
      m.topic = it->second;
      m.record_ns = static_cast<TimeNs>(t[0]) * kNsPerSecond + t[1];
      m.data = std::span<const uint8_t>(r.data, r.size);
      if (!emit(m)) stop = true;
    };
    Record r;
    while (!stop && NextRecord(p, end, &r)) {
      const uint8_t op = r.op();
      if (op == 0x07) connection(r);
      if (op == 0x02) message(r);
      if (op == 0x05) {
        const std::string compression = r.fields["compression"];
        const uint32_t size = r.U32("size");
        const uint8_t* body = r.data;
        uint32_t body_size = r.size;
        if (compression == "bz2" || compression == "lz4") {
          if (size > (1u << 30)) break;  // a damaged header (recorders write ~768 KiB chunks)
          chunk.resize(size);
          unsigned int out = size;
          const int rc =
              compression == "bz2"
                  ? BZ2_bzBuffToBuffDecompress(chunk.data(), &out,
                                               const_cast<char*>(reinterpret_cast<const char*>(r.data)),
                                               r.size, 0, 0)
                  : roslz4_buffToBuffDecompress(const_cast<char*>(reinterpret_cast<const char*>(r.data)),
                                                r.size, chunk.data(), &out);
          if (rc != 0 || out != size) break;  // damaged: stop here
          body = reinterpret_cast<const uint8_t*>(chunk.data());
          body_size = size;
        } else if (compression != "none") {
          throw InputError(path_.string(), 0, "chunk compression '" + compression + "' is not supported");
        }
        const uint8_t* q = body;
        Record inner;
        while (q < body + body_size && NextRecord(q, body + body_size, &inner)) {
          if (inner.op() == 0x07) connection(inner);
          if (inner.op() == 0x02) message(inner);
        }
      }
      last_complete = p;
    }
    const uint64_t read = static_cast<uint64_t>(last_complete - begin);
    const std::string note = path_.string() + ": the bag has no index (cut short while recording?); read " +
                             std::to_string(read) + " of " + std::to_string(bytes_.size()) +
                             " bytes, up to its last complete chunk";
    if (stats) {
      stats->file_bytes = bytes_.size();
      stats->bytes_read = read;
      stats->truncated = true;
      stats->truncation = note;
    } else {
      note_ = note;
    }
  }

  std::string bytes_;
  std::map<uint32_t, size_t> conn_topic_;
};

class Ros1Bag final : public BagReader {
 public:
  explicit Ros1Bag(const std::filesystem::path& path) : BagReader(path) {
    try {
      bag_.open(path.string(), rosbag::bagmode::Read);
    } catch (const rosbag::BagUnindexedException&) {
      throw;  // OpenRos1Bag reads it with Ros1UnindexedBag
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

namespace {

// rosbag_storage allocates whatever a record's length fields say (a damaged bag asks
// for gigabytes; fuzz finding) and seeks to the index position the bag header names.
// So before it sees a bag: every top-level record must fit in the file, chunks must
// claim a plausible size (<= 1 GiB), and the index position and every chunk position
// must be record boundaries. Otherwise the bag goes to the bounded walker.
bool RecordsConsistent(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  in.seekg(0, std::ios::end);
  const uint64_t size = static_cast<uint64_t>(in.tellg());
  std::set<uint64_t> boundaries;
  std::vector<uint64_t> targets;  // positions other records point at
  uint64_t pos = 13;              // after "#ROSBAG V2.0\n"
  std::string header;
  while (pos < size) {
    if (pos + 4 > size) return false;
    uint32_t hlen = 0, dlen = 0;
    in.seekg(static_cast<std::streamoff>(pos));
    in.read(reinterpret_cast<char*>(&hlen), 4);
    if (!in || hlen > (64u << 20) || pos + 8 + hlen > size) return false;
    header.resize(hlen);
    in.read(header.data(), hlen);
    in.read(reinterpret_cast<char*>(&dlen), 4);
    if (!in || pos + 8 + hlen + dlen > size) return false;
    Record r;
    const std::string bytes = std::string(reinterpret_cast<const char*>(&hlen), 4) + header +
                              std::string(4, '\0');
    const uint8_t* b = reinterpret_cast<const uint8_t*>(bytes.data());
    if (!NextRecord(b, b + bytes.size(), &r)) return false;
    const uint8_t op = r.op();
    if (op == 0x05 && r.U32("size") > (1u << 30)) return false;
    if (op == 0x03 || op == 0x06) {
      const std::string key = op == 0x03 ? "index_pos" : "chunk_pos";
      const auto it = r.fields.find(key);
      if (it == r.fields.end() || it->second.size() != 8) return false;
      uint64_t target = 0;
      std::memcpy(&target, it->second.data(), 8);
      if (op == 0x03 && target == 0) return false;  // unindexed: the walker reads it
      targets.push_back(target);
    }
    boundaries.insert(pos);
    pos += 8 + hlen + dlen;
  }
  for (uint64_t t : targets)
    if (!boundaries.count(t)) return false;
  return true;
}

}  // namespace

std::unique_ptr<BagReader> OpenRos1Bag(const std::filesystem::path& path) {
  if (!RecordsConsistent(path)) {
    auto bag = std::make_unique<Ros1UnindexedBag>(path);
    if (bag->topics().empty())
      throw InputError(path.string(), 0, "damaged ROS 1 bag: no complete chunk with a connection");
    return bag;
  }
  try {
    return std::make_unique<Ros1Bag>(path);
  } catch (const rosbag::BagUnindexedException&) {
    return std::make_unique<Ros1UnindexedBag>(path);
  } catch (const InputError&) {
    // rosbag_storage fails on a bag cut inside its data; walk what is complete.
    auto bag = std::make_unique<Ros1UnindexedBag>(path);
    if (bag->topics().empty()) throw;
    return bag;
  }
}

}  // namespace inspectmap
