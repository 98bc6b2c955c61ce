// Photometric alignment for the semi-direct front end (seed SDPL-VIO sec. 3.2.3, after
// SVO: Forster, Pizzoli, Scaramuzza, ICRA 2014; written for inspectmap from the paper):
//
//  - AlignSparse: sparse model-based image alignment. The pose cur_from_ref that
//    minimises the intensity differences of small patches around points with known depth
//    in the reference frame, coarse to fine over the image pyramid, inverse-compositional
//    (the reference patches' Jacobians are computed once per level), with an affine
//    brightness model I_cur = gain * I_ref + offset per frame pair, Huber weights on a
//    MAD scale, Gauss-Newton on the 6 pose + 2 brightness parameters.
//  - AlignPatch: feature alignment. One point refined in 2-D against a reference patch
//    that has been warped by the affine map from the reference to the current image,
//    inverse-compositional in (x, y, offset) on one pyramid level.
//
// Images are 8-bit grey pyramids as cv::buildPyramid makes them (a pixel x at level 0 is
// x / 2^l at level l). Includes OpenCV core: include only from code that already uses it.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "geometry/se3.h"
#include "sensors/camera.h"
#include "util/options.h"

namespace inspectmap {

struct SparseAlignmentOptions {
  int max_level = 2;        // coarsest pyramid level aligned (0 = full resolution) [-]
  int min_level = 1;        // finest level aligned [-]
  int patch_size = 4;       // side of the square patch per point [px, at each level]
  int max_iterations = 15;  // Gauss-Newton iterations per level at most [-]
  double huber_k = 1.345;   // Huber threshold in units of the residuals' MAD scale [-]
  double min_scale = 2.0;   // floor of that scale [grey levels]
  bool affine_brightness = true;  // estimate gain and offset (else identity)
  int min_points = 20;            // fewer points with depth: no alignment [-]
  double convergence = 1e-5;      // stop when |update| (pose tangent) is below this [-]

  void Visit(OptionVisitor& v) {
    v.Field("max_level", &max_level, "coarsest pyramid level aligned (0 = full resolution)");
    v.Field("min_level", &min_level, "finest pyramid level aligned");
    v.Field("patch_size", &patch_size, "side of the square patch per point [px]");
    v.Field("max_iterations", &max_iterations, "Gauss-Newton iterations per level at most");
    v.Field("huber_k", &huber_k, "Huber threshold in MAD-scale units");
    v.Field("min_scale", &min_scale, "floor of the residual scale [grey levels]");
    v.Field("affine_brightness", &affine_brightness, "estimate a gain and an offset per frame pair");
    v.Field("min_points", &min_points, "fewer points with depth: no alignment");
    v.Field("convergence", &convergence, "stop below this pose update norm");
  }
  void Check() const;
};

struct SparseAlignmentResult {
  bool ok = false;  // enough points, and the photometric error not raised (beyond 2 %)
  SE3 cur_from_ref;         // the estimate (the initial one when !ok)
  double gain = 1, offset = 0;  // I_cur ~ gain * I_ref + offset
  int iterations = 0;       // over all levels
  int points = 0;           // points with a patch inside both images at the finest level
  double rms_initial = 0;   // robust-free RMS intensity residual at the finest level [grey]
  double rms_final = 0;     //   before and after [grey levels]
  std::string failure;      // why !ok
};

// Aligns `cur` to `ref`. points_in_ref[i] is point i in the reference camera [m] and
// ref_pixels[i] its (distorted) pixel in the reference image at level 0. Both pyramids
// must have at least max_level + 1 levels of the camera's size.
SparseAlignmentResult AlignSparse(const std::vector<cv::Mat>& ref_pyramid,
                                  const std::vector<cv::Mat>& cur_pyramid, const CameraModel& camera,
                                  const std::vector<Eigen::Vector3d>& points_in_ref,
                                  const std::vector<Eigen::Vector2d>& ref_pixels,
                                  const SE3& initial_cur_from_ref, const SparseAlignmentOptions& options);

// A reference patch for AlignPatch: the reference image around the point at one level,
// as floats (copied, so the reference image can be dropped).
struct ReferenceCrop {
  cv::Mat pixels;          // CV_32F, (2 r + 1)^2
  Eigen::Vector2d origin;  // level coordinates of pixels(0, 0)
  Eigen::Vector2d centre;  // the point at this level
};
// The crop of radius `radius` [px] around `pixel_at_level` from `image` (8-bit grey);
// empty pixels if it does not fit inside the image.
ReferenceCrop CropReference(const cv::Mat& image, const Eigen::Vector2d& pixel_at_level, int radius);

struct PatchAlignmentResult {
  bool converged = false;
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  // at the level aligned
  int iterations = 0;
  double rms = 0;  // intensity residual after the offset [grey levels]
};

// Refines `start` (level coordinates in `image`, 8-bit grey) so that the patch of side
// `patch_size` around it matches the reference crop warped by A = d(x_cur)/d(x_ref)
// (2x2, the same at every level). Fails (converged = false) when the warped patch leaves
// the crop, the patch leaves the image or the iterations run out.
PatchAlignmentResult AlignPatch(const cv::Mat& image, const ReferenceCrop& reference,
                                const Eigen::Matrix2d& A, const Eigen::Vector2d& start, int patch_size,
                                int max_iterations, double convergence_px);

}  // namespace inspectmap
