#include "geometry/align.h"

#include <Eigen/SVD>
#include <cmath>
#include <string>

#include "util/error.h"

namespace inspectmap {
namespace {

void CheckInputs(const std::vector<Eigen::Vector3d>& source,
                 const std::vector<Eigen::Vector3d>& target, size_t min_points,
                 const char* what) {
  if (source.size() != target.size()) {
    throw InputError(std::string(what) + ": " + std::to_string(source.size()) +
                     " source points but " + std::to_string(target.size()) + " target points");
  }
  if (source.size() < min_points) {
    throw InputError(std::string(what) + ": needs at least " + std::to_string(min_points) +
                     " point pairs, got " + std::to_string(source.size()));
  }
  for (size_t i = 0; i < source.size(); ++i) {
    if (!source[i].allFinite() || !target[i].allFinite()) {
      throw InputError(std::string(what) + ": non-finite point at index " + std::to_string(i));
    }
  }
}

Eigen::Vector3d Mean(const std::vector<Eigen::Vector3d>& points) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const auto& p : points) sum += p;
  return sum / static_cast<double>(points.size());
}

}  // namespace

Sim3 AlignUmeyama(const std::vector<Eigen::Vector3d>& source,
                  const std::vector<Eigen::Vector3d>& target, bool with_scale) {
  CheckInputs(source, target, 3, "AlignUmeyama");
  const double n = static_cast<double>(source.size());
  const Eigen::Vector3d mean_s = Mean(source);
  const Eigen::Vector3d mean_t = Mean(target);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();  // target-source cross-covariance
  double var_s = 0.0;
  for (size_t i = 0; i < source.size(); ++i) {
    const Eigen::Vector3d ds = source[i] - mean_s;
    cov += (target[i] - mean_t) * ds.transpose();
    var_s += ds.squaredNorm();
  }
  cov /= n;
  var_s /= n;
  // Relative thresholds: a spread at rounding level of the coordinates is none.
  if (!(var_s > 1e-20 * mean_s.squaredNorm())) {
    throw InputError("AlignUmeyama: degenerate input, all source points coincide");
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d d = svd.singularValues();
  if (!(d[1] > 1e-10 * d[0])) {
    throw InputError("AlignUmeyama: degenerate input, points are collinear or coincide");
  }
  // S = diag(1, 1, -1) when U V^T would be a reflection.
  Eigen::Vector3d S = Eigen::Vector3d::Ones();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0.0) S[2] = -1.0;
  const Eigen::Matrix3d R = svd.matrixU() * S.asDiagonal() * svd.matrixV().transpose();
  const double scale = with_scale ? d.dot(S) / var_s : 1.0;
  const SO3 rotation(R);
  return Sim3(scale, rotation, mean_t - scale * (rotation * mean_s));
}

SE3 AlignPositionYaw(const std::vector<Eigen::Vector3d>& source,
                     const std::vector<Eigen::Vector3d>& target) {
  CheckInputs(source, target, 2, "AlignPositionYaw");
  const double n = static_cast<double>(source.size());
  const Eigen::Vector3d mean_s = Mean(source);
  const Eigen::Vector3d mean_t = Mean(target);
  // Maximise sum_i t_i . Rz(yaw) s_i over the centred horizontal components:
  // cos(yaw) * b + sin(yaw) * a.
  double a = 0.0, b = 0.0, ss = 0.0, tt = 0.0;
  for (size_t i = 0; i < source.size(); ++i) {
    const Eigen::Vector2d s = (source[i] - mean_s).head<2>();
    const Eigen::Vector2d t = (target[i] - mean_t).head<2>();
    a += s.x() * t.y() - s.y() * t.x();
    b += s.dot(t);
    ss += s.squaredNorm();
    tt += t.squaredNorm();
  }
  if (!(ss / n > 1e-20 * mean_s.head<2>().squaredNorm()) ||
      !(tt / n > 1e-20 * mean_t.head<2>().squaredNorm()) ||
      !(std::hypot(a, b) > 1e-12 * std::sqrt(ss * tt))) {
    throw InputError("AlignPositionYaw: degenerate input, no horizontal extent");
  }
  const SO3 rotation = SO3::Exp(Eigen::Vector3d(0.0, 0.0, std::atan2(a, b)));
  return SE3(rotation, mean_t - rotation * mean_s);
}

}  // namespace inspectmap
