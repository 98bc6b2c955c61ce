// inspectmap refine --run RUN --out OUT: loop closure and global BA over a finished run
// (lib/loop/refine.h, docs/loop.md); inspectmap vocab train: a vocabulary file.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_util.h"
#include "commands.h"
#include "features/orb_extractor.h"
#include "io/image_io.h"
#include "loop/colmap_bridge.h"
#include "loop/refine.h"
#include "util/progress.h"
#include "util/run_summary.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/options.h"

namespace inspectmap::tools {
namespace {

struct RefineConfigFile {
  RefineOptions options;
  void Visit(OptionVisitor& v) { v.Section("refine", &options); }
};

std::string PoseText(const SE3& T) {
  const Eigen::Quaterniond& q = T.quaternion();
  const Eigen::Vector3d& t = T.translation();
  return fmt::format("{:.6f},{:.6f},{:.6f},{:.9f},{:.9f},{:.9f},{:.9f}", t.x(), t.y(), t.z(), q.x(), q.y(), q.z(),
                     q.w());
}

std::string LoopsCsv(const RefineResult& r) {
  std::ostringstream o;
  o << "query_kf,match_kf,score,normalised_score,matches,inliers,accepted,reason,"
       "tx,ty,tz,qx,qy,qz,qw,scale,gt_distance_m,gt_angle_deg,gt_revisit,gt_error_m,gt_error_deg\n";
  for (const LoopRecord& l : r.loops)
    o << fmt::format("{},{},{:.6f},{:.4f},{},{},{},{},{},{:.5f},{:.4f},{:.3f},{},{:.4f},{:.3f}\n", l.query_kf, l.match_kf, l.score,
                     l.normalised_score, l.matches, l.inliers, l.accepted ? 1 : 0,
                     l.reason.empty() ? std::string() : fmt::format("\"{}\"", l.reason), PoseText(l.match_from_query), l.scale, l.gt_distance_m,
                     l.gt_angle_deg, l.gt_revisit, l.gt_error_m, l.gt_error_deg);
  return o.str();
}

std::string ScoresCsv(const RefineResult& r) {
  std::ostringstream o;
  o << "query_kf,match_kf,score,normalised_score,gt_revisit\n";
  for (const BowScore& s : r.scores)
    o << fmt::format("{},{},{:.6f},{:.4f},{}\n", s.query_kf, s.match_kf, s.score, s.normalised_score, s.gt_revisit);
  return o.str();
}

nlohmann::json StatsJson(const RefineStats& s) {
  nlohmann::json j;
  j["keyframes"] = s.keyframes;
  j["points_before"] = s.points_before;
  j["points_after"] = s.points_after;
  j["descriptors"] = s.descriptors;
  j["pose_graph"] = s.pose_graph;
  j["vocabulary"] = s.vocabulary;
  j["vocabulary_words"] = s.vocabulary_words;
  j["loops"] = {{"candidates", s.candidates}, {"verified", s.verified}, {"accepted", s.accepted},
                {"fused_observations", s.fused}};
  j["ba"] = {{"backend", s.ba_backend},
             {"colmap_seconds", s.ba_seconds_colmap},
             {"observations", s.ba_observations},
             {"removed", s.ba_removed},
             {"wheel_factors", s.ba_wheel_factors},
             {"mean_error_before_px", s.error_before_px},
             {"mean_error_after_px", s.error_after_px}};
  j["ms"] = {{"vocabulary", s.ms_vocabulary}, {"bow", s.ms_bow},       {"detect_verify", s.ms_detect},
             {"pose_graph_fusion", s.ms_pose_graph}, {"ba", s.ms_ba}, {"query_per_keyframe", s.ms_query_mean}};
  if (s.gt_revisit_keyframes >= 0) {
    const double precision = s.accepted ? static_cast<double>(s.gt_correct_accepted) / s.accepted : 1.0;
    const double recall =
        s.gt_revisit_keyframes ? static_cast<double>(s.gt_found_keyframes) / s.gt_revisit_keyframes : 1.0;
    j["ground_truth"] = {{"revisit_keyframes", s.gt_revisit_keyframes},
                         {"revisits_already_covisible", s.gt_covisible_revisit_keyframes},
                         {"found_keyframes", s.gt_found_keyframes},
                         {"accepted_within_revisit", s.gt_true_accepted},
                         {"accepted_correct", s.gt_correct_accepted},
                         {"precision", precision},
                         {"recall", recall}};
  }
  return j;
}

}  // namespace

int RunRefine(int argc, char** argv) {
  CLI::App app(
      "Close a finished run's loops and re-solve its map: place recognition (bag of words), "
      "geometric verification, landmark fusion, an SE(3) pose graph with every loop and a global "
      "bundle adjustment. Reads RUN/map.bin and RUN/trajectory.txt; writes OUT/trajectory.txt "
      "(refined), trajectory_odometry.txt (the input's), keyframes.txt, map.bin, loops.csv, "
      "bow_scores.csv, summary.json, config.yaml and log.txt.",
      "inspectmap refine");
  std::string run, out, ground_truth;
  std::vector<std::string> overrides;
  bool force = false, quiet = false;
  RefineOptions options;
  app.add_option("--run", run, "run folder holding map.bin and trajectory.txt (inspectmap track)")->required();
  app.add_option("--out", out, "folder to write (default RUN/refine)");
  app.add_option("--vocabulary", options.vocabulary, "vocabulary file (inspectmap vocab train); default: trained from the run's keyframes");
  app.add_option("--ground-truth", ground_truth,
                 "ground-truth trajectory (TUM, EuRoC csv): loops.csv and summary.json then score the loops "
                 "against the true revisits (within 1 m and 30 deg)");
  app.add_option_function<std::string>(
         "--config", [&options](const std::string& f) { ReadOptionsFile(f, "refine", &options); },
         "YAML file whose `refine:` section sets the options")
      ->trigger_on_parse();
  app.add_option("--set", overrides, "override an option, e.g. verify.min_inliers=50 (repeatable)");
  app.add_flag("--force", force, "replace an existing, non-empty output folder");
  app.add_flag("--quiet", quiet, "no summary on stdout, no progress on stderr");
  if (int code = ParseCli(app, argc, argv); code >= 0) return code;
  ApplyOverrides(overrides, "--set", &options);
  options.Check();

  const std::filesystem::path run_dir(run);
  std::error_code ec;
  if (!std::filesystem::is_directory(run_dir, ec)) throw InputError(run, 0, "run folder does not exist");
  const std::filesystem::path map_path = run_dir / "map.bin";
  if (!std::filesystem::exists(map_path, ec))
    throw InputError(map_path.string(), 0, "map file does not exist (write it with `inspectmap track`)");
  const Map map = ReadMap(map_path);
  TrajectoryReadOptions ro;
  ro.format = TrajectoryFormat::kTum;
  const std::filesystem::path traj_path = run_dir / "trajectory.txt";
  if (!std::filesystem::exists(traj_path, ec))
    throw InputError(traj_path.string(), 0, "trajectory file does not exist (write it with `inspectmap track`)");
  const Trajectory odometry = ReadTrajectory(traj_path, ro);
  std::optional<RefineGroundTruth> gt;
  if (!ground_truth.empty()) {
    gt.emplace();
    gt->trajectory = ReadTrajectory(ground_truth);
    // The camera's mounting from the run itself: the first keyframe's camera pose and
    // the body pose at its stamp.
    if (!map.keyframes.empty())
      if (const auto body = odometry.PoseAt(map.keyframes.front().t_ns))
        gt->body_from_cam = body->inverse() * map.keyframes.front().T_world_cam;
  }
  // Keyframe images resolve against the map's image_root and dataset, then the run.
  const std::vector<std::filesystem::path> roots = {run_dir};

  const std::filesystem::path out_dir = out.empty() ? run_dir / "refine" : std::filesystem::path(out);
  AtomicOutputDir dir(out_dir, force);
  PhasedProgress progress("refine", quiet);
  // A visual-wheel run's wheels join the global BA (its data set read again).
  std::optional<slam::SavedRunWheels> wheels;
  if (options.ba_iterations > 0 && options.ba_backend == "ceres") {
    std::string why;
    wheels = slam::LoadSavedRunWheels(run_dir, map, &why);
    if (!wheels && why != "not a visual-wheel run" && !quiet)
      std::fprintf(stderr, "warning: %s: the global BA holds it without its wheels: %s\n", run_dir.string().c_str(),
                   why.c_str());
  }
  RefineResult result = RefineMap(map, options, roots, gt ? &*gt : nullptr, progress.Fn(), std::move(wheels));
  progress.Finish();
  if (result.stats.ba_wanted && options.ba_backend == "colmap") {
    const ColmapBaResult c = ColmapBundleAdjust(&result.map, dir.temp_path() / "colmap", options.ba_iterations);
    if (c.ran) {
      result.stats.ba_backend = "colmap";
      result.stats.ba_seconds_colmap = c.seconds;
      result.stats.error_after_px = MapReprojectionError(result.map);
      result.log.push_back(fmt::format("COLMAP bundle_adjuster: {} images, {} points, {:.2f} s, mean reprojection "
                                       "error {:.3f} -> {:.3f} px",
                                       c.images, c.points, c.seconds, result.stats.error_before_px,
                                       result.stats.error_after_px));
    } else {
      result.log.push_back(c.message);
      std::fprintf(stderr, "%s\n", c.message.c_str());
    }
  }
  const Trajectory refined = CorrectTrajectory(odometry, map, result.map);
  const std::filesystem::path tmp = dir.temp_path();
  WriteTrajectory(tmp / "trajectory.txt", refined, TrajectoryFormat::kTum);
  WriteTrajectory(tmp / "trajectory_odometry.txt", odometry, TrajectoryFormat::kTum);
  Trajectory keyframes;
  for (const MapKeyframe& k : result.map.keyframes) {
    // Keyframe poses as body poses: the refined trajectory at the keyframe's stamp.
    const auto p = refined.PoseAt(k.t_ns);
    if (!p) continue;
    TrajectoryPose pose;
    pose.t_ns = k.t_ns;
    pose.world_from_body = *p;
    keyframes.poses.push_back(pose);
  }
  WriteTrajectory(tmp / "keyframes.txt", keyframes, TrajectoryFormat::kTum);
  Map refined_map = result.map;
  refined_map.metadata["producer"] = "inspectmap refine";
  refined_map.metadata["refined_from"] = std::filesystem::absolute(run_dir).string();
  WriteMap(refined_map, tmp / "map.bin");
  WriteFileAtomic(tmp / "loops.csv", LoopsCsv(result));
  WriteFileAtomic(tmp / "bow_scores.csv", ScoresCsv(result));
  nlohmann::json summary = ReadSummaryFiles(run_dir);
  summary["refine"] = StatsJson(result.stats);
  summary["refine"]["input"] = std::filesystem::absolute(run_dir).string();
  WriteSummaryFiles(tmp, std::move(summary));
  RefineConfigFile config{options};
  WriteFileAtomic(tmp / "config.yaml", OptionsToYaml(config));
  std::string log;
  for (const std::string& l : result.log) log += l + "\n";
  WriteFileAtomic(tmp / "log.txt", log);
  dir.Commit();
  if (!quiet) {
    const RefineStats& s = result.stats;
    const std::string ba = s.ba_backend.empty()
                               ? std::string("no global BA")
                               : fmt::format("global BA ({}) {:.3f} -> {:.3f} px", s.ba_backend, s.error_before_px,
                                             s.error_after_px);
    std::printf("refined %d keyframes: %d loop candidates, %d verified, %d accepted, %d observations fused; %s; "
                "%.1f s in all\n",
                s.keyframes, s.candidates, s.verified, s.accepted, s.fused, ba.c_str(),
                (s.ms_vocabulary + s.ms_bow + s.ms_detect + s.ms_pose_graph + s.ms_ba) / 1000.0 + s.ba_seconds_colmap);
    if (s.accepted == 0) std::printf("no loop found\n");
    std::printf("wrote %s\n", out_dir.string().c_str());
  }
  return kExitOk;
}

int RunVocab(int argc, char** argv) {
  CLI::App app("Train a bag-of-words vocabulary of ORB descriptors (docs/loop.md) for `inspectmap refine --vocabulary`.",
               "inspectmap vocab");
  app.require_subcommand(1);
  CLI::App* train = app.add_subcommand("train", "train a vocabulary tree on images");
  std::vector<std::string> images;
  std::string out;
  int step = 1;
  std::vector<std::string> overrides;
  place::VocabularyOptions options;
  OrbExtractorOptions orb;
  train->add_option("--images", images, "image files or folders of images (PNG, JPEG; sorted by name)")->required();
  train->add_option("--out", out, "vocabulary file to write")->required();
  train->add_option("--step", step, "use every N-th image of each folder")->check(CLI::PositiveNumber);
  train->add_option("--branching", options.branching, "children per node (k)");
  train->add_option("--depth", options.depth, "levels below the root");
  train->add_option("--seed", options.seed, "k-means++ seed");
  train->add_option("--features", orb.num_features, "ORB features per image");
  if (int code = ParseCli(app, argc, argv); code >= 0) return code;
  options.Check();
  orb.Check();
  std::vector<std::filesystem::path> files;
  for (const std::string& s : images) {
    std::error_code ec;
    if (std::filesystem::is_directory(s, ec)) {
      std::vector<std::filesystem::path> in_dir;
      for (const auto& e : std::filesystem::directory_iterator(s)) {
        const std::string ext = e.path().extension().string();
        if (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".pgm") in_dir.push_back(e.path());
      }
      std::sort(in_dir.begin(), in_dir.end());
      for (size_t i = 0; i < in_dir.size(); i += static_cast<size_t>(step)) files.push_back(in_dir[i]);
    } else if (std::filesystem::exists(s, ec)) {
      files.emplace_back(s);
    } else {
      throw InputError(s, 0, "image or folder does not exist");
    }
  }
  if (files.empty()) throw InputError("vocab train: no images found in " + fmt::format("{}", fmt::join(images, ", ")));
  const OrbExtractor extractor(orb);
  std::vector<std::vector<place::Descriptor>> descs;
  for (const auto& f : files) {
    const FeatureSet fs = extractor.Extract(LoadImage(f, ImageLoadMode::kGray));
    descs.push_back(OrbDescriptorRows(fs.descriptors));
  }
  const place::Vocabulary v = place::Vocabulary::Train(descs, options);
  v.Write(out);
  std::printf("vocabulary: %d words (branching %d, depth %d) from %zu images -> %s\n", v.words(), v.branching(),
              v.depth(), files.size(), out.c_str());
  return kExitOk;
}

}  // namespace inspectmap::tools
