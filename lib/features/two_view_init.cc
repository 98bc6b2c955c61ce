#include "features/two_view_init.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <future>
#include <limits>
#include <random>

#include "geometry/triangulation.h"
#include "util/error.h"

namespace inspectmap {

void TwoViewInitOptions::Check() const {
  CheckOption(sigma_px > 0.0 && std::isfinite(sigma_px), "sigma_px", "must be > 0");
  CheckOption(ransac_iterations >= 1, "ransac_iterations", "must be >= 1");
  CheckOption(seed >= 0, "seed", "must be >= 0");
  CheckOption(homography_ratio >= 0.0 && homography_ratio <= 1.0, "homography_ratio",
              "must be in [0, 1]");
  CheckOption(parallax_rank >= 0, "parallax_rank", "must be >= 0");
  CheckOption(min_parallax_deg >= 0.0 && min_parallax_deg < 90.0, "min_parallax_deg",
              "must be in [0, 90)");
  CheckOption(min_triangulated >= 1, "min_triangulated", "must be >= 1");
  CheckOption(min_triangulated_ratio >= 0.0 && min_triangulated_ratio <= 1.0,
              "min_triangulated_ratio", "must be in [0, 1]");
  CheckOption(min_point_parallax_deg >= 0.0 && min_point_parallax_deg < 90.0,
              "min_point_parallax_deg", "must be in [0, 90)");
  CheckOption(ambiguity_ratio_f > 0.0 && ambiguity_ratio_f <= 1.0, "ambiguity_ratio_f",
              "must be in (0, 1]");
  CheckOption(ambiguity_ratio_h > 0.0 && ambiguity_ratio_h <= 1.0, "ambiguity_ratio_h",
              "must be in (0, 1]");
}

namespace {

// ORB-SLAM's bounds: chi-square 95 % quantiles for 2 (transfer) and 1 (line distance)
// degrees of freedom; both models score against the same Gamma so they compare.
constexpr double kChi2Homography = 5.991;
constexpr double kChi2Fundamental = 3.841;
constexpr double kGamma = 5.991;
constexpr int kSampleSize = 8;
constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

std::string Format(const char* fmt, ...) {
  char buffer[256];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(buffer, sizeof(buffer), fmt, args);
  va_end(args);
  return buffer;
}

using Matrix9d = Eigen::Matrix<double, 9, 9>;
using Vector9d = Eigen::Matrix<double, 9, 1>;

// Hartley's normalisation: centroid to the origin, mean distance from it sqrt(2).
Eigen::Matrix3d NormalizingTransform(const std::vector<Eigen::Vector2d>& x) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : x) mean += p;
  mean /= static_cast<double>(x.size());
  double spread = 0;
  for (const Eigen::Vector2d& p : x) spread += (p - mean).norm();
  spread /= static_cast<double>(x.size());
  const double s = spread > 1e-12 ? std::sqrt(2.0) / spread : 1.0;
  Eigen::Matrix3d T;
  T << s, 0, -s * mean.x(), 0, s, -s * mean.y(), 0, 0, 1;
  return T;
}

std::vector<Eigen::Vector2d> Transformed(const Eigen::Matrix3d& T,
                                         const std::vector<Eigen::Vector2d>& x) {
  std::vector<Eigen::Vector2d> out;
  out.reserve(x.size());
  for (const Eigen::Vector2d& p : x) out.push_back((T * p.homogeneous()).hnormalized());
  return out;
}

// Unit null vector of the stacked rows (least squares): the eigenvector of the smallest
// eigenvalue of sum(r r^T), of which only the lower triangle is filled (and read).
Vector9d NullVector(const Matrix9d& normal) {
  const Eigen::SelfAdjointEigenSolver<Matrix9d> eig(normal);
  return eig.eigenvectors().col(0);
}

// Homography x2 ~ H x1 (DLT) from matches `idx` in normalised coordinates.
Eigen::Matrix3d FitHomography(const std::vector<Eigen::Vector2d>& n1,
                              const std::vector<Eigen::Vector2d>& n2, const std::vector<int>& idx) {
  Matrix9d normal = Matrix9d::Zero();
  Vector9d r;
  for (int i : idx) {
    const Eigen::Vector3d p = n1[i].homogeneous();
    const Eigen::Vector2d& q = n2[i];
    // The two independent rows of q x (H p) = 0 in the unknowns h = (row 1, row 2, row 3).
    r << 0, 0, 0, -p, q.y() * p;
    normal.selfadjointView<Eigen::Lower>().rankUpdate(r);
    r << p, 0, 0, 0, -q.x() * p;
    normal.selfadjointView<Eigen::Lower>().rankUpdate(r);
  }
  const Vector9d h = NullVector(normal);
  Eigen::Matrix3d H;
  H << h[0], h[1], h[2], h[3], h[4], h[5], h[6], h[7], h[8];
  return H;
}

// Fundamental x2^T F x1 = 0 (8-point, rank 2 enforced) in normalised coordinates.
Eigen::Matrix3d FitFundamental(const std::vector<Eigen::Vector2d>& n1,
                               const std::vector<Eigen::Vector2d>& n2,
                               const std::vector<int>& idx) {
  Matrix9d normal = Matrix9d::Zero();
  Vector9d r;
  for (int i : idx) {
    const Eigen::Vector3d p = n1[i].homogeneous();
    const Eigen::Vector3d q = n2[i].homogeneous();
    r << q.x() * p, q.y() * p, p;
    normal.selfadjointView<Eigen::Lower>().rankUpdate(r);
  }
  const Vector9d f = NullVector(normal);
  Eigen::Matrix3d F;
  F << f[0], f[1], f[2], f[3], f[4], f[5], f[6], f[7], f[8];
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(F, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Vector3d s = svd.singularValues();
  s[2] = 0;
  return svd.matrixU() * s.asDiagonal() * svd.matrixV().transpose();
}

// rho(chi2) of one transfer direction; `inside` is cleared when over the bound.
void Accumulate(double chi2, double bound, double* score, bool* inside) {
  if (chi2 < bound) {
    *score += kGamma - chi2;
  } else {
    *inside = false;
  }
}

// Sets of 8 distinct matches of 0..n-1 (partial Fisher-Yates on mt19937 draws; the
// modulo keeps the sequence the same on every standard library).
std::vector<std::vector<int>> SampleSets(int n, int count, int seed) {
  std::mt19937 rng(static_cast<uint32_t>(seed));
  std::vector<int> pool(n);
  std::vector<std::vector<int>> sets(count, std::vector<int>(kSampleSize));
  for (auto& set : sets) {
    for (int i = 0; i < n; ++i) pool[i] = i;
    for (int k = 0; k < kSampleSize; ++k) {
      const int j = k + static_cast<int>(rng() % static_cast<uint32_t>(n - k));
      std::swap(pool[k], pool[j]);
      set[k] = pool[k];
    }
  }
  return sets;
}

struct ModelFit {
  bool valid = false;
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();  // In ideal pixels.
  TwoViewModelScore score;
};

struct Matches {
  std::vector<Eigen::Vector2d> px1, px2;      // Ideal pinhole pixels.
  std::vector<Eigen::Vector2d> norm1, norm2;  // Normalised camera coordinates.
  std::vector<Eigen::Vector2d> h1, h2;        // Hartley-normalised pixels.
  Eigen::Matrix3d T1, T2;                     // px -> h.
};

ModelFit FitModel(bool homography, const Matches& m, const std::vector<std::vector<int>>& sets,
                  const TwoViewInitOptions& options) {
  const Eigen::Matrix3d T2_inv = m.T2.inverse();
  const auto fit = [&](const std::vector<int>& idx) -> Eigen::Matrix3d {
    if (homography) return T2_inv * FitHomography(m.h1, m.h2, idx) * m.T1;
    return m.T2.transpose() * FitFundamental(m.h1, m.h2, idx) * m.T1;
  };
  const auto score = [&](const Eigen::Matrix3d& M) {
    return homography ? ScoreHomography(M, m.px1, m.px2, options.sigma_px)
                      : ScoreFundamental(M, m.px1, m.px2, options.sigma_px);
  };
  ModelFit best;
  for (const std::vector<int>& set : sets) {
    const Eigen::Matrix3d M = fit(set);
    if (!M.allFinite()) continue;
    TwoViewModelScore s = score(M);
    if (!best.valid || s.score > best.score.score) {
      best.valid = true;
      best.M = M;
      best.score = std::move(s);
    }
  }
  if (options.refine && best.valid && best.score.inliers >= kSampleSize) {
    std::vector<int> inliers;
    for (size_t i = 0; i < best.score.inlier.size(); ++i)
      if (best.score.inlier[i]) inliers.push_back(static_cast<int>(i));
    const Eigen::Matrix3d M = fit(inliers);
    if (M.allFinite()) {
      TwoViewModelScore s = score(M);
      if (s.score > best.score.score) {
        best.M = M;
        best.score = std::move(s);
      }
    }
  }
  return best;
}

struct Candidate {
  Eigen::Matrix3d R;
  Eigen::Vector3d t;  // |t| = 1.
};

// The 4 poses of an essential matrix: (U W V^T or U W^T V^T, +-u3).
std::vector<Candidate> EssentialCandidates(const Eigen::Matrix3d& E) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(E, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d U = svd.matrixU(), V = svd.matrixV();
  if (U.determinant() < 0) U = -U;
  if (V.determinant() < 0) V = -V;
  Eigen::Matrix3d W;
  W << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  const Eigen::Matrix3d Ra = U * W * V.transpose();
  const Eigen::Matrix3d Rb = U * W.transpose() * V.transpose();
  const Eigen::Vector3d t = U.col(2).normalized();
  return {{Ra, t}, {Ra, -t}, {Rb, t}, {Rb, -t}};
}

// The 8 poses of a calibrated homography A = K^-1 H K = d R + t n^T (Faugeras and
// Lustman 1988, via the SVD A = U diag(d1, d2, d3) V^T): 4 sign choices each for
// d' = d2 and d' = -d2. `rotation_only` is set (and nothing returned) when two singular
// values coincide: then the homography is a pure rotation or the plane is at infinity.
std::vector<Candidate> HomographyCandidates(const Eigen::Matrix3d& A, Eigen::Vector3d* sv,
                                            bool* rotation_only) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(A, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix3d U = svd.matrixU(), V = svd.matrixV();
  const double s = U.determinant() * V.determinant() > 0 ? 1.0 : -1.0;
  const Eigen::Vector3d d = svd.singularValues();
  *sv = d / d[1];
  *rotation_only = !(d[0] / d[1] >= 1.00001 && d[1] / d[2] >= 1.00001);
  if (*rotation_only) return {};
  const double d1 = d[0], d2 = d[1], d3 = d[2];
  const double a1 = std::sqrt((d1 * d1 - d2 * d2) / (d1 * d1 - d3 * d3));
  const double a3 = std::sqrt((d2 * d2 - d3 * d3) / (d1 * d1 - d3 * d3));
  const double e1[4] = {1, 1, -1, -1};
  const double e3[4] = {1, -1, 1, -1};
  const double root = std::sqrt((d1 * d1 - d2 * d2) * (d2 * d2 - d3 * d3));
  std::vector<Candidate> out;
  // d' = d2: R' a rotation about the second axis by theta.
  const double cos_theta = (d2 * d2 + d1 * d3) / ((d1 + d3) * d2);
  for (int k = 0; k < 4; ++k) {
    const double x1 = e1[k] * a1, x3 = e3[k] * a3;
    const double sin_theta = e1[k] * e3[k] * root / ((d1 + d3) * d2);
    Eigen::Matrix3d Rp;
    Rp << cos_theta, 0, -sin_theta, 0, 1, 0, sin_theta, 0, cos_theta;
    const Eigen::Vector3d tp = (d1 - d3) * Eigen::Vector3d(x1, 0, -x3);
    out.push_back({s * U * Rp * V.transpose(), (U * tp).normalized()});
  }
  // d' = -d2: R' a reflection-composed rotation by phi.
  const double cos_phi = (d1 * d3 - d2 * d2) / ((d1 - d3) * d2);
  for (int k = 0; k < 4; ++k) {
    const double x1 = e1[k] * a1, x3 = e3[k] * a3;
    const double sin_phi = e1[k] * e3[k] * root / ((d1 - d3) * d2);
    Eigen::Matrix3d Rp;
    Rp << cos_phi, 0, sin_phi, 0, -1, 0, sin_phi, 0, -cos_phi;
    const Eigen::Vector3d tp = (d1 + d3) * Eigen::Vector3d(x1, 0, x3);
    out.push_back({s * U * Rp * V.transpose(), (U * tp).normalized()});
  }
  return out;
}

struct Evaluation {
  int good = 0;
  double parallax_deg = 0;              // The rank-th largest (or median) over the good points.
  std::vector<Eigen::Vector3d> points;  // Per usable match (NaN unless good).
  std::vector<double> point_parallax;   // Per usable match [deg].
  std::vector<char> good_flag;          // Per usable match.
};

struct Intrinsics {
  double fx, fy, cx, cy;
  Eigen::Vector2d Pixel(const Eigen::Vector3d& p) const {
    return {fx * p.x() / p.z() + cx, fy * p.y() / p.z() + cy};
  }
};

// Triangulates matches `idx` (DLT, normalised coordinates) for cam2_from_cam1 = (R, t)
// and keeps the points in front of both cameras that reproject within 2 sigma in both
// images (ORB-SLAM's CheckRT).
Evaluation Evaluate(const Candidate& c, const Matches& m, const std::vector<int>& idx,
                    const Intrinsics& k, double sigma_px, int parallax_rank) {
  const size_t n = m.px1.size();
  Evaluation e;
  e.points.assign(n, Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN()));
  e.point_parallax.assign(n, 0.0);
  e.good_flag.assign(n, 0);
  const SE3 cam1 = SE3::Identity();
  const SE3 cam2(SO3(c.R), c.t);
  const double bound = 4.0 * sigma_px * sigma_px;
  std::vector<double> parallaxes;
  parallaxes.reserve(idx.size());
  for (int i : idx) {
    const std::optional<Eigen::Vector3d> p = TriangulateDlt(cam1, cam2, m.norm1[i], m.norm2[i]);
    if (!p || !p->allFinite()) continue;
    if ((k.Pixel(*p) - m.px1[i]).squaredNorm() > bound) continue;
    if ((k.Pixel(cam2 * *p) - m.px2[i]).squaredNorm() > bound) continue;
    const double parallax = TriangulationAngle(cam1, cam2, *p) * kRadToDeg;
    e.points[i] = *p;
    e.point_parallax[i] = parallax;
    e.good_flag[i] = 1;
    parallaxes.push_back(parallax);
  }
  e.good = static_cast<int>(parallaxes.size());
  if (!parallaxes.empty()) {
    // The rank-th largest parallax (ORB-SLAM: the 50th), or the median (rank 0).
    const size_t k = parallax_rank > 0 ? parallaxes.size() - 1 - std::min(parallaxes.size() - 1, static_cast<size_t>(parallax_rank))
                                       : parallaxes.size() / 2;
    std::nth_element(parallaxes.begin(), parallaxes.begin() + static_cast<std::ptrdiff_t>(k), parallaxes.end());
    e.parallax_deg = parallaxes[k];
  }
  return e;
}

// Levenberg-Marquardt with a central-difference Jacobian over an N-parameter local
// update `perturb(state, delta)` of `state`; `residuals(state)` returns the stacked
// residuals [px]. Stops after 30 iterations or when the cost no longer decreases.
template <int N, typename State, typename Perturb, typename Residuals>
State LevenbergMarquardt(const State& start, const Perturb& perturb, const Residuals& residuals) {
  using VectorN = Eigen::Matrix<double, N, 1>;
  using MatrixN = Eigen::Matrix<double, N, N>;
  constexpr double kStep = 1e-6;
  State x = start;
  Eigen::VectorXd r = residuals(x);
  double cost = r.squaredNorm();
  double lambda = -1;
  for (int iteration = 0; iteration < 30; ++iteration) {
    Eigen::Matrix<double, Eigen::Dynamic, N> J(r.size(), N);
    for (int p = 0; p < N; ++p) {
      VectorN d = VectorN::Zero();
      d[p] = kStep;
      J.col(p) = (residuals(perturb(x, d)) - residuals(perturb(x, -d))) / (2 * kStep);
    }
    const MatrixN JtJ = J.transpose() * J;
    const VectorN Jtr = J.transpose() * r;
    if (lambda < 0) lambda = 1e-4 * JtJ.diagonal().maxCoeff();
    bool improved = false;
    for (int attempt = 0; attempt < 10 && !improved; ++attempt) {
      MatrixN A = JtJ;
      A.diagonal() += lambda * JtJ.diagonal().cwiseMax(1e-12);
      const VectorN delta = A.ldlt().solve(-Jtr);
      if (!delta.allFinite()) break;
      const State next = perturb(x, delta);
      const Eigen::VectorXd r_next = residuals(next);
      const double next_cost = r_next.squaredNorm();
      if (next_cost < cost) {
        const bool converged = cost - next_cost < 1e-10 * cost || delta.norm() < 1e-12;
        x = next;
        r = r_next;
        cost = next_cost;
        lambda *= 0.3;
        improved = true;
        if (converged) return x;
      } else {
        lambda *= 10;
      }
    }
    if (!improved) break;
  }
  return x;
}

// Rotation vector on the left and a step of t in its tangent plane (|t| stays 1).
Candidate Moved(const Candidate& c, const Eigen::Vector3d& dphi, double da, double db) {
  const Eigen::Vector3d a = c.t.unitOrthogonal(), b = c.t.cross(a);
  return {SO3::Exp(dphi).matrix() * c.R, (c.t + da * a + db * b).normalized()};
}

// Sampson distances [px] of matches `idx` to the epipolar geometry of cam2_from_cam1 =
// (R, t): F = K^-T [t]x R K^-1 on the ideal pixels.
Eigen::VectorXd SampsonResiduals(const Candidate& c, const Matches& m, const std::vector<int>& idx,
                                 const Eigen::Matrix3d& K_inv) {
  const Eigen::Matrix3d F = K_inv.transpose() * Hat(c.t) * c.R * K_inv;
  Eigen::VectorXd r(idx.size());
  for (size_t j = 0; j < idx.size(); ++j) {
    const Eigen::Vector3d p1 = m.px1[idx[j]].homogeneous(), p2 = m.px2[idx[j]].homogeneous();
    const Eigen::Vector3d l2 = F * p1, l1 = F.transpose() * p2;
    const double den = l2.head<2>().squaredNorm() + l1.head<2>().squaredNorm();
    r[j] = den > 0 ? p2.dot(l2) / std::sqrt(den) : 0.0;
  }
  return r;
}

// A pose with the plane that induces the homography: A = R + t w^T in normalised
// coordinates (w = n / d of the plane n^T X = d in frame 1, with |t| = 1).
struct PlanarPose {
  Candidate c;
  Eigen::Vector3d w;
};

// w for a candidate of the calibrated homography A (any scale): the least-squares
// (lambda, w) of lambda A - t w^T = R.
Eigen::Vector3d PlaneOf(const Eigen::Matrix3d& A, const Candidate& c) {
  Eigen::Matrix<double, 9, 4> M = Eigen::Matrix<double, 9, 4>::Zero();
  Eigen::Matrix<double, 9, 1> b;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      M(3 * i + j, 0) = A(i, j);
      M(3 * i + j, 1 + j) = -c.t[i];
      b[3 * i + j] = c.R(i, j);
    }
  }
  const Eigen::Vector4d x = M.colPivHouseholderQr().solve(b);
  return x.tail<3>();
}

// Symmetric transfer errors [px] (4 per match) of the plane-induced homography.
Eigen::VectorXd TransferResiduals(const PlanarPose& p, const Matches& m,
                                  const std::vector<int>& idx, const Eigen::Matrix3d& K,
                                  const Eigen::Matrix3d& K_inv) {
  const Eigen::Matrix3d H = K * (p.c.R + p.c.t * p.w.transpose()) * K_inv;
  const Eigen::Matrix3d H_inv = H.inverse();
  Eigen::VectorXd r(4 * idx.size());
  for (size_t j = 0; j < idx.size(); ++j) {
    const Eigen::Vector2d& x1 = m.px1[idx[j]];
    const Eigen::Vector2d& x2 = m.px2[idx[j]];
    r.segment<2>(4 * j) = (H * x1.homogeneous()).hnormalized() - x2;
    r.segment<2>(4 * j + 2) = (H_inv * x2.homogeneous()).hnormalized() - x1;
  }
  if (!r.allFinite()) r.setConstant(1e6);
  return r;
}

// Refines a pose from the linear H / F estimates, which leave a small-baseline pose a
// few tenths of a degree off (and with parallax of a few degrees that is a depth error
// of several percent): an epipolar pose minimises the Sampson distances (5 DOF), a
// homography pose the symmetric transfer errors of R + t w^T (8 DOF). The matches are
// re-selected around the current estimate in every round (within about 3 sigma, from
// all usable matches), so the gate of the linear model does not bias the result.
Candidate RefinePose(const Candidate& start, const Matches& m, const Eigen::Matrix3d& K,
                     const Eigen::Matrix3d* homography, double sigma_px) {
  const Eigen::Matrix3d K_inv = K.inverse();
  std::vector<int> all(m.px1.size());
  for (size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  std::vector<int> previous;
  if (!homography) {
    const double bound = 9.0 * sigma_px * sigma_px;  // Sampson distance: 1 DOF.
    Candidate c = start;
    const auto perturb = [](const Candidate& x, const Eigen::Matrix<double, 5, 1>& d) {
      return Moved(x, d.head<3>(), d[3], d[4]);
    };
    for (int round = 0; round < 4; ++round) {
      const Eigen::VectorXd r = SampsonResiduals(c, m, all, K_inv);
      std::vector<int> idx;
      for (int i : all)
        if (r[i] * r[i] < bound) idx.push_back(i);
      if (idx.size() < 5 || idx == previous) break;
      c = LevenbergMarquardt<5>(
          c, perturb, [&](const Candidate& x) { return SampsonResiduals(x, m, idx, K_inv); });
      previous = std::move(idx);
    }
    return c;
  }
  // Transfer error per direction ~ 2 sigma^2 chi2(2): 99 % below 18.4 sigma^2.
  const double bound = 18.4 * sigma_px * sigma_px;
  PlanarPose p{start, PlaneOf(K_inv * *homography * K, start)};
  const auto perturb = [](const PlanarPose& x, const Eigen::Matrix<double, 8, 1>& d) {
    return PlanarPose{Moved(x.c, d.head<3>(), d[3], d[4]), x.w + d.tail<3>()};
  };
  for (int round = 0; round < 4; ++round) {
    const Eigen::VectorXd r = TransferResiduals(p, m, all, K, K_inv);
    std::vector<int> idx;
    for (int i : all)
      if (r.segment<2>(4 * i).squaredNorm() < bound &&
          r.segment<2>(4 * i + 2).squaredNorm() < bound)
        idx.push_back(i);
    if (idx.size() < 4 || idx == previous) break;
    p = LevenbergMarquardt<8>(
        p, perturb, [&](const PlanarPose& x) { return TransferResiduals(x, m, idx, K, K_inv); });
    previous = std::move(idx);
  }
  return p.c;
}

}  // namespace

TwoViewModelScore ScoreHomography(const Eigen::Matrix3d& H, const std::vector<Eigen::Vector2d>& x1,
                                  const std::vector<Eigen::Vector2d>& x2, double sigma_px) {
  IM_CHECK(x1.size() == x2.size());
  TwoViewModelScore out;
  out.inlier.assign(x1.size(), 0);
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(H);
  if (!H.allFinite() || !lu.isInvertible()) return out;
  const Eigen::Matrix3d H_inv = lu.inverse();
  const double inv_s2 = 1.0 / (sigma_px * sigma_px);
  const double inf = std::numeric_limits<double>::infinity();
  const auto transfer_chi2 = [&](const Eigen::Matrix3d& M, const Eigen::Vector2d& from,
                                 const Eigen::Vector2d& to) {
    const Eigen::Vector3d v = M * from.homogeneous();
    if (!(std::abs(v.z()) > 1e-12)) return inf;
    return (v.hnormalized() - to).squaredNorm() * inv_s2;
  };
  for (size_t i = 0; i < x1.size(); ++i) {
    bool inside = true;
    Accumulate(transfer_chi2(H, x1[i], x2[i]), kChi2Homography, &out.score, &inside);
    Accumulate(transfer_chi2(H_inv, x2[i], x1[i]), kChi2Homography, &out.score, &inside);
    out.inlier[i] = inside;
    out.inliers += inside;
  }
  return out;
}

TwoViewModelScore ScoreFundamental(const Eigen::Matrix3d& F, const std::vector<Eigen::Vector2d>& x1,
                                   const std::vector<Eigen::Vector2d>& x2, double sigma_px) {
  IM_CHECK(x1.size() == x2.size());
  TwoViewModelScore out;
  out.inlier.assign(x1.size(), 0);
  if (!F.allFinite()) return out;
  const double inv_s2 = 1.0 / (sigma_px * sigma_px);
  const double inf = std::numeric_limits<double>::infinity();
  const auto line_chi2 = [&](const Eigen::Vector3d& line, double residual) {
    const double norm2 = line.x() * line.x() + line.y() * line.y();
    if (!(norm2 > 0)) return inf;
    return residual * residual / norm2 * inv_s2;
  };
  for (size_t i = 0; i < x1.size(); ++i) {
    const Eigen::Vector3d p1 = x1[i].homogeneous(), p2 = x2[i].homogeneous();
    const Eigen::Vector3d line2 = F * p1;              // Epipolar line in image 2.
    const Eigen::Vector3d line1 = F.transpose() * p2;  // Epipolar line in image 1.
    const double residual = p2.dot(line2);             // = p1 . line1.
    bool inside = true;
    Accumulate(line_chi2(line2, residual), kChi2Fundamental, &out.score, &inside);
    Accumulate(line_chi2(line1, residual), kChi2Fundamental, &out.score, &inside);
    out.inlier[i] = inside;
    out.inliers += inside;
  }
  return out;
}

TwoViewInitResult InitializeTwoView(const CameraModel& camera,
                                    const std::vector<Eigen::Vector2d>& pixels1,
                                    const std::vector<Eigen::Vector2d>& pixels2,
                                    const TwoViewInitOptions& options) {
  options.Check();
  if (pixels1.size() != pixels2.size())
    throw InputError(Format("InitializeTwoView: %zu pixels in frame 1 but %zu in frame 2",
                            pixels1.size(), pixels2.size()));
  TwoViewInitResult result;
  result.points_cam1.assign(pixels1.size(),
                            Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN()));
  result.triangulated.assign(pixels1.size(), 0);

  // Undistort: rays with z > 0 become normalised coordinates and ideal pinhole pixels.
  const Intrinsics k{camera.fx(), camera.fy(), camera.cx(), camera.cy()};
  Matches m;
  std::vector<int> input_index;  // Usable match -> input match.
  for (size_t i = 0; i < pixels1.size(); ++i) {
    const Eigen::Vector3d r1 = camera.Unproject(pixels1[i]);
    const Eigen::Vector3d r2 = camera.Unproject(pixels2[i]);
    if (!(r1.z() > 1e-6 && r2.z() > 1e-6) || !r1.allFinite() || !r2.allFinite()) continue;
    m.norm1.push_back(r1.hnormalized());
    m.norm2.push_back(r2.hnormalized());
    m.px1.push_back(k.Pixel(r1));
    m.px2.push_back(k.Pixel(r2));
    input_index.push_back(static_cast<int>(i));
  }
  const int n = static_cast<int>(input_index.size());
  const int needed = std::max(kSampleSize, options.min_triangulated);
  if (n < needed) {
    result.failure = Format("too few matches (%d usable, need %d)", n, needed);
    return result;
  }
  m.T1 = NormalizingTransform(m.px1);
  m.T2 = NormalizingTransform(m.px2);
  m.h1 = Transformed(m.T1, m.px1);
  m.h2 = Transformed(m.T2, m.px2);

  // Both models on the same sets, on two threads (independent, so the same result).
  const std::vector<std::vector<int>> sets = SampleSets(n, options.ransac_iterations, options.seed);
  ModelFit h, f;
  if (options.parallel) {
    std::future<ModelFit> h_future =
        std::async(std::launch::async, [&] { return FitModel(true, m, sets, options); });
    f = FitModel(false, m, sets, options);
    h = h_future.get();
  } else {
    h = FitModel(true, m, sets, options);
    f = FitModel(false, m, sets, options);
  }
  result.score_h = h.valid ? h.score.score : 0.0;
  result.score_f = f.valid ? f.score.score : 0.0;
  const double total = result.score_h + result.score_f;
  if (!(total > 0)) {
    result.failure = "no model: neither a homography nor a fundamental matrix fits the matches";
    return result;
  }
  result.ratio_h = result.score_h / total;
  const bool use_h = result.ratio_h > options.homography_ratio;
  result.model = use_h ? "homography" : "fundamental";
  const ModelFit& fit = use_h ? h : f;
  result.inliers = fit.score.inliers;
  std::vector<int> inliers;
  for (int i = 0; i < n; ++i)
    if (fit.score.inlier[i]) inliers.push_back(i);

  // The candidate poses of the chosen model.
  const Eigen::Matrix3d K = camera.K();
  std::vector<Candidate> candidates;
  if (use_h) {
    Eigen::Vector3d sv;
    bool rotation_only = false;
    candidates = HomographyCandidates(K.inverse() * fit.M * K, &sv, &rotation_only);
    if (rotation_only) {
      result.failure = Format(
          "low parallax: the homography is a pure rotation (singular values %.6f : 1 : %.6f)",
          sv[0], sv[2]);
      return result;
    }
  } else {
    candidates = EssentialCandidates(K.transpose() * fit.M * K);
  }
  std::vector<Evaluation> evaluations;
  evaluations.reserve(candidates.size());
  for (const Candidate& c : candidates)
    evaluations.push_back(Evaluate(c, m, inliers, k, options.sigma_px, options.parallax_rank));
  size_t best = 0;
  for (size_t c = 1; c < evaluations.size(); ++c)
    if (evaluations[c].good > evaluations[best].good) best = c;
  if (options.refine_pose && evaluations[best].good >= 5) {
    const Candidate refined =
        RefinePose(candidates[best], m, K, use_h ? &fit.M : nullptr, options.sigma_px);
    Evaluation refined_evaluation = Evaluate(refined, m, inliers, k, options.sigma_px, options.parallax_rank);
    if (refined_evaluation.good >= evaluations[best].good) {
      candidates[best] = refined;
      evaluations[best] = std::move(refined_evaluation);
    }
  }
  const Evaluation& e = evaluations[best];
  int second = 0, similar = 0;
  for (size_t c = 0; c < evaluations.size(); ++c) {
    if (c != best) second = std::max(second, evaluations[c].good);
    if (evaluations[c].good > options.ambiguity_ratio_f * e.good) ++similar;
  }
  result.parallax_deg = e.parallax_deg;

  // Acceptance: parallax first (it is the cause of most other failures), then support.
  if (e.good == 0) {
    result.failure = Format("no candidate pose triangulates any of the %d %s inliers",
                            result.inliers, result.model.c_str());
    return result;
  }
  if (e.parallax_deg < options.min_parallax_deg) {
    result.failure =
        options.parallax_rank > 0
            ? Format("low parallax %.2f deg (rank %d of %d points by parallax, need %.2f)", e.parallax_deg,
                     options.parallax_rank, e.good, options.min_parallax_deg)
            : Format("low parallax %.2f deg (median of %d points, need %.2f)", e.parallax_deg, e.good,
                     options.min_parallax_deg);
    return result;
  }
  const int min_good =
      use_h
          ? options.min_triangulated
          : std::max(options.min_triangulated,
                     static_cast<int>(std::ceil(options.min_triangulated_ratio * result.inliers)));
  if (e.good < min_good) {
    result.failure = Format("too few triangulated points (%d of %d %s inliers, need %d)", e.good,
                            result.inliers, result.model.c_str(), min_good);
    return result;
  }
  if (use_h && !(second < options.ambiguity_ratio_h * e.good)) {
    result.failure =
        Format("ambiguous homography solutions (best %d, second %d points)", e.good, second);
    return result;
  }
  if (!use_h && similar > 1) {
    result.failure =
        Format("ambiguous essential-matrix solutions (best %d, second %d points)", e.good, second);
    return result;
  }

  result.ok = true;
  const Candidate& c = candidates[best];
  result.cam2_from_cam1 = SE3(SO3(c.R), c.t);
  // The map points: every usable match that triangulates well with the final pose (after
  // refinement more than the linear model's inliers do).
  std::vector<int> usable(n);
  for (int i = 0; i < n; ++i) usable[i] = i;
  const Evaluation points = Evaluate(c, m, usable, k, options.sigma_px, options.parallax_rank);
  for (int i = 0; i < n; ++i) {
    if (!points.good_flag[i]) continue;
    const int in = input_index[i];
    result.points_cam1[in] = points.points[i];
    if (points.point_parallax[i] >= options.min_point_parallax_deg) {
      result.triangulated[in] = 1;
      ++result.num_triangulated;
    }
  }
  return result;
}

TwoViewInitResult InitializeTwoView(const CameraModel& camera,
                                    const std::vector<cv::Point2f>& pixels1,
                                    const std::vector<cv::Point2f>& pixels2,
                                    const TwoViewInitOptions& options) {
  const auto convert = [](const std::vector<cv::Point2f>& in) {
    std::vector<Eigen::Vector2d> out;
    out.reserve(in.size());
    for (const cv::Point2f& p : in) out.emplace_back(p.x, p.y);
    return out;
  };
  return InitializeTwoView(camera, convert(pixels1), convert(pixels2), options);
}

}  // namespace inspectmap
