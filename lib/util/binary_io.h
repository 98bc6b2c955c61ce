// Little-endian binary encoding for inspectmap's versioned files (map.bin, vocab.bin):
// an encoder, a bounds-checked decoder whose every failure is an InputError naming the
// file and the byte offset of the bad item, and the CRC-32 their footers carry.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>
#include <type_traits>

#include "util/error.h"

namespace inspectmap {

// CRC-32 (IEEE 802.3, reflected, polynomial 0xEDB88320), as zlib's crc32().
uint32_t Crc32(const char* data, size_t size);

// Little-endian encoder (the byte order is explicit, so files are portable).
class ByteWriter {
 public:
  template <typename T>
  void Put(T value) {
    static_assert(std::is_arithmetic_v<T>);
    using U = std::conditional_t<
        sizeof(T) == 1, uint8_t,
        std::conditional_t<sizeof(T) == 2, uint16_t,
                           std::conditional_t<sizeof(T) == 4, uint32_t, uint64_t>>>;
    U bits;
    std::memcpy(&bits, &value, sizeof(T));
    for (size_t i = 0; i < sizeof(T); ++i)
      buf_.push_back(static_cast<char>((bits >> (8 * i)) & 0xFFu));
  }
  void PutString(const std::string& s) {
    Put<uint32_t>(static_cast<uint32_t>(s.size()));
    buf_.append(s);
  }
  void PutBytes(const void* data, size_t n) { buf_.append(static_cast<const char*>(data), n); }
  std::string& buffer() { return buf_; }

 private:
  std::string buf_;
};

// Little-endian decoder over the whole file; every failure names the file and the
// byte offset where the bad item starts.
class ByteReader {
 public:
  ByteReader(const std::string& file, const std::string& data, size_t end)
      : file_(file), data_(data), end_(end) {}

  [[noreturn]] void Fail(uint64_t offset, const std::string& what) const {
    throw InputError(file_, 0, "at byte " + std::to_string(offset) + ": " + what);
  }
  uint64_t offset() const { return pos_; }
  uint64_t remaining() const { return end_ - pos_; }

  void Need(uint64_t n, const char* what) const {
    if (n > remaining())
      Fail(pos_, std::string("file truncated: ") + what + " needs " + std::to_string(n) +
                     " bytes, " + std::to_string(remaining()) + " left");
  }
  template <typename T>
  T Get(const char* what) {
    Need(sizeof(T), what);
    using U = std::conditional_t<
        sizeof(T) == 1, uint8_t,
        std::conditional_t<sizeof(T) == 2, uint16_t,
                           std::conditional_t<sizeof(T) == 4, uint32_t, uint64_t>>>;
    U bits = 0;
    for (size_t i = 0; i < sizeof(T); ++i)
      bits |= static_cast<U>(static_cast<uint8_t>(data_[pos_ + i])) << (8 * i);
    pos_ += sizeof(T);
    T value;
    std::memcpy(&value, &bits, sizeof(T));
    return value;
  }
  double GetFinite(const char* what) {
    const uint64_t at = pos_;
    const double v = Get<double>(what);
    if (!std::isfinite(v)) Fail(at, std::string(what) + " is not finite (file corrupt)");
    return v;
  }
  std::string GetString(const char* what) {
    const uint64_t at = pos_;
    const uint32_t n = Get<uint32_t>(what);
    if (n > remaining())
      Fail(at, std::string(what) + ": string length " + std::to_string(n) + " exceeds the " +
                   std::to_string(remaining()) + " bytes left (file truncated or corrupt)");
    std::string s = data_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  void GetBytes(void* out, size_t n, const char* what) {
    Need(n, what);
    std::memcpy(out, data_.data() + pos_, n);
    pos_ += n;
  }
  // Reads a count and checks that `count` elements of at least `min_bytes` each fit.
  uint64_t GetCount(const char* what, uint64_t min_bytes) {
    const uint64_t at = pos_;
    const uint64_t n = Get<uint64_t>(what);
    CheckCount(at, n, min_bytes, what);
    return n;
  }
  void CheckCount(uint64_t at, uint64_t n, uint64_t min_bytes, const char* what) const {
    if (min_bytes > 0 && n > remaining() / min_bytes)
      Fail(at, std::string("bad count: ") + std::to_string(n) + " " + what + " of at least " +
                   std::to_string(min_bytes) + " bytes each cannot fit in the " +
                   std::to_string(remaining()) + " bytes left (file truncated or corrupt)");
  }

 private:
  const std::string& file_;
  const std::string& data_;
  size_t end_;
  uint64_t pos_ = 0;
};

// The whole of a versioned binary file. Throws InputError "<kind> file does not exist" or
// "cannot open / read the <kind> file".
std::string ReadBinaryFile(const std::filesystem::path& path, const std::string& kind);

// Throws InputError (at byte 0) unless `data` starts with the 8-byte `magic`, named
// `name` in the message: "not an inspectmap <kind> file (magic "<name>" missing)".
void CheckMagic(const std::string& file, const std::string& data, const char* magic, const std::string& kind,
                const std::string& name);

// Checks the little-endian CRC-32 of data[0, body_end) stored at body_end (the footer),
// failing through `r` (file truncated, checksum mismatch).
void CheckCrcFooter(const ByteReader& r, const std::string& data, size_t body_end);

}  // namespace inspectmap
