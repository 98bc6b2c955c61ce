// Options of the trajectory evaluation (`inspectmap eval`, `inspectmap compare`).
//
// Every field has a default, a unit and a YAML key (Visit); Check() throws InputError
// naming the bad option. The metric definitions and the reference tools they match
// are in docs/evaluation.md.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "geometry/se3.h"
#include "util/options.h"

namespace inspectmap {

// How the estimate is aligned to the reference before the errors are computed.
enum class AlignMode {
  kNone,    // errors in the frames as given
  kSE3,     // rotation + translation (Horn 1987 / Umeyama 1991 without scale)
  kSim3,    // rotation + translation + scale (Umeyama 1991; monocular estimates)
  kPosYaw,  // translation + yaw about the world z axis (4-DoF; VIO, gravity aligned)
  kOrigin,  // the first matched poses made equal (evo --align_origin): no fit, drift counts in full
  kFixed,   // a given ref_from_est (EvalOptions::fixed_alignment), e.g. the mapping run's
};
// "none", "se3", "sim3", "posyaw", "origin", "fixed".
std::string ToString(AlignMode mode);
// Inverse of ToString (case-insensitive; "4dof" also means posyaw). Throws InputError.
AlignMode AlignModeFromString(std::string_view name);

// What an RPE delta counts.
enum class DeltaUnit { kFrames, kSeconds, kMetres };
// "frames", "seconds", "metres".
std::string ToString(DeltaUnit unit);
// Inverse of ToString; also "f", "s", "m", "meters". Throws InputError.
DeltaUnit DeltaUnitFromString(std::string_view name);

struct EvalOptions {
  // --- association (as TUM associate.py) -----------------------------------------
  // Largest |t_ref - (t_est + offset)| of an associated pair [s] (strictly less).
  double max_diff_s = 0.02;
  // Added to every estimate stamp before association [s].
  double offset_s = 0.0;
  // Interpolate the reference at the estimate's stamps instead of picking the
  // nearest reference stamp (slerp + linear translation).
  bool interpolate_ref = false;
  // Largest gap between the two reference poses an interpolated pose lies between [s].
  double max_interp_gap_s = 0.5;

  // --- alignment ------------------------------------------------------------------
  std::string align = "se3";  // none | se3 | sim3 | posyaw | origin | fixed
  // align "fixed": ref_from_est "tx ty tz qx qy qz qw [scale]" applied instead of a fit
  // [m, unit quaternion, -] (a run localised in a saved map is evaluated with the
  // alignment found for the mapping run: AlignmentFromFile).
  std::vector<double> fixed_alignment;
  // Fit the alignment on the first N matched poses only (0 = all).
  int align_first_n = 0;
  // Fit the alignment on the matched poses of the first T seconds only (0 = all) [s].
  double align_first_s = 0.0;
  // Fixed hand-eye transform body_from_camera "tx ty tz qx qy qz qw" [m, unit
  // quaternion]: the estimate is a camera trajectory world_from_camera and is turned
  // into world_from_body = world_from_camera * camera_from_body before anything else.
  // Empty = none.
  std::vector<double> est_body_from_cam;

  // --- relative pose error ---------------------------------------------------------
  std::vector<double> rpe_deltas = {1.0};  // in rpe_unit
  std::string rpe_unit = "frames";         // frames | seconds | metres
  // "all": a pair starts at every matched pose (evo --all_pairs, TUM --fixed_delta);
  // "consecutive": non-overlapping pairs 0->d, d->2d, ... (evo's default).
  std::string rpe_pairs = "all";

  // --- KITTI drift -----------------------------------------------------------------
  // Segment lengths along the reference path [m] (KITTI devkit: 100..800).
  std::vector<double> drift_lengths_m = {100, 200, 300, 400, 500, 600, 700, 800};
  // A segment starts at every n-th matched pose (KITTI devkit: 10).
  int drift_step_frames = 10;

  // --- completeness and warnings ---------------------------------------------------
  // Consecutive matched estimate stamps further apart than this leave a gap that does
  // not count as covered [s].
  double completeness_max_gap_s = 1.0;
  // Warn when less than this share of the estimate's time span overlaps the
  // reference's [0..1].
  double min_overlap_warn = 0.5;
  // Warn when the aligned positions' second principal extent is below this share
  // of the first (nearly collinear path: rotation about it unconstrained) [0..1].
  double collinear_warn_ratio = 0.1;

  void Visit(OptionVisitor& v);
  // Throws InputError("option '<name>' ...") for the first bad field.
  void Check() const;

  AlignMode align_mode() const { return AlignModeFromString(align); }
  DeltaUnit rpe_delta_unit() const { return DeltaUnitFromString(rpe_unit); }
  // est_body_from_cam as a transform (identity when empty).
  SE3 BodyFromCamera() const;
};

// Parses a transform argument: "tx ty tz qx qy qz qw" (spaces and/or commas), or the
// name of a file holding those 7 numbers, 12 numbers (3x4 row-major [R | t]) or 16
// numbers (4x4 row-major). Returns the 7-number form. Throws InputError.
std::vector<double> ParseTransformArgument(const std::string& text_or_file);

// The alignment for align "fixed" from a file: an earlier evaluation's metrics.json
// (`inspectmap eval --out`: its alignment, with the scale) or a transform file as
// ParseTransformArgument reads. Returns "tx ty tz qx qy qz qw scale". Throws InputError.
std::vector<double> AlignmentFromFile(const std::string& path);

}  // namespace inspectmap
