// Wheel dead reckoning (see wheel_odometry.h).
#include "baselines/wheel_odometry.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <sstream>

#include "eval/evaluate.h"
#include "inertial/wheel_preintegration.h"
#include "util/run_summary.h"
#include "util/atomic_file.h"
#include "util/error.h"

namespace inspectmap {

WheelOdometryRun RunWheelOdometry(const Dataset& dataset, double max_speed_rad_s) {
  const std::string root = dataset.root().string();
  if (dataset.wheel().size() < 2 || !dataset.rig().wheel)
    throw InputError(root, 0, "no wheel stream with a calibration (wheel0/data.csv and wheel0/sensor.yaml)");
  if (dataset.cameras().empty() || dataset.cameras()[0].records.empty())
    throw InputError(root, 0, "no camera stamps to give poses at");
  const WheelCalibration& calib = *dataset.rig().wheel;
  const CleanedWheelStream w = CleanWheelSamples(dataset.wheel(), calib, max_speed_rad_s);
  WheelOdometryRun run;
  run.dropped_samples = w.dropped;
  run.log = w.events;
  const SE3 T_bw = calib.body_from_wheel, T_wb = T_bw.inverse();
  const TimeNs w0 = w.samples.front().t_ns, w1 = w.samples.back().t_ns;
  WheelPreintegrator pre(calib);
  SE3 world_from_wheel;
  TimeNs t_prev = -1;
  for (const ImageRecord& r : dataset.cameras()[0].records) {
    ++run.stamps;
    if (r.t_ns < w0 || r.t_ns > w1) continue;
    if (t_prev >= 0 && r.t_ns > t_prev) {
      try {
        pre.Integrate(w.samples, t_prev, r.t_ns);
      } catch (const InputError& e) {
        run.log.push_back(fmt::format("{:.3f} s: {}: the pose chain restarts", NsToSeconds(r.t_ns), e.what()));
        run.trajectory.poses.clear();
        world_from_wheel = SE3();
        t_prev = r.t_ns;
        continue;
      }
      world_from_wheel = world_from_wheel * pre.result().CorrectedDelta(Eigen::Vector3d::Zero());
      run.distance_m += pre.result().distance_m;
    } else if (t_prev >= 0) {
      continue;  // duplicate stamp
    }
    t_prev = r.t_ns;
    TrajectoryPose p;
    p.t_ns = r.t_ns;
    p.world_from_body = T_bw * world_from_wheel * T_wb;
    run.trajectory.poses.push_back(p);
    ++run.covered;
  }
  return run;
}

void WriteWheelOdometryRun(const std::filesystem::path& dir, const WheelOdometryRun& run,
                           const Trajectory* ground_truth) {
  WriteTrajectory(dir / "trajectory.txt", run.trajectory, TrajectoryFormat::kTum);
  std::ostringstream log;
  for (const std::string& l : run.log) log << l << "\n";
  WriteFileAtomic(dir / "log.txt", log.str());
  nlohmann::json j;
  j["method"] = "wheel-odometry";
  j["stamps"] = run.stamps;
  j["covered"] = run.covered;
  j["dropped_samples"] = run.dropped_samples;
  j["distance_m"] = run.distance_m;
  if (ground_truth && run.trajectory.size() >= 3) {
    EvalOptions eo;
    eo.align = "se3";
    try {
      const EvalResult e = Evaluate(*ground_truth, run.trajectory, eo);
      j["ate_se3_rmse_m"] = e.ate_trans_m.rmse;
    } catch (const std::exception& e) {
      // A straight drive leaves the SE(3) alignment degenerate: the run stays valid,
      // only this score is not given (inspectmap eval --align posyaw scores it).
      j["ate_se3_rmse_m"] = nullptr;
      j["ate_note"] = e.what();
    }
  }
  WriteSummaryFiles(dir, std::move(j));
}

}  // namespace inspectmap
