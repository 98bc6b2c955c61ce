// RGB-D run over a data set (see rgbd_run.h).
#include "rgbd/rgbd_run.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <opencv2/core.hpp>

#include <chrono>
#include <sstream>

#include "io/image_io.h"
#include "io/trajectory.h"
#include "util/atomic_file.h"
#include "util/sha256.h"
#include "util/error.h"
#include "util/time.h"

namespace inspectmap {

void RgbdRunOptions::Check() const {
  rgbd.Check();
  CheckOption(max_frames >= 0, "max_frames", "must be >= 0");
}

RgbdRunResult RunRgbd(const Dataset& dataset, const RgbdRunOptions& options, double rgbd_max_gap_s,
                      const std::function<void(int64_t, int64_t)>& progress) {
  options.Check();
  const auto t_start = std::chrono::steady_clock::now();
  if (dataset.cameras().empty() || dataset.rig().cameras.empty())
    throw InputError(dataset.root().string(), 0, "no camera stream to track");
  if (!dataset.depth())
    throw InputError(dataset.root().string(), 0,
                     "no depth stream: RGB-D tracking needs a TUM folder or a run with depth0/");
  const CameraModel& camera = *dataset.rig().cameras[0].camera;
  const double depth_factor = dataset.rig().depth ? dataset.rig().depth->depth_factor : 5000.0;
  const ImageStream& colour = dataset.cameras()[0];
  const ImageStream& depth = *dataset.depth();

  RgbdRunResult out;
  std::vector<RgbdPair> pairs = dataset.AssociateRgbd(rgbd_max_gap_s);
  out.pairs = static_cast<int64_t>(pairs.size());
  out.colour_without_depth = static_cast<int64_t>(colour.records.size()) - out.pairs;
  if (out.colour_without_depth > 0)
    out.log.push_back(fmt::format("{} colour frames have no depth partner within {} s and are skipped",
                                  out.colour_without_depth, rgbd_max_gap_s));
  if (options.max_frames > 0 && out.pairs > options.max_frames) pairs.resize(options.max_frames);
  if (pairs.empty()) throw InputError(colour.index.string(), 0, "no colour/depth pairs to track");

  RgbdTracker tracker(camera, options.rgbd);
  LostSpan open_span;
  bool in_span = false;
  auto close_span = [&]() {
    if (!in_span) return;
    out.lost_spans.push_back(open_span);
    out.log.push_back(fmt::format("lost: frames {}..{} ({:.3f}..{:.3f} s), {} frames: {}",
                                  open_span.first_index, open_span.last_index,
                                  NsToSeconds(open_span.first_t_ns), NsToSeconds(open_span.last_t_ns),
                                  open_span.last_index - open_span.first_index + 1, open_span.reason));
    in_span = false;
  };
  const int64_t total = static_cast<int64_t>(pairs.size());
  for (int64_t k = 0; k < total; ++k) {
    const RgbdPair& pair = pairs[static_cast<size_t>(k)];
    const ImageRecord& c = colour.records[pair.color_index];
    const ImageRecord& d = depth.records[pair.depth_index];
    RgbdFrameInput in;
    in.index = k;
    in.t_ns = c.t_ns;
    in.image_path = c.path.string();
    in.depth_path = d.path.string();
    in.depth_scale = depth_factor;
    in.depth_t_ns = d.t_ns;
    RgbdFrameResult r;
    try {
      if (!c.present) throw InputError(c.path.string(), 0, "listed image is missing");
      if (!d.present) throw InputError(d.path.string(), 0, "listed depth image is missing");
      in.image = LoadImage(c.path, ImageLoadMode::kColor);
      in.depth_m = LoadDepthMetres(d.path, depth_factor);
      r = tracker.Process(in);
    } catch (const InputError& e) {
      ++out.unreadable;
      out.log.push_back(fmt::format("frame {} ({:.3f} s) skipped: {}", k, NsToSeconds(c.t_ns), e.what()));
      r = RgbdFrameResult{};
      r.index = k;
      r.t_ns = c.t_ns;
      r.note = std::string("unreadable: ") + e.what();
    } catch (const cv::Exception& e) {
      // An OpenCV failure on one frame's data (e.g. a degenerate RANSAC input): that
      // frame has no pose, the run goes on.
      out.log.push_back(fmt::format("frame {} ({:.3f} s) not tracked: OpenCV error: {}", k,
                                    NsToSeconds(c.t_ns), e.what()));
      r = RgbdFrameResult{};
      r.index = k;
      r.t_ns = c.t_ns;
      r.note = std::string("OpenCV error: ") + e.err;
    }
    if (r.initialised) out.log.push_back(fmt::format("frame {} ({:.3f} s): map initialised, {} keypoints with depth",
                                                     k, NsToSeconds(c.t_ns), r.features_with_depth));
    if (r.relocalised) {
      ++out.relocalised;
      out.log.push_back(fmt::format("frame {} ({:.3f} s): relocalised, {} inliers", k, NsToSeconds(c.t_ns), r.inliers));
    }
    if (r.tracked) {
      ++out.tracked;
      close_span();
    } else {
      ++out.lost;
      if (!in_span) {
        open_span = {k, k, c.t_ns, c.t_ns, r.note};
        in_span = true;
      } else {
        open_span.last_index = k;
        open_span.last_t_ns = c.t_ns;
      }
    }
    out.frames.push_back(std::move(r));
    if (progress) progress(k + 1, total);
  }
  close_span();
  // The tracker's world is the first camera frame; results are given in the first
  // BODY frame (the rig's body, = camera for TUM) and trajectories as body poses, so
  // they compare directly with the data set's ground truth.
  const SE3 T_bc = dataset.rig().cameras[0].body_from_camera;
  const SE3 T_cb = T_bc.inverse();
  out.trajectory = tracker.FrameTrajectory();
  for (StampedPose& p : out.trajectory) p.T_wc = T_bc * p.T_wc * T_cb;
  out.keyframes = tracker.KeyframeTrajectory();
  for (StampedPose& p : out.keyframes) p.T_wc = T_bc * p.T_wc * T_cb;
  out.map = tracker.ToMap();
  for (MapKeyframe& kf : out.map.keyframes) kf.T_world_cam = T_bc * kf.T_world_cam;
  for (MapPoint& p : out.map.points) p.position = T_bc * p.position;
  out.map.metadata["dataset"] = dataset.root().string();
  out.map.metadata["producer"] = "inspectmap track (rgbd)";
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

namespace {

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size() - 1) + 0.5))];
}

}  // namespace

void WriteRgbdRun(const RgbdRunResult& r, const RgbdRunOptions& options,
                  const std::filesystem::path& dir) {
  WriteTrajectory(dir / "trajectory.txt", ToTrajectory(r.trajectory), TrajectoryFormat::kTum);
  WriteTrajectory(dir / "keyframes.txt", ToTrajectory(r.keyframes), TrajectoryFormat::kTum);
  WriteMap(r.map, dir / "map.bin");

  std::ostringstream csv;
  csv << "index,t_s,tracked,keyframe,relocalised,features,features_with_depth,matches,inliers,"
         "dense_points,ms_features,ms_tracking,ms_mapping,ms_total,note\n";
  std::vector<double> total_ms, feat_ms, track_ms, map_ms;
  for (const RgbdFrameResult& f : r.frames) {
    const double tot = f.ms_features + f.ms_tracking + f.ms_mapping;
    csv << fmt::format("{},{:.9f},{},{},{},{},{},{},{},{},{:.3f},{:.3f},{:.3f},{:.3f},\"{}\"\n", f.index,
                       NsToSeconds(f.t_ns), int(f.tracked), int(f.keyframe), int(f.relocalised),
                       f.features, f.features_with_depth, f.matches, f.inliers, f.dense_points, f.ms_features,
                       f.ms_tracking, f.ms_mapping, tot, f.note);
    total_ms.push_back(tot);
    feat_ms.push_back(f.ms_features);
    track_ms.push_back(f.ms_tracking);
    map_ms.push_back(f.ms_mapping);
  }
  WriteFileAtomic(dir / "timing.csv", csv.str());

  std::ostringstream log;
  for (const std::string& line : r.log) log << line << "\n";
  WriteFileAtomic(dir / "log.txt", log.str());

  auto mean = [](const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return v.empty() ? 0.0 : s / static_cast<double>(v.size());
  };
  nlohmann::json j;
  j["pairs"] = r.pairs;
  j["frames_processed"] = r.frames.size();
  j["tracked"] = r.tracked;
  j["lost"] = r.lost;
  j["relocalised"] = r.relocalised;
  j["colour_without_depth"] = r.colour_without_depth;
  j["unreadable"] = r.unreadable;
  j["keyframes"] = r.map.keyframes.size();
  j["map_points"] = r.map.points.size();
  j["lost_spans"] = nlohmann::json::array();
  for (const LostSpan& s : r.lost_spans)
    j["lost_spans"].push_back({{"first_index", s.first_index}, {"last_index", s.last_index},
                               {"first_t_s", NsToSeconds(s.first_t_ns)}, {"last_t_s", NsToSeconds(s.last_t_ns)},
                               {"reason", s.reason}});
  j["ms_per_frame"] = {{"features_mean", mean(feat_ms)}, {"tracking_mean", mean(track_ms)},
                       {"mapping_mean", mean(map_ms)}, {"total_mean", mean(total_ms)},
                       {"total_median", Percentile(total_ms, 0.5)}, {"total_p95", Percentile(total_ms, 0.95)}};
  j["wall_s"] = r.wall_s;
  WriteFileAtomic(dir / "summary.json", j.dump(2) + "\n");
  const std::string config = OptionsToYaml(options);
  WriteFileAtomic(dir / "config.yaml", config);

  // manifest.json: what produced this run, so it can be reproduced and compared.
  nlohmann::json m;
  m["producer"] = "inspectmap track (rgbd)";
  m["inspectmap_version"] = INSPECTMAP_VERSION;
  m["compiler"] = fmt::format("{} {}", __VERSION__, INSPECTMAP_BUILD_TYPE);
  m["dataset"] = r.map.metadata.count("dataset") ? r.map.metadata.at("dataset") : "";
  m["config_sha256"] = Sha256Hex(config);  // as the pipeline runner hashes configs
  m["deterministic"] = true;  // single-threaded; no random sampling outside fixed-seed RANSAC
  m["outputs"] = {"trajectory.txt", "keyframes.txt", "map.bin", "timing.csv", "log.txt",
                  "summary.json", "config.yaml"};
  m["wall_s"] = r.wall_s;
  WriteFileAtomic(dir / "manifest.json", m.dump(2) + "\n");
}

}  // namespace inspectmap
