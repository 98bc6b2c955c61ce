// Export time of each format for a map of 50 keyframes with 640x480 depth and ~20k
// points (a simulated 10 x 8 x 3 m room; test/export/room_map.h). One ExportMap call
// per format and iteration; "octomap" and "grid" include building the OcTree with the
// default options (5 cm, every 4th pixel, 5 m range) unless the name says otherwise.
// Numbers: docs/exports.md.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>

#include "export/export.h"
#include "room_map.h"

namespace inspectmap {
namespace {

struct Fixture {
  std::filesystem::path dir;
  Map map;
  Fixture() {
    dir = std::filesystem::temp_directory_path() /
          ("inspectmap_export_bench_" + std::to_string(::getpid()));
    test::RoomSpec spec;
    spec.size = {10, 8, 3};
    spec.width = 640;
    spec.height = 480;
    spec.f = 525;
    spec.keyframes = 50;
    spec.circle_radius_m = 2.0;
    spec.point_step_px = 28;
    map = test::MakeRoomMap(dir / "room", spec);
  }
  ~Fixture() {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
};

Fixture& Get() {
  static Fixture f;
  return f;
}

void BM_Export(benchmark::State& state, const char* format, int pixel_step = 4,
               double resolution_m = 0.05) {
  Fixture& f = Get();
  ExportOptions o;
  o.octomap.pixel_step = pixel_step;
  o.octomap.resolution_m = resolution_m;
  o.geo.anchor = {47.378177, 8.540192, 408.0, 0.0};
  ExportReport r;
  for (auto _ : state) r = ExportMap(f.map, {format}, f.dir / "out", o);
  state.counters["keyframes"] = static_cast<double>(f.map.keyframes.size());
  state.counters["points"] = static_cast<double>(f.map.points.size());
  if (std::string(format) == "octomap") {
    state.counters["leaves"] = static_cast<double>(r.octomap.leaves);
    state.counters["endpoints"] = static_cast<double>(r.octomap.endpoints);
  }
}

BENCHMARK_CAPTURE(BM_Export, ply, "ply")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_Export, pcd, "pcd")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_Export, colmap, "colmap")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_Export, octomap, "octomap")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(2);
// The cost is the free space swept per keyframe (frustum volume / resolution^3), not
// the number of rays: fewer pixels barely help, a coarser resolution does.
BENCHMARK_CAPTURE(BM_Export, octomap_step8, "octomap", 8)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(2);
BENCHMARK_CAPTURE(BM_Export, octomap_10cm, "octomap", 4, 0.10)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(2);
BENCHMARK_CAPTURE(BM_Export, grid, "grid")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(2);
BENCHMARK_CAPTURE(BM_Export, geojson, "geojson")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_Export, kml, "kml")->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace inspectmap
