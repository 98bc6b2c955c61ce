// Bit counts and Hamming distances of binary descriptors. The build targets baseline
// x86-64, which has no popcnt instruction: there __builtin_popcountll becomes a call to
// libgcc's __popcountdi2 (1 % of a monocular run by itself), while counting by halving
// sums stays inline.
#pragma once

#include <cstdint>
#include <cstring>

namespace inspectmap {

inline int BitCount64(uint64_t x) {
  x = x - ((x >> 1) & 0x5555555555555555ull);
  x = (x & 0x3333333333333333ull) + ((x >> 2) & 0x3333333333333333ull);
  x = (x + (x >> 4)) & 0x0f0f0f0f0f0f0f0full;
  return static_cast<int>((x * 0x0101010101010101ull) >> 56);
}

// Hamming distance of two `bytes`-long bit strings.
inline int HammingBytes(const uint8_t* a, const uint8_t* b, int bytes) {
  int d = 0;
  int k = 0;
  for (; k + 8 <= bytes; k += 8) {
    uint64_t x, y;
    std::memcpy(&x, a + k, 8);
    std::memcpy(&y, b + k, 8);
    d += BitCount64(x ^ y);
  }
  for (; k < bytes; ++k) d += BitCount64(static_cast<uint64_t>(a[k] ^ b[k]));
  return d;
}

// 256-bit ORB descriptor distance.
inline int Hamming256(const uint8_t* a, const uint8_t* b) { return HammingBytes(a, b, 32); }

}  // namespace inspectmap
