// Line segment matching and tracking: LBD Hamming distance among the candidates that
// pass geometric gates (direction, overlap, position; after an optional homography
// prediction), ratio test and mutual check; and a frame-to-frame line tracker with ids.
// Includes OpenCV core: include only from code that already uses OpenCV.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "features/line_detector.h"
#include "util/options.h"

namespace inspectmap {

struct LineMatchOptions {
  int max_hamming = 80;            // Largest LBD distance of a match (of 256 bits) [-].
  double ratio = 0.9;              // Best < ratio * second best among the gated (1 = off) [-].
  bool mutual = true;              // Each train line keeps only its best query line.
  double max_angle_deg = 10.0;     // Direction difference (polarity included) [deg].
  double max_distance_px = 40.0;   // Distance of the train midpoint from the query line [px].
  double max_midpoint_px = 120.0;  // Distance between the two midpoints [px].
  double min_overlap = 0.3;        // Overlap along the line / shorter length [0, 1].

  void Visit(OptionVisitor& v) {
    v.Field("max_hamming", &max_hamming, "largest LBD Hamming distance of a match (of 256)");
    v.Field("ratio", &ratio, "best < ratio * second best among the gated candidates (1 = off)");
    v.Field("mutual", &mutual, "each train line keeps only its best query line");
    v.Field("max_angle_deg", &max_angle_deg, "largest direction difference [deg]");
    v.Field("max_distance_px", &max_distance_px,
            "largest distance of the train midpoint from the query line [px]");
    v.Field("max_midpoint_px", &max_midpoint_px, "largest distance between the midpoints [px]");
    v.Field("min_overlap", &min_overlap, "smallest overlap along the line / shorter length");
  }
  // Throws InputError naming the first bad option.
  void Check() const;
};

// Geometric consistency of two segments (query already mapped into the train image).
struct LinePairGeometry {
  double angle_deg = 0;    // Direction difference [deg], in [0, 180].
  double distance_px = 0;  // Train midpoint from the query line [px].
  double midpoint_px = 0;  // Between the midpoints [px].
  double overlap = 0;      // Overlap of the train segment projected on the query / shorter [0, 1].
};
LinePairGeometry CompareLines(const LineSegment& query, const LineSegment& train);

// Maps a segment's end points by a homography (3x3).
LineSegment WarpSegment(const cv::Matx33d& h, const LineSegment& line);

// Matches query lines to train lines. `train_from_query` (optional) predicts where the
// query lines are in the train image before the gates. Both sets need descriptors.
// DMatch.queryIdx / trainIdx index the lines, distance is the Hamming distance.
std::vector<cv::DMatch> MatchLines(const LineFeatureSet& query, const LineFeatureSet& train,
                                   const LineMatchOptions& options,
                                   const cv::Matx33d* train_from_query = nullptr);

struct LineTrackerOptions {
  LineDetectorOptions detection;
  LineMatchOptions matching;
  void Visit(OptionVisitor& v) {
    v.Section("detection", &detection);
    v.Section("matching", &matching);
  }
  void Check() const {
    detection.Check();
    matching.Check();
  }
};

struct LineTrack {
  int64_t id = -1;          // Unique per tracker, increasing in creation order.
  LineSegment line;         // In the current frame.
  int length = 1;           // Frames observed, the current one included.
  int64_t first_frame = 0;  // Index of the frame that created it.
};

// Detects lines in every frame and matches them to the previous frame's: a matched
// line continues its track, the others start new ones. Not thread-safe.
class LineTracker {
 public:
  // Throws InputError if options.Check() fails; detection.describe is forced on.
  explicit LineTracker(const LineTrackerOptions& options);

  // `current_from_previous` (optional): predicted motion of the previous lines.
  const std::vector<LineTrack>& Track(const cv::Mat& image,
                                      const cv::Matx33d* current_from_previous = nullptr);

  const std::vector<LineTrack>& tracks() const { return tracks_; }
  // Tracks continued by the last Track() call.
  int last_matched() const { return last_matched_; }
  int64_t frames() const { return frame_; }
  // The current frame's lines and descriptors (rows as tracks()).
  const LineFeatureSet& features() const { return features_; }

 private:
  LineTrackerOptions options_;
  LineDetector detector_;
  LineFeatureSet features_;
  std::vector<LineTrack> tracks_;
  cv::Size size_;
  int last_matched_ = 0;
  int64_t frame_ = 0;
  int64_t next_id_ = 0;
};

}  // namespace inspectmap
