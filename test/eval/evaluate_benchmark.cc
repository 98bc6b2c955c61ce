// eval of a 100 000-pose pair with RPE at 10 deltas (issue 3: target < 2 s).
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "eval/evaluate.h"
#include "eval/report.h"

namespace inspectmap {
namespace {

constexpr int kPoses = 100'000;

// A 200 Hz wandering ground truth and a noisy, rotated and scaled estimate at
// stamps jittered by up to 2 ms (so association has to search).
void MakePair(Trajectory* ref, Trajectory* est) {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.01);
  std::uniform_int_distribution<int> jitter(-2'000'000, 2'000'000);
  const Sim3 est_from_ref(0.5, SO3::Exp(Eigen::Vector3d(0.1, 0.2, 1.0)), Eigen::Vector3d(1, 2, 3));
  for (int i = 0; i < kPoses; ++i) {
    const double a = 0.001 * i;
    const SE3 p(SO3::Exp(Eigen::Vector3d(0.1 * std::sin(a), 0.1 * std::cos(a), a)),
                Eigen::Vector3d(10 * std::cos(a), 8 * std::sin(1.3 * a), std::sin(0.2 * a)));
    const TimeNs t = 1'400'000'000'000'000'000LL + static_cast<TimeNs>(i) * 5'000'000;
    ref->poses.push_back({t, p, {}, {}, {}});
    const Eigen::Vector3d q = p.translation() + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    est->poses.push_back({t + jitter(rng),
                          SE3(est_from_ref.rotation() * p.rotation(), est_from_ref * q),
                          {},
                          {},
                          {}});
  }
}

EvalOptions Options() {
  EvalOptions o;
  o.align = "sim3";
  o.max_diff_s = 0.003;
  o.rpe_deltas = {1, 2, 5, 10, 20, 50, 100, 200, 500, 1000};
  return o;
}

void BM_Evaluate100k(benchmark::State& state) {
  Trajectory ref, est;
  MakePair(&ref, &est);
  const EvalOptions o = Options();
  for (auto _ : state) {
    EvalResult r = Evaluate(ref, est, o);
    benchmark::DoNotOptimize(r.ate_trans_m.rmse);
  }
}
BENCHMARK(BM_Evaluate100k)->Unit(benchmark::kMillisecond);

// The same plus reading both files and writing every output except the plots.
void BM_EvaluateFiles100k(benchmark::State& state) {
  Trajectory ref, est;
  MakePair(&ref, &est);
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("inspectmap_bench_eval_" + std::to_string(getpid()));
  WriteTrajectory(dir / "ref.txt", ref, TrajectoryFormat::kTum);
  WriteTrajectory(dir / "est.txt", est, TrajectoryFormat::kTum);
  const EvalOptions o = Options();
  ReportOptions ro;
  ro.plots = false;
  for (auto _ : state) {
    const Trajectory r1 = ReadTrajectory(dir / "ref.txt");
    const Trajectory e1 = ReadTrajectory(dir / "est.txt");
    const EvalResult r = Evaluate(r1, e1, o);
    WriteEvalOutputs(dir / "out", r, {"ref.txt", "est.txt", "", ""}, o, ro);
  }
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_EvaluateFiles100k)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace inspectmap
