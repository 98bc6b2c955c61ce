// Local bundle adjustment of the keyframe map around a new keyframe (ORB-SLAM's local
// BA): the keyframe and its best covisible keyframes are optimised with every
// landmark they observe; the other keyframes observing those landmarks are held fixed
// (as is the first keyframe, the gauge). Ceres, Huber loss, Schur complement
// (landmarks eliminated first). After a first solve, observations whose error is
// beyond the 95% chi-square bound (or behind the camera) are removed and the problem
// is solved again without them; landmarks left without observations are deleted.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "slam/observation.h"
#include "slam/slam_options.h"
#include "slam/working_map.h"

namespace inspectmap::slam {

struct LocalBaStats {
  int keyframes = 0, fixed_keyframes = 0, landmarks = 0, observations = 0;
  int removed_observations = 0;
  double initial_cost = 0, final_cost = 0;
};

// Every keyframe and landmark, the first keyframe fixed (the gauge; a monocular map's
// scale stays free, as ORB-SLAM's global BA), with the same outlier rule.
LocalBaStats GlobalBundleAdjust(const ObservationModel& model, const SlamOptions& options, int iterations,
                                WorkingMap* map);

LocalBaStats LocalBundleAdjust(const ObservationModel& model, const SlamOptions& options,
                               int64_t keyframe_id, WorkingMap* map);

}  // namespace inspectmap::slam
