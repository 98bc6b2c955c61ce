// Bag import speed (MB/s of bag read): a ~1 GB ROS 1 bag written by the real rosbag API
// (2800 EuRoC 752x480 mono8 frames at 20 Hz + 200 Hz IMU), imported into a run folder
// (PNG level 1). Not part of ctest; run build/test/bag/bench_bag_import.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "bag/bag_import.h"
#include "ros1_test_writer.h"
#include "support/test_support.h"
#include "util/memory.h"

namespace inspectmap {
namespace {
namespace fs = std::filesystem;

void BM_ImportRos1Bag(benchmark::State& state) {
  const fs::path euroc = test::SharedDataDir() / "euroc/V1_01_easy_first95";
  if (!fs::exists(euroc)) {
    state.SkipWithError("shared data missing");
    return;
  }
  const fs::path dir = fs::temp_directory_path() / "inspectmap_bench_bag_import";
  fs::create_directories(dir);
  const fs::path bag = dir / "large.bag";
  const int frames = static_cast<int>(state.range(0));
  if (!fs::exists(bag) || fs::file_size(bag) < 1000u * static_cast<uint64_t>(frames) * 360)
    test::WriteLargeRos1Bag(euroc.string(), bag.string(), frames);
  const double mb = static_cast<double>(fs::file_size(bag)) / 1e6;
  double seconds = 0;
  for (auto _ : state) {
    BagImportOptions o;
    o.overwrite = true;
    const BagImportReport r = ImportBag(bag, dir / "run", o);
    seconds = r.seconds;
    benchmark::DoNotOptimize(r.streams.size());
  }
  state.counters["bag_MB"] = mb;
  state.counters["MB_per_s"] = mb / seconds;
  state.counters["ms_per_frame"] = 1000.0 * seconds / frames;
  state.counters["peak_rss_MiB"] = PeakRssMb();
}
BENCHMARK(BM_ImportRos1Bag)->Arg(2800)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace
}  // namespace inspectmap
