// Benchmarks of the preintegration: 1 s of 200 Hz IMU with covariance and bias
// Jacobians (target < 100 us on one core; midpoint, Euler and RK4), and 1 s of 100 Hz
// wheel speeds.
#include <benchmark/benchmark.h>

#include "inertial/imu_preintegration.h"
#include "inertial/simulation.h"
#include "inertial/wheel_preintegration.h"

namespace inspectmap {
namespace {

const Eigen::Vector3d kGravity(0.0, 0.0, -9.81);

void Preintegrate(benchmark::State& state, const char* integration, bool bias_walk) {
  const test::SimImuData data =
      test::SimulateImu(test::SimImuMotion{}, 2.0, 200.0, ImuNoise{}, {}, kGravity, 1);
  ImuPreintegratorOptions options;
  options.integration = integration;
  options.propagate_bias_walk = bias_walk;
  ImuPreintegrator pre(options);
  for (auto _ : state) {
    pre.Integrate(data.samples, 250'000'000, 1'250'000'000);  // 1 s, 200 intervals
    benchmark::DoNotOptimize(pre.result().covariance(8, 8));
  }
  state.SetItemsProcessed(state.iterations() * 200);
}

void BM_ImuPreintegrate1s_Midpoint(benchmark::State& s) { Preintegrate(s, "midpoint", true); }
void BM_ImuPreintegrate1s_Midpoint_NoBiasWalk(benchmark::State& s) { Preintegrate(s, "midpoint", false); }
void BM_ImuPreintegrate1s_Euler(benchmark::State& s) { Preintegrate(s, "euler", true); }
void BM_ImuPreintegrate1s_Rk4(benchmark::State& s) { Preintegrate(s, "rk4", true); }
BENCHMARK(BM_ImuPreintegrate1s_Midpoint)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ImuPreintegrate1s_Midpoint_NoBiasWalk)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ImuPreintegrate1s_Euler)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ImuPreintegrate1s_Rk4)->Unit(benchmark::kMicrosecond);

void BM_WheelPreintegrate1s(benchmark::State& state) {
  const WheelCalibration calib;
  const auto samples = test::SimulateWheel(test::SimWheelMotion{}, calib, 2.0, 100.0, 1);
  WheelPreintegrator pre(calib);
  for (auto _ : state) {
    pre.Integrate(samples, 250'000'000, 1'250'000'000);  // 1 s, 100 intervals
    benchmark::DoNotOptimize(pre.result().covariance(5, 5));
  }
}
BENCHMARK(BM_WheelPreintegrate1s)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace inspectmap
