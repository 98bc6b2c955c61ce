// Dense depth alignment (see dense_depth.h).
#include "rgbd/dense_depth.h"

#include <cmath>

namespace inspectmap::rgbd {

RayTable::RayTable(const CameraModel& camera) : camera_(camera), width_(camera.width()) {
  const size_t n = static_cast<size_t>(camera.width()) * camera.height();
  rays_.resize(n);
  known_.assign(n, 0);
}

void RayTable::Compute(int u, int v, size_t i) const {
  const Eigen::Vector3d r = camera_.Unproject(Eigen::Vector2d(u, v));
  rays_[i] = (r / r.z()).cast<float>();
  known_[i] = 1;
}

namespace {

// Depth at (u, v) if valid and no 4-neighbour `step` away jumps by more than the edge ratio.
float SmoothDepth(const cv::Mat& depth, int u, int v, int step, const RgbdDepthOptions& d,
                  double max_edge_ratio) {
  const float z = depth.at<float>(v, u);
  if (!d.InRange(z)) return 0.f;
  const float tol = static_cast<float>(max_edge_ratio) * z;
  const int du[4] = {step, -step, 0, 0}, dv[4] = {0, 0, step, -step};
  for (int k = 0; k < 4; ++k) {
    const int x = u + du[k], y = v + dv[k];
    if (x < 0 || y < 0 || x >= depth.cols || y >= depth.rows) continue;
    const float n = depth.at<float>(y, x);
    if (!(n > 0) || std::abs(n - z) > tol) return 0.f;
  }
  return z;
}

}  // namespace

DepthReference BuildDepthReference(const CameraModel& camera, const RayTable& rays,
                                   const cv::Mat& depth_m, const SE3& T_c_d,
                                   const RgbdDepthOptions& depth, const RgbdDenseOptions& dense) {
  DepthReference ref;
  ref.step = dense.reference_step_px;
  ref.T_d_c = T_c_d.inverse();
  if (depth_m.empty() || depth_m.cols != camera.width() || depth_m.rows != camera.height()) return ref;
  const int s = ref.step;
  ref.cols = (camera.width() + s - 1) / s;
  ref.rows = (camera.height() + s - 1) / s;
  const size_t n = static_cast<size_t>(ref.cols) * ref.rows;
  ref.vertex.assign(n, Eigen::Vector3f::Zero());
  ref.normal.assign(n, Eigen::Vector3f::Zero());
  std::vector<float> z(n, 0.f);
  for (int r = 0; r < ref.rows; ++r)
    for (int c = 0; c < ref.cols; ++c) {
      const int u = c * s, v = r * s;
      const float zz = depth_m.at<float>(v, u);
      if (!depth.InRange(zz)) continue;
      z[static_cast<size_t>(r) * ref.cols + c] = zz;
      ref.vertex[static_cast<size_t>(r) * ref.cols + c] = rays.at(u, v) * zz;
    }
  const float edge = static_cast<float>(dense.max_edge_ratio);
  for (int r = 1; r + 1 < ref.rows; ++r)
    for (int c = 1; c + 1 < ref.cols; ++c) {
      const size_t i = static_cast<size_t>(r) * ref.cols + c;
      const float zc = z[i];
      if (zc <= 0) continue;
      const size_t l = i - 1, rr = i + 1, up = i - ref.cols, dn = i + ref.cols;
      bool ok = true;
      for (size_t j : {l, rr, up, dn}) ok = ok && z[j] > 0 && std::abs(z[j] - zc) <= edge * zc;
      if (!ok) continue;
      Eigen::Vector3f nrm = (ref.vertex[rr] - ref.vertex[l]).cross(ref.vertex[dn] - ref.vertex[up]);
      const float len = nrm.norm();
      if (!(len > 0)) continue;
      nrm /= len;
      if (nrm.dot(ref.vertex[i]) > 0) nrm = -nrm;  // towards the camera
      ref.normal[i] = nrm;
      ++ref.valid;
    }
  return ref;
}

std::vector<Eigen::Vector3d> SampleDepth(const RayTable& rays, const cv::Mat& depth_m,
                                         const SE3& T_c_d, const RgbdDepthOptions& depth,
                                         const RgbdDenseOptions& dense) {
  std::vector<Eigen::Vector3d> out;
  if (depth_m.empty()) return out;
  const int s = dense.sample_step_px;
  out.reserve(static_cast<size_t>(depth_m.cols / s + 1) * (depth_m.rows / s + 1));
  for (int v = s / 2; v < depth_m.rows; v += s)
    for (int u = s / 2; u < depth_m.cols; u += s) {
      const float z = SmoothDepth(depth_m, u, v, 2, depth, dense.max_edge_ratio);
      if (z <= 0) continue;
      out.push_back(T_c_d * (rays.at(u, v).cast<double>() * static_cast<double>(z)));
    }
  return out;
}

void AccumulateDense(const CameraModel& camera, const DepthReference& reference,
                     const std::vector<Eigen::Vector3d>& samples, const SE3& T_kc,
                     const RgbdDenseOptions& dense, DenseSystem* system) {
  if (reference.valid == 0) return;
  const SE3 A = reference.T_d_c * T_kc;  // keyframe depth camera from current colour camera
  const Eigen::Matrix3d R_A = A.rotation().matrix();
  const Eigen::Matrix3d R_At = R_A.transpose();
  const Eigen::Vector3d t_A = A.translation();
  const double inv_step = 1.0 / reference.step;
  const double max_d2 = dense.max_distance_m * dense.max_distance_m;
  for (const Eigen::Vector3d& p : samples) {
    const Eigen::Vector3d pk = R_A * p + t_A;
    Eigen::Vector2d uv;
    if (pk.z() <= 0 || !camera.Project(pk, &uv)) continue;
    const int c = static_cast<int>(std::lround(uv.x() * inv_step));
    const int r = static_cast<int>(std::lround(uv.y() * inv_step));
    if (c < 0 || r < 0 || c >= reference.cols || r >= reference.rows) continue;
    const size_t i = static_cast<size_t>(r) * reference.cols + c;
    const Eigen::Vector3f& nf = reference.normal[i];
    if (nf.isZero()) continue;
    const Eigen::Vector3d q = reference.vertex[i].cast<double>();
    const Eigen::Vector3d n = nf.cast<double>();
    const Eigen::Vector3d d = pk - q;
    if (d.squaredNorm() > max_d2) continue;
    const double sigma = dense.sigma_coeff * q.z() * q.z() + dense.sigma_min_m;
    const double e = n.dot(d) / sigma;
    const double ae = std::abs(e);
    const double w = ae <= dense.huber ? 1.0 : dense.huber / ae;  // IRLS Huber weight
    const Eigen::Vector3d m = R_At * n;
    Eigen::Matrix<double, 6, 1> J;
    J.head<3>() = m / sigma;
    J.tail<3>() = p.cross(m) / sigma;
    const double ww = w * dense.weight;
    system->H.noalias() += ww * J * J.transpose();
    system->g.noalias() += ww * e * J;
    system->cost += dense.weight * (ae <= dense.huber ? 0.5 * e * e : dense.huber * (ae - 0.5 * dense.huber));
    ++system->associated;
  }
}

}  // namespace inspectmap::rgbd
