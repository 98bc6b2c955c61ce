// MCAP (https://mcap.dev/spec), written for this project from the specification:
// magic, then records (opcode u8, length u64, content); Schema (0x03), Channel (0x04)
// and Message (0x05) records at top level or inside Chunk (0x06) records compressed
// with "", "zstd" or "lz4" (LZ4 frame); the Footer (0x02) points at the summary
// section, whose Channel and Statistics (0x0B) records give the topic list and the
// message counts without reading the data. A file without a summary (cut short while
// recording) is scanned, and read up to its last complete record.
#include <fcntl.h>
#include <lz4frame.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zstd.h>

#include <algorithm>
#include <cstring>
#include <map>

#include "bag/bag_reader.h"
#include "util/error.h"

namespace inspectmap {
namespace {

constexpr char kMagic[] = "\x89MCAP0\r\n";
constexpr size_t kMagicSize = 8;

enum Op : uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kStatistics = 0x0B,
  kDataEnd = 0x0F,
};

// Little-endian reads over a byte range; any read past the end throws Short.
struct Short {};
class Cursor {
 public:
  Cursor(const uint8_t* p, size_t n) : p_(p), end_(p + n) {}
  template <typename T>
  T Get() {
    Need(sizeof(T));
    T v;
    std::memcpy(&v, p_, sizeof(T));
    p_ += sizeof(T);
    return v;
  }
  std::string String() {
    const uint32_t n = Get<uint32_t>();
    Need(n);
    std::string s(reinterpret_cast<const char*>(p_), n);
    p_ += n;
    return s;
  }
  std::span<const uint8_t> Bytes(uint64_t n) {
    Need(n);
    std::span<const uint8_t> s(p_, n);
    p_ += n;
    return s;
  }
  void Skip(uint64_t n) { Bytes(n); }
  size_t left() const { return static_cast<size_t>(end_ - p_); }
  const uint8_t* pos() const { return p_; }

 private:
  void Need(uint64_t n) const {
    if (n > static_cast<uint64_t>(end_ - p_)) throw Short{};
  }
  const uint8_t* p_;
  const uint8_t* end_;
};

struct Channel {
  std::string topic, encoding;
  uint16_t schema = 0;
};

class McapBag final : public BagReader {
 public:
  explicit McapBag(const std::filesystem::path& path) : BagReader(path) {
    file_ = path;
    if (std::filesystem::is_directory(path)) {
      for (const auto& e : std::filesystem::directory_iterator(path))
        if (e.path().extension() == ".mcap") file_ = e.path();
    }
    Map();
    if (size_ < kMagicSize || std::memcmp(data_, kMagic, kMagicSize) != 0)
      throw InputError(file_.string(), 0, "not an MCAP file (bad magic)");
    if (!ReadSummary()) Scan(nullptr, nullptr);  // no summary or counts: one pass
  }
  ~McapBag() override {
    if (data_) munmap(const_cast<uint8_t*>(data_), size_);
  }

  BagFormat format() const override { return BagFormat::kMcap; }

  BagReadStats Read(const std::vector<size_t>& chosen,
                    const std::function<bool(const BagMessage&)>& on_message) override {
    std::vector<bool> want(topics_.size(), chosen.empty());
    for (size_t i : chosen) want.at(i) = true;
    BagReadStats stats;
    Scan(&want, [&](const BagMessage& m) {
      ++stats.messages;
      return on_message(m);
    }, &stats);
    return stats;
  }

 private:
  void Map() {
    const int fd = open(file_.c_str(), O_RDONLY);
    if (fd < 0) throw InputError(file_.string(), 0, "cannot open");
    struct stat st {};
    fstat(fd, &st);
    size_ = static_cast<size_t>(st.st_size);
    if (size_ > 0) {
      void* p = mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, fd, 0);
      if (p == MAP_FAILED) {
        close(fd);
        throw InputError(file_.string(), 0, "cannot map the file");
      }
      data_ = static_cast<const uint8_t*>(p);
    }
    close(fd);
  }

  std::string Where(const uint8_t* p) const {
    return "byte " + std::to_string(p - data_);
  }

  // Channel and schema records (from the summary or met while scanning).
  void AddSchema(Cursor c) {
    const uint16_t id = c.Get<uint16_t>();
    schemas_[id] = c.String();  // name
  }
  void AddChannel(Cursor c) {
    const uint16_t id = c.Get<uint16_t>();
    if (channel_topic_.count(id)) return;
    Channel ch;
    ch.schema = c.Get<uint16_t>();
    ch.topic = c.String();
    ch.encoding = c.String();
    const auto s = schemas_.find(ch.schema);
    const std::string type = s == schemas_.end() ? "" : NormaliseRosType(s->second);
    MessageEncoding enc;
    if (ch.encoding == "cdr") {
      enc = MessageEncoding::kCdr;
    } else if (ch.encoding == "ros1") {
      enc = MessageEncoding::kRos1;
    } else {
      unsupported_encodings_[ch.topic] = ch.encoding;
      enc = MessageEncoding::kCdr;
    }
    size_t index = topics_.size();
    for (size_t i = 0; i < topics_.size(); ++i)
      if (topics_[i].name == ch.topic) index = i;
    if (index == topics_.size()) topics_.push_back({ch.topic, type, enc, 0});
    channel_topic_[id] = index;
  }

  bool ReadSummary() {
    // ... Footer (opcode 1 + length 8 + 20 bytes) + magic.
    constexpr size_t kFooterRecord = 1 + 8 + 8 + 8 + 4;
    if (size_ < 2 * kMagicSize + kFooterRecord) return false;
    const uint8_t* tail = data_ + size_ - kMagicSize;
    if (std::memcmp(tail, kMagic, kMagicSize) != 0) return false;
    Cursor f(tail - kFooterRecord, kFooterRecord);
    if (f.Get<uint8_t>() != kFooter || f.Get<uint64_t>() != 20) return false;
    const uint64_t summary_start = f.Get<uint64_t>();
    if (summary_start == 0 || summary_start >= size_) return false;
    Cursor c(data_ + summary_start, static_cast<size_t>(tail - kFooterRecord - data_) - summary_start);
    bool counts = false;
    try {
      while (c.left() > 0) {
        const uint8_t op = c.Get<uint8_t>();
        const uint64_t len = c.Get<uint64_t>();
        Cursor r(c.Bytes(len).data(), len);
        if (op == kSchema) AddSchema(r);
        if (op == kChannel) AddChannel(r);
        if (op == kStatistics) {
          r.Skip(8 + 2 + 4 + 4 + 4 + 4 + 8 + 8);
          const uint32_t n = r.Get<uint32_t>();
          Cursor m(r.Bytes(n).data(), n);
          while (m.left() > 0) {
            const uint16_t id = m.Get<uint16_t>();
            const uint64_t count = m.Get<uint64_t>();
            const auto it = channel_topic_.find(id);
            if (it != channel_topic_.end()) topics_[it->second].count += count;
          }
          counts = true;
        }
      }
    } catch (const Short&) {
      throw InputError(file_.string(), 0, "damaged MCAP summary section");
    }
    return counts;
  }

  // Walks the data section. want == nullptr: only collect channels and counts.
  void Scan(const std::vector<bool>* want, const std::function<bool(const BagMessage&)>& emit,
            BagReadStats* stats = nullptr) {
    if (want == nullptr)
      for (BagTopic& t : topics_) t.count = 0;
    Cursor c(data_ + kMagicSize, size_ - kMagicSize);
    std::vector<uint8_t> chunk;
    struct Pending {
      TimeNs t;
      size_t topic;
      std::span<const uint8_t> data;
    };
    std::vector<Pending> pending;
    bool stop = false;
    const uint8_t* last_complete = c.pos();
    if (stats) stats->file_bytes = size_;
    auto message = [&](Cursor r, std::vector<Pending>* sink) {
      const uint16_t ch = r.Get<uint16_t>();
      r.Skip(4);  // sequence
      const uint64_t log_time = r.Get<uint64_t>();
      r.Skip(8);  // publish time
      const auto it = channel_topic_.find(ch);
      if (it == channel_topic_.end())
        throw InputError(file_.string(), 0, "a message names channel " + std::to_string(ch) +
                                                 ", which no Channel record defines");
      if (want == nullptr) ++topics_[it->second].count;
      if (want && (*want)[it->second])
        sink->push_back({static_cast<TimeNs>(log_time), it->second, r.Bytes(r.left())});
    };
    auto flush = [&]() {
      std::stable_sort(pending.begin(), pending.end(),
                       [](const Pending& a, const Pending& b) { return a.t < b.t; });
      for (const Pending& p : pending) {
        if (stop) break;
        BagMessage m;
        m.topic = p.topic;
        m.record_ns = p.t;
        m.data = p.data;
        if (!emit(m)) stop = true;
      }
      pending.clear();
    };
    try {
      while (c.left() > 0 && !stop) {
        const uint8_t* record = c.pos();
        const uint8_t op = c.Get<uint8_t>();
        const uint64_t len = c.Get<uint64_t>();
        if (op == kFooter || op == kDataEnd) break;
        Cursor r(c.Bytes(len).data(), len);
        if (op == kSchema) AddSchema(r);
        if (op == kChannel) AddChannel(r);
        if (op == kMessage) {
          message(r, &pending);
          flush();
        }
        if (op == kChunk) {
          r.Skip(8 + 8);
          const uint64_t uncompressed = r.Get<uint64_t>();
          r.Skip(4);  // crc
          const std::string compression = r.String();
          const uint64_t n = r.Get<uint64_t>();
          const std::span<const uint8_t> body = r.Bytes(n);
          const uint8_t* p = body.data();
          size_t size = body.size();
          if (!compression.empty() && uncompressed > (uint64_t{1} << 30))  // writers use ~1-8 MiB
            throw InputError(file_.string(), 0, "damaged chunk at " + Where(record) + ": it claims " +
                                                    std::to_string(uncompressed) + " bytes uncompressed");
          if (compression == "zstd") {
            chunk.resize(uncompressed);
            const size_t got = ZSTD_decompress(chunk.data(), chunk.size(), p, size);
            if (ZSTD_isError(got) || got != uncompressed)
              throw InputError(file_.string(), 0, "damaged zstd chunk at " + Where(record));
            p = chunk.data();
            size = chunk.size();
          } else if (compression == "lz4") {
            chunk.resize(uncompressed);
            LZ4F_dctx* dctx = nullptr;
            LZ4F_createDecompressionContext(&dctx, LZ4F_VERSION);
            size_t dst = chunk.size(), src = size;
            const size_t rc = LZ4F_decompress(dctx, chunk.data(), &dst, p, &src, nullptr);
            LZ4F_freeDecompressionContext(dctx);
            if (LZ4F_isError(rc) || dst != uncompressed)
              throw InputError(file_.string(), 0, "damaged lz4 chunk at " + Where(record));
            p = chunk.data();
            size = chunk.size();
          } else if (!compression.empty()) {
            throw InputError(file_.string(), 0, "chunk compression '" + compression +
                                                    "' is not supported (zstd, lz4 or none)");
          }
          Cursor in(p, size);
          try {
            while (in.left() > 0) {
              const uint8_t iop = in.Get<uint8_t>();
              const uint64_t ilen = in.Get<uint64_t>();
              Cursor ir(in.Bytes(ilen).data(), ilen);
              if (iop == kSchema) AddSchema(ir);
              if (iop == kChannel) AddChannel(ir);
              if (iop == kMessage) message(ir, &pending);
            }
          } catch (const Short&) {
            throw InputError(file_.string(), 0, "damaged chunk at " + Where(record));
          }
          flush();
        }
        last_complete = c.pos();
      }
    } catch (const Short&) {
      // Cut short inside a record: everything before it was read.
      flush();
      const std::string what = file_.string() + ": the file ends inside a record at " +
                               Where(last_complete) + " of " + std::to_string(size_) +
                               "; read the " + std::to_string(last_complete - data_) +
                               " bytes before it";
      if (stats) {
        stats->truncated = true;
        stats->truncation = what;
      } else {
        note_ = what;
      }
    }
    if (stats) stats->bytes_read = static_cast<uint64_t>(last_complete - data_);
  }

  std::filesystem::path file_;
  const uint8_t* data_ = nullptr;
  size_t size_ = 0;
  std::map<uint16_t, std::string> schemas_;
  std::map<uint16_t, size_t> channel_topic_;
  std::map<std::string, std::string> unsupported_encodings_;
};

}  // namespace

std::unique_ptr<BagReader> OpenMcapBag(const std::filesystem::path& path) {
  return std::make_unique<McapBag>(path);
}

}  // namespace inspectmap
