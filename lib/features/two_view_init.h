// Two-view initialisation: homography and fundamental in parallel, model selection by
// score, as ORB-SLAM (Mur-Artal et al. 2015, sec. IV), written for inspectmap.
//
// The monocular map starts from two frames with matched features. Both a homography
// (planar scene or little parallax) and a fundamental matrix (general scene) are fitted
// by RANSAC on the same 8-match sets (fixed seed) and every hypothesis is scored the
// ORB-SLAM way: for each match and both transfer directions rho(d^2) = Gamma -
// d^2 / sigma^2 if d^2 / sigma^2 < T_M, else 0 (Gamma = 5.99, T_H = 5.99, T_F = 3.84;
// d the symmetric transfer error for H, the point-to-epipolar-line distance for F).
// The homography is chosen when R_H = S_H / (S_H + S_F) > homography_ratio. The
// relative pose then comes from the 8 Faugeras solutions of the homography or the 4
// of the essential matrix E = K^T F K; each is checked by triangulating the inliers
// (positive depth, reprojection error below 4 sigma^2 in both images), and the best is
// accepted only when it is clearly better than the others, enough points triangulate
// and their median parallax is large enough.
//
// Beyond ORB-SLAM (refine_pose, on by default): the chosen pose is refined by
// Levenberg-Marquardt, a fundamental-matrix pose on the Sampson distances (5 DOF), a
// homography pose on the symmetric transfer errors of R + t n^T / d (8 DOF), with the
// matches re-selected around the estimate. The linear 8-point / DLT estimates leave a
// 0.3 m baseline at 2-8 m depth some 0.3 deg off in rotation, and with parallax of a
// few degrees that is a 10 % depth error. The acceptance checks run on the chosen
// model's inliers; the returned points are all matches that triangulate well with the
// final pose.
//
// Selection margin: with pixel noise as large as sigma_px, a plane scores R_H ~= 0.41
// (ORB-SLAM's scores are built for sigma_px above the real noise); at 0.7 px noise per
// coordinate and sigma_px = 1 it scores ~0.45, a general 3-D scene ~0.1.
//
// Pixels are undistorted first: Unproject() gives the normalised ray and fx, fy, cx, cy
// of the camera turn it into an ideal pinhole pixel, in which all errors are measured.
// Includes OpenCV core (for the cv::Point2f overload): include only from code that
// already uses OpenCV.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "geometry/se3.h"
#include "sensors/camera.h"
#include "util/options.h"

namespace inspectmap {

struct TwoViewInitOptions {
  double sigma_px = 1.0;           // Feature position noise, both images [px].
  int ransac_iterations = 200;     // 8-match sets, shared by H and F [-].
  int seed = 0;                    // Seed of the set sampler (mt19937) [-].
  bool refine = true;              // Re-fit each model on its inliers (kept if it scores higher).
  bool parallel = true;            // Fit H and F on two threads (same result either way).
  bool refine_pose = true;         // LM-refine the chosen pose (Sampson for F, transfer for H).
  double homography_ratio = 0.40;  // Choose H if S_H / (S_H + S_F) > this [-].
  double min_parallax_deg = 1.0;   // Parallax (of rank parallax_rank) of the good points at least [deg].
  // Which parallax is compared: the parallax_rank-th largest of the good points
  // (ORB-SLAM: 50, which accepts forward motion, whose far points have none), or the
  // median (0).
  int parallax_rank = 50;
  int min_triangulated = 50;       // Good points of the chosen pose at least [-].
  double min_triangulated_ratio = 0.9;   // F only: good points >= this * F inliers [-].
  double min_point_parallax_deg = 0.36;  // A good point below this parallax is not kept [deg].
  double ambiguity_ratio_f = 0.7;        // F: another candidate above this * best -> fail [-].
  double ambiguity_ratio_h = 0.75;       // H: second best at or above this * best -> fail [-].
  void Visit(OptionVisitor& v) {
    v.Field("sigma_px", &sigma_px, "feature position noise in both images [px]");
    v.Field("ransac_iterations", &ransac_iterations, "RANSAC 8-match sets shared by H and F");
    v.Field("seed", &seed, "seed of the RANSAC set sampler");
    v.Field("refine", &refine, "re-fit each model on its inliers, kept if it scores higher");
    v.Field("parallel", &parallel, "fit the homography and the fundamental on two threads");
    v.Field("refine_pose", &refine_pose,
            "refine the chosen pose (Sampson distance for F, transfer error for H)");
    v.Field("homography_ratio", &homography_ratio, "choose H if S_H / (S_H + S_F) > this");
    v.Field("min_parallax_deg", &min_parallax_deg,
            "parallax of rank parallax_rank of the good points at least [deg]");
    v.Field("parallax_rank", &parallax_rank,
            "compare the parallax_rank-th largest parallax (ORB-SLAM 50; 0 = the median)");
    v.Field("min_triangulated", &min_triangulated, "good triangulated points at least");
    v.Field("min_triangulated_ratio", &min_triangulated_ratio,
            "fundamental: good points at least this share of its inliers");
    v.Field("min_point_parallax_deg", &min_point_parallax_deg,
            "a good point with less parallax is not kept as triangulated [deg]");
    v.Field("ambiguity_ratio_f", &ambiguity_ratio_f,
            "fundamental: fail if another pose has more than this share of the best's points");
    v.Field("ambiguity_ratio_h", &ambiguity_ratio_h,
            "homography: fail unless the second pose has less than this share of the best's");
  }
  void Check() const;
};

struct TwoViewInitResult {
  bool ok = false;
  std::string model;    // "homography" or "fundamental" (the selected one; "" if none).
  std::string failure;  // Why ok is false, e.g. "low parallax 0.4 deg (...)"; "" when ok.
  double score_h = 0;   // S_H of the best homography [-].
  double score_f = 0;   // S_F of the best fundamental matrix [-].
  double ratio_h = 0;   // S_H / (S_H + S_F) [-] (0 when both are 0).
  // The pose of frame 2 relative to frame 1, |t| = 1 (identity when !ok).
  SE3 cam2_from_cam1;
  // Per input match: the point in frame 1 with the baseline as unit, finite where it
  // triangulated in front of both cameras and reprojects within 2 sigma_px in both
  // images for the final pose, NaN elsewhere (all NaN when !ok).
  std::vector<Eigen::Vector3d> points_cam1;
  // Per input match: 1 if points_cam1 is finite and its parallax is at least
  // min_point_parallax_deg (a map point to keep); all 0 when !ok.
  std::vector<char> triangulated;
  int num_triangulated = 0;  // Number of 1s in `triangulated`.
  int inliers = 0;           // Inliers of the selected model (its RANSAC gate).
  // The parallax of rank parallax_rank (or the median) of the chosen pose's good points
  // among those inliers [deg] (also set on a parallax or support failure).
  double parallax_deg = 0;
};

// Initialises from matches pixels1[i] <-> pixels2[i] (raw, possibly distorted pixels
// of `camera` in frames 1 and 2). Never throws for a degenerate scene (ok = false with
// `failure`); throws InputError for different list lengths or bad options.
TwoViewInitResult InitializeTwoView(const CameraModel& camera,
                                    const std::vector<Eigen::Vector2d>& pixels1,
                                    const std::vector<Eigen::Vector2d>& pixels2,
                                    const TwoViewInitOptions& options = {});
TwoViewInitResult InitializeTwoView(const CameraModel& camera,
                                    const std::vector<cv::Point2f>& pixels1,
                                    const std::vector<cv::Point2f>& pixels2,
                                    const TwoViewInitOptions& options = {});

// The ORB-SLAM score of a model on matches x1[i] <-> x2[i] in ideal pinhole pixels.
struct TwoViewModelScore {
  double score = 0;          // S_M [-].
  int inliers = 0;           // Matches within the bound in both directions.
  std::vector<char> inlier;  // Per match.
};
// Homography x2 ~ H x1: symmetric transfer error, T_H = 5.99.
TwoViewModelScore ScoreHomography(const Eigen::Matrix3d& H, const std::vector<Eigen::Vector2d>& x1,
                                  const std::vector<Eigen::Vector2d>& x2, double sigma_px);
// Fundamental x2^T F x1 = 0: distance to the epipolar line in each image, T_F = 3.84.
TwoViewModelScore ScoreFundamental(const Eigen::Matrix3d& F, const std::vector<Eigen::Vector2d>& x1,
                                   const std::vector<Eigen::Vector2d>& x2, double sigma_px);

}  // namespace inspectmap
