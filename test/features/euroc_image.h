// The 752x480 EuRoC frame the feature benchmarks run on (V1_01_easy_first95, cam0),
// from the shared data ($INSPECTMAP_SHARED_DATA, else the configured default); empty
// if the slice is not there. $INSPECTMAP_BENCH_IMAGE names another image instead (a
// simulated frame, say).
#pragma once

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <opencv2/core.hpp>

#include "io/image_io.h"

namespace inspectmap {

inline cv::Mat EurocImage() {
  if (const char* image = std::getenv("INSPECTMAP_BENCH_IMAGE"); image && *image)
    return std::filesystem::exists(image) ? LoadImage(image, ImageLoadMode::kGray) : cv::Mat();
  const char* env = std::getenv("INSPECTMAP_SHARED_DATA");
  const std::filesystem::path root = env && *env ? env : INSPECTMAP_SHARED_DATA_DEFAULT;
  const auto p = root / "euroc/V1_01_easy_first95/mav0/cam0/data/1403715273262142976.png";
  if (!std::filesystem::exists(p)) return {};
  return LoadImage(p, ImageLoadMode::kGray);
}

// A benchmark's set-up: OpenCV on one thread and the EuRoC frame; if the frame is
// missing, the benchmark is marked skipped and the image is empty (return then).
inline cv::Mat BenchmarkImage(benchmark::State& state) {
  cv::setNumThreads(1);
  cv::Mat img = EurocImage();
  if (img.empty()) state.SkipWithError("shared EuRoC image not found");
  return img;
}

}  // namespace inspectmap
