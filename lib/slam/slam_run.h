// Runs the keyframe SLAM core over a data set and writes its run folder, for one of
// three systems:
//   rgbd   - the colour/depth pairs of the TUM association (a TUM folder, an inspection
//            run with depth0/, a simulated run);
//   stereo - cam0/cam1 pairs by stamp (within slam.stereo.max_gap_s), rectified with
//            sensors/rectification.h (EuRoC, KITTI with image_1/, inspection runs);
//   mono   - cam0 alone (KITTI, EuRoC, any camera); the scale is the initial one
//            (median depth 1 in the first keyframe): evaluate with --align sim3.
// "auto" picks rgbd with a depth stream, else stereo with two cameras, else mono.
// Frames without a partner, unreadable images and lost frames are counted and written to
// the run's log, never given made-up poses.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "io/dataset.h"
#include "map/map.h"
#include "rgbd/rgbd_options.h"
#include "slam/keyframe_tracker.h"

namespace inspectmap {

struct SlamRunOptions {
  // rgbd | stereo | mono | auto (by the data set's streams); wheel-rgbd | wheel-stereo |
  // wheel-mono: the visual-wheel system (seed 3) on that camera, with wheel0/.
  std::string system = "auto";
  SlamOptions slam;             // start from DefaultSlamOptions(system)
  int64_t max_frames = 0;       // Process at most this many frames (0 = all) [-].
  void Visit(OptionVisitor& v) {
    v.Field("system", &system,
            "rgbd, stereo, mono or auto (by the data set's streams); wheel-rgbd, wheel-stereo, wheel-mono");
    v.Section("slam", &slam);
    v.Field("max_frames", &max_frames, "process at most this many frames (0 = all)");
  }
  void Check() const;
  // A system's run options: `system` with that system's tracker defaults
  // (DefaultSlamOptions). SlamRunOptions{} is "auto" with the RGB-D defaults.
  static SlamRunOptions ForSystem(DepthSource source, bool wheels = false) {
    SlamRunOptions o;
    o.system = (wheels ? "wheel-" : "") + ToString(source);
    o.slam = DefaultSlamOptions(source, wheels);
    return o;
  }
};

// True for the visual-wheel systems ("wheel-rgbd", "wheel-stereo", "wheel-mono").
bool IsWheelSystem(const std::string& system);

// The tracker defaults of the system a map's metadata names ("rgbd", "stereo", "mono",
// "wheel-*"; anything else, e.g. "vio" or "", the monocular ones): a later BA weighs
// the map's observations as the tracker did.
SlamOptions SlamOptionsOfSystem(const std::string& system);

// The camera system `requested` ("auto", "rgbd", "stereo", "mono"; a "wheel-" prefix is
// ignored here) resolves to for `dataset`:
// auto -> rgbd with a depth stream, else stereo with two calibrated cameras whose
// second stream has images, else mono. Throws InputError when the data set cannot
// feed the requested system (no depth stream for rgbd, one camera for stereo).
DepthSource ResolveSystem(const Dataset& dataset, const std::string& requested);

// A span of consecutive frames without a pose.
struct LostSpan {
  int64_t first_index = 0, last_index = 0;
  TimeNs first_t_ns = 0, last_t_ns = 0;
  std::string reason;  // of the first frame
};

struct SlamRunResult {
  DepthSource system = DepthSource::kDepthImage;
  bool wheels = false;  // the visual-wheel system (wheel-*)
  std::string system_name;  // as written: rgbd, stereo, mono, wheel-rgbd, ...
  WheelReport wheel;        // wheels only
  WheelCalibration wheel_nominal;
  std::vector<FrameResult> frames;
  // World = the body frame at the first tracked frame (the rig's body_from_camera
  // of camera 0 relates them; TUM: body = camera). Poses are world_from_body.
  std::vector<StampedPose> trajectory;  // every tracked frame
  std::vector<StampedPose> keyframes;
  Map map;
  std::vector<LostSpan> lost_spans;
  std::vector<std::string> log;   // human-readable events, in order
  int64_t pairs = 0;              // frames to track: RGB-D or stereo pairs, mono images
  int64_t colour_without_depth = 0;  // rgbd: colour images without a depth partner
  int64_t unpaired = 0;           // stereo: left or right images without a partner
  double baseline_m = 0;          // stereo: rectified baseline [m]
  int64_t unreadable = 0;         // pairs whose images could not be loaded
  int64_t tracked = 0, lost = 0, relocalised = 0;
  int64_t loops = 0;  // loops closed (slam.loop)
  double wall_s = 0;
};

// Poses as a Trajectory (world_from_body = each pose), e.g. for WriteTrajectory or eval.
Trajectory ToTrajectory(const std::vector<StampedPose>& poses);

// RGB-D pairs colour and depth images within `rgbd_max_gap_s` (DatasetOptions,
// --rgbd-max-gap). options.system must be resolved (not "auto": see ResolveSystem) or
// is resolved here. Throws InputError if the data set has no camera, no depth stream
// (rgbd), no second camera or a calibration that cannot be rectified (stereo), or no
// frames; a monocular run that never initialises returns with tracked == 0.

SlamRunResult RunSlam(const Dataset& dataset, const SlamRunOptions& options,
                      double rgbd_max_gap_s = DatasetOptions{}.rgbd_max_gap_s,
                      const std::function<void(int64_t done, int64_t total)>& progress = {});

// Writes into `dir` (which must exist): trajectory.txt and keyframes.txt (TUM, body poses),
// map.bin, timing.csv, log.txt, summary.json, config.yaml, manifest.json.
void WriteSlamRun(const SlamRunResult& result, const SlamRunOptions& options,
                  const std::filesystem::path& dir);

}  // namespace inspectmap
