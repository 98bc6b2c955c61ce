// Scale of the offline back end (issue 18 goal: global BA of a 1000-keyframe,
// 100 000-point map in <= 60 s on 2 cores and <= 2 GB; a vocabulary query <= 1 ms per
// keyframe) on the synthetic room (synthetic_scene.h): 1000 keyframes over 5 laps, 300
// observations per keyframe, 100 000 points of which the tracks reach.
//   build/test/loop/bench_loop_refine --benchmark_filter=GlobalBa
// BM_Merge: inspectmap merge of two such runs (issue 19).
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <cmath>

#include "loop/merge.h"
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

// The BA alone (no loop search), 20 iterations, with `threads` Ceres threads (first
// argument) and the linear solver (second: 0 auto = sparse Schur for this loop-free map, 1
// iterative Schur).
void BM_GlobalBa(benchmark::State& state) {
  const Scene& sc = LargeScene();
  RefineOptions o;
  o.loops = false;
  o.ba_iterations = 20;
  o.ba_threads = static_cast<int>(state.range(0));
  o.ba_solver = state.range(1) == 1 ? "iterative_schur" : "auto";
  RefineStats st;
  for (auto _ : state) st = RefineMap(sc.map, o).stats;
  state.counters["keyframes"] = st.keyframes;
  state.counters["points"] = st.points_before;
  state.counters["observations"] = st.ba_observations;
  state.counters["ba_s"] = st.ms_ba / 1000.0;
  state.counters["error_px"] = st.error_after_px;
  state.counters["peak_rss_MB"] = PeakRssMb();
}
BENCHMARK(BM_GlobalBa)->ArgsProduct({{1, 2}, {0, 1}})->Unit(benchmark::kSecond)->Iterations(1);

// The whole refine: vocabulary from the run, detection, verification, graph, BA.
// Argument: the BA linear solver (0 auto = iterative Schur for the looped map, 1 sparse
// Schur).
void BM_Refine(benchmark::State& state) {
  const Scene& sc = LargeScene();
  RefineOptions o;
  o.ba_threads = 2;
  o.ba_solver = state.range(0) == 1 ? "sparse_schur" : "auto";
  RefineStats st;
  double rmse = 0;
  for (auto _ : state) {
    const RefineResult r = RefineMap(sc.map, o);
    st = r.stats;
    // Keyframe position error against the exact truth (the first keyframe is the gauge).
    double s = 0;
    for (size_t k = 0; k < sc.truth.size(); ++k)
      s += (r.map.keyframes[k].T_world_cam.translation() - sc.truth[k].translation()).squaredNorm();
    rmse = std::sqrt(s / static_cast<double>(sc.truth.size()));
  }
  state.counters["loops"] = st.accepted;
  state.counters["position_rmse_m"] = rmse;
  state.counters["error_px"] = st.error_after_px;
  state.counters["vocabulary_s"] = st.ms_vocabulary / 1000.0;
  state.counters["detect_s"] = st.ms_detect / 1000.0;
  state.counters["query_ms"] = st.ms_query_mean;
  state.counters["ba_s"] = st.ms_ba / 1000.0;
  state.counters["peak_rss_MB"] = PeakRssMb();
}
BENCHMARK(BM_Refine)->Arg(0)->Arg(1)->Unit(benchmark::kSecond)->Iterations(1);

// inspectmap merge of two 1000-keyframe runs (issue 19 goal: <= 2 min): the large room
// and a copy of it moved by a known SE(3) (keyframes, points), merged without BA.
void BM_Merge(benchmark::State& state) {
  const Scene& sc = LargeScene();
  Map b = sc.map;
  const SE3 T(SO3::Exp(Eigen::Vector3d(0.05, -0.02, 0.7)), Eigen::Vector3d(3, -1, 0.2));
  for (MapKeyframe& k : b.keyframes) k.T_world_cam = T * k.T_world_cam;
  for (MapPoint& p : b.points) p.position = T * p.position;
  MergeOptions o;
  MergeResult r;
  for (auto _ : state) r = MergeMaps({sc.map, b}, {"a", "b"}, {{}, {}}, o);
  const Sim3 expect(T.inverse());
  state.counters["keyframes"] = static_cast<double>(r.map.keyframes.size());
  state.counters["localised"] = r.runs[1].localised;
  state.counters["agreeing"] = r.runs[1].agreeing;
  state.counters["fused"] = r.runs[1].fused;
  state.counters["align_err_m"] = (r.runs[1].map_from_run.translation() - expect.translation()).norm();
  state.counters["localise_s"] = r.ms_localise / 1000.0;
  state.counters["fusion_s"] = r.ms_ba / 1000.0;
  state.counters["peak_rss_MB"] = PeakRssMb();
}
BENCHMARK(BM_Merge)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace
}  // namespace inspectmap
