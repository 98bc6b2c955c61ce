// Scale of the offline back end (issue 18 goal: global BA of a 1000-keyframe,
// 100 000-point map in <= 60 s on 2 cores and <= 2 GB; a vocabulary query <= 1 ms per
// keyframe) on the synthetic room (synthetic_scene.h): 1000 keyframes over 5 laps, 300
// observations per keyframe, 100 000 points of which the tracks reach.
//   build/test/loop/bench_loop_refine --benchmark_filter=GlobalBa
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include "loop/refine.h"
#include "synthetic_scene.h"

namespace inspectmap {
namespace {

const Scene& LargeScene() {
  static const Scene scene = [] {
    SceneOptions o;
    o.keyframes = 1000;
    o.per_lap = 200;
    o.points = 100000;
    o.room_m = 40;
    o.max_observations = 300;
    return MakeSyntheticScene(o);
  }();
  return scene;
}

double PeakRssMb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

// The BA alone (no loop search), 20 iterations, with `threads` Ceres threads.
void BM_GlobalBa(benchmark::State& state) {
  const Scene& sc = LargeScene();
  RefineOptions o;
  o.loops = false;
  o.ba_iterations = 20;
  o.ba_threads = static_cast<int>(state.range(0));
  RefineStats st;
  for (auto _ : state) st = RefineMap(sc.map, o).stats;
  state.counters["keyframes"] = st.keyframes;
  state.counters["points"] = st.points_before;
  state.counters["observations"] = st.ba_observations;
  state.counters["ba_s"] = st.ms_ba / 1000.0;
  state.counters["error_px"] = st.error_after_px;
  state.counters["peak_rss_MB"] = PeakRssMb();
}
BENCHMARK(BM_GlobalBa)->Arg(1)->Arg(2)->Unit(benchmark::kSecond)->Iterations(1);

// The whole refine: vocabulary from the run, detection, verification, graph, BA.
void BM_Refine(benchmark::State& state) {
  const Scene& sc = LargeScene();
  RefineOptions o;
  o.ba_threads = 2;
  RefineStats st;
  for (auto _ : state) st = RefineMap(sc.map, o).stats;
  state.counters["loops"] = st.accepted;
  state.counters["vocabulary_s"] = st.ms_vocabulary / 1000.0;
  state.counters["detect_s"] = st.ms_detect / 1000.0;
  state.counters["query_ms"] = st.ms_query_mean;
  state.counters["ba_s"] = st.ms_ba / 1000.0;
  state.counters["peak_rss_MB"] = PeakRssMb();
}
BENCHMARK(BM_Refine)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace
}  // namespace inspectmap
