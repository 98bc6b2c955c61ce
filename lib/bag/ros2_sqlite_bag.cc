// ROS 2 bags in rosbag2's sqlite3 storage: tables topics(id, name, type,
// serialization_format, ...) and messages(id, topic_id, timestamp, data). A folder is
// read through its metadata.yaml (relative_file_paths, compression); messages
// compressed one by one with zstd (compression_mode MESSAGE) are decompressed.
#include <sqlite3.h>
#include <yaml-cpp/yaml.h>
#include <zstd.h>

#include <algorithm>
#include <map>
#include <utility>

#include "bag/bag_reader.h"
#include "util/error.h"

namespace inspectmap {
namespace {

struct Db {
  sqlite3* db = nullptr;
  Db() = default;
  Db(Db&& o) noexcept : db(std::exchange(o.db, nullptr)) {}
  Db(const Db&) = delete;
  Db& operator=(const Db&) = delete;
  ~Db() {
    if (db) sqlite3_close(db);
  }
};

struct Stmt {
  sqlite3_stmt* s = nullptr;
  ~Stmt() {
    if (s) sqlite3_finalize(s);
  }
};

class Ros2SqliteBag final : public BagReader {
 public:
  explicit Ros2SqliteBag(const std::filesystem::path& path) : BagReader(path) {
    if (std::filesystem::is_directory(path)) {
      const std::filesystem::path meta = path / "metadata.yaml";
      if (!std::filesystem::is_regular_file(meta))
        throw InputError(path.string(), 0, "a rosbag2 folder needs metadata.yaml");
      YAML::Node info;
      try {
        info = YAML::LoadFile(meta.string())["rosbag2_bagfile_information"];
      } catch (const YAML::Exception& e) {
        throw InputError(meta.string(), e.mark.line + 1, e.msg);
      }
      if (!info) throw InputError(meta.string(), 0, "no rosbag2_bagfile_information");
      const std::string storage = info["storage_identifier"].as<std::string>("sqlite3");
      if (storage != "sqlite3")
        throw InputError(meta.string(), 0, "storage '" + storage + "' is not sqlite3");
      const std::string mode = info["compression_mode"].as<std::string>("");
      const std::string fmt = info["compression_format"].as<std::string>("");
      if (!mode.empty() && mode != "MESSAGE" && mode != "message")
        throw InputError(meta.string(), 0,
                         "compression_mode " + mode + " is not supported (decompress the "
                         "files first, `ros2 bag decompress`)");
      if (!mode.empty() && fmt != "zstd")
        throw InputError(meta.string(), 0, "compression_format '" + fmt + "' is not supported");
      zstd_messages_ = !mode.empty();
      for (const YAML::Node& f : info["relative_file_paths"])
        files_.push_back(path / f.as<std::string>());
      if (files_.empty())
        for (const auto& e : std::filesystem::directory_iterator(path))
          if (e.path().extension() == ".db3") files_.push_back(e.path());
      std::sort(files_.begin(), files_.end());
      if (files_.empty()) throw InputError(path.string(), 0, "no .db3 file in the bag folder");
    } else {
      files_.push_back(path);
    }
    std::map<std::string, size_t> by_name;
    for (const std::filesystem::path& f : files_) {
      Db db = OpenDb(f);
      Stmt st;
      Prepare(db, f, "SELECT id, name, type, serialization_format FROM topics", &st);
      std::map<int64_t, size_t>& ids = topic_ids_[f.string()];
      while (sqlite3_step(st.s) == SQLITE_ROW) {
        const int64_t id = sqlite3_column_int64(st.s, 0);
        const std::string name = Text(st.s, 1), type = Text(st.s, 2), ser = Text(st.s, 3);
        if (ser != "cdr")
          throw InputError(f.string(), 0,
                           "topic " + name + " is serialised as '" + ser + "' (only cdr)");
        auto [it, fresh] = by_name.emplace(name, topics_.size());
        if (fresh) topics_.push_back({name, NormaliseRosType(type), MessageEncoding::kCdr, 0});
        ids[id] = it->second;
      }
      Stmt count;
      Prepare(db, f, "SELECT topic_id, COUNT(*) FROM messages GROUP BY topic_id", &count);
      while (sqlite3_step(count.s) == SQLITE_ROW) {
        const auto it = ids.find(sqlite3_column_int64(count.s, 0));
        if (it != ids.end()) topics_[it->second].count += sqlite3_column_int64(count.s, 1);
      }
    }
  }

  BagFormat format() const override { return BagFormat::kRos2Sqlite; }

  BagReadStats Read(const std::vector<size_t>& chosen,
                    const std::function<bool(const BagMessage&)>& on_message) override {
    std::vector<bool> want(topics_.size(), chosen.empty());
    for (size_t i : chosen) want.at(i) = true;
    BagReadStats stats;
    std::vector<uint8_t> buffer;
    for (const std::filesystem::path& f : files_) {
      stats.file_bytes += std::filesystem::file_size(f);
      Db db = OpenDb(f);
      Stmt st;
      Prepare(db, f, "SELECT topic_id, timestamp, data FROM messages ORDER BY timestamp, id", &st);
      const std::map<int64_t, size_t>& ids = topic_ids_.at(f.string());
      int rc;
      while ((rc = sqlite3_step(st.s)) == SQLITE_ROW) {
        const auto it = ids.find(sqlite3_column_int64(st.s, 0));
        if (it == ids.end() || !want[it->second]) continue;
        const auto* blob = static_cast<const uint8_t*>(sqlite3_column_blob(st.s, 2));
        const size_t size = static_cast<size_t>(sqlite3_column_bytes(st.s, 2));
        BagMessage m;
        m.topic = it->second;
        m.record_ns = sqlite3_column_int64(st.s, 1);
        m.data = std::span<const uint8_t>(blob, size);
        if (zstd_messages_) {
          const unsigned long long n = ZSTD_getFrameContentSize(blob, size);
          if (n == ZSTD_CONTENTSIZE_ERROR || n == ZSTD_CONTENTSIZE_UNKNOWN)
            throw InputError(f.string(), 0, "a message is not a zstd frame");
          buffer.resize(n);
          const size_t got = ZSTD_decompress(buffer.data(), n, blob, size);
          if (ZSTD_isError(got) || got != n)
            throw InputError(f.string(), 0, "damaged zstd message");
          m.data = buffer;
        }
        ++stats.messages;
        if (!on_message(m)) return stats;
      }
      if (rc != SQLITE_DONE) {
        stats.truncated = true;
        stats.truncation = f.string() + ": sqlite stopped after " +
                           std::to_string(stats.messages) + " messages (" +
                           sqlite3_errmsg(db.db) + ")";
        break;
      }
      stats.bytes_read += std::filesystem::file_size(f);
    }
    return stats;
  }

 private:
  static Db OpenDb(const std::filesystem::path& f) {
    Db db;
    if (sqlite3_open_v2(f.c_str(), &db.db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK)
      throw InputError(f.string(), 0, std::string("cannot open: ") + sqlite3_errmsg(db.db));
    return db;
  }
  static void Prepare(const Db& db, const std::filesystem::path& f, const char* sql, Stmt* st) {
    if (sqlite3_prepare_v2(db.db, sql, -1, &st->s, nullptr) != SQLITE_OK)
      throw InputError(f.string(), 0,
                       std::string("not a rosbag2 sqlite3 file (") + sqlite3_errmsg(db.db) + ")");
  }
  static std::string Text(sqlite3_stmt* s, int col) {
    const unsigned char* t = sqlite3_column_text(s, col);
    return t ? reinterpret_cast<const char*>(t) : "";
  }

  std::vector<std::filesystem::path> files_;
  std::map<std::string, std::map<int64_t, size_t>> topic_ids_;
  bool zstd_messages_ = false;
};

}  // namespace

std::unique_ptr<BagReader> OpenRos2SqliteBag(const std::filesystem::path& path) {
  return std::make_unique<Ros2SqliteBag>(path);
}

}  // namespace inspectmap
