#include "estimator/vio_run.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <sstream>

#include "io/image_io.h"
#include "map/map.h"
#include "util/run_summary.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/prefetch.h"
#include "util/sha256.h"
#include "util/stats.h"

namespace inspectmap {
void VioRunOptions::Check() const {
  vio.Check();
  CheckOption(max_frames >= 0, "max_frames", "must be >= 0");
  CheckOption(accel_saturation_m_s2 > 0, "accel_saturation_m_s2", "must be > 0");
  CheckOption(imu_rate_tolerance > 0, "imu_rate_tolerance", "must be > 0");
  CheckOption(stereo_max_gap_s > 0, "stereo_max_gap_s", "must be > 0");
}

VioRunResult RunVio(const Dataset& dataset, const VioRunOptions& options,
                    const std::function<void(int64_t, int64_t)>& progress) {
  options.Check();
  const auto start = std::chrono::steady_clock::now();
  if (dataset.cameras().empty() || dataset.rig().cameras.empty())
    throw InputError(dataset.root().string(), 0, "the data set has no camera (the VIO needs cam0)");
  if (dataset.imu().empty() || !dataset.rig().imu)
    throw InputError(dataset.root().string(), 0, "the data set has no IMU stream (the VIO needs imu0)");
  const ImageStream& stream = dataset.cameras()[0];
  if (stream.records.empty()) throw InputError(stream.index.string(), 0, "no images to track");
  const std::vector<ImuSample>& imu = dataset.imu();
  VioRunResult out;

  // IMU checks: rate against sensor.yaml, saturation.
  {
    std::vector<double> dts;
    for (size_t k = 1; k < imu.size(); ++k) dts.push_back(NsToSeconds(imu[k].t_ns - imu[k - 1].t_ns));
    const double median_dt = Percentile(dts, 0.5);
    out.imu_rate_hz = median_dt > 0 ? 1.0 / median_dt : 0.0;
    const double nominal = dataset.rig().imu->rate_hz;
    if (nominal > 0 && std::abs(out.imu_rate_hz - nominal) > options.imu_rate_tolerance * nominal)
      out.log.push_back(fmt::format("warning: measured IMU rate {:.1f} Hz differs from sensor.yaml's {:.1f} Hz",
                                    out.imu_rate_hz, nominal));
    for (const ImuSample& s : imu)
      if (s.accel_m_s2.cwiseAbs().maxCoeff() >= options.accel_saturation_m_s2) ++out.saturated_samples;
    if (out.saturated_samples > 0)
      out.log.push_back(fmt::format("warning: {} accelerometer samples at or beyond {:.0f} m/s^2 (saturated)",
                                    out.saturated_samples, options.accel_saturation_m_s2));
  }

  VioOptions vo = options.vio;
  vo.preintegration.noise = dataset.rig().imu->noise;
  // Stereo: the right image of each left one (by stamp); without a partner it is mono.
  const ImageStream* right = nullptr;
  std::vector<int64_t> right_of(stream.records.size(), -1);
  if (vo.stereo) {
    if (dataset.cameras().size() < 2 || dataset.rig().cameras.size() < 2)
      throw InputError(dataset.root().string(), 0, "vio.stereo: the data set has no second camera (cam1)");
    right = &dataset.cameras()[1];
    for (const auto& [l, r] : PairStereo(stream, *right, SecondsToNs(options.stereo_max_gap_s)))
      right_of[l] = static_cast<int64_t>(r);
    out.stereo = true;
  }
  SlidingWindowVio vio(dataset.rig().cameras[0], dataset.rig().imu->body_from_imu, imu, vo,
                       vo.stereo ? &dataset.rig().cameras[1] : nullptr);
  const int64_t total = options.max_frames > 0
                            ? std::min<int64_t>(options.max_frames, static_cast<int64_t>(stream.records.size()))
                            : static_cast<int64_t>(stream.records.size());
  int64_t before_imu = 0, after_imu = 0;
  // Images are decoded on a second thread ahead of the estimator (util/prefetch.h; PNG
  // decoding is ~17 % of a run's instructions); the results do not depend on it.
  auto in_imu = [&](const ImageRecord& rec) { return rec.t_ns >= imu.front().t_ns && rec.t_ns <= imu.back().t_ns; };
  struct Images {
    cv::Mat left, right;
    std::string right_error;  // a missing or unreadable right image: the frame is tracked mono
  };
  auto load = [&](int64_t k) {
    const ImageRecord& rec = stream.records[static_cast<size_t>(k)];
    Images im;
    if (!in_imu(rec)) return im;
    if (!rec.present) throw InputError(rec.path.string(), 0, "listed image is missing");
    im.left = LoadImage(rec.path, ImageLoadMode::kGray);
    if (const int64_t r = right_of[static_cast<size_t>(k)]; r >= 0) {
      const ImageRecord& rr = right->records[static_cast<size_t>(r)];
      try {
        if (!rr.present) throw InputError(rr.path.string(), 0, "listed image is missing");
        im.right = LoadImage(rr.path, ImageLoadMode::kGray);
        if (im.right.size() != im.left.size())
          throw InputError(rr.path.string(), 0, "the right image's size differs from the left one's");
      } catch (const InputError& e) {
        im.right = cv::Mat();
        im.right_error = e.what();
      }
    }
    return im;
  };
  OrderedPrefetch<Images> images(total, PrefetchDepth().load(), load);
  for (int64_t k = 0; k < total; ++k) {
    const ImageRecord& rec = stream.records[static_cast<size_t>(k)];
    VioFrameResult r;
    if (!in_imu(rec)) {
      images.Next();
      r.index = k;
      r.t_ns = rec.t_ns;
      r.status = VioStatus::kSkipped;
      r.note = "outside the IMU stream";
      (rec.t_ns < imu.front().t_ns ? before_imu : after_imu)++;
    } else {
      try {
        const Images im = images.Next();  // rethrows the loader's InputError
        if (right && im.right.empty()) ++out.unpaired;
        if (!im.right_error.empty())
          out.log.push_back(fmt::format("frame {} ({:.3f} s) tracked monocular: {}", k, NsToSeconds(rec.t_ns),
                                        im.right_error));
        r = vio.Process(im.left, rec.t_ns, im.right);
        r.index = k;
      } catch (const InputError& e) {
        ++out.unreadable;
        out.log.push_back(fmt::format("frame {} ({:.3f} s) skipped: {}", k, NsToSeconds(rec.t_ns), e.what()));
        r = VioFrameResult{};
        r.index = k;
        r.t_ns = rec.t_ns;
        r.status = VioStatus::kSkipped;
        r.note = std::string("unreadable: ") + e.what();
      }
    }
    switch (r.status) {
      case VioStatus::kTracking: ++out.tracked; break;
      case VioStatus::kImuOnly: ++out.imu_only; break;
      case VioStatus::kInitialising: ++out.initialising; break;
      case VioStatus::kSkipped: ++out.skipped; break;
      case VioStatus::kReset: break;
    }
    if (r.has_pose) {
      TrajectoryPose p;
      p.t_ns = r.t_ns;
      p.world_from_body = r.world_from_body;
      p.velocity_in_world = r.velocity;
      p.gyro_bias = r.bias.gyro;
      p.accel_bias = r.bias.accel;
      out.trajectory.poses.push_back(p);
    }
    out.frames.push_back(r);
    if (progress) progress(k + 1, total);
  }
  if (out.unpaired > 0)
    out.log.push_back(fmt::format("stereo: {} left images without a usable right image (none within {} s, "
                                  "missing or unreadable) tracked monocular",
                                  out.unpaired, options.stereo_max_gap_s));
  if (before_imu + after_imu > 0)
    out.log.push_back(fmt::format("{} images before the first and {} after the last IMU sample skipped",
                                  before_imu, after_imu));
  vio.Finish();
  out.images = total;
  out.resets = vio.resets();
  out.init = vio.init_report();
  out.marginalization_ms = vio.marginalization_ms();
  out.lines = vio.line_stats();
  out.stereo_stats = vio.stereo_stats();
  if (options.vio.covariance && dataset.ground_truth())
    out.consistency = EvaluateConsistency(*dataset.ground_truth(), out.frames, dataset.rig().imu->body_from_imu);
  out.lines_enabled = options.vio.lines.enabled;
  for (const std::string& l : vio.log()) out.log.push_back(l);

  // The map: keyframes (camera poses, image paths) and the points anchored in them.
  const CameraModel& cam = *dataset.rig().cameras[0].camera;
  MapCamera mc;
  mc.model = ToString(cam.type());
  mc.width = cam.width();
  mc.height = cam.height();
  mc.fx = cam.fx(), mc.fy = cam.fy(), mc.cx = cam.cx(), mc.cy = cam.cy();
  mc.distortion = cam.distortion();
  out.map.cameras.push_back(mc);
  std::vector<VioKeyframe> kfs = vio.keyframes();
  std::sort(kfs.begin(), kfs.end(), [](const VioKeyframe& a, const VioKeyframe& b) { return a.t_ns < b.t_ns; });
  const SE3 camera_from_body = dataset.rig().cameras[0].body_from_camera.inverse();
  // Points by track id (the first keyframe that emits a track places it); each keyframe
  // keeps its observations of emitted points as keypoints (pixels through the camera).
  std::map<int64_t, size_t> point_of_track;
  for (const VioKeyframe& k : kfs)
    for (const auto& [id, pw] : k.points)
      if (!point_of_track.count(id)) {
        point_of_track[id] = out.map.points.size();
        MapPoint mp;
        mp.id = id;
        mp.position = pw;
        out.map.points.push_back(mp);
      }
  for (size_t i = 0; i < kfs.size(); ++i) {
    const VioKeyframe& k = kfs[i];
    MapKeyframe mk;
    mk.id = static_cast<int64_t>(i);
    mk.t_ns = k.t_ns;
    mk.T_world_cam = k.world_from_camera;
    if (k.index >= 0 && k.index < static_cast<int64_t>(stream.records.size()))
      mk.image_path = stream.records[static_cast<size_t>(k.index)].path.string();
    for (const auto& [id, x] : k.observations) {
      const auto it = point_of_track.find(id);
      Eigen::Vector2d uv;
      if (it == point_of_track.end() || !cam.Project(x.homogeneous(), &uv) || !cam.InImage(uv)) continue;
      MapKeypoint kp;
      kp.u = static_cast<float>(uv.x());
      kp.v = static_cast<float>(uv.y());
      kp.point_id = id;
      out.map.points[it->second].observations.push_back({mk.id, static_cast<int32_t>(mk.keypoints.size())});
      mk.keypoints.push_back(kp);
    }
    out.map.keyframes.push_back(mk);
    TrajectoryPose p;
    p.t_ns = k.t_ns;
    p.world_from_body = k.world_from_camera * camera_from_body;
    out.keyframes.poses.push_back(p);
    for (const VioKeyframe::Line& l : k.lines)
      out.map.lines.push_back({static_cast<int64_t>(out.map.lines.size()), l.start, l.end});
  }
  std::sort(out.map.points.begin(), out.map.points.end(),
            [](const MapPoint& a, const MapPoint& b) { return a.id < b.id; });
  out.map.metadata["dataset"] = dataset.root().string();
  out.map.metadata["system"] = "vio";
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

void WriteVioRun(const VioRunResult& r, const VioRunOptions& options, const std::filesystem::path& dir) {
  WriteTrajectory(dir / "trajectory.txt", r.trajectory, TrajectoryFormat::kTum);
  WriteTrajectory(dir / "keyframes.txt", r.keyframes, TrajectoryFormat::kTum);
  WriteMap(r.map, dir / "map.bin");
  std::ostringstream states, timing;
  states << "t_s,status,vx,vy,vz,bgx,bgy,bgz,bax,bay,baz\n";
  timing << "index,t_s,status,keyframe,still,features,landmarks,iterations,ms_frontend,ms_solve,"
            "ms_marginalization,ms_total,note\n";
  std::vector<double> front, solve, marg, tot;
  for (const VioFrameResult& f : r.frames) {
    timing << fmt::format("{},{:.9f},{},{},{},{},{},{},{:.3f},{:.3f},{:.3f},{:.3f},\"{}\"\n", f.index,
                          NsToSeconds(f.t_ns), ToString(f.status), int(f.keyframe), int(f.still), f.features,
                          f.landmarks, f.solver_iterations, f.ms_frontend, f.ms_solve, f.ms_marginalization,
                          f.ms_total, f.note);
    if (f.status == VioStatus::kSkipped) continue;
    front.push_back(f.ms_frontend), solve.push_back(f.ms_solve), marg.push_back(f.ms_marginalization);
    tot.push_back(f.ms_total);
    if (!f.has_pose) continue;
    states << fmt::format("{:.9f},{},{:.6f},{:.6f},{:.6f},{:.7f},{:.7f},{:.7f},{:.6f},{:.6f},{:.6f}\n",
                          NsToSeconds(f.t_ns), ToString(f.status), f.velocity.x(), f.velocity.y(),
                          f.velocity.z(), f.bias.gyro.x(), f.bias.gyro.y(), f.bias.gyro.z(), f.bias.accel.x(),
                          f.bias.accel.y(), f.bias.accel.z());
  }
  WriteFileAtomic(dir / "states.csv", states.str());
  if (options.vio.covariance) {
    // Per keyframe: the covariance of (position, rotation) of the IMU pose in the world
    // (upper triangle, row by row) and of the velocity.
    std::ostringstream cov;
    cov << "t_s";
    for (int i = 0; i < 6; ++i)
      for (int k = i; k < 6; ++k) cov << ",P" << i << k;
    cov << ",Vxx,Vxy,Vxz,Vyy,Vyz,Vzz\n";
    for (const VioFrameResult& f : r.frames) {
      if (!f.has_covariance) continue;
      cov << fmt::format("{:.9f}", NsToSeconds(f.t_ns));
      for (int i = 0; i < 6; ++i)
        for (int k = i; k < 6; ++k) cov << fmt::format(",{:.6e}", f.covariance_world(i, k));
      for (int i = 0; i < 3; ++i)
        for (int k = i; k < 3; ++k) cov << fmt::format(",{:.6e}", f.velocity_covariance(i, k));
      cov << "\n";
    }
    WriteFileAtomic(dir / "covariance.csv", cov.str());
  }
  WriteFileAtomic(dir / "timing.csv", timing.str());
  std::ostringstream log;
  for (const std::string& l : r.log) log << l << "\n";
  WriteFileAtomic(dir / "log.txt", log.str());

  nlohmann::json j;
  j["system"] = "vio";
  j["images"] = r.images;
  j["tracked"] = r.tracked;
  j["imu_only"] = r.imu_only;
  j["initialising"] = r.initialising;
  j["skipped"] = r.skipped;
  j["unreadable"] = r.unreadable;
  j["resets"] = r.resets;
  j["keyframes"] = r.map.keyframes.size();
  j["map_points"] = r.map.points.size();
  j["imu_rate_hz"] = r.imu_rate_hz;
  j["saturated_accel_samples"] = r.saturated_samples;
  if (r.consistency) {
    const VioConsistency& c = *r.consistency;
    j["consistency"] = {{"keyframes", c.keyframes},
                        {"nees_position_mean", c.nees_position_mean},
                        {"nees_rotation_mean", c.nees_rotation_mean},
                        {"nees_pose_mean", c.nees_pose_mean},
                        {"within95_position", c.within95_position},
                        {"within95_rotation", c.within95_rotation},
                        {"within95_pose", c.within95_pose}};
  }
  if (r.stereo) {
    std::vector<double> matches, ms;
    for (const VioFrameResult& f : r.frames)
      if (f.stereo_matches >= 0) matches.push_back(f.stereo_matches), ms.push_back(f.ms_stereo);
    const StereoMatchStats& st = r.stereo_stats;
    j["stereo"] = {{"frames_matched", matches.size()},
                   {"unpaired", r.unpaired},
                   {"tracks_tried", st.tried},
                   {"matched", st.matched},
                   {"lost_klt", st.lost_klt},
                   {"lost_back_tracking", st.lost_fb},
                   {"lost_epipolar", st.lost_epipolar},
                   {"lost_depth", st.lost_depth},
                   {"matches_per_frame_mean", Mean(matches)},
                   {"ms_per_frame_mean", Mean(ms)}};
  }
  j["init"] = {{"done", r.init.done},
               {"method", r.init.method},
               {"t_s", NsToSeconds(r.init.t_ns)},
               {"scale", r.init.scale},
               {"scale_linear_alignment", r.init.scale_linear},
               {"inertial_only_map", r.init.inertial_only_map},
               {"accel_bias", {r.init.accel_bias.x(), r.init.accel_bias.y(), r.init.accel_bias.z()}},
               {"gravity_in_imu", {r.init.gravity_in_imu.x(), r.init.gravity_in_imu.y(), r.init.gravity_in_imu.z()}},
               {"gyro_bias", {r.init.gyro_bias.x(), r.init.gyro_bias.y(), r.init.gyro_bias.z()}},
               {"gravity_direction_std_deg", r.init.gravity_direction_std_deg}};
  j["ms_per_frame"] = {{"frontend_mean", Mean(front)},           {"solve_mean", Mean(solve)},
                       {"marginalization_mean", Mean(marg)},     {"total_mean", Mean(tot)},
                       {"total_median", Percentile(tot, 0.5)},    {"total_p95", Percentile(tot, 0.95)},
                       {"marginalization_per_keyframe_mean", Mean(r.marginalization_ms)}};
  if (r.lines_enabled) {
    const VioLineStats& l = r.lines;
    j["lines"] = {{"keyframes", l.keyframes},
                  {"detected_per_keyframe", l.keyframes ? double(l.detected) / l.keyframes : 0.0},
                  {"matched_per_keyframe", l.keyframes ? double(l.matched) / l.keyframes : 0.0},
                  {"triangulated", l.triangulated},
                  {"rejected_degenerate", l.degenerate},
                  {"rejected_too_far", l.too_far},
                  {"rejected_too_near", l.too_near},
                  {"dropped_observations", l.dropped_observations},
                  {"map_lines", r.map.lines.size()},
                  {"ms_per_keyframe", l.keyframes ? l.ms / l.keyframes : 0.0}};
  }
  // The semi-direct front end's steps (frontend.tracking = semi_direct).
  std::vector<double> sd_iter, sd_pyr, sd_align, sd_feat, sd_det, sd_points, sd_before, sd_after, sd_depth, sd_renewed;
  int sd_frames = 0, sd_aligned = 0;
  for (const VioFrameResult& f : r.frames) {
    if (!f.semi_direct) continue;
    const SemiDirectStats& s = *f.semi_direct;
    ++sd_frames;
    sd_pyr.push_back(s.ms_pyramid), sd_align.push_back(s.ms_alignment), sd_feat.push_back(s.ms_features);
    sd_det.push_back(s.ms_detection), sd_depth.push_back(s.with_depth), sd_renewed.push_back(s.renewed);
    if (!s.aligned) continue;
    ++sd_aligned;
    sd_points.push_back(s.alignment_points), sd_before.push_back(s.rms_before), sd_after.push_back(s.rms_after);
    sd_iter.push_back(s.alignment_iterations);
  }
  if (sd_frames > 0)
    j["semi_direct"] = {{"frames", sd_frames},
                        {"aligned_frames", sd_aligned},
                        {"alignment_points_mean", Mean(sd_points)},
                        {"alignment_iterations_mean", Mean(sd_iter)},
                        {"photometric_rms_before_mean", Mean(sd_before)},
                        {"photometric_rms_after_mean", Mean(sd_after)},
                        {"tracks_with_depth_mean", Mean(sd_depth)},
                        {"references_renewed_mean", Mean(sd_renewed)},
                        {"ms_pyramid_mean", Mean(sd_pyr)},
                        {"ms_alignment_mean", Mean(sd_align)},
                        {"ms_feature_alignment_mean", Mean(sd_feat)},
                        {"ms_detection_mean", Mean(sd_det)}};
  j["wall_s"] = r.wall_s;
  WriteSummaryFiles(dir, std::move(j));
  const std::string config = OptionsToYaml(options);
  WriteFileAtomic(dir / "config.yaml", config);
  nlohmann::json m;
  m["producer"] = "inspectmap track (vio)";
  m["system"] = "vio";
  m["inspectmap_version"] = INSPECTMAP_VERSION;
  m["dataset"] = r.map.metadata.count("dataset") ? r.map.metadata.at("dataset") : "";
  m["config_sha256"] = Sha256Hex(config);
  m["deterministic"] = true;
  m["outputs"] = {"trajectory.txt", "keyframes.txt", "map.bin", "states.csv", "timing.csv",
                  "log.txt",        "summary.json",  "timing.json",    "config.yaml"};
  if (options.vio.covariance) m["outputs"].push_back("covariance.csv");
  WriteFileAtomic(dir / "manifest.json", m.dump(2) + "\n");
}

}  // namespace inspectmap
