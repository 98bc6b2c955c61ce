// Rendering speed: 752x480 frames (EuRoC cam0, radtan) of the shipped worlds with
// noise. Arguments: threads (1, 2), depth (0, 1), anti-aliasing (0 none, 1 quincunx,
// 2 grid 2x2, 3 corners). Time = ms per frame. Also texture evaluation per type.
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <filesystem>

#include "sim/render.h"
#include "sim/texture.h"
#include "sim/world.h"

namespace inspectmap::sim {
namespace {

void BM_Render752x480(benchmark::State& state, const char* world_name, Eigen::Vector3d position,
                      double yaw_deg) {
  const World world = LoadWorld(std::filesystem::path(INSPECTMAP_CONFIGS_DIR) / "sim" / "worlds" /
                                (std::string(world_name) + ".yaml"));
  const int threads = static_cast<int>(state.range(0));
  const bool depth = state.range(1) != 0;
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
  RenderOptions ro;
  // Anti-aliasing: 0 = none (grid 1x1), 1 = quincunx (default), 2 = grid 2x2, 3 = corners.
  const int aa = static_cast<int>(state.range(2));
  ro.pattern = aa == 1 ? "quincunx" : aa == 3 ? "corners" : "grid";
  ro.supersampling = aa == 2 ? 2 : 1;
  const auto camera =
      MakeCameraModel(CameraModelType::kRadTan, 752, 480, 458.654, 457.296, 367.215, 248.375,
                      {-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05});
  const CameraRays rays = MakeCameraRays(*camera, ro);
  const double yaw = yaw_deg * M_PI / 180;
  Eigen::Matrix3d r;
  r.col(2) = Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0);
  r.col(1) = Eigen::Vector3d(0, 0, -1);
  r.col(0) = r.col(1).cross(r.col(2));
  Frame frame;
  uint64_t k = 0;
  for (auto _ : state) {
    RenderFrame(world, rays, SE3(SO3(r), position), 1.0, ro, true, ++k, depth, &frame);
    benchmark::DoNotOptimize(frame.rgb.data());
  }
}

BENCHMARK_CAPTURE(BM_Render752x480, vicon_room, "vicon_room", Eigen::Vector3d(-2, -2, 1.2), 45.0)
    ->ArgsProduct({{1, 2}, {0, 1}, {0, 1, 2, 3}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_Render752x480, corridor, "corridor", Eigen::Vector3d(5, 0, 1.2), 0.0)
    ->ArgsProduct({{1, 2}, {0, 1}, {1, 3}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_Render752x480, machine_hall, "machine_hall", Eigen::Vector3d(0, -8, 2), 90.0)
    ->ArgsProduct({{1, 2}, {0, 1}, {1, 3}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Procedural texture evaluation along rows of a surface seen at ~3 m by a 752 px wide
// camera (0.7 cm per sample), by texture type (0 noise ... 8 wood): 0 = hashing every
// lattice value, 1 = with the NoiseCache, 2 = with lattice tables and the cache (as
// the renderer). Time per 1000 samples.
void BM_TextureEvaluate(benchmark::State& state) {
  Texture t;
  t.type = static_cast<TextureType>(state.range(0));
  t.seed = 17;
  const int mode = static_cast<int>(state.range(1));
  if (mode == 2) t.BuildTables(0, 8, 0, 4, size_t{1} << 22);
  NoiseCache cache;
  double v = 0, acc = 0;
  for (auto _ : state) {
    for (int i = 0; i < 1000; ++i) acc += t.Evaluate(0.3 + 0.007 * i, v, mode ? &cache : nullptr)[0];
    v = v > 3.9 ? 0 : v + 0.007;
    benchmark::DoNotOptimize(acc);
  }
  state.SetItemsProcessed(state.iterations() * 1000);
}
BENCHMARK(BM_TextureEvaluate)->ArgsProduct({benchmark::CreateDenseRange(0, 8, 1), {0, 1, 2}});

}  // namespace
}  // namespace inspectmap::sim
