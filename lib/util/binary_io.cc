#include "util/binary_io.h"

#include <array>
#include <fstream>
#include <iterator>

namespace inspectmap {

uint32_t Crc32(const char* data, size_t size) {
  static const std::array<uint32_t, 256> table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  uint32_t crc = 0xFFFFFFFFu;
  for (size_t i = 0; i < size; ++i)
    crc = table[(crc ^ static_cast<uint8_t>(data[i])) & 0xFFu] ^ (crc >> 8);
  return crc ^ 0xFFFFFFFFu;
}

std::string ReadBinaryFile(const std::filesystem::path& path, const std::string& kind) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    std::error_code ec;
    throw InputError(path.string(), 0,
                     std::filesystem::exists(path, ec) ? "cannot open the " + kind + " file"
                                                       : kind + " file does not exist");
  }
  std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw InputError(path.string(), 0, "cannot read the " + kind + " file");
  return data;
}

void CheckMagic(const std::string& file, const std::string& data, const char* magic, const std::string& kind,
                const std::string& name) {
  if (data.size() < 8 || std::memcmp(data.data(), magic, 8) != 0)
    throw InputError(file, 0, "at byte 0: not an inspectmap " + kind + " file (magic \"" + name + "\" missing)");
}

void CheckCrcFooter(const ByteReader& r, const std::string& data, size_t body_end) {
  if (data.size() < body_end + 4) r.Fail(data.size(), "file truncated: the checksum is missing");
  uint32_t stored = 0;
  for (size_t i = 0; i < 4; ++i) stored |= static_cast<uint32_t>(static_cast<uint8_t>(data[body_end + i])) << (8 * i);
  if (stored != Crc32(data.data(), body_end)) r.Fail(body_end, "checksum mismatch (file corrupt)");
}

}  // namespace inspectmap
