// Sparse point tracking: FAST corners on a grid (fast_grid.h), refined to subpixel
// (cv::cornerSubPix), tracked frame to frame with pyramidal Lucas-Kanade
// (cv::calcOpticalFlowPyrLK) and a forward-backward check, with track bookkeeping
// (ids, lengths) and replenishment away from the live tracks. The backward pass starts
// at the previous position and uses fewer levels (as VINS-Mono): a forward result that
// is right converges back within max_fb_error_px, a wrong one is pulled elsewhere. Includes OpenCV
// core: include only from code that already uses OpenCV.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "features/fast_grid.h"
#include "util/options.h"

namespace inspectmap {

struct PointTrackerOptions {
  int max_tracks = 150;  // Live tracks kept; lost ones are replaced [-].
  // Corners for new tracks (min distance, grid, FAST). The fallback threshold is 10,
  // not 7: at 7 dark image regions yield sensor-noise corners, which cost 1 ms to find
  // on a EuRoC frame and track badly.
  FastGridOptions detection{.min_threshold = 10};
  int window_px = 15;             // Lucas-Kanade window side [px] (odd).
  int pyramid_levels = 3;         // Pyramid levels above the image (0 = none) [-].
  int fb_pyramid_levels = 1;      // Levels of the backward pass (starts at the old point) [-].
  int max_iterations = 30;        // Lucas-Kanade iterations per level at most [-].
  double epsilon_px = 0.01;       // Lucas-Kanade stops when an update is below this [px].
  double max_fb_error_px = 0.5;   // Forward-backward: back-tracked point vs start [px].
  bool subpixel = true;           // cv::cornerSubPix on new corners.
  bool subpixel_tracked = false;  // Also cv::cornerSubPix on tracked points.
  int subpixel_window_px = 4;     // Half side of the cornerSubPix window [px].

  void Visit(OptionVisitor& v) {
    v.Field("max_tracks", &max_tracks, "live tracks kept; lost ones are replaced");
    v.Section("detection", &detection);
    v.Field("window_px", &window_px, "Lucas-Kanade window side [px] (odd)");
    v.Field("pyramid_levels", &pyramid_levels, "pyramid levels above the image (0 = none)");
    v.Field("fb_pyramid_levels", &fb_pyramid_levels,
            "pyramid levels of the backward pass, which starts at the previous position");
    v.Field("max_iterations", &max_iterations, "Lucas-Kanade iterations per level at most");
    v.Field("epsilon_px", &epsilon_px, "Lucas-Kanade stops below this update [px]");
    v.Field("max_fb_error_px", &max_fb_error_px,
            "forward-backward check: largest back-tracked error [px]");
    v.Field("subpixel", &subpixel, "cornerSubPix on new corners");
    v.Field("subpixel_tracked", &subpixel_tracked, "also cornerSubPix on tracked points");
    v.Field("subpixel_window_px", &subpixel_window_px, "half side of the cornerSubPix window [px]");
  }
  // Throws InputError naming the first bad option.
  void Check() const;
};

struct PointTrack {
  int64_t id = -1;          // Unique per tracker, increasing in creation order.
  cv::Point2f pt;           // Position in the current frame [px].
  cv::Point2f previous_pt;  // Position in the previous frame (= pt for a new track) [px].
  int length = 1;           // Frames this track was observed in, the current one included.
  int64_t first_frame = 0;  // Index of the frame that created it.
};

// What the last Track() call did.
struct PointTrackerStats {
  int tracked = 0;      // Tracks that survived from the previous frame.
  int lost_klt = 0;     // Lucas-Kanade failed (status 0).
  int lost_fb = 0;      // Failed the forward-backward check.
  int lost_border = 0;  // Left the image (or its border margin).
  int added = 0;        // New tracks from new corners.
};

// Corners for up to `want` new tracks: the FAST grid away from `existing` tracks
// (options.detection), refined by cv::cornerSubPix when options.subpixel. The corner
// search of PointTracker and of the semi-direct tracker (frontend/semi_direct_tracker.h).
std::vector<cv::Point2f> DetectNewCorners(const cv::Mat& gray, const PointTrackerOptions& options, int want,
                                          const std::vector<PointTrack>& existing);

class PointTracker {
 public:
  // Throws InputError if options.Check() fails.
  explicit PointTracker(const PointTrackerOptions& options);

  // Tracks the live tracks into `image` (8-bit grey or BGR), drops the lost ones and
  // tops up to max_tracks with new corners at least detection.min_distance_px away
  // from the survivors. The first frame (or a frame of another size) only detects.
  const std::vector<PointTrack>& Track(const cv::Mat& image);

  // The same with a motion prior: the previous positions mapped by the homography
  // `current_from_previous` (e.g. the rotation-only homography K R K^-1 from a gyro)
  // start the Lucas-Kanade search.
  const std::vector<PointTrack>& Track(const cv::Mat& image,
                                       const cv::Matx33d& current_from_previous);

  const std::vector<PointTrack>& tracks() const { return tracks_; }
  const PointTrackerStats& last_stats() const { return stats_; }
  // Frames processed so far.
  int64_t frames() const { return frame_; }
  const PointTrackerOptions& options() const { return options_; }
  // Drops the tracks with these ids (e.g. outliers of a geometric check); the next
  // Track() replaces them. Unknown ids are ignored. Returns how many were dropped.
  int RemoveTracks(const std::vector<int64_t>& ids);
  // Forgets all tracks (ids keep increasing).
  void Reset();

 private:
  const std::vector<PointTrack>& TrackImpl(const cv::Mat& image, const cv::Matx33d* prior);
  void Replenish(const cv::Mat& gray);

  PointTrackerOptions options_;
  std::vector<PointTrack> tracks_;
  std::vector<cv::Mat> previous_pyramid_;
  std::vector<cv::Mat> spare_pyramid_;
  cv::Size previous_size_;
  PointTrackerStats stats_;
  int64_t frame_ = 0;
  int64_t next_id_ = 0;
};

}  // namespace inspectmap
