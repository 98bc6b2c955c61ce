// Runs the RGB-D system over a data set (a TUM folder, an inspection run with depth,
// or a simulated run) and writes its results. Frames are the colour/depth pairs of
// the TUM association; colour frames without a depth partner, unreadable images and
// lost frames are counted and written to the run's log, never given made-up poses.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "io/dataset.h"
#include "map/map.h"
#include "rgbd/rgbd_options.h"
#include "rgbd/rgbd_tracker.h"

namespace inspectmap {

struct RgbdRunOptions {
  RgbdOptions rgbd;
  int64_t max_frames = 0;  // Process at most this many pairs (0 = all) [-].
  void Visit(OptionVisitor& v) {
    v.Section("rgbd", &rgbd);
    v.Field("max_frames", &max_frames, "process at most this many RGB-D pairs (0 = all)");
  }
  void Check() const;
};

// A span of consecutive frames without a pose.
struct LostSpan {
  int64_t first_index = 0, last_index = 0;
  TimeNs first_t_ns = 0, last_t_ns = 0;
  std::string reason;  // of the first frame
};

struct RgbdRunResult {
  std::vector<RgbdFrameResult> frames;
  // World = the body frame at the first tracked frame (the rig's body_from_camera
  // of camera 0 relates them; TUM: body = camera). Poses are world_from_body.
  std::vector<StampedPose> trajectory;  // every tracked frame
  std::vector<StampedPose> keyframes;
  Map map;
  std::vector<LostSpan> lost_spans;
  std::vector<std::string> log;   // human-readable events, in order
  int64_t pairs = 0;              // RGB-D pairs in the data set
  int64_t colour_without_depth = 0;
  int64_t unreadable = 0;         // pairs whose images could not be loaded
  int64_t tracked = 0, lost = 0, relocalised = 0;
  double wall_s = 0;
};

// Poses as a Trajectory (world_from_body = each pose), e.g. for WriteTrajectory or eval.
Trajectory ToTrajectory(const std::vector<StampedPose>& poses);

// Pairs colour and depth images within `rgbd_max_gap_s` (DatasetOptions, --rgbd-max-gap).
// Throws InputError if the data set has no camera or no depth stream.
RgbdRunResult RunRgbd(const Dataset& dataset, const RgbdRunOptions& options,
                      double rgbd_max_gap_s = DatasetOptions{}.rgbd_max_gap_s,
                      const std::function<void(int64_t done, int64_t total)>& progress = {});

// Writes into `dir` (which must exist): trajectory.txt and keyframes.txt (TUM, body poses),
// map.bin, timing.csv, log.txt, summary.json, config.yaml.
void WriteRgbdRun(const RgbdRunResult& result, const RgbdRunOptions& options,
                  const std::filesystem::path& dir);

}  // namespace inspectmap
