// Validation of the keyframe SLAM options (see slam_options.h).
#include "slam/slam_options.h"

#include <cmath>

#include "util/error.h"

namespace inspectmap {

void TrackingOptions::Check() const {
  CheckOption(sigma_px > 0, "tracking.sigma_px", "must be > 0");
  CheckOption(max_hamming > 0 && max_hamming <= 256, "tracking.max_hamming", "must be in 1..256");
  CheckOption(ratio > 0 && ratio <= 1, "tracking.ratio", "must be in (0, 1]");
  CheckOption(last_frame_radius_px > 0 && local_map_radius_px > 0, "tracking.*_radius_px",
              "must be > 0");
  CheckOption(min_matches >= 4 && min_inliers >= 4, "tracking.min_matches",
              "min_matches and min_inliers must be >= 4");
  CheckOption(local_keyframes >= 1 && relocalisation_keyframes >= 1, "tracking.local_keyframes",
              "local_keyframes and relocalisation_keyframes must be >= 1");
  CheckOption(optimisation_rounds >= 1 && iterations_per_round >= 1, "tracking.optimisation_rounds",
              "optimisation_rounds and iterations_per_round must be >= 1");
}

void KeyframeOptions::Check() const {
  CheckOption(min_tracked_ratio > 0 && min_tracked_ratio <= 1, "keyframes.min_tracked_ratio",
              "must be in (0, 1]");
  CheckOption(max_frames >= 1, "keyframes.max_frames", "must be >= 1");
  CheckOption(min_frames >= 0 && min_frames < max_frames, "keyframes.min_frames",
              "must be >= 0 and below keyframes.max_frames");
  CheckOption(min_close_tracked >= 0 && min_close_untracked >= 0, "keyframes.min_close_tracked",
              "min_close_tracked and min_close_untracked must be >= 0");
  CheckOption(reference_min_observations >= 2, "keyframes.reference_min_observations", "must be >= 2");
}

void MappingOptions::Check() const {
  CheckOption(ba_keyframes >= 1 && ba_fixed_keyframes >= 1, "mapping.ba_keyframes",
              "ba_keyframes and ba_fixed_keyframes must be >= 1");
  CheckOption(ba_iterations >= 1, "mapping.ba_iterations", "must be >= 1");
  CheckOption(early_global_ba_keyframes >= 0, "mapping.early_global_ba_keyframes", "must be >= 0");
  CheckOption(final_ba_iterations >= 0, "mapping.final_ba_iterations", "must be >= 0");
  CheckOption(triangulation_keyframes >= 1, "mapping.triangulation_keyframes", "must be >= 1");
  CheckOption(triangulation_max_hamming > 0 && triangulation_max_hamming <= 256,
              "mapping.triangulation_max_hamming", "must be in 1..256");
  CheckOption(triangulation_ratio > 0 && triangulation_ratio <= 1, "mapping.triangulation_ratio",
              "must be in (0, 1]");
  CheckOption(min_parallax_deg >= 0 && min_parallax_deg < 90, "mapping.min_parallax_deg",
              "must be in [0, 90)");
  CheckOption(fuse_radius_px > 0, "mapping.fuse_radius_px", "must be > 0");
  CheckOption(min_found_ratio >= 0 && min_found_ratio < 1, "mapping.min_found_ratio",
              "must be in [0, 1)");
}

void StereoOptions::Check() const {
  match.Check();
  CheckOption(close_depth_baselines > 0, "stereo.close_depth_baselines", "must be > 0");
  CheckOption(min_new_points >= 0, "stereo.min_new_points", "must be >= 0");
  CheckOption(max_gap_s >= 0 && std::isfinite(max_gap_s), "stereo.max_gap_s", "must be >= 0");
}

void MonoOptions::Check() const {
  init.Check();
  CheckOption(init_window_px > 0, "mono.init_window_px", "must be > 0");
  CheckOption(init_min_matches >= 8, "mono.init_min_matches", "must be >= 8");
  CheckOption(init_max_hamming > 0 && init_max_hamming <= 256, "mono.init_max_hamming",
              "must be in 1..256");
  CheckOption(init_ratio > 0 && init_ratio <= 1, "mono.init_ratio", "must be in (0, 1]");
  CheckOption(init_max_octave >= 0, "mono.init_max_octave", "must be >= 0");
  CheckOption(min_tracked_after_ba >= 8, "mono.min_tracked_after_ba", "must be >= 8");
  CheckOption(max_reference_age >= 1, "mono.max_reference_age", "must be >= 1");
  CheckOption(init_min_motion_deg >= 0 && init_min_motion_deg < 90, "mono.init_min_motion_deg",
              "must be in [0, 90)");
}

std::string ToString(DepthSource source) {
  switch (source) {
    case DepthSource::kDepthImage: return "rgbd";
    case DepthSource::kStereo: return "stereo";
    case DepthSource::kMono: return "mono";
  }
  return "?";
}

DepthSource DepthSourceFromString(const std::string& name, const std::string& origin) {
  if (name == "rgbd") return DepthSource::kDepthImage;
  if (name == "stereo") return DepthSource::kStereo;
  if (name == "mono") return DepthSource::kMono;
  throw InputError(origin, 0, "unknown system '" + name + "' (rgbd, stereo or mono)");
}

void WheelFusionOptions::Check() const {
  preintegration.Check();
  const auto finite_nonneg = [](double x) { return std::isfinite(x) && x >= 0; };
  CheckOption(finite_nonneg(planar_sigma_z_m) && finite_nonneg(planar_sigma_tilt_rad),
              "wheel.planar_sigma_z_m", "planar_sigma_z_m and planar_sigma_tilt_rad must be finite and >= 0");
  CheckOption(std::isfinite(calibration_prior_rel) && calibration_prior_rel > 0, "wheel.calibration_prior_rel",
              "must be finite and > 0");
  CheckOption(finite_nonneg(planar_global_sigma_z_m) && finite_nonneg(planar_global_sigma_tilt_rad),
              "wheel.planar_global_sigma_z_m", "planar_global_sigma_z_m and planar_global_sigma_tilt_rad must be finite and >= 0");
  CheckOption(temporal_keyframes >= 0, "wheel.temporal_keyframes", "must be >= 0");
  CheckOption(mono_temporal_triangulation >= 0, "wheel.mono_temporal_triangulation", "must be >= 0");
  CheckOption(finite_nonneg(baseline_min_turn_rad), "wheel.baseline_min_turn_rad", "must be finite and >= 0");
  CheckOption(std::isfinite(slip_chi2) && slip_chi2 > 0, "wheel.slip_chi2", "must be finite and > 0");
  CheckOption(std::isfinite(slip_inflation) && slip_inflation >= 1, "wheel.slip_inflation", "must be >= 1");
  CheckOption(finite_nonneg(max_wheel_only_s), "wheel.max_wheel_only_s", "must be finite and >= 0");
  CheckOption(reattach_min_depth_points >= 0, "wheel.reattach_min_depth_points", "must be >= 0");
  CheckOption(std::isfinite(max_speed_rad_s) && max_speed_rad_s > 0, "wheel.max_speed_rad_s",
              "must be finite and > 0");
}

void LoopOptions::Check() const {
  CheckOption(min_keyframe_gap >= 1 && std::isfinite(min_time_gap_s) && min_time_gap_s >= 0, "loop.min_keyframe_gap",
              "min_keyframe_gap must be >= 1 and min_time_gap_s >= 0");
  CheckOption(std::isfinite(search_radius_m) && search_radius_m > 0, "loop.search_radius_m", "must be > 0");
  CheckOption(max_view_angle_deg > 0 && max_view_angle_deg <= 180, "loop.max_view_angle_deg", "must be in (0, 180]");
  CheckOption(max_candidates >= 1, "loop.max_candidates", "must be >= 1");
  CheckOption(min_matches >= 6 && min_inliers >= 6 && min_projected >= 6, "loop.min_matches",
              "min_matches, min_inliers and min_projected must be >= 6");
  CheckOption(covisibility_edge_min >= 1, "loop.covisibility_edge_min", "must be >= 1");
  CheckOption(std::isfinite(loop_edge_weight) && loop_edge_weight > 0, "loop.loop_edge_weight", "must be > 0");
  CheckOption(global_ba_iterations >= 0 && cooldown_keyframes >= 0, "loop.global_ba_iterations",
              "global_ba_iterations and cooldown_keyframes must be >= 0");
}

namespace {
SlamOptions VisualDefaults(DepthSource source);
}  // namespace

SlamOptions DefaultSlamOptions(DepthSource source, bool wheels) {
  SlamOptions o = VisualDefaults(source);
  // Loop correction is SE(3): a monocular map's scale drifts (Sim(3) loops: issue 18).
  if (source == DepthSource::kMono && !wheels) o.loop.enabled = false;
  if (!wheels) return o;
  o.wheel.enabled = true;
  // The final MAP over every keyframe with the visual, wheel and planar factors, which
  // also gives the calibration's estimate and uncertainty.
  o.mapping.final_ba_iterations = 30;
  return o;
}

namespace {
SlamOptions VisualDefaults(DepthSource source) {
  SlamOptions o;
  if (source == DepthSource::kDepthImage) return o;
  o.mapping.triangulate = true;
  o.mapping.fuse = true;
  o.keyframes.reference_min_observations = 3;
  o.dense.enabled = false;
  // Offline there is no mapping thread to throttle keyframes (ORB-SLAM's takes a frame or
  // two per keyframe): at most one keyframe in three frames while tracking is healthy.
  o.keyframes.min_frames = 2;
  o.mapping.ba_iterations = 5;
  // 8 fixed keyframes anchor the local BA (RGB-D: 20): on the suite equal or better
  // (KITTI 0.287 -> 0.258 m, stereo 30 s 6.0 -> 5.6 mm, mono 35.4 -> 35.3 mm) and 15 %
  // less local-BA time.
  o.mapping.ba_fixed_keyframes = 8;
  if (source == DepthSource::kStereo) {
    o.depth.min_depth_m = 0.05;
    o.depth.max_depth_m = 1000.0;  // the stereo residual models far points; close = 40 baselines
    o.depth.max_point_depth_m = 1000.0;
  } else {
    o.keyframes.min_tracked_ratio = 0.9;
    // Chosen on the suite (KITTI 07 slice, simulated V1_01 replay; docs/slam.md): a
    // keyframe at most every 4th frame and 1.5 deg rays for new points (ORB-SLAM: 1.15).
    o.keyframes.min_frames = 3;
    o.mapping.min_parallax_deg = 1.5;
    o.tracking.last_frame_radius_px = 15;  // ORB-SLAM's monocular motion-model window
    o.mapping.triangulation_keyframes = 20;
    o.keyframes.min_close_tracked = 0;
    o.depth.min_depth_m = 0.0;
  }
  return o;
}
}  // namespace

void SlamOptions::Check() const {
  orb.Check();
  depth.Check();
  stereo.Check();
  mono.Check();
  tracking.Check();
  keyframes.Check();
  mapping.Check();
  dense.Check();
  wheel.Check();
  loop.Check();
}

}  // namespace inspectmap
