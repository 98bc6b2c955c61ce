// Merging the maps of several runs of one site into one map (issue 19, docs/localise.md):
// every keyframe of each further run localised in the map built so far (bag of words,
// then loop/map_matcher.h's verification), the run's alignment (SE(3), or Sim(3) when a
// monocular map is involved) fitted by RANSAC over the keyframes that localised, the run
// moved into the first run's frame and appended, the points seen by both runs fused, and
// optionally one global BA over the union (slam/local_ba.h).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "geometry/sim3.h"
#include "io/trajectory.h"
#include "loop/map_matcher.h"
#include "map/map.h"
#include "slam/saved_run_wheels.h"
#include "util/options.h"

namespace inspectmap {

struct MergeOptions {
  std::string vocabulary;  // vocab.bin; empty: trained from the first run's keyframes
  place::VocabularyOptions vocabulary_training;
  int direct_index_levels_up = 2;
  LoopVerifyOptions verify;
  int covisibility_min = 15;       // shared points for covisible keyframes [-]
  int max_candidates = 3;          // bag-of-words candidates verified per keyframe [-]
  // Alignment: "auto" (sim3 when either map is monocular, else se3), "se3", "sim3" or
  // "none": the runs are in the first one's frame already (e.g. `inspectmap localise`'s
  // extension/ of the areas the map lacks), merged as they are, fused where they overlap.
  std::string alignment = "auto";
  int min_agreeing_keyframes = 4;  // localised keyframes that agree with the alignment [-]
  double agree_m = 0.10;           // a keyframe agrees within this distance [m]
  int ransac_iterations = 200;     // [-]
  // Global BA over the union (0: none) [-], the first run's keyframes held
  // (ba_hold_reference), each run with its own wheel factors (visual-wheel runs whose data
  // set can be read again) or odometry priors. It registers the runs to each other: the
  // revisits' merged routes against their localisation in the map (`inspectmap
  // localise`), corridor wheel-RGB-D 31.8 -> 5.8 mm, vicon stereo 27.0 -> 11.8 mm, desk
  // RGB-D 0.9 -> 1.4 mm (docs/localise.md). With every keyframe free (only the first
  // held) it bends a long corridor even with the wheel factors (0.022 -> 0.10 m).
  int ba_iterations = 20;
  int ba_threads = 1;              // [-]
  // Hold the first run's keyframes in the BA (the reference map's frame and shape; the
  // other runs and the points move). false: only its first keyframe is held.
  bool ba_hold_reference = true;
  // Odometry priors of the global BA: each keyframe of a run without a relative-pose
  // constraint of its own (the RGB-D dense term) gets one to the run's previous
  // keyframe, measured by the run's own (tracked) relative pose, so that the BA holds
  // what the run's wheel, stereo or IMU terms held and the fused points move the runs
  // against each other. Standard deviation of a keyframe step: odometry_sigma_m +
  // odometry_sigma_ratio x its length, and odometry_sigma_deg; odometry_sigma_m <= 0: none.
  double odometry_sigma_m = 0.01;      // [m]
  double odometry_sigma_ratio = 0.02;  // [-]
  double odometry_sigma_deg = 0.5;     // [deg]
  double max_error_growth = 1.5;   // BA refused if the mean reprojection error grows beyond [x]
  void Visit(OptionVisitor& v) {
    v.Field("vocabulary", &vocabulary, "vocabulary file; empty: trained from the first run's keyframes");
    v.Section("vocabulary_training", &vocabulary_training);
    v.Field("direct_index_levels_up", &direct_index_levels_up, "matching shares a vocabulary node this far above the words");
    v.Section("verify", &verify);
    v.Field("covisibility_min", &covisibility_min, "shared points for covisible keyframes");
    v.Field("max_candidates", &max_candidates, "bag-of-words candidates verified per keyframe");
    v.Field("alignment", &alignment,
            "auto (sim3 with a monocular map, else se3), se3, sim3 or none (runs in the first's frame already)");
    v.Field("min_agreeing_keyframes", &min_agreeing_keyframes, "localised keyframes agreeing with a run's alignment");
    v.Field("agree_m", &agree_m, "a localised keyframe agrees with the alignment within this distance [m]");
    v.Field("ransac_iterations", &ransac_iterations, "alignment RANSAC iterations");
    v.Field("ba_iterations", &ba_iterations, "global BA iterations over the union (0: none)");
    v.Field("ba_threads", &ba_threads, "Ceres threads of the global BA");
    v.Field("ba_hold_reference", &ba_hold_reference,
            "hold the first run's keyframes in the BA (false: only its first keyframe)");
    v.Field("odometry_sigma_m", &odometry_sigma_m,
            "global BA: a keyframe step's odometry prior, translation sigma [m] (<= 0: no priors)");
    v.Field("odometry_sigma_ratio", &odometry_sigma_ratio, "... plus this x the step's length [-]");
    v.Field("odometry_sigma_deg", &odometry_sigma_deg, "... and its rotation sigma [deg]");
    v.Field("max_error_growth", &max_error_growth, "BA refused if the mean reprojection error grows by more");
  }
  void Check() const;
};

struct MergeRunReport {
  std::string name;
  int keyframes = 0;
  int localised = 0;   // keyframes localised in the map built so far
  int agreeing = 0;    // of those, agreeing with the alignment
  bool merged = false;
  std::string reason;  // why not merged
  Sim3 map_from_run;   // the run's world into the merged map's (the first run's) world
  int64_t keyframe_id_offset = 0, point_id_offset = 0;
  int fused = 0;       // its points fused with the map's
  // Its keyframes (id, stamp, pose) in the merged frame before the global BA: with the
  // merged map, CorrectTrajectory (loop/refine.h) moves the run's route with the BA.
  Map moved;
};

struct MergeResult {
  Map map;
  std::vector<MergeRunReport> runs;  // one per input, the first the reference
  double error_before_px = 0, error_after_px = 0;
  int ba_observations = 0, ba_removed = 0;
  int odometry_priors = 0;  // keyframe steps held by an odometry prior in the BA
  int wheel_factors = 0;    // ... by a wheel factor
  double ms_localise = 0, ms_ba = 0;
  std::vector<std::string> log;
};

// Merges `maps` (one camera model, within 1 %) into the first one's frame. `names` label
// the runs; `image_roots[i]` resolve map i's relative image paths. Throws InputError for
// bad options, an empty list, maps of other cameras; a run that cannot be aligned is left
// out (its report says why); RuntimeError when the BA diverges. `wheels[i]` (empty, or
// one per map): map i's wheels (slam/saved_run_wheels.h), whose factors join the BA (the
// first map's are not used while ba_hold_reference holds it).
MergeResult MergeMaps(const std::vector<Map>& maps, const std::vector<std::string>& names,
                      const std::vector<std::vector<std::filesystem::path>>& image_roots, const MergeOptions& options,
                      std::vector<std::optional<slam::SavedRunWheels>> wheels = {});

// A trajectory of a run moved into the merged frame by its alignment.
Trajectory MoveTrajectory(const Trajectory& trajectory, const Sim3& map_from_run);
// The same, then corrected with the global BA's keyframe corrections: the run's route
// in the merged map.
Trajectory MergedRoute(const Trajectory& trajectory, const MergeRunReport& run, const Map& merged);

}  // namespace inspectmap
