// Line landmarks for Ceres (seed SDPL-VIO's point-line window; PL-VIO's formulation, He
// et al. Sensors 2018, written for inspectmap from the paper, no PL-VIO code):
//
//  - PluckerManifold: a line block of 6 doubles (n, v) in the world (geometry/plucker.h,
//    kept at |n|^2 + |v|^2 = 1) with the 4-DoF orthonormal update
//      U <- U Exp(theta),  W <- W R(phi),   delta = [theta (3); phi (1)].
//  - LineReprojectionResidual: the distances of an observed segment's two endpoints
//    (normalised, undistorted image coordinates) from the projection of the line into
//    the camera, whitened by sqrt_info (e.g. focal_px / pixel_sigma). Blocks:
//      pose [7]  world_from_body (SE3Manifold, lifted Jacobian: pose_manifold.h)
//      line [6]  (n, v) in the world (PluckerManifold; the Jacobian is the true ambient one)
//    With T_cw = (T_wb T_bc)^-1: n_c = R_cw n + t_cw x (R_cw v); the image line is
//    l = n_c (normalised coordinates), r_k = sqrt_info (x_k . l) / |l_xy|.
// Analytic Jacobians (test/optim/line_residual_test.cc checks them numerically).
#pragma once

#include <ceres/manifold.h>
#include <ceres/sized_cost_function.h>

#include <Eigen/Core>

#include "geometry/plucker.h"
#include "geometry/se3.h"

namespace inspectmap {

inline constexpr int kLineSize = 6;         // ambient size of a line block
inline constexpr int kLineTangentSize = 4;  // tangent size of a line block

void LineToParams(const PluckerLine& line, double* x);  // normalised
PluckerLine LineFromParams(const double* x);

class PluckerManifold final : public ceres::Manifold {
 public:
  int AmbientSize() const override { return kLineSize; }
  int TangentSize() const override { return kLineTangentSize; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  bool PlusJacobian(const double* x, double* jacobian) const override;  // 6x4 row-major
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  bool MinusJacobian(const double* x, double* jacobian) const override;  // 4x6 row-major
};

class LineReprojectionResidual final : public ceres::SizedCostFunction<2, 7, 6> {
 public:
  // `start`, `end`: the observed segment's endpoints in normalised image coordinates.
  LineReprojectionResidual(const Eigen::Vector2d& start, const Eigen::Vector2d& end,
                           const SE3& body_from_camera, double sqrt_info);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  Eigen::Vector3d s_, e_;
  Eigen::Matrix3d R_cb_;
  Eigen::Vector3d t_cb_;
  double sqrt_info_;
};

// Two-view (or more) line triangulation: the planes through each camera centre and its
// observed segment, intersected pairwise with the widest angle.
struct LineTriangulationOptions {
  double min_plane_angle_deg = 3.0;  // planes closer than this are degenerate (the line
                                     // lies near the epipolar plane) [deg]
  double max_distance_m = 30.0;      // farther from the first camera: rejected [m]
  double min_distance_m = 0.1;       // nearer: rejected [m]
};
enum class LineTriangulationStatus { kOk, kTooFewViews, kDegenerate, kTooFar, kTooNear };
const char* ToString(LineTriangulationStatus status);

struct LineObservationView {
  SE3 world_from_camera;
  Eigen::Vector2d start, end;  // normalised image coordinates
};
LineTriangulationStatus TriangulateLine(const std::vector<LineObservationView>& views,
                                        const LineTriangulationOptions& options, PluckerLine* line);

// The 3-D endpoints of a line for display: the observed segment's endpoints of `view`
// back-projected onto the line (closest points between the rays and the line).
std::pair<Eigen::Vector3d, Eigen::Vector3d> LineEndpoints(const PluckerLine& line, const LineObservationView& view);

}  // namespace inspectmap
