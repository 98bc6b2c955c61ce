#include "sensors/camera.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <sstream>

#include "util/error.h"

namespace inspectmap {
namespace {

constexpr double kMinDepth = 1e-9;    // Points with z <= this [m] are behind the camera.
constexpr double kUndistortTol = 1e-10;  // Normalised-coordinate tolerance.
constexpr int kMaxIterations = 50;

class PinholeCamera : public CameraModel {
 public:
  PinholeCamera(int w, int h, double fx, double fy, double cx, double cy)
      : CameraModel(w, h, fx, fy, cx, cy, {}) {}
  CameraModelType type() const override { return CameraModelType::kPinhole; }

  bool Project(const Eigen::Vector3d& p, Eigen::Vector2d* uv,
               Eigen::Matrix<double, 2, 3>* J) const override {
    if (p.z() <= kMinDepth) return false;
    const double iz = 1.0 / p.z();
    *uv = {fx() * p.x() * iz + cx(), fy() * p.y() * iz + cy()};
    if (J) {
      *J << fx() * iz, 0.0, -fx() * p.x() * iz * iz,  //
          0.0, fy() * iz, -fy() * p.y() * iz * iz;
    }
    return true;
  }
  Eigen::Vector3d Unproject(const Eigen::Vector2d& uv) const override {
    return {(uv.x() - cx()) / fx(), (uv.y() - cy()) / fy(), 1.0};
  }
};

// Radial-tangential (OpenCV plumb bob): k1 k2 p1 p2 [k3].
class RadTanCamera : public CameraModel {
 public:
  RadTanCamera(int w, int h, double fx, double fy, double cx, double cy, std::vector<double> d)
      : CameraModel(w, h, fx, fy, cx, cy, std::move(d)) {
    const auto& c = distortion();
    k1_ = c[0], k2_ = c[1], p1_ = c[2], p2_ = c[3], k3_ = c.size() > 4 ? c[4] : 0.0;
    // Largest normalised radius up to which r * radial(r) grows (the model inverts).
    max_r2_ = 100.0 * 100.0;
    for (double r = 1e-3; r < 100.0; r += 1e-3) {
      const double r2 = r * r;
      if (1.0 + 3.0 * k1_ * r2 + 5.0 * k2_ * r2 * r2 + 7.0 * k3_ * r2 * r2 * r2 <= 0.0) {
        max_r2_ = r2;
        break;
      }
    }
  }
  CameraModelType type() const override { return CameraModelType::kRadTan; }

  // Distorts normalised (x, y); D = d(xd, yd)/d(x, y).
  Eigen::Vector2d Distort(const Eigen::Vector2d& n, Eigen::Matrix2d* D) const {
    const double x = n.x(), y = n.y();
    const double r2 = x * x + y * y;
    const double radial = 1.0 + r2 * (k1_ + r2 * (k2_ + r2 * k3_));
    const Eigen::Vector2d d(x * radial + 2.0 * p1_ * x * y + p2_ * (r2 + 2.0 * x * x),
                            y * radial + p1_ * (r2 + 2.0 * y * y) + 2.0 * p2_ * x * y);
    if (D) {
      const double dradial = 2.0 * (k1_ + r2 * (2.0 * k2_ + 3.0 * k3_ * r2));  // / d(r2) * 2
      (*D)(0, 0) = radial + x * x * dradial + 2.0 * p1_ * y + 6.0 * p2_ * x;
      (*D)(0, 1) = x * y * dradial + 2.0 * p1_ * x + 2.0 * p2_ * y;
      (*D)(1, 0) = x * y * dradial + 2.0 * p1_ * x + 2.0 * p2_ * y;
      (*D)(1, 1) = radial + y * y * dradial + 6.0 * p1_ * y + 2.0 * p2_ * x;
    }
    return d;
  }

  bool Project(const Eigen::Vector3d& p, Eigen::Vector2d* uv,
               Eigen::Matrix<double, 2, 3>* J) const override {
    if (p.z() <= kMinDepth) return false;
    const double iz = 1.0 / p.z();
    const Eigen::Vector2d n(p.x() * iz, p.y() * iz);
    if (n.squaredNorm() > max_r2_) return false;
    Eigen::Matrix2d D;
    const Eigen::Vector2d d = Distort(n, J ? &D : nullptr);
    *uv = {fx() * d.x() + cx(), fy() * d.y() + cy()};
    if (J) {
      Eigen::Matrix<double, 2, 3> dn;
      dn << iz, 0.0, -n.x() * iz, 0.0, iz, -n.y() * iz;
      *J = Eigen::DiagonalMatrix<double, 2>(fx(), fy()) * D * dn;
    }
    return true;
  }

  Eigen::Vector3d Unproject(const Eigen::Vector2d& uv) const override {
    const Eigen::Vector2d target((uv.x() - cx()) / fx(), (uv.y() - cy()) / fy());
    Eigen::Vector2d n = target;  // Gauss-Newton (2x2 Newton) from the distorted point.
    for (int i = 0; i < kMaxIterations; ++i) {
      Eigen::Matrix2d D;
      const Eigen::Vector2d residual = Distort(n, &D) - target;
      if (residual.norm() < 0.01 * kUndistortTol) break;
      const double det = D(0, 0) * D(1, 1) - D(0, 1) * D(1, 0);
      if (std::abs(det) < 1e-300) break;
      const Eigen::Vector2d step =
          Eigen::Vector2d(D(1, 1) * residual.x() - D(0, 1) * residual.y(),
                          D(0, 0) * residual.y() - D(1, 0) * residual.x()) / det;
      n -= step;
      if (step.norm() < 0.01 * kUndistortTol) break;
    }
    return {n.x(), n.y(), 1.0};
  }

 private:
  double k1_, k2_, p1_, p2_, k3_;
  double max_r2_;
};

// Equidistant / Kannala-Brandt: theta_d = theta (1 + k1 t^2 + k2 t^4 + k3 t^6 + k4 t^8).
class EquidistantCamera : public CameraModel {
 public:
  EquidistantCamera(int w, int h, double fx, double fy, double cx, double cy,
                    std::vector<double> d)
      : CameraModel(w, h, fx, fy, cx, cy, std::move(d)) {
    const auto& c = distortion();
    k_ = {c[0], c[1], c[2], c[3]};
    // Valid angles: theta_d increasing, not straight behind the camera ...
    max_theta_ = std::numbers::pi - 1e-6;
    for (double t = 1e-4; t < max_theta_; t += 1e-4) {
      if (ThetaDPrime(t) <= 0.0) {
        max_theta_ = t;
        break;
      }
    }
    // ... and at most 10% beyond the angle seen in the farthest image corner.
    double corner_theta_d = 0.0;
    for (double u : {0.0, w - 1.0})
      for (double v : {0.0, h - 1.0})
        corner_theta_d = std::max(corner_theta_d, std::hypot((u - cx) / fx, (v - cy) / fy));
    max_theta_ = std::min(max_theta_, 1.1 * InvertThetaD(corner_theta_d));
  }
  CameraModelType type() const override { return CameraModelType::kEquidistant; }

  double ThetaD(double t) const {
    const double t2 = t * t;
    return t * (1.0 + t2 * (k_[0] + t2 * (k_[1] + t2 * (k_[2] + t2 * k_[3]))));
  }
  double ThetaDPrime(double t) const {
    const double t2 = t * t;
    return 1.0 + t2 * (3.0 * k_[0] + t2 * (5.0 * k_[1] + t2 * (7.0 * k_[2] + t2 * 9.0 * k_[3])));
  }

  bool Project(const Eigen::Vector3d& p, Eigen::Vector2d* uv,
               Eigen::Matrix<double, 2, 3>* J) const override {
    const double r2 = p.x() * p.x() + p.y() * p.y();
    const double r = std::sqrt(r2);
    const double rho2 = r2 + p.z() * p.z();
    if (rho2 <= kMinDepth * kMinDepth) return false;
    if (r <= 1e-12 * std::abs(p.z())) {  // On the optical axis: the pinhole limit.
      if (p.z() <= kMinDepth) return false;
      const double iz = 1.0 / p.z();
      *uv = {fx() * p.x() * iz + cx(), fy() * p.y() * iz + cy()};
      if (J) *J << fx() * iz, 0.0, -fx() * p.x() * iz * iz, 0.0, fy() * iz, -fy() * p.y() * iz * iz;
      return true;
    }
    const double theta = std::atan2(r, p.z());
    if (theta >= max_theta_) return false;
    const double theta_d = ThetaD(theta);
    const double s = theta_d / r;  // distorted normalised = s * (x, y)
    *uv = {fx() * s * p.x() + cx(), fy() * s * p.y() + cy()};
    if (J) {
      const Eigen::RowVector3d dr(p.x() / r, p.y() / r, 0.0);
      const Eigen::RowVector3d dtheta(p.z() / rho2 * p.x() / r, p.z() / rho2 * p.y() / r,
                                      -r / rho2);
      const Eigen::RowVector3d ds = ThetaDPrime(theta) / r * dtheta - theta_d / r2 * dr;
      J->row(0) = fx() * (p.x() * ds + Eigen::RowVector3d(s, 0.0, 0.0));
      J->row(1) = fy() * (p.y() * ds + Eigen::RowVector3d(0.0, s, 0.0));
    }
    return true;
  }

  Eigen::Vector3d Unproject(const Eigen::Vector2d& uv) const override {
    const Eigen::Vector2d d((uv.x() - cx()) / fx(), (uv.y() - cy()) / fy());
    const double theta_d = d.norm();
    if (theta_d < 1e-15) return {d.x(), d.y(), 1.0};
    const double theta = InvertThetaD(theta_d);
    const Eigen::Vector2d dir = d / theta_d;
    if (theta < 0.5 * std::numbers::pi - 1e-9) {
      const double t = std::tan(theta);
      return {t * dir.x(), t * dir.y(), 1.0};
    }
    const double st = std::sin(theta);
    return {st * dir.x(), st * dir.y(), std::cos(theta)};
  }

 private:
  // Newton on ThetaD(theta) = theta_d, within [0, max_theta_].
  double InvertThetaD(double theta_d) const {
    double theta = std::min(theta_d, max_theta_);
    for (int i = 0; i < kMaxIterations; ++i) {
      const double step = (ThetaD(theta) - theta_d) / ThetaDPrime(theta);
      theta = std::clamp(theta - step, 0.0, max_theta_);
      if (std::abs(step) < 0.01 * kUndistortTol) break;
    }
    return theta;
  }

  std::array<double, 4> k_;
  double max_theta_;
};

}  // namespace

std::string ToString(CameraModelType type) {
  switch (type) {
    case CameraModelType::kPinhole: return "pinhole";
    case CameraModelType::kRadTan: return "radtan";
    case CameraModelType::kEquidistant: return "equidistant";
  }
  return "unknown";
}

CameraModelType CameraModelTypeFromString(const std::string& name) {
  if (name == "pinhole" || name == "none") return CameraModelType::kPinhole;
  if (name == "radtan" || name == "radial-tangential" || name == "plumb_bob" || name == "opencv")
    return CameraModelType::kRadTan;
  if (name == "equidistant" || name == "fisheye" || name == "kannala_brandt")
    return CameraModelType::kEquidistant;
  throw InputError("unknown camera model '" + name +
                   "' (expected pinhole, radtan or equidistant)");
}

Eigen::Matrix3d CameraModel::K() const {
  Eigen::Matrix3d K;
  K << fx_, 0.0, cx_, 0.0, fy_, cy_, 0.0, 0.0, 1.0;
  return K;
}

bool CameraModel::InImage(const Eigen::Vector2d& uv, double border) const {
  return uv.x() >= border && uv.y() >= border && uv.x() <= width_ - 1 - border &&
         uv.y() <= height_ - 1 - border;
}

std::string CameraModel::Summary() const {
  std::ostringstream s;
  s << ToString(type()) << " " << width_ << "x" << height_ << " fx=" << fx_ << " fy=" << fy_
    << " cx=" << cx_ << " cy=" << cy_ << " d=[";
  s.precision(9);
  for (size_t i = 0; i < distortion_.size(); ++i) s << (i ? ", " : "") << distortion_[i];
  s << "]";
  return s.str();
}

std::unique_ptr<CameraModel> MakeCameraModel(CameraModelType type, int width, int height,
                                             double fx, double fy, double cx, double cy,
                                             std::vector<double> distortion) {
  const std::string what = ToString(type) + " camera: ";
  if (width <= 0 || height <= 0)
    throw InputError(what + "image size " + std::to_string(width) + "x" +
                     std::to_string(height) + " must be positive");
  if (!std::isfinite(fx) || !std::isfinite(fy) || fx <= 0 || fy <= 0)
    throw InputError(what + "focal lengths must be finite and positive");
  if (!std::isfinite(cx) || !std::isfinite(cy))
    throw InputError(what + "principal point must be finite");
  for (double d : distortion)
    if (!std::isfinite(d)) throw InputError(what + "distortion coefficients must be finite");
  const size_t n = distortion.size();
  switch (type) {
    case CameraModelType::kPinhole:
      for (double d : distortion)
        if (d != 0.0) throw InputError(what + "pinhole camera with non-zero distortion");
      return std::make_unique<PinholeCamera>(width, height, fx, fy, cx, cy);
    case CameraModelType::kRadTan:
      if (n != 4 && n != 5)
        throw InputError(what + "expected 4 or 5 distortion coefficients (k1 k2 p1 p2 [k3]), got " +
                         std::to_string(n));
      return std::make_unique<RadTanCamera>(width, height, fx, fy, cx, cy, std::move(distortion));
    case CameraModelType::kEquidistant:
      if (n != 4)
        throw InputError(what + "expected 4 distortion coefficients (k1 k2 k3 k4), got " +
                         std::to_string(n));
      return std::make_unique<EquidistantCamera>(width, height, fx, fy, cx, cy,
                                                 std::move(distortion));
  }
  throw InputError(what + "unknown model");
}

}  // namespace inspectmap
