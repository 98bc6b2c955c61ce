// inspectmap localise --map RUN_OR_MAP --dataset NEW --out RUN2: every frame of a new run
// placed in a saved map's frame (lib/localise/localise.h, docs/localise.md).
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "cli_util.h"
#include "commands.h"
#include "estimator/vio_run.h"
#include "io/dataset.h"
#include "localise/localise.h"
#include "sensors/rectification.h"
#include "slam/slam_run.h"
#include "util/run_summary.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/options.h"
#include "util/progress.h"
#include "util/sha256.h"
#include "util/binary_io.h"

namespace inspectmap::tools {
namespace {

// The `localise:` section of a --config file, and the odometry's system.
struct LocaliseConfigFile {
  std::string system = "auto";
  LocaliseOptions options;
  void Visit(OptionVisitor& v) {
    v.Field("system", &system, "odometry of the new run: auto, rgbd, stereo, mono, vio, wheel-*, none");
    v.Section("localise", &options);
  }
  void Check() const { options.Check(); }
};

// Milliseconds per frame, apart from frames.csv so that the results repeat byte for byte.
std::string TimingCsv(const LocaliseResult& r) {
  std::ostringstream o;
  o << "index,t_s,ms_read,ms_features,ms_localise\n";
  for (const LocalisedFrame& f : r.frames)
    o << fmt::format("{},{:.6f},{:.3f},{:.3f},{:.3f}\n", f.index, NsToSeconds(f.t_ns), f.ms_read, f.ms_features,
                     f.ms_localise);
  return o.str();
}

std::string FramesCsv(const LocaliseResult& r) {
  std::ostringstream o;
  o << "index,t_s,status,how,features,matches,inliers,candidates,map_keyframe,tx,ty,tz,qx,qy,qz,qw,note\n";
  for (const LocalisedFrame& f : r.frames) {
    const bool posed = f.status != LocaliseStatus::kLost;
    const Eigen::Vector3d t = posed ? f.T_map_body.translation() : Eigen::Vector3d::Zero();
    const Eigen::Quaterniond q = posed ? f.T_map_body.quaternion() : Eigen::Quaterniond::Identity();
    o << fmt::format("{},{:.6f},{},{},{},{},{},{},{},", f.index, NsToSeconds(f.t_ns), ToString(f.status), f.how,
                     f.features, f.matches, f.inliers, f.candidates, f.map_keyframe);
    if (posed)
      o << fmt::format("{:.6f},{:.6f},{:.6f},{:.9f},{:.9f},{:.9f},{:.9f}", t.x(), t.y(), t.z(), q.x(), q.y(), q.z(),
                       q.w());
    else
      o << ",,,,,,";
    o << "," << (f.note.empty() ? "" : "\"" + f.note + "\"") << "\n";
  }
  return o.str();
}

}  // namespace

int RunLocalise(int argc, char** argv) {
  CLI::App app(
      "Localise a new run in a saved map: place recognition and PnP-RANSAC to enter the map, tracking "
      "against its landmarks with the map fixed, the new run's own odometry across areas the map lacks "
      "(re-attached when the map is seen again). Writes OUT/trajectory.txt (map frame, body poses, TUM), "
      "frames.csv (status localised | odometry | lost per frame), summary.json, manifest.json (the map's "
      "id and hash), config.yaml, log.txt and odometry/ (the new run tracked on its own).",
      "inspectmap localise");
  std::string map_arg, dataset_path, out, system, odometry_run;
  std::vector<std::string> overrides;
  bool force = false, quiet = false;
  DatasetOptions dataset_options;
  LocaliseConfigFile config;
  app.add_option("--map", map_arg, "the saved map: a run folder holding map.bin, or a map.bin file")->required();
  app.add_option("--dataset", dataset_path, "the new run's data set (TUM, EuRoC, KITTI, inspection run, simulated run)")
      ->required();
  app.add_option("--out", out, "run folder to write")->required();
  app.add_option("--system", system,
                 "odometry of the new run: auto (as `inspectmap track`), rgbd, stereo, mono, vio, wheel-rgbd, "
                 "wheel-stereo, wheel-mono, or none (frames the map does not localise are lost)");
  app.add_option("--odometry", odometry_run,
                 "use this already tracked run of the new data set (its trajectory.txt) as the odometry");
  std::string vocabulary;
  app.add_option("--vocabulary", vocabulary, "vocabulary file; default: trained from the map (or the config's)");
  AddDatasetOptions(app, &dataset_options);
  app.add_option("--set", overrides, "override a localise: option, e.g. track_min_inliers=40 (repeatable)");
  app.add_flag("--force", force, "replace an existing, non-empty output folder");
  app.add_flag("--quiet", quiet, "no progress output");
  if (int code = ParseCli(app, argc, argv); code >= 0) return code;
  std::string config_file;
  if (CLI::Option* c = app.get_option("--config"); c->count() > 0) config_file = c->as<std::string>();
  if (!config_file.empty()) ReadOptionsFile(config_file, "localise", &config.options);
  if (!vocabulary.empty()) config.options.vocabulary = vocabulary;  // the command line wins
  if (!system.empty()) config.system = system;
  ApplyOverrides(overrides, "--set", &config.options);
  config.options.Check();

  // The map.
  std::error_code ec;
  std::filesystem::path map_path(map_arg);
  if (std::filesystem::is_directory(map_path, ec)) map_path /= "map.bin";
  if (!std::filesystem::exists(map_path, ec))
    throw InputError(map_path.string(), 0, "map file does not exist (write it with `inspectmap track`)");
  const std::string map_bytes = ReadBinaryFile(map_path, "map");
  const std::string map_sha = Sha256Hex(map_bytes);
  const Map map = ReadMap(map_path);
  const std::string map_id = map.metadata.count("map_id") ? map.metadata.at("map_id") : map_sha.substr(0, 16);
  const std::string map_system = map.metadata.count("system") ? map.metadata.at("system") : "";

  // The new run.
  const auto dataset = OpenDataset(dataset_path, dataset_options);
  for (const std::string& w : dataset->warnings()) std::cerr << "warning: " << w << "\n";
  if (dataset->rig().cameras.empty() || !dataset->rig().cameras.front().camera)
    throw InputError(dataset_path, 0, "the new run has no camera calibration (give --calibration RIG.yaml)");
  const CameraCalibration& cam0 = dataset->rig().cameras.front();

  AtomicOutputDir dir(out, force);
  const std::filesystem::path tmp = dir.temp_path();
  std::vector<std::string> log;
  log.push_back(fmt::format("map {} (id {}, sha256 {}): {} keyframes, {} points, system {}", map_path.string(), map_id,
                            map_sha, map.keyframes.size(), map.points.size(), map_system.empty() ? "?" : map_system));
  // A stereo map (stereo, wheel-stereo) holds the rectified pinhole camera.
  const bool stereo_map = map_system.size() >= 6 && map_system.substr(map_system.size() - 6) == "stereo";
  for (const MapKeyframe& k : map.keyframes)
    if (const MapCamera* mc = map.FindCamera(k.camera_id)) {
      for (const std::string& w : CompareCameras(*mc, *cam0.camera, stereo_map)) {
        std::cerr << "warning: " << map_path.string() << ": " << w << "\n";
        log.push_back("warning: " + w);
      }
      break;
    }

  // The odometry of the new run: tracked now, or read from a run folder.
  Trajectory odometry;
  std::optional<Map> odometry_map;
  bool have_odometry = false, monocular = false, with_depth = dataset->depth().has_value();
  std::string odometry_source = "none";
  double odometry_ms = 0;
  if (!odometry_run.empty()) {
    const std::filesystem::path t = std::filesystem::path(odometry_run) / "trajectory.txt";
    if (!std::filesystem::exists(t, ec)) throw InputError(t.string(), 0, "odometry run has no trajectory.txt");
    TrajectoryReadOptions ro;
    ro.format = TrajectoryFormat::kTum;
    odometry = ReadTrajectory(t, ro);
    have_odometry = true;
    if (std::filesystem::exists(std::filesystem::path(odometry_run) / "map.bin", ec))
      odometry_map = ReadMap(std::filesystem::path(odometry_run) / "map.bin");
    odometry_source = std::filesystem::absolute(odometry_run).string();
    std::ifstream s(std::filesystem::path(odometry_run) / "summary.json");
    if (s) {
      try {
        const nlohmann::json j = nlohmann::json::parse(s);
        monocular = j.value("system", std::string()) == "mono";
      } catch (const nlohmann::json::exception&) {
      }
    }
  } else if (config.system != "none") {
    std::filesystem::create_directories(tmp / "odometry");
    Progress progress("odometry", quiet);
    if (config.system == "vio") {
      VioRunOptions vo;
      if (!config_file.empty()) ReadOptionsFile(config_file, "vio", &vo.vio);
      vo.Check();
      const VioRunResult r = RunVio(*dataset, vo, [&](int64_t d, int64_t t) { progress.Update(d, t); });
      WriteVioRun(r, vo, tmp / "odometry");
      odometry_map = r.map;
      odometry = r.trajectory;
      for (const VioFrameResult& f : r.frames) odometry_ms += f.ms_total;
      if (!r.frames.empty()) odometry_ms /= static_cast<double>(r.frames.size());
      with_depth = false;
    } else {
      const DepthSource source = ResolveSystem(*dataset, config.system);
      const bool wheels = IsWheelSystem(config.system);
      SlamRunOptions so = SlamRunOptions::ForSystem(source, wheels);
      if (!config_file.empty()) ReadOptionsFile(config_file, "slam", &so.slam);
      so.Check();
      const SlamRunResult r = RunSlam(*dataset, so, dataset_options.rgbd_max_gap_s,
                                      [&](int64_t d, int64_t t) { progress.Update(d, t); });
      WriteSlamRun(r, so, tmp / "odometry");
      odometry_map = r.map;
      odometry = ToTrajectory(r.trajectory);
      for (const FrameResult& f : r.frames) odometry_ms += f.ms_features + f.ms_tracking + f.ms_mapping;
      if (!r.frames.empty()) odometry_ms /= static_cast<double>(r.frames.size());
      monocular = source == DepthSource::kMono && !wheels;
      with_depth = source == DepthSource::kDepthImage;
      config.system = so.system;
    }
    progress.Finish();
    have_odometry = true;
    odometry_source = "odometry/ (" + config.system + ")";
  }
  log.push_back(fmt::format("odometry: {}, {} poses{}", odometry_source, odometry.size(),
                            monocular ? " (monocular: its scale is fitted to the map's)" : ""));

  // Localisation.
  LoadedMap loaded = LoadMapForMatching(map, {map_path.parent_path()}, &log);
  LocaliseInput input;
  input.camera = cam0.camera.get();
  input.body_from_camera = cam0.body_from_camera;
  // A stereo new run in a stereo map: both images rectified as the map's were, and the
  // row matches give the keypoints their measured depths.
  std::optional<StereoRectification> rect;
  double stereo_gap_s = -1;
  if (stereo_map && config.options.stereo_depth && dataset->rig().cameras.size() >= 2 &&
      dataset->cameras().size() >= 2) {
    rect = RectifyStereo(cam0, dataset->rig().cameras[1], 0.0);
    if (rect->rectified && rect->baseline_m > 0 && std::isfinite(rect->rectified->fx())) {
      const SlamOptions stereo_defaults = DefaultSlamOptions(DepthSource::kStereo, false);
      input.stereo = &*rect;
      input.camera = rect->rectified.get();
      input.body_from_camera = cam0.body_from_camera * rect->LeftFromRectifiedLeft();
      input.stereo_match = stereo_defaults.stereo.match;
      input.stereo_max_depth_m = stereo_defaults.stereo.close_depth_baselines * rect->baseline_m;
      stereo_gap_s = stereo_defaults.stereo.max_gap_s;
      log.push_back(fmt::format("stereo: rectified {}x{}, fx {:.2f} px, baseline {:.4f} m; depths up to {:.2f} m",
                                input.camera->width(), input.camera->height(), input.camera->fx(), rect->baseline_m,
                                input.stereo_max_depth_m));
    } else {
      log.push_back("stereo: the calibration cannot be rectified; the left images alone are localised");
    }
  }
  const std::vector<LocaliseFrame> frames =
      ListLocaliseFrames(*dataset, with_depth, dataset_options.rgbd_max_gap_s, stereo_gap_s);
  if (dataset->rig().depth) input.depth_scale = dataset->rig().depth->depth_factor;
  input.odometry = have_odometry ? &odometry : nullptr;
  input.odometry_monocular = monocular;
  input.map_monocular = map_system == "mono";
  Progress progress("localise", quiet);
  LocaliseResult result =
      Localise(&loaded, frames, input, config.options, [&](int64_t d, int64_t t) { progress.Update(d, t); });
  progress.Finish();
  for (const std::string& l : result.log) log.push_back(l);
  const LocaliseStats& s = result.stats;

  WriteTrajectory(tmp / "trajectory.txt", LocalisedTrajectory(result), TrajectoryFormat::kTum);
  // The new run's keyframes where the map lacks them, in the map's frame, kept apart.
  size_t extension_keyframes = 0;
  if (odometry_map) {
    const Map extension = ExtensionMap(result, *odometry_map, odometry, monocular);
    extension_keyframes = extension.keyframes.size();
    if (extension_keyframes > 0) {
      std::filesystem::create_directories(tmp / "extension");
      WriteMap(extension, tmp / "extension/map.bin");
      log.push_back(fmt::format("extension/map.bin: {} keyframes, {} points of the areas the map lacks, in its frame",
                                extension.keyframes.size(), extension.points.size()));
    }
  }
  WriteFileAtomic(tmp / "frames.csv", FramesCsv(result));
  WriteFileAtomic(tmp / "timing.csv", TimingCsv(result));
  nlohmann::json j;
  j["system"] = "localise";
  j["localise"] = {{"frames", s.frames},
                   {"localised", s.localised},
                   {"odometry", s.odometry},
                   {"lost", s.lost},
                   {"localised_ratio", s.localised_ratio},
                   {"posed_ratio", s.frames ? static_cast<double>(s.localised + s.odometry) / s.frames : 0.0},
                   {"tracked", s.tracked},
                   {"relocalised", s.relocalised},
                   {"unreadable", s.unreadable},
                   {"first_localised_s", s.first_localised_s},
                   {"odometry_scale", s.odometry_scale},
                   {"gated", s.gated},
                   {"smoothing_outliers", s.smoothing_outliers},
                   {"extension_keyframes", extension_keyframes},
                   {"vocabulary", s.vocabulary},
                   {"vocabulary_words", s.vocabulary_words},
                   {"ms_per_frame", {{"read_mean", s.ms_read_mean},
                                     {"features_mean", s.ms_features_mean},
                                     {"localise_mean", s.ms_localise_mean},
                                     {"total_mean", s.ms_read_mean + s.ms_features_mean + s.ms_localise_mean},
                                     {"odometry_mean", odometry_ms}}},
                   {"ms_load", s.ms_load},
                   {"ms_smoothing", s.ms_smoothing}};
  j["localise"]["spans"] = nlohmann::json::array();
  for (const OdometrySpan& sp : result.spans)
    j["localise"]["spans"].push_back({{"first_index", sp.first_index},
                                      {"last_index", sp.last_index},
                                      {"first_t_s", NsToSeconds(sp.first_t_ns)},
                                      {"last_t_s", NsToSeconds(sp.last_t_ns)},
                                      {"reattached", sp.reattached},
                                      {"correction_m", sp.correction_m},
                                      {"correction_deg", sp.correction_deg}});
  j["map"] = {{"path", std::filesystem::absolute(map_path).string()}, {"id", map_id}, {"sha256", map_sha},
              {"keyframes", map.keyframes.size()}, {"points", map.points.size()}, {"system", map_system}};
  j["odometry"] = {{"source", odometry_source}, {"poses", odometry.size()}, {"monocular", monocular}};
  WriteSummaryFiles(tmp, std::move(j));
  const std::string config_text = OptionsToYaml(config);
  WriteFileAtomic(tmp / "config.yaml", config_text);
  nlohmann::json m;
  m["producer"] = "inspectmap localise";
  m["map"] = {{"path", std::filesystem::absolute(map_path).string()}, {"id", map_id}, {"sha256", map_sha}};
  m["dataset"] = std::filesystem::absolute(dataset_path).string();
  m["config_sha256"] = Sha256Hex(config_text);
  m["deterministic"] = true;
  m["outputs"] = {"trajectory.txt", "frames.csv", "summary.json", "timing.json", "timing.csv", "config.yaml", "log.txt"};
  WriteFileAtomic(tmp / "manifest.json", m.dump(2) + "\n");
  std::string log_text;
  for (const std::string& l : log) log_text += l + "\n";
  WriteFileAtomic(tmp / "log.txt", log_text);
  dir.Commit();

  std::printf("localised %lld of %lld frames (%.1f %%: %lld tracked, %lld relocalised), %lld by odometry, %lld lost; "
              "first localised after %.2f s; %.1f + %.1f + %.1f ms per frame (reading, features, localisation)\n",
              static_cast<long long>(s.localised), static_cast<long long>(s.frames), 100.0 * s.localised_ratio,
              static_cast<long long>(s.tracked), static_cast<long long>(s.relocalised),
              static_cast<long long>(s.odometry), static_cast<long long>(s.lost), s.first_localised_s,
              s.ms_read_mean, s.ms_features_mean, s.ms_localise_mean);
  std::printf("wrote %s (map frame: evaluate with inspectmap eval --alignment-from MAPPING_EVAL/metrics.json)\n",
              out.c_str());
  if (s.localised == 0) {
    std::fprintf(stderr, "error: %s: no frame localised in the map %s: a different place? (0 %% localised)\n",
                 dataset_path.c_str(), map_path.string().c_str());
    return kExitFailure;
  }
  return kExitOk;
}

}  // namespace inspectmap::tools
