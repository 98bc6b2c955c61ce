// Stage timings: milliseconds of the steady clock since a start point.
#pragma once

#include <chrono>

namespace inspectmap {

inline double MsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace inspectmap
