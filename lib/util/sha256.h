// SHA-256 (FIPS 180-4) of byte strings, as lower-case hex: config and input hashes of
// pipeline stages and run manifests. Written here because none of
// the project's dependencies offers a hash function (OpenSSL is not one of them).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace inspectmap {

// Incremental SHA-256: Update() any number of times, then HexDigest() once.
class Sha256 {
 public:
  Sha256();
  void Update(std::string_view bytes);
  // The 64 hex digits of the digest; the object must not be updated afterwards.
  std::string HexDigest();

 private:
  void Block(const uint8_t* block);
  uint32_t h_[8];
  uint8_t buffer_[64];
  size_t buffered_ = 0;
  uint64_t length_ = 0;  // bytes so far
};

// SHA-256 of `bytes` as 64 lower-case hex digits.
std::string Sha256Hex(std::string_view bytes);

}  // namespace inspectmap
