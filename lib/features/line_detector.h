// Line segments: detection (OpenCV's LSD, cv::createLineSegmentDetector, restored in
// imgproc since 4.5.1; or EDLines / the LSD port of the contrib line_descriptor module),
// polarity and gradient strength measured along each segment, merging of collinear
// fragments, length and gradient filtering, and LBD binary descriptors (contrib
// cv::line_descriptor::BinaryDescriptor::compute, on the half-size image LSD ran on).
// Includes OpenCV core: include only from code that already uses OpenCV.
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "util/options.h"

namespace inspectmap {

// A segment from p0 to p1, oriented by polarity: the image gradient across it points
// to the right of p0 -> p1 (x right, y down), i.e. the brighter side is on the right.
struct LineSegment {
  cv::Point2f p0, p1;  // End points [px].
  float gradient = 0;  // Mean gradient across the segment, sampled along it [grey levels/px].

  float Length() const { return static_cast<float>(cv::norm(p1 - p0)); }
  // Direction of p0 -> p1 [deg], in [0, 360).
  float AngleDeg() const;
  cv::Point2f Mid() const { return 0.5f * (p0 + p1); }
};

struct LineMergeOptions {
  double max_angle_deg = 2.0;    // Direction difference [deg].
  double max_distance_px = 1.5;  // End points of the shorter from the longer's line [px].
  double max_gap_px = 10.0;      // Gap between the two along the line (overlap is fine) [px].
  void Visit(OptionVisitor& v) {
    v.Field("max_angle_deg", &max_angle_deg, "largest direction difference [deg]");
    v.Field("max_distance_px", &max_distance_px,
            "largest distance of the shorter segment's ends from the longer's line [px]");
    v.Field("max_gap_px", &max_gap_px, "largest gap between the fragments along the line [px]");
  }
  void Check() const;
};

struct LineDetectorOptions {
  // "lsd" (cv::createLineSegmentDetector), "edlines" (line_descriptor BinaryDescriptor's
  // EDLines) or "lsd_contrib" (line_descriptor LSDDetector).
  std::string detector = "lsd";
  double lsd_scale = 0.5;  // LSD works on the image resized by this (0, 1] [-].
  bool lsd_refine = true;  // LSD_REFINE_STD (split curved regions) instead of NONE.
  bool merge = true;       // Join collinear fragments (before the length filter).
  LineMergeOptions merging;
  double min_length_px = 20.0;  // Shorter segments are dropped (after merging) [px].
  double min_gradient =
      8.0;               // Weaker mean gradients across a segment are dropped [grey levels/px].
  int max_lines = 150;   // Longest kept at most (0 = all) [-].
  bool describe = true;  // Compute LBD descriptors.
  // LBD on the image subsampled by this as LSD subsamples (Gaussian, then resize); the
  // LSD image itself when equal to lsd_scale (0, 1] [-].
  double describe_scale = 0.5;

  void Visit(OptionVisitor& v) {
    v.Field("detector", &detector, "lsd, edlines or lsd_contrib");
    v.Field("lsd_scale", &lsd_scale, "LSD runs on the image scaled by this (0..1]");
    v.Field("lsd_refine", &lsd_refine, "LSD_REFINE_STD (else LSD_REFINE_NONE)");
    v.Field("merge", &merge, "join collinear fragments");
    v.Section("merging", &merging);
    v.Field("min_length_px", &min_length_px, "drop shorter segments (after merging) [px]");
    v.Field("min_gradient", &min_gradient,
            "drop segments with a weaker mean gradient across them [grey levels/px]");
    v.Field("max_lines", &max_lines, "keep at most this many, the longest (0 = all)");
    v.Field("describe", &describe, "compute LBD descriptors");
    v.Field("describe_scale", &describe_scale,
            "LBD on the image subsampled by this as for LSD (0..1]: bands of 7 px there");
  }
  // Throws InputError naming the first bad option.
  void Check() const;
};

struct LineFeatureSet {
  std::vector<LineSegment> lines;  // Longest first.
  cv::Mat descriptors;             // LBD, CV_8U, 32 bytes a row (empty if not described).
};

// Not thread-safe: OpenCV's detectors and LBD keep state between calls.
class LineDetector {
 public:
  // Throws InputError if options.Check() fails.
  explicit LineDetector(const LineDetectorOptions& options);
  ~LineDetector();
  LineDetector(const LineDetector&) = delete;
  LineDetector& operator=(const LineDetector&) = delete;

  // Detects, merges, filters and describes. `image` is 8-bit grey or BGR; an empty
  // image gives an empty set.
  LineFeatureSet Detect(const cv::Mat& image) const;

  // LBD descriptors of given segments on `gray` (rows in the order of `lines`); the
  // same as Detect's for its lines.
  cv::Mat Describe(const cv::Mat& gray, const std::vector<LineSegment>& lines) const;

  const LineDetectorOptions& options() const { return options_; }

 private:
  struct Impl;
  LineDetectorOptions options_;
  std::unique_ptr<Impl> impl_;
};

// Orients `segment` by polarity (see LineSegment) and sets its mean gradient, sampled
// about once a pixel along it with central differences on `gray`.
void MeasureSegmentGradient(const cv::Mat& gray, LineSegment* segment);

// Joins segments of the same direction that lie on one line with a small gap, longest
// first: the merged segment spans the extreme projections onto the longer one's line.
// Repeats until nothing merges. Keeps the order longest first.
std::vector<LineSegment> MergeCollinearSegments(std::vector<LineSegment> segments,
                                                const LineMergeOptions& options);

}  // namespace inspectmap
