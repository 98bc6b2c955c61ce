// Features of single images and matches of image pairs for a person to look at:
// detection with a named detector, matching with a named mismatch filter, JSON of
// keypoints / lines / matches and drawings (behind `inspectmap features detect|match`).
// Includes OpenCV core: include only from code that already uses OpenCV.
#pragma once

#include <filesystem>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "features/line_detector.h"
#include "features/line_matching.h"

namespace inspectmap {

struct FeatureDetectOptions {
  // orb (cv::ORB), horb (homogenised ORB), fast (FAST grid), lsd or edlines (lines).
  std::string detector = "horb";
  int max_features = 1000;  // Keypoints (orb, horb, fast) or lines (lsd, edlines) at most [-].
  // Throws InputError naming the first bad option.
  void Check() const;
};

struct ImageFeatures {
  std::string detector;
  cv::Size size;
  std::vector<cv::KeyPoint> keypoints;  // orb, horb, fast
  cv::Mat descriptors;                  // ORB rows (orb, horb); empty for fast
  std::vector<LineSegment> lines;       // lsd, edlines
  cv::Mat line_descriptors;             // LBD rows
  bool HasLines() const { return detector == "lsd" || detector == "edlines"; }
};

// Detects on an 8-bit grey (or BGR) image.
ImageFeatures DetectImageFeatures(const cv::Mat& image, const FeatureDetectOptions& options);

// {"image", "detector", "width", "height", "keypoints": [{x, y, size, angle, response,
// octave}], "lines": [{x0, y0, x1, y1, length, gradient}]} (pixel-centre coordinates).
std::string FeaturesJson(const ImageFeatures& features, const std::string& image_name);

// The image in colour with keypoints (circles of their size, orientation ticks) or
// lines (coloured segments, a dot at p0).
cv::Mat DrawImageFeatures(const cv::Mat& image, const ImageFeatures& features);

struct PairMatchOptions {
  FeatureDetectOptions detection;
  // Mismatch elimination for point matches: none, homography, fundamental, gms.
  // Lines (lsd, edlines) take none only. fast tracks image 1's corners into image 2
  // with KLT (point_tracker.h) before the filter.
  std::string filter = "fundamental";
  void Check() const;
};

struct PairMatches {
  ImageFeatures first, second;
  std::vector<cv::DMatch> matches;  // Before the filter (queryIdx: first, trainIdx: second).
  std::vector<char> kept;           // Per match: survived the filter.
  std::string filter;
  int Kept() const;
};

// Line gates for two arbitrary views (no motion prior): 30 deg, 150 px from the line,
// midpoints 450 px apart, LBD ratio 0.9. The tracker's defaults (10 deg, 40 px) assume
// consecutive frames.
LineMatchOptions WideLineGates();

PairMatches MatchImagePair(const cv::Mat& first, const cv::Mat& second,
                           const PairMatchOptions& options);

// {"first", "second", "detector", "filter", "keypoints1"/"lines1", "keypoints2"/"lines2",
// "matches": [{i, j, distance, kept}], "kept"}.
std::string PairMatchesJson(const PairMatches& m, const std::string& first_name,
                            const std::string& second_name);

// Both images side by side; kept matches green, rejected ones red (lines: matched
// segments in one colour per match in both images).
cv::Mat DrawPairMatches(const cv::Mat& first, const cv::Mat& second, const PairMatches& m);

// Encodes as PNG and writes atomically. Throws RuntimeError on failure.
void WritePng(const std::filesystem::path& path, const cv::Mat& image);

}  // namespace inspectmap
