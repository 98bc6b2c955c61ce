// Benchmarks of the residuals: one evaluation with all Jacobians (IMU target < 5 us).
#include <benchmark/benchmark.h>

#include "inertial/simulation.h"
#include "optim/imu_residual.h"
#include "optim/pose_manifold.h"
#include "optim/wheel_residual.h"

namespace inspectmap {
namespace {

const Eigen::Vector3d kGravity(0.0, 0.0, -9.81);

void ImuEvaluate(benchmark::State& state, bool with_jacobians) {
  const test::SimImuMotion motion;
  const test::SimImuData data = test::SimulateImu(motion, 2.0, 200.0, ImuNoise{}, {}, kGravity, 1);
  ImuPreintegrator pre;
  pre.Integrate(data.samples, 250'000'000, 1'250'000'000);
  const ImuResidual cost(pre.result(), kGravity);
  double pose_i[7], pose_j[7], v_i[3] = {0.1, 0.2, 0.3}, v_j[3] = {0.3, 0.2, 0.1};
  double b_i[6] = {0.001, 0.002, 0.003, 0.01, 0.02, 0.03}, b_j[6] = {0, 0, 0, 0, 0, 0};
  PoseToParams(motion.State(0.25).world_from_imu, pose_i);
  PoseToParams(motion.State(1.25).world_from_imu, pose_j);
  const double* params[6] = {pose_i, v_i, b_i, pose_j, v_j, b_j};
  double residuals[15], j0[15 * 7], j1[15 * 3], j2[15 * 6], j3[15 * 7], j4[15 * 3], j5[15 * 6];
  double* jac[6] = {j0, j1, j2, j3, j4, j5};
  for (auto _ : state) {
    cost.Evaluate(params, residuals, with_jacobians ? jac : nullptr);
    benchmark::DoNotOptimize(residuals[0]);
    benchmark::DoNotOptimize(j2[0]);
  }
}
void BM_ImuResidual_WithJacobians(benchmark::State& s) { ImuEvaluate(s, true); }
void BM_ImuResidual_ResidualOnly(benchmark::State& s) { ImuEvaluate(s, false); }
BENCHMARK(BM_ImuResidual_WithJacobians)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ImuResidual_ResidualOnly)->Unit(benchmark::kMicrosecond);

void BM_WheelResidual_WithJacobians(benchmark::State& state) {
  const test::SimWheelMotion motion;
  const WheelCalibration calib;
  const auto samples = test::SimulateWheel(motion, calib, 2.0, 100.0, 1);
  WheelPreintegrator pre(calib);
  pre.Integrate(samples, 250'000'000, 1'250'000'000);
  const WheelResidual cost(pre.result(), calib.body_from_wheel);
  double pose_i[7], pose_j[7], c[3] = {0, 0, 0};
  PoseToParams(SE3(), pose_i);
  PoseToParams(motion.Delta(0.25, 1.25), pose_j);
  const double* params[3] = {pose_i, pose_j, c};
  double residuals[6], j0[6 * 7], j1[6 * 7], j2[6 * 3];
  double* jac[3] = {j0, j1, j2};
  for (auto _ : state) {
    cost.Evaluate(params, residuals, jac);
    benchmark::DoNotOptimize(residuals[0]);
    benchmark::DoNotOptimize(j2[0]);
  }
}
BENCHMARK(BM_WheelResidual_WithJacobians)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace inspectmap
