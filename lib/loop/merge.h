// Merging the maps of several runs of one site into one map (issue 19, docs/localise.md):
// every keyframe of each further run localised in the map built so far (bag of words,
// then loop/map_matcher.h's verification), the run's alignment (SE(3), or Sim(3) when a
// monocular map is involved) fitted by RANSAC over the keyframes that localised, the run
// moved into the first run's frame and appended, the points seen by both runs fused, and
// optionally one global BA over the union (slam/local_ba.h).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "geometry/sim3.h"
#include "io/trajectory.h"
#include "loop/map_matcher.h"
#include "map/map.h"
#include "util/options.h"

namespace inspectmap {

struct MergeOptions {
  std::string vocabulary;  // vocab.bin; empty: trained from the first run's keyframes
  place::VocabularyOptions vocabulary_training;
  int direct_index_levels_up = 2;
  LoopVerifyOptions verify;
  int covisibility_min = 15;       // shared points for covisible keyframes [-]
  int max_candidates = 3;          // bag-of-words candidates verified per keyframe [-]
  // Alignment: "auto" (sim3 when either map is monocular, else se3), "se3" or "sim3".
  std::string alignment = "auto";
  int min_agreeing_keyframes = 4;  // localised keyframes that agree with the alignment [-]
  double agree_m = 0.10;           // a keyframe agrees within this distance [m]
  int ransac_iterations = 200;     // [-]
  // Global BA over the union (0: none) [-]. Off by default: it holds reprojection and
  // depth only, without the wheel, stereo-disparity and IMU terms of the runs' own
  // trackers, and bent the maps it was tried on (corridor wheel-RGB-D runs 0.029 ->
  // 0.058 m at 20 iterations, vicon stereo 0.0069 -> 0.010 m at 5; docs/localise.md).
  int ba_iterations = 0;
  int ba_threads = 1;              // [-]
  double max_error_growth = 1.5;   // BA refused if the mean reprojection error grows beyond [x]
  void Visit(OptionVisitor& v) {
    v.Field("vocabulary", &vocabulary, "vocabulary file; empty: trained from the first run's keyframes");
    v.Section("vocabulary_training", &vocabulary_training);
    v.Field("direct_index_levels_up", &direct_index_levels_up, "matching shares a vocabulary node this far above the words");
    v.Section("verify", &verify);
    v.Field("covisibility_min", &covisibility_min, "shared points for covisible keyframes");
    v.Field("max_candidates", &max_candidates, "bag-of-words candidates verified per keyframe");
    v.Field("alignment", &alignment, "auto (sim3 with a monocular map, else se3), se3 or sim3");
    v.Field("min_agreeing_keyframes", &min_agreeing_keyframes, "localised keyframes agreeing with a run's alignment");
    v.Field("agree_m", &agree_m, "a localised keyframe agrees with the alignment within this distance [m]");
    v.Field("ransac_iterations", &ransac_iterations, "alignment RANSAC iterations");
    v.Field("ba_iterations", &ba_iterations, "global BA iterations over the union (0: none)");
    v.Field("ba_threads", &ba_threads, "Ceres threads of the global BA");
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
  double ms_localise = 0, ms_ba = 0;
  std::vector<std::string> log;
};

// Merges `maps` (one camera model, within 1 %) into the first one's frame. `names` label
// the runs; `image_roots[i]` resolve map i's relative image paths. Throws InputError for
// bad options, an empty list, maps of other cameras; a run that cannot be aligned is left
// out (its report says why); RuntimeError when the BA diverges.
MergeResult MergeMaps(const std::vector<Map>& maps, const std::vector<std::string>& names,
                      const std::vector<std::vector<std::filesystem::path>>& image_roots, const MergeOptions& options);

// A trajectory of a run moved into the merged frame by its alignment.
Trajectory MoveTrajectory(const Trajectory& trajectory, const Sim3& map_from_run);
// The same, then corrected with the global BA's keyframe corrections: the run's route
// in the merged map.
Trajectory MergedRoute(const Trajectory& trajectory, const MergeRunReport& run, const Map& merged);

}  // namespace inspectmap
