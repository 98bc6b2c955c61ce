#include "optim/line_residual.h"

#include <Eigen/Geometry>
#include <cmath>

#include "geometry/so3.h"

namespace inspectmap {

void LineToParams(const PluckerLine& line, double* x) {
  const PluckerLine l = line.Normalised();
  Eigen::Map<Eigen::Vector3d> n(x), v(x + 3);
  n = l.n;
  v = l.v;
}

PluckerLine LineFromParams(const double* x) {
  return {Eigen::Map<const Eigen::Vector3d>(x), Eigen::Map<const Eigen::Vector3d>(x + 3)};
}

bool PluckerManifold::Plus(const double* x, const double* delta, double* x_plus_delta) const {
  const OrthonormalLine o = OrthonormalLine::From(LineFromParams(x));
  OrthonormalLine p;
  p.U = o.U * SO3::Exp(Eigen::Vector3d(delta[0], delta[1], delta[2])).matrix();
  const double c = std::cos(delta[3]), s = std::sin(delta[3]);
  p.w1 = o.w1 * c - o.w2 * s;
  p.w2 = o.w2 * c + o.w1 * s;
  LineToParams(p.ToPlucker(), x_plus_delta);
  return true;
}

namespace {
// d Plus(x, delta) / d delta at delta = 0 (6x4), columns theta1..3, phi.
Eigen::Matrix<double, 6, 4> PlusJacobianAt(const OrthonormalLine& o) {
  const Eigen::Vector3d u1 = o.U.col(0), u2 = o.U.col(1), u3 = o.U.col(2);
  Eigen::Matrix<double, 6, 4> J;
  J.block<3, 1>(0, 0).setZero();
  J.block<3, 1>(0, 1) = -o.w1 * u3;
  J.block<3, 1>(0, 2) = o.w1 * u2;
  J.block<3, 1>(0, 3) = -o.w2 * u1;
  J.block<3, 1>(3, 0) = o.w2 * u3;
  J.block<3, 1>(3, 1).setZero();
  J.block<3, 1>(3, 2) = -o.w2 * u1;
  J.block<3, 1>(3, 3) = o.w1 * u2;
  return J;
}
}  // namespace

bool PluckerManifold::PlusJacobian(const double* x, double* jacobian) const {
  Eigen::Map<Eigen::Matrix<double, 6, 4, Eigen::RowMajor>> J(jacobian);
  J = PlusJacobianAt(OrthonormalLine::From(LineFromParams(x)));
  return true;
}

bool PluckerManifold::Minus(const double* y, const double* x, double* y_minus_x) const {
  const OrthonormalLine ox = OrthonormalLine::From(LineFromParams(x));
  const OrthonormalLine oy = OrthonormalLine::From(LineFromParams(y));
  const Eigen::Vector3d theta = SO3(Eigen::Matrix3d(ox.U.transpose() * oy.U)).Log();
  y_minus_x[0] = theta.x(), y_minus_x[1] = theta.y(), y_minus_x[2] = theta.z();
  y_minus_x[3] = std::atan2(ox.w1 * oy.w2 - ox.w2 * oy.w1, ox.w1 * oy.w1 + ox.w2 * oy.w2);
  return true;
}

bool PluckerManifold::MinusJacobian(const double* x, double* jacobian) const {
  // The columns of the plus Jacobian are orthogonal with norms (w2, w1, 1, 1): its
  // pseudo-inverse is diag(1 / norm^2) J^T (a zero column, a line through the origin,
  // gives a zero row).
  const OrthonormalLine o = OrthonormalLine::From(LineFromParams(x));
  const Eigen::Matrix<double, 6, 4> J = PlusJacobianAt(o);
  Eigen::Matrix<double, 4, 6> P = J.transpose();
  for (int k = 0; k < 4; ++k) {
    const double sq = J.col(k).squaredNorm();
    P.row(k) = sq > 1e-24 ? Eigen::Matrix<double, 1, 6>(P.row(k) / sq) : Eigen::Matrix<double, 1, 6>::Zero();
  }
  Eigen::Map<Eigen::Matrix<double, 4, 6, Eigen::RowMajor>> out(jacobian);
  out = P;
  return true;
}

LineReprojectionResidual::LineReprojectionResidual(const Eigen::Vector2d& start, const Eigen::Vector2d& end,
                                                   const SE3& body_from_camera, double sqrt_info)
    : s_(start.x(), start.y(), 1.0),
      e_(end.x(), end.y(), 1.0),
      R_cb_(body_from_camera.rotation().matrix().transpose()),
      t_cb_(-(body_from_camera.rotation().matrix().transpose() * body_from_camera.translation())),
      sqrt_info_(sqrt_info) {}

bool LineReprojectionResidual::Evaluate(double const* const* parameters, double* residuals,
                                        double** jacobians) const {
  const double* x = parameters[0];
  const Eigen::Vector3d t_wb = Eigen::Map<const Eigen::Vector3d>(x);
  const Eigen::Matrix3d R_wb = Eigen::Quaterniond(x[6], x[3], x[4], x[5]).normalized().toRotationMatrix();
  const Eigen::Vector3d n = Eigen::Map<const Eigen::Vector3d>(parameters[1]);
  const Eigen::Vector3d v = Eigen::Map<const Eigen::Vector3d>(parameters[1] + 3);
  const Eigen::Matrix3d R_bw = R_wb.transpose();
  const Eigen::Vector3d n_b = R_bw * (n - t_wb.cross(v));
  const Eigen::Vector3d v_b = R_bw * v;
  const Eigen::Vector3d l = R_cb_ * n_b + t_cb_.cross(R_cb_ * v_b);
  const double rho2 = l.x() * l.x() + l.y() * l.y();
  if (!(rho2 > 1e-24)) return false;  // the line passes through the camera centre
  const double rho = std::sqrt(rho2);
  const double ds = s_.dot(l), de = e_.dot(l);
  residuals[0] = sqrt_info_ * ds / rho;
  residuals[1] = sqrt_info_ * de / rho;
  if (!jacobians) return true;

  // d r / d l (2x3).
  Eigen::Matrix<double, 2, 3> dr_dl;
  const Eigen::RowVector3d lxy(l.x(), l.y(), 0.0);
  dr_dl.row(0) = sqrt_info_ * (s_.transpose() / rho - ds / (rho2 * rho) * lxy);
  dr_dl.row(1) = sqrt_info_ * (e_.transpose() / rho - de / (rho2 * rho) * lxy);
  const Eigen::Matrix3d tcb_R_cb = Hat(t_cb_) * R_cb_;
  if (jacobians[0]) {
    // Right perturbation of world_from_body: d n_b = [v_b]x rho + [n_b]x phi, d v_b = [v_b]x phi.
    Eigen::Map<Eigen::Matrix<double, 2, 7, Eigen::RowMajor>> J(jacobians[0]);
    J.leftCols<3>() = dr_dl * R_cb_ * Hat(v_b);
    J.middleCols<3>(3) = dr_dl * (R_cb_ * Hat(n_b) + tcb_R_cb * Hat(v_b));
    J.col(6).setZero();
  }
  if (jacobians[1]) {
    Eigen::Map<Eigen::Matrix<double, 2, 6, Eigen::RowMajor>> J(jacobians[1]);
    const Eigen::Matrix3d dl_dn = R_cb_ * R_bw;
    J.leftCols<3>() = dr_dl * dl_dn;
    J.rightCols<3>() = dr_dl * (-dl_dn * Hat(t_wb) + tcb_R_cb * R_bw);
  }
  return true;
}

const char* ToString(LineTriangulationStatus status) {
  switch (status) {
    case LineTriangulationStatus::kOk: return "ok";
    case LineTriangulationStatus::kTooFewViews: return "too few views";
    case LineTriangulationStatus::kDegenerate: return "degenerate (near the epipolar plane)";
    case LineTriangulationStatus::kTooFar: return "too far";
    case LineTriangulationStatus::kTooNear: return "too near";
  }
  return "?";
}

LineTriangulationStatus TriangulateLine(const std::vector<LineObservationView>& views,
                                        const LineTriangulationOptions& options, PluckerLine* line) {
  if (views.size() < 2) return LineTriangulationStatus::kTooFewViews;
  std::vector<Eigen::Vector4d> planes;
  for (const LineObservationView& w : views) planes.push_back(BackProjectSegment(w.world_from_camera, w.start, w.end));
  // The first view with the view whose plane meets it at the widest angle.
  size_t best = 0;
  double best_sin = -1;
  for (size_t k = 1; k < planes.size(); ++k) {
    const double s = planes[0].head<3>().cross(planes[k].head<3>()).norm();
    if (s > best_sin) best_sin = s, best = k;
  }
  const std::optional<PluckerLine> l =
      IntersectPlanes(planes[0], planes[best], options.min_plane_angle_deg * M_PI / 180.0);
  if (!l) return LineTriangulationStatus::kDegenerate;
  const double d = l->Transformed(views[0].world_from_camera.inverse()).DistanceFromOrigin();
  if (d > options.max_distance_m) return LineTriangulationStatus::kTooFar;
  if (d < options.min_distance_m) return LineTriangulationStatus::kTooNear;
  *line = *l;
  return LineTriangulationStatus::kOk;
}

std::pair<Eigen::Vector3d, Eigen::Vector3d> LineEndpoints(const PluckerLine& line, const LineObservationView& view) {
  const Eigen::Vector3d p0 = line.ClosestPointToOrigin(), u = line.v.normalized();
  const Eigen::Vector3d c = view.world_from_camera.translation();
  auto closest = [&](const Eigen::Vector2d& x) {
    const Eigen::Vector3d d = (view.world_from_camera.rotation() * Eigen::Vector3d(x.x(), x.y(), 1)).normalized();
    // Closest points of p0 + a u and c + b d.
    const Eigen::Vector3d w = p0 - c;
    const double b = u.dot(d), dd = d.dot(w), uu = u.dot(w), den = 1 - b * b;
    const double a = den > 1e-12 ? (b * dd - uu) / den : -uu;
    return Eigen::Vector3d(p0 + a * u);
  };
  return {closest(view.start), closest(view.end)};
}

}  // namespace inspectmap
