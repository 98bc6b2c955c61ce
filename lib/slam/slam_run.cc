// A keyframe SLAM run over a data set (see slam_run.h).
#include "slam/slam_run.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <chrono>
#include <cmath>
#include <optional>
#include <set>
#include <sstream>

#include "io/image_io.h"
#include "io/trajectory.h"
#include "sensors/rectification.h"
#include "util/run_summary.h"
#include "util/atomic_file.h"
#include "util/stats.h"
#include "util/sha256.h"
#include "util/error.h"
#include "util/prefetch.h"
#include "util/time.h"

namespace inspectmap {

bool IsWheelSystem(const std::string& system) { return system.rfind("wheel-", 0) == 0; }

SlamOptions SlamOptionsOfSystem(const std::string& system) {
  const bool wheels = IsWheelSystem(system);
  const std::string base = wheels ? system.substr(6) : system;
  if (base == "rgbd") return DefaultSlamOptions(DepthSource::kDepthImage, wheels);
  if (base == "stereo") return DefaultSlamOptions(DepthSource::kStereo, wheels);
  return DefaultSlamOptions(DepthSource::kMono, wheels);
}

void SlamRunOptions::Check() const {
  const std::string camera = IsWheelSystem(system) ? system.substr(6) : system;
  CheckOption((camera == "auto" && !IsWheelSystem(system)) || camera == "rgbd" || camera == "stereo" ||
                  camera == "mono",
              "system", "must be auto, rgbd, stereo, mono, wheel-rgbd, wheel-stereo or wheel-mono");
  slam.Check();
  CheckOption(max_frames >= 0, "max_frames", "must be >= 0");
}

DepthSource ResolveSystem(const Dataset& dataset, const std::string& requested_system) {
  const std::string requested = IsWheelSystem(requested_system) ? requested_system.substr(6) : requested_system;
  const std::string root = dataset.root().string();
  auto has_images = [](const ImageStream& s) {
    for (const ImageRecord& r : s.records)
      if (r.present) return true;
    return false;
  };
  const bool two_cameras = dataset.cameras().size() >= 2 && dataset.rig().cameras.size() >= 2 &&
                           has_images(dataset.cameras()[1]);
  if (requested == "auto") {
    if (dataset.depth()) return DepthSource::kDepthImage;
    return two_cameras ? DepthSource::kStereo : DepthSource::kMono;
  }
  const DepthSource s = DepthSourceFromString(requested, "--system");
  if (s == DepthSource::kDepthImage && !dataset.depth())
    throw InputError(root, 0, "no depth stream: RGB-D tracking needs a TUM folder or a run with depth0/");
  if (s == DepthSource::kStereo && !two_cameras)
    throw InputError(root, 0,
                     dataset.cameras().size() < 2 || dataset.rig().cameras.size() < 2
                         ? "stereo tracking needs two calibrated cameras (cam0 and cam1); this data set has " +
                               std::to_string(std::min(dataset.cameras().size(), dataset.rig().cameras.size()))
                         : "stereo tracking needs images of the second camera (" +
                               dataset.cameras()[1].name + " has none on disk)");
  return s;
}

namespace {

// One frame to track: the image records it reads.
struct FrameJob {
  const ImageRecord* image = nullptr;
  const ImageRecord* right = nullptr;  // stereo
  const ImageRecord* depth = nullptr;  // rgbd
};


}  // namespace

SlamRunResult RunSlam(const Dataset& dataset, const SlamRunOptions& options, double rgbd_max_gap_s,
                      const std::function<void(int64_t, int64_t)>& progress) {
  options.Check();
  const auto t_start = std::chrono::steady_clock::now();
  if (dataset.cameras().empty() || dataset.rig().cameras.empty())
    throw InputError(dataset.root().string(), 0, "no camera stream to track");
  const DepthSource system = ResolveSystem(dataset, options.system);
  const ImageStream& colour = dataset.cameras()[0];

  SlamRunResult out;
  out.system = system;
  out.wheels = IsWheelSystem(options.system) || options.slam.wheel.enabled;
  out.system_name = (out.wheels ? "wheel-" : "") + ToString(system);
  std::vector<FrameJob> jobs;
  // The tracked camera and its body_from_camera.
  std::shared_ptr<const CameraModel> camera = dataset.rig().cameras[0].camera;
  SE3 T_bc = dataset.rig().cameras[0].body_from_camera;
  TrackerSetup setup;
  setup.source = system;
  std::optional<StereoRectification> rect;
  double depth_factor = 5000.0;
  if (system == DepthSource::kDepthImage) {
    depth_factor = dataset.rig().depth ? dataset.rig().depth->depth_factor : 5000.0;
    const ImageStream& depth = *dataset.depth();
    const std::vector<RgbdPair> pairs = dataset.AssociateRgbd(rgbd_max_gap_s);
    out.colour_without_depth = static_cast<int64_t>(colour.records.size() - pairs.size());
    if (out.colour_without_depth > 0)
      out.log.push_back(fmt::format("{} colour frames have no depth partner within {} s and are skipped",
                                    out.colour_without_depth, rgbd_max_gap_s));
    for (const RgbdPair& p : pairs)
      jobs.push_back({&colour.records[p.color_index], nullptr, &depth.records[p.depth_index]});
  } else if (system == DepthSource::kStereo) {
    const ImageStream& right = dataset.cameras()[1];
    const auto pairs = PairStereo(colour, right, SecondsToNs(options.slam.stereo.max_gap_s));
    out.unpaired = static_cast<int64_t>(colour.records.size() + right.records.size() - 2 * pairs.size());
    if (out.unpaired > 0)
      out.log.push_back(fmt::format("{} of {} left and {} right images have no partner within {} s and are "
                                    "skipped",
                                    out.unpaired, colour.records.size(), right.records.size(),
                                    options.slam.stereo.max_gap_s));
    for (const auto& [l, r] : pairs) jobs.push_back({&colour.records[l], &right.records[r], nullptr});
    rect = RectifyStereo(dataset.rig().cameras[0], dataset.rig().cameras[1], 0.0);
    if (!rect->rectified || !(rect->baseline_m > 0) || !std::isfinite(rect->rectified->fx()))
      throw InputError(dataset.root().string(), 0, "the stereo calibration cannot be rectified");
    camera = rect->rectified;
    setup.baseline_m = rect->baseline_m;
    out.baseline_m = rect->baseline_m;
    // body_from_rectified_left = body_from_left * left_from_rectified_left.
    T_bc = T_bc * rect->LeftFromRectifiedLeft();
    out.log.push_back(fmt::format("stereo: rectified {}x{}, fx {:.2f} px, baseline {:.4f} m, {} pairs",
                                  camera->width(), camera->height(), camera->fx(), rect->baseline_m,
                                  pairs.size()));
  } else {
    for (const ImageRecord& r : colour.records) jobs.push_back({&r, nullptr, nullptr});
  }
  out.pairs = static_cast<int64_t>(jobs.size());
  if (options.max_frames > 0 && out.pairs > options.max_frames) jobs.resize(static_cast<size_t>(options.max_frames));
  if (jobs.empty())
    throw InputError(colour.index.string(), 0,
                     system == DepthSource::kDepthImage ? "no colour/depth pairs to track"
                     : system == DepthSource::kStereo   ? "no left/right image pairs to track"
                                                        : "no images to track");

  // Visual-wheel: the cleaned wheel stream and its calibration; spans it does not cover
  // run visual only.
  SlamOptions slam_options = options.slam;
  slam_options.wheel.enabled = out.wheels;
  CleanedWheelStream wheel_stream;
  setup.body_from_camera = T_bc;
  if (out.wheels) {
    if (dataset.wheel().size() < 2 || !dataset.rig().wheel) {
      out.log.push_back(dataset.wheel().size() < 2 ? "no wheel stream (wheel0/): the run is visual only"
                                                   : "no wheel calibration: the run is visual only");
    } else {
      out.wheel_nominal = *dataset.rig().wheel;
      wheel_stream = CleanWheelSamples(dataset.wheel(), *dataset.rig().wheel, slam_options.wheel.max_speed_rad_s);
      for (const std::string& e : wheel_stream.events) out.log.push_back(e);
      if (wheel_stream.dropped + wheel_stream.unwrapped + wheel_stream.rebased > 0)
        out.log.push_back(fmt::format("wheel stream: {} samples dropped, {} wrap-arounds undone, {} jumps re-based",
                                      wheel_stream.dropped, wheel_stream.unwrapped, wheel_stream.rebased));
      setup.wheel = wheel_stream.samples;
      setup.wheel_calibration = *dataset.rig().wheel;
      const TimeNs w0 = wheel_stream.samples.front().t_ns, w1 = wheel_stream.samples.back().t_ns;
      const TimeNs c0 = jobs.front().image->t_ns, c1 = jobs.back().image->t_ns;
      out.log.push_back(fmt::format("wheels: {} samples over {:.3f}..{:.3f} s, radii {} / {} m, baseline {} m",
                                    wheel_stream.samples.size(), NsToSeconds(w0), NsToSeconds(w1),
                                    out.wheel_nominal.radius_left_m, out.wheel_nominal.radius_right_m,
                                    out.wheel_nominal.baseline_m));
      if (w0 > c0 || w1 < c1)
        out.log.push_back(fmt::format("the wheel stream does not cover the camera's {:.3f}..{:.3f} s: frames "
                                      "outside it are tracked visual only",
                                      NsToSeconds(c0), NsToSeconds(c1)));
    }
  }
  KeyframeTracker tracker(*camera, slam_options, setup);
  const bool colour_images = system == DepthSource::kDepthImage;
  const int64_t total = static_cast<int64_t>(jobs.size());
  bool initialised = false;
  // Frame k's images, read, decoded, rectified and described (ORB) on a second thread
  // ahead of the tracker (util/prefetch.h): none of it depends on the tracker's state,
  // so the run's output is the same with any prefetch depth. A bad file's error is
  // rethrown below, at its frame.
  const int prefetch_depth = PrefetchDepth().load();
  const bool prefetching = prefetch_depth > 0;
  auto load = [&](int64_t k) {
    const FrameJob& job = jobs[static_cast<size_t>(k)];
    const ImageRecord& c = *job.image;
    TrackerInput in;
    in.index = k;
    in.t_ns = c.t_ns;
    in.image_path = c.path.string();
    in.depth_scale = depth_factor;
    if (job.depth) {
      in.depth_path = job.depth->path.string();
      in.depth_t_ns = job.depth->t_ns;
    }
    if (!c.present) throw InputError(c.path.string(), 0, "listed image is missing");
    if (job.depth && !job.depth->present) throw InputError(job.depth->path.string(), 0, "listed depth image is missing");
    if (job.right && !job.right->present) throw InputError(job.right->path.string(), 0, "listed image is missing");
    in.image = LoadImage(c.path, colour_images ? ImageLoadMode::kColor : ImageLoadMode::kGray);
    if (job.depth) in.depth_m = LoadDepthMetres(job.depth->path, depth_factor);
    if (job.right) {
      const cv::Mat right = LoadImage(job.right->path, ImageLoadMode::kGray);
      if (right.cols != in.image.cols || right.rows != in.image.rows)
        throw InputError(job.right->path.string(), 0,
                         fmt::format("right image is {}x{}, the left {}x{}", right.cols, right.rows,
                                     in.image.cols, in.image.rows));
      in.image = rect->RectifyLeft(in.image);
      in.right_image = rect->RectifyRight(right);
    }
    // A wrong-sized image is refused by Process, before any features are used. Without
    // prefetching Process extracts them itself (the right image's ORB on its own thread).
    if (prefetching && in.image.cols == camera->width() && in.image.rows == camera->height())
      in.features = tracker.ExtractFeatures(in);
    return in;
  };
  // Two workers: decoding and ORB of one frame take longer than the tracker needs for
  // it, so frames k and k+1 are prepared at once (2 cores: measured in docs/throughput.md).
  OrderedPrefetch<TrackerInput> inputs(total, prefetch_depth, load, 2);
  for (int64_t k = 0; k < total; ++k) {
    const ImageRecord& c = *jobs[static_cast<size_t>(k)].image;
    FrameResult r;
    try {
      r = tracker.Process(inputs.Next());
    } catch (const InputError& e) {
      ++out.unreadable;
      out.log.push_back(fmt::format("frame {} ({:.3f} s) skipped: {}", k, NsToSeconds(c.t_ns), e.what()));
      r = FrameResult{};
      r.index = k;
      r.t_ns = c.t_ns;
      r.note = std::string("unreadable: ") + e.what();
    } catch (const cv::Exception& e) {
      // An OpenCV failure on one frame's data (e.g. a degenerate RANSAC input): that
      // frame has no pose, the run goes on.
      out.log.push_back(fmt::format("frame {} ({:.3f} s) not tracked: OpenCV error: {}", k,
                                    NsToSeconds(c.t_ns), e.what()));
      r = FrameResult{};
      r.index = k;
      r.t_ns = c.t_ns;
      r.note = std::string("OpenCV error: ") + e.err;
    }
    if (r.initialised) {
      initialised = true;
      out.log.push_back(system == DepthSource::kMono
                            ? fmt::format("frame {} ({:.3f} s): map {}, {} points", k, NsToSeconds(c.t_ns),
                                          r.note, r.new_points)
                            : fmt::format("frame {} ({:.3f} s): map initialised, {} keypoints with depth", k,
                                          NsToSeconds(c.t_ns), r.features_with_depth));
    }
    if (r.wheel_only && (k == 0 || !out.frames.back().wheel_only))
      out.log.push_back(fmt::format("frame {} ({:.3f} s): {}; the wheels carry the pose", k, NsToSeconds(c.t_ns),
                                    r.note));
    if (r.wheel_only == false && k > 0 && !out.frames.empty() && out.frames.back().wheel_only && r.tracked)
      out.log.push_back(fmt::format("frame {} ({:.3f} s): vision re-attached, {} inliers", k, NsToSeconds(c.t_ns),
                                    r.inliers));
    if (r.loop_closed) {
      ++out.loops;
      out.log.push_back(fmt::format("frame {} ({:.3f} s): {}", k, NsToSeconds(c.t_ns), r.note));
    }
    if (r.note.find("wheel slip") != std::string::npos)
      out.log.push_back(fmt::format("frame {} ({:.3f} s): {}", k, NsToSeconds(c.t_ns), r.note));
    if (r.relocalised) {
      ++out.relocalised;
      out.log.push_back(fmt::format("frame {} ({:.3f} s): relocalised, {} inliers", k, NsToSeconds(c.t_ns), r.inliers));
    }
    out.frames.push_back(std::move(r));
    if (progress) progress(k + 1, total);
  }
  if (system == DepthSource::kMono && !initialised)
    out.log.push_back("not initialised: the camera never moved enough for two-view geometry");
  // The tracker's world is the first camera frame; results are given in the first
  // BODY frame (the rig's body, = camera for TUM) and trajectories as body poses, so
  // they compare directly with the data set's ground truth.
  tracker.Finish();
  const SE3 T_cb = T_bc.inverse();
  out.trajectory = tracker.FrameTrajectory();
  for (StampedPose& p : out.trajectory) p.T_wc = T_bc * p.T_wc * T_cb;
  out.keyframes = tracker.KeyframeTrajectory();
  for (StampedPose& p : out.keyframes) p.T_wc = T_bc * p.T_wc * T_cb;
  // A monocular map starts from a reference frame and localises the frames between it
  // and the one that started the map afterwards: they are tracked, after the fact.
  // In the visual-wheel systems the wheels pose those vision cannot.
  std::set<int64_t> posed;
  for (const StampedPose& p : out.trajectory) posed.insert(p.index);
  const std::vector<int64_t> by_wheels = tracker.WheelPosedBeforeInitialisation();
  const std::set<int64_t> wheel_posed(by_wheels.begin(), by_wheels.end());
  for (FrameResult& f : out.frames)
    if (!f.tracked && posed.count(f.index)) {
      f.tracked = true;
      f.wheel_only = wheel_posed.count(f.index) > 0;
      f.note = f.wheel_only ? "wheel only before the map initialisation" : "localised after the map initialisation";
    }
  if (!by_wheels.empty())
    out.log.push_back(fmt::format("{} frames before the map initialisation posed by the wheels", by_wheels.size()));
  // Lost spans: runs of frames without a pose.
  for (size_t k = 0; k < out.frames.size(); ++k) {
    const FrameResult& f = out.frames[k];
    if (f.tracked) {
      ++out.tracked;
      continue;
    }
    ++out.lost;
    if (k > 0 && !out.frames[k - 1].tracked) {
      out.lost_spans.back().last_index = f.index;
      out.lost_spans.back().last_t_ns = f.t_ns;
    } else {
      out.lost_spans.push_back({f.index, f.index, f.t_ns, f.t_ns, f.note});
    }
  }
  for (const LostSpan& s : out.lost_spans)
    out.log.push_back(fmt::format("lost: frames {}..{} ({:.3f}..{:.3f} s), {} frames: {}", s.first_index,
                                  s.last_index, NsToSeconds(s.first_t_ns), NsToSeconds(s.last_t_ns),
                                  s.last_index - s.first_index + 1, s.reason));
  out.map = tracker.ToMap();
  for (MapKeyframe& kf : out.map.keyframes) kf.T_world_cam = T_bc * kf.T_world_cam;
  for (MapPoint& p : out.map.points) p.position = T_bc * p.position;
  out.map.metadata["dataset"] = dataset.root().string();
  out.map.metadata["producer"] = "inspectmap track (" + out.system_name + ")";
  out.map.metadata["system"] = out.system_name;
  if (out.wheels) {
    out.wheel = tracker.wheel_report();
    if (out.wheel.used) {
      const WheelCalibration& n = out.wheel_nominal;
      const Eigen::Vector3d& c = out.wheel.correction;
      const Eigen::Vector3d sd = out.wheel.covariance.diagonal().cwiseSqrt();
      out.log.push_back(fmt::format(
          "wheel calibration: radius left {:.5f} +- {:.5f} m, right {:.5f} +- {:.5f} m, baseline {:.5f} +- {:.5f} m "
          "(nominal {} / {} / {}); {} wheel factors, {} slips, {} wheel-only frames, {} frames without wheel data",
          n.radius_left_m + c[0], sd[0], n.radius_right_m + c[1], sd[1], n.baseline_m + c[2], sd[2], n.radius_left_m,
          n.radius_right_m, n.baseline_m, out.wheel.wheel_factors, out.wheel.slips, out.wheel.wheel_only_frames,
          out.wheel.uncovered_frames));
    }
  }
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return out;
}

Trajectory ToTrajectory(const std::vector<StampedPose>& poses) {
  Trajectory t;
  for (const StampedPose& p : poses) {
    TrajectoryPose tp;
    tp.t_ns = p.t_ns;
    tp.world_from_body = p.T_wc;
    t.poses.push_back(tp);
  }
  return t;
}

void WriteSlamRun(const SlamRunResult& r, const SlamRunOptions& options,
                  const std::filesystem::path& dir) {
  WriteTrajectory(dir / "trajectory.txt", ToTrajectory(r.trajectory), TrajectoryFormat::kTum);
  WriteTrajectory(dir / "keyframes.txt", ToTrajectory(r.keyframes), TrajectoryFormat::kTum);
  WriteMap(r.map, dir / "map.bin");

  std::ostringstream csv;
  csv << "index,t_s,tracked,keyframe,relocalised,wheel_only,loop,features,features_with_depth,matches,inliers,"
         "dense_points,new_points,ms_features,ms_tracking,ms_mapping,ms_total,ms_triangulation,ms_fusion,"
         "ms_local_ba,note\n";
  std::vector<double> total_ms, feat_ms, track_ms, map_ms;
  for (const FrameResult& f : r.frames) {
    const double tot = f.ms_features + f.ms_tracking + f.ms_mapping;
    csv << fmt::format("{},{:.9f},{},{},{},{},{},{},{},{},{},{},{},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},{:.3f},\"{}\"\n",
                       f.index, NsToSeconds(f.t_ns), int(f.tracked), int(f.keyframe), int(f.relocalised),
                       int(f.wheel_only), int(f.loop_closed),
                       f.features, f.features_with_depth, f.matches, f.inliers, f.dense_points, f.new_points,
                       f.ms_features, f.ms_tracking, f.ms_mapping, tot, f.ms_triangulation, f.ms_fusion,
                       f.ms_local_ba, f.note);
    total_ms.push_back(tot);
    feat_ms.push_back(f.ms_features);
    track_ms.push_back(f.ms_tracking);
    map_ms.push_back(f.ms_mapping);
  }
  WriteFileAtomic(dir / "timing.csv", csv.str());

  std::ostringstream log;
  for (const std::string& line : r.log) log << line << "\n";
  WriteFileAtomic(dir / "log.txt", log.str());

  nlohmann::json j;
  j["system"] = r.system_name.empty() ? ToString(r.system) : r.system_name;
  if (r.wheels) {
    nlohmann::json w;
    w["used"] = r.wheel.used;
    if (r.wheel.used) {
      const WheelCalibration& n = r.wheel_nominal;
      const Eigen::Vector3d& c = r.wheel.correction;
      auto num = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); };
      w["radius_left_m"] = {{"nominal", n.radius_left_m}, {"estimate", n.radius_left_m + c[0]},
                            {"std", num(std::sqrt(r.wheel.covariance(0, 0)))}};
      w["radius_right_m"] = {{"nominal", n.radius_right_m}, {"estimate", n.radius_right_m + c[1]},
                             {"std", num(std::sqrt(r.wheel.covariance(1, 1)))}};
      w["baseline_m"] = {{"nominal", n.baseline_m}, {"estimate", n.baseline_m + c[2]},
                         {"std", num(std::sqrt(r.wheel.covariance(2, 2)))}};
      w["wheel_factors"] = r.wheel.wheel_factors;
      w["slips"] = r.wheel.slips;
      w["wheel_only_frames"] = r.wheel.wheel_only_frames;
      w["frames_without_wheel_data"] = r.wheel.uncovered_frames;
    }
    j["wheel"] = w;
  }
  j["pairs"] = r.pairs;
  j["frames_processed"] = r.frames.size();
  j["tracked"] = r.tracked;
  j["lost"] = r.lost;
  j["relocalised"] = r.relocalised;
  j["loops"] = r.loops;
  j["colour_without_depth"] = r.colour_without_depth;
  j["unreadable"] = r.unreadable;
  if (r.system == DepthSource::kStereo) {
    j["unpaired"] = r.unpaired;
    j["baseline_m"] = r.baseline_m;
  }
  j["keyframes"] = r.map.keyframes.size();
  j["map_points"] = r.map.points.size();
  j["lost_spans"] = nlohmann::json::array();
  for (const LostSpan& s : r.lost_spans)
    j["lost_spans"].push_back({{"first_index", s.first_index}, {"last_index", s.last_index},
                               {"first_t_s", NsToSeconds(s.first_t_ns)}, {"last_t_s", NsToSeconds(s.last_t_ns)},
                               {"reason", s.reason}});
  j["ms_per_frame"] = {{"features_mean", Mean(feat_ms)}, {"tracking_mean", Mean(track_ms)},
                       {"mapping_mean", Mean(map_ms)}, {"total_mean", Mean(total_ms)},
                       {"total_median", Percentile(total_ms, 0.5)}, {"total_p95", Percentile(total_ms, 0.95)}};
  j["wall_s"] = r.wall_s;
  WriteSummaryFiles(dir, std::move(j));
  const std::string config = OptionsToYaml(options);
  WriteFileAtomic(dir / "config.yaml", config);

  // manifest.json: what produced this run, so it can be reproduced and compared.
  nlohmann::json m;
  const std::string name = r.system_name.empty() ? ToString(r.system) : r.system_name;
  m["producer"] = "inspectmap track (" + name + ")";
  m["system"] = name;
  m["inspectmap_version"] = INSPECTMAP_VERSION;
  m["compiler"] = fmt::format("{} {}", __VERSION__, INSPECTMAP_BUILD_TYPE);
  m["dataset"] = r.map.metadata.count("dataset") ? r.map.metadata.at("dataset") : "";
  m["config_sha256"] = Sha256Hex(config);  // as the pipeline runner hashes configs
  m["deterministic"] = true;  // single-threaded; no random sampling outside fixed-seed RANSAC
  m["outputs"] = {"trajectory.txt", "keyframes.txt", "map.bin", "timing.csv", "log.txt",
                  "summary.json", "timing.json", "config.yaml"};
  WriteFileAtomic(dir / "manifest.json", m.dump(2) + "\n");
}

}  // namespace inspectmap
