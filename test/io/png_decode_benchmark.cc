// Decoding one recorded PNG: the fast path (libdeflate + own unfiltering) against
// cv::imdecode, on a TUM fr1 colour image (640x480 RGB), its 16-bit depth image and a
// EuRoC grey image (752x480). Reads the shared data (INSPECTMAP_SHARED_DATA or
// ../shared/data); a missing file skips its benchmark.
#include <benchmark/benchmark.h>
#include <malloc.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "io/png_decode.h"

namespace inspectmap {
namespace {

// As `inspectmap` itself (tools/main.cc): megabyte blocks stay in the heap, so neither
// decoder pays for fresh pages on every image.
const bool kHeapSettings = [] {
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  return true;
}();

std::vector<uchar> Bytes(const std::string& relative) {
  const char* env = std::getenv("INSPECTMAP_SHARED_DATA");
  const std::filesystem::path data = env ? env : "../shared/data";
  const std::filesystem::path dir = (data / relative).parent_path();
  if (!std::filesystem::is_directory(dir)) return {};
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir)) files.push_back(e.path());
  if (files.empty()) return {};
  std::sort(files.begin(), files.end());
  std::ifstream in(files.front(), std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

const char* kFiles[] = {"tum/rgbd_dataset_freiburg1_xyz/rgb/x", "tum/rgbd_dataset_freiburg1_xyz/depth/x",
                        "euroc/V1_01_easy_first95/mav0/cam0/data/x"};
const PngTarget kTargets[] = {PngTarget::kColor, PngTarget::kUnchanged, PngTarget::kGray};
const int kFlags[] = {cv::IMREAD_COLOR, cv::IMREAD_UNCHANGED, cv::IMREAD_GRAYSCALE};

void BM_Fast(benchmark::State& state) {
  const std::vector<uchar> bytes = Bytes(kFiles[state.range(0)]);
  if (bytes.empty()) return state.SkipWithError("no shared data");
  for (auto _ : state) benchmark::DoNotOptimize(DecodePngFast(bytes, kTargets[state.range(0)]));
}
void BM_OpenCv(benchmark::State& state) {
  const std::vector<uchar> bytes = Bytes(kFiles[state.range(0)]);
  if (bytes.empty()) return state.SkipWithError("no shared data");
  for (auto _ : state) benchmark::DoNotOptimize(cv::imdecode(bytes, kFlags[state.range(0)]));
}
// 0: TUM colour, 1: TUM depth, 2: EuRoC grey.
BENCHMARK(BM_Fast)->DenseRange(0, 2)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_OpenCv)->DenseRange(0, 2)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace inspectmap
