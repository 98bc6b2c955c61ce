#include "frontend/direct_alignment.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <array>
#include <cmath>

#include "geometry/so3.h"
#include "util/error.h"

namespace inspectmap {

void SparseAlignmentOptions::Check() const {
  CheckOption(max_level >= 0 && max_level <= 6, "sparse_alignment.max_level", "must be in [0, 6]");
  CheckOption(min_level >= 0 && min_level <= max_level, "sparse_alignment.min_level",
              "must be in [0, max_level]");
  CheckOption(patch_size >= 2 && patch_size <= 16, "sparse_alignment.patch_size", "must be in [2, 16]");
  CheckOption(max_iterations >= 1, "sparse_alignment.max_iterations", "must be >= 1");
  CheckOption(huber_k > 0, "sparse_alignment.huber_k", "must be > 0");
  CheckOption(min_scale > 0, "sparse_alignment.min_scale", "must be > 0");
  CheckOption(min_points >= 3, "sparse_alignment.min_points", "must be >= 3");
  CheckOption(convergence > 0, "sparse_alignment.convergence", "must be > 0");
}

namespace {

// Bilinear sample of an 8-bit image at (x, y); the caller keeps 0 <= x < cols - 1,
// 0 <= y < rows - 1.
inline float Sample(const cv::Mat& img, double x, double y) {
  const int ix = static_cast<int>(x), iy = static_cast<int>(y);
  const float ax = static_cast<float>(x - ix), ay = static_cast<float>(y - iy);
  const uint8_t* r0 = img.ptr<uint8_t>(iy) + ix;
  const uint8_t* r1 = r0 + img.step[0];
  return (1 - ay) * ((1 - ax) * r0[0] + ax * r0[1]) + ay * ((1 - ax) * r1[0] + ax * r1[1]);
}
inline float SampleF(const cv::Mat& img, double x, double y) {
  const int ix = static_cast<int>(x), iy = static_cast<int>(y);
  const float ax = static_cast<float>(x - ix), ay = static_cast<float>(y - iy);
  const float* r0 = img.ptr<float>(iy) + ix;
  const float* r1 = reinterpret_cast<const float*>(reinterpret_cast<const uint8_t*>(r0) + img.step[0]);
  return (1 - ay) * ((1 - ax) * r0[0] + ax * r0[1]) + ay * ((1 - ax) * r1[0] + ax * r1[1]);
}
inline bool Inside(const cv::Mat& img, double x, double y, double margin) {
  return x >= margin && y >= margin && x < img.cols - 1 - margin && y < img.rows - 1 - margin;
}

using Vector8d = Eigen::Matrix<double, 8, 1>;
using Matrix8d = Eigen::Matrix<double, 8, 8>;
using Row6d = Eigen::Matrix<double, 1, 6>;

// The reference side of one level: per patch pixel its intensity and pose Jacobian.
struct LevelReference {
  int patch = 0;
  std::vector<int> point;  // owning point per pixel (patches are contiguous, row-major)
  std::vector<float> intensity;
  std::vector<Row6d, Eigen::aligned_allocator<Row6d>> jacobian;
};

LevelReference BuildReference(const cv::Mat& ref, double scale, const CameraModel& camera,
                              const std::vector<Eigen::Vector3d>& points,
                              const std::vector<Eigen::Vector2d>& pixels, int patch) {
  LevelReference out;
  out.patch = patch;
  const double half = 0.5 * (patch - 1);
  for (size_t i = 0; i < points.size(); ++i) {
    Eigen::Vector2d uv;
    Eigen::Matrix<double, 2, 3> Jp;
    if (!camera.Project(points[i], &uv, &Jp)) continue;
    const Eigen::Vector2d c = pixels[i] * scale;
    if (!Inside(ref, c.x() - half - 1, c.y() - half - 1, 0) || !Inside(ref, c.x() + half + 1, c.y() + half + 1, 0))
      continue;
    Eigen::Matrix<double, 3, 6> dp;  // d(exp(delta) p)/d delta, delta = [rho; phi]
    dp.leftCols<3>().setIdentity();
    dp.rightCols<3>() = -Hat(points[i]);
    const Eigen::Matrix<double, 2, 6> Jw = scale * Jp * dp;
    for (int v = 0; v < patch; ++v)
      for (int u = 0; u < patch; ++u) {
        const double x = c.x() + u - half, y = c.y() + v - half;
        const double gx = 0.5 * (Sample(ref, x + 1, y) - Sample(ref, x - 1, y));
        const double gy = 0.5 * (Sample(ref, x, y + 1) - Sample(ref, x, y - 1));
        out.point.push_back(static_cast<int>(i));
        out.intensity.push_back(Sample(ref, x, y));
        out.jacobian.push_back(gx * Jw.row(0) + gy * Jw.row(1));
      }
  }
  return out;
}

struct Residuals {
  std::vector<double> e;     // g I_ref + offset - I_cur per reference pixel (NaN: outside)
  int valid = 0;
  int points = 0;
};

Residuals Evaluate(const LevelReference& ref, const cv::Mat& cur, double scale, const CameraModel& camera,
                   const std::vector<Eigen::Vector3d>& points, const SE3& T, double gain, double offset) {
  Residuals r;
  r.e.assign(ref.intensity.size(), std::numeric_limits<double>::quiet_NaN());
  const size_t patch = static_cast<size_t>(ref.patch) * ref.patch;
  const double half = 0.5 * (ref.patch - 1);
  for (size_t k0 = 0; k0 < ref.intensity.size(); k0 += patch) {
    Eigen::Vector2d uv;
    if (!camera.Project(T * points[ref.point[k0]], &uv)) continue;
    ++r.points;
    // The patch's pixels share one sub-pixel fraction: one set of bilinear weights.
    const double x0 = uv.x() * scale - half, y0 = uv.y() * scale - half;
    if (!Inside(cur, x0, y0, 0) || !Inside(cur, x0 + ref.patch - 1, y0 + ref.patch - 1, 0)) continue;
    const int ix = static_cast<int>(x0), iy = static_cast<int>(y0);
    const double ax = x0 - ix, ay = y0 - iy;
    const double w00 = (1 - ax) * (1 - ay), w01 = ax * (1 - ay), w10 = (1 - ax) * ay, w11 = ax * ay;
    size_t k = k0;
    for (int v = 0; v < ref.patch; ++v) {
      const uint8_t* r0 = cur.ptr<uint8_t>(iy + v) + ix;
      const uint8_t* r1 = r0 + cur.step[0];
      for (int u = 0; u < ref.patch; ++u, ++k) {
        const double I = w00 * r0[u] + w01 * r0[u + 1] + w10 * r1[u] + w11 * r1[u + 1];
        r.e[k] = gain * ref.intensity[k] + offset - I;
      }
    }
    r.valid += static_cast<int>(patch);
  }
  return r;
}

double Mad(const std::vector<double>& e) {
  std::vector<double> a;
  a.reserve(e.size());
  for (double v : e)
    if (!std::isnan(v)) a.push_back(std::abs(v));
  if (a.empty()) return 0;
  auto mid = a.begin() + a.size() / 2;
  std::nth_element(a.begin(), mid, a.end());
  return 1.4826 * *mid;
}

double RobustCost(const std::vector<double>& e, double k) {
  double c = 0;
  int n = 0;
  for (double v : e) {
    if (std::isnan(v)) continue;
    const double a = std::abs(v);
    c += a <= k ? 0.5 * a * a : k * (a - 0.5 * k);
    ++n;
  }
  return n ? c / n : std::numeric_limits<double>::infinity();
}

double Rms(const std::vector<double>& e) {
  double s = 0;
  int n = 0;
  for (double v : e)
    if (!std::isnan(v)) s += v * v, ++n;
  return n ? std::sqrt(s / n) : 0;
}

}  // namespace

SparseAlignmentResult AlignSparse(const std::vector<cv::Mat>& ref_pyramid,
                                  const std::vector<cv::Mat>& cur_pyramid, const CameraModel& camera,
                                  const std::vector<Eigen::Vector3d>& points_in_ref,
                                  const std::vector<Eigen::Vector2d>& ref_pixels,
                                  const SE3& initial_cur_from_ref, const SparseAlignmentOptions& options) {
  SparseAlignmentResult out;
  out.cur_from_ref = initial_cur_from_ref;
  if (points_in_ref.size() != ref_pixels.size()) throw InputError("AlignSparse: points and pixels differ in number");
  if (static_cast<int>(points_in_ref.size()) < options.min_points) {
    out.failure = "too few points with depth";
    return out;
  }
  const int top = std::min<int>(options.max_level, static_cast<int>(std::min(ref_pyramid.size(), cur_pyramid.size())) - 1);
  const int bottom = std::min(options.min_level, top);
  SE3 T = initial_cur_from_ref;
  double gain = 1, offset = 0;
  // The finest level's reference and its residuals at the final state, for the verdict.
  LevelReference bottom_ref;
  Residuals bottom_r;
  bool have_bottom = false;
  for (int level = top; level >= bottom; --level) {
    const double scale = 1.0 / (1 << level);
    LevelReference ref =
        BuildReference(ref_pyramid[level], scale, camera, points_in_ref, ref_pixels, options.patch_size);
    if (ref.intensity.empty()) continue;
    Residuals r = Evaluate(ref, cur_pyramid[level], scale, camera, points_in_ref, T, gain, offset);
    const double sigma = std::max(options.min_scale, Mad(r.e));
    const double k = options.huber_k * sigma;
    double cost = RobustCost(r.e, k);
    for (int it = 0; it < options.max_iterations; ++it) {
      Matrix8d H = Matrix8d::Zero();
      Vector8d b = Vector8d::Zero();
      for (size_t j = 0; j < r.e.size(); ++j) {
        const double e = r.e[j];
        if (std::isnan(e)) continue;
        const double w = std::abs(e) <= k ? 1.0 : k / std::abs(e);
        Vector8d J;
        J.head<6>() = gain * ref.jacobian[j].transpose();
        J(6) = ref.intensity[j];
        J(7) = 1.0;
        H.noalias() += (w * J) * J.transpose();
        b.noalias() += w * e * J;
      }
      if (!options.affine_brightness) {
        H.row(6).setZero(), H.col(6).setZero(), H.row(7).setZero(), H.col(7).setZero();
        H(6, 6) = H(7, 7) = 1;
        b(6) = b(7) = 0;
      }
      const Vector8d delta = H.ldlt().solve(-b);
      if (!delta.allFinite()) break;
      const SE3 T_new = T * SE3::Exp(delta.head<6>()).inverse();
      const double gain_new = gain + delta(6), offset_new = offset + delta(7);
      Residuals r_new = Evaluate(ref, cur_pyramid[level], scale, camera, points_in_ref, T_new, gain_new, offset_new);
      const double cost_new = RobustCost(r_new.e, k);
      ++out.iterations;
      if (!(cost_new < cost) || r_new.valid < r.valid / 2) break;  // keep the better state
      T = T_new, gain = gain_new, offset = offset_new, cost = cost_new, r = std::move(r_new);
      if (delta.head<6>().norm() < options.convergence) break;
    }
    if (level == bottom) bottom_ref = std::move(ref), bottom_r = std::move(r), have_bottom = true;
  }
  // Judged at the finest level aligned, with the final brightness for both poses (r
  // always holds the residuals of the accepted state).
  const double scale = 1.0 / (1 << bottom);
  if (!have_bottom) {
    bottom_ref = BuildReference(ref_pyramid[bottom], scale, camera, points_in_ref, ref_pixels, options.patch_size);
    bottom_r = Evaluate(bottom_ref, cur_pyramid[bottom], scale, camera, points_in_ref, T, gain, offset);
  }
  const Residuals r0 =
      Evaluate(bottom_ref, cur_pyramid[bottom], scale, camera, points_in_ref, initial_cur_from_ref, gain, offset);
  const Residuals& r1 = bottom_r;
  out.points = r1.points;
  out.rms_initial = Rms(r0.e);
  out.rms_final = Rms(r1.e);
  if (r1.points < options.min_points) {
    out.failure = "too few points inside both images";
    return out;
  }
  // A prediction that was already right cannot be improved: within 2 % the better of
  // the two poses is kept; beyond, the alignment failed.
  if (out.rms_final > out.rms_initial * 1.02 + 1e-9) {
    out.failure = "the alignment raised the photometric error";
    return out;
  }
  out.ok = true;
  out.cur_from_ref = out.rms_final <= out.rms_initial ? T : initial_cur_from_ref;
  out.rms_final = std::min(out.rms_final, out.rms_initial);
  out.gain = gain;
  out.offset = offset;
  return out;
}

ReferenceCrop CropReference(const cv::Mat& image, const Eigen::Vector2d& pixel_at_level, int radius) {
  ReferenceCrop crop;
  crop.centre = pixel_at_level;
  const int x0 = static_cast<int>(std::floor(pixel_at_level.x())) - radius;
  const int y0 = static_cast<int>(std::floor(pixel_at_level.y())) - radius;
  const int side = 2 * radius + 2;
  if (x0 < 0 || y0 < 0 || x0 + side > image.cols || y0 + side > image.rows) return crop;
  image(cv::Rect(x0, y0, side, side)).convertTo(crop.pixels, CV_32F);
  crop.origin = Eigen::Vector2d(x0, y0);
  return crop;
}

PatchAlignmentResult AlignPatch(const cv::Mat& image, const ReferenceCrop& reference, const Eigen::Matrix2d& A,
                                const Eigen::Vector2d& start, int patch_size, int max_iterations,
                                double convergence_px) {
  PatchAlignmentResult out;
  out.position = start;
  if (reference.pixels.empty()) return out;
  const Eigen::Matrix2d Ainv = A.inverse();
  if (!Ainv.allFinite()) return out;
  // The warped template with a one-pixel border for its gradients.
  constexpr int kMaxPatch = 16;
  if (patch_size < 2 || patch_size > kMaxPatch) return out;
  const int n = patch_size + 2;
  const double half = 0.5 * (patch_size - 1) + 1;
  std::array<float, (kMaxPatch + 2) * (kMaxPatch + 2)> tpl;
  // The warped grid's corners inside the crop means every sample is (it is convex).
  const Eigen::Vector2d c0 = reference.centre - reference.origin + Ainv * Eigen::Vector2d(-half, -half);
  const Eigen::Vector2d du = Ainv.col(0), dv = Ainv.col(1);
  const std::array<Eigen::Vector2d, 4> corners = {c0, Eigen::Vector2d(c0 + (n - 1) * du),
                                                   Eigen::Vector2d(c0 + (n - 1) * dv),
                                                   Eigen::Vector2d(c0 + (n - 1) * (du + dv))};
  for (const Eigen::Vector2d& corner : corners)
    if (!Inside(reference.pixels, corner.x(), corner.y(), 0)) return out;
  for (int v = 0; v < n; ++v) {
    Eigen::Vector2d x = c0 + v * dv;
    for (int u = 0; u < n; ++u, x += du) tpl[v * n + u] = SampleF(reference.pixels, x.x(), x.y());
  }
  const int m = patch_size * patch_size;
  std::array<Eigen::Vector3d, kMaxPatch * kMaxPatch> J;
  std::array<float, kMaxPatch * kMaxPatch> t;
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  for (int v = 0; v < patch_size; ++v)
    for (int u = 0; u < patch_size; ++u) {
      const int k = (v + 1) * n + (u + 1);
      J[v * patch_size + u] = Eigen::Vector3d(0.5 * (tpl[k + 1] - tpl[k - 1]), 0.5 * (tpl[k + n] - tpl[k - n]), 1.0);
      t[v * patch_size + u] = tpl[k];
      H += J[v * patch_size + u] * J[v * patch_size + u].transpose();
    }
  std::array<std::array<float, 2>, kMaxPatch * kMaxPatch> Jf;
  for (int k = 0; k < m; ++k) Jf[k] = {static_cast<float>(J[k].x()), static_cast<float>(J[k].y())};
  const Eigen::Matrix3d Hinv = H.inverse();
  if (!Hinv.allFinite()) return out;
  const double inner = 0.5 * (patch_size - 1);
  Eigen::Vector2d pos = start;
  double offset = 0;
  for (int it = 0; it < max_iterations; ++it) {
    if (!Inside(image, pos.x() - inner, pos.y() - inner, 0) || !Inside(image, pos.x() + inner, pos.y() + inner, 0))
      return out;
    // Every pixel of the patch has the same sub-pixel fraction: one set of weights.
    const double x0 = pos.x() - inner, y0 = pos.y() - inner;
    const int ix = static_cast<int>(x0), iy = static_cast<int>(y0);
    const float ax = static_cast<float>(x0 - ix), ay = static_cast<float>(y0 - iy);
    const float w00 = (1 - ax) * (1 - ay), w01 = ax * (1 - ay), w10 = (1 - ax) * ay, w11 = ax * ay;
    float b0 = 0, b1 = 0, b2 = 0, ssf = 0;
    for (int v = 0; v < patch_size; ++v) {
      const uint8_t* r0 = image.ptr<uint8_t>(iy + v) + ix;
      const uint8_t* r1 = r0 + image.step[0];
      for (int u = 0; u < patch_size; ++u) {
        const int k = v * patch_size + u;
        const float I = w00 * r0[u] + w01 * r0[u + 1] + w10 * r1[u] + w11 * r1[u + 1];
        const float e = t[k] + static_cast<float>(offset) - I;
        b0 += e * Jf[k][0], b1 += e * Jf[k][1], b2 += e;
        ssf += e * e;
      }
    }
    const Eigen::Vector3d b(b0, b1, b2);
    const double ss = ssf;
    const Eigen::Vector3d d = -Hinv * b;
    pos -= d.head<2>();
    offset += d(2);
    ++out.iterations;
    out.rms = std::sqrt(ss / m);
    if (d.head<2>().norm() < convergence_px) {
      out.converged = Inside(image, pos.x() - inner, pos.y() - inner, 0) &&
                      Inside(image, pos.x() + inner, pos.y() + inner, 0);
      break;
    }
  }
  out.position = pos;
  return out;
}

}  // namespace inspectmap
