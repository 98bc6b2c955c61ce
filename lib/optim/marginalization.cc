#include "optim/marginalization.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "optim/pose_manifold.h"

namespace inspectmap {
namespace {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct BlockInfo {
  int ambient = 0, tangent = 0, offset = 0;
  bool drop = false;
};

// The tangent of a kept block relative to its linearisation point.
Eigen::VectorXd BlockDelta(const double* x, const std::vector<double>& x0, int ambient, int tangent) {
  if (ambient == kPoseSize && tangent == kPoseTangentSize)
    return (PoseFromParams(x0.data()).inverse() * PoseFromParams(x)).Log();
  Eigen::VectorXd d(ambient);
  for (int i = 0; i < ambient; ++i) d[i] = x[i] - x0[static_cast<size_t>(i)];
  return d;
}

}  // namespace

int MarginalizationPrior::tangent_size() const {
  int n = 0;
  for (int t : tangent_sizes) n += t;
  return n;
}

bool MarginalizationPrior::Holds(const double* block) const {
  return std::find(blocks.begin(), blocks.end(), block) != blocks.end();
}

std::unique_ptr<MarginalizationPrior> Marginalize(const std::vector<MarginalizationTerm>& terms,
                                                  const std::vector<const double*>& pose_blocks,
                                                  const MarginalizationOptions& options,
                                                  const std::map<const double*, const ceres::Manifold*>& manifold_blocks) {
  std::map<const double*, BlockInfo> info;
  std::vector<double*> order;  // first-seen order, for determinism
  for (const MarginalizationTerm& t : terms) {
    const std::vector<int32_t>& sizes = t.cost->parameter_block_sizes();
    if (sizes.size() != t.blocks.size())
      throw std::invalid_argument("Marginalize: parameter block count does not match the cost");
    for (size_t k = 0; k < t.blocks.size(); ++k) {
      auto [it, inserted] = info.try_emplace(t.blocks[k]);
      if (inserted) {
        it->second.ambient = sizes[k];
        const bool pose = std::find(pose_blocks.begin(), pose_blocks.end(), t.blocks[k]) != pose_blocks.end();
        auto man = manifold_blocks.find(t.blocks[k]);
        it->second.tangent = pose ? kPoseTangentSize
                             : man != manifold_blocks.end() ? man->second->TangentSize()
                                                            : sizes[k];
        order.push_back(t.blocks[k]);
      }
    }
    for (int d : t.drop) info.at(t.blocks.at(static_cast<size_t>(d))).drop = true;
  }
  for (const auto& [block, manifold] : manifold_blocks) {
    auto it = info.find(block);
    if (it != info.end() && !it->second.drop)
      throw std::invalid_argument("Marginalize: a block on a manifold other than SE3 must be dropped");
  }
  // Dropped blocks first, then the kept ones.
  int m = 0, n = 0;
  for (double* b : order)
    if (info[b].drop) info[b].offset = m, m += info[b].tangent;
  std::vector<double*> kept;
  for (double* b : order)
    if (!info[b].drop) info[b].offset = m + n, n += info[b].tangent, kept.push_back(b);
  if (n == 0) return nullptr;

  const int size = m + n;
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(size, size);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(size);
  for (const MarginalizationTerm& t : terms) {
    const int rows = t.cost->num_residuals();
    const std::vector<int32_t>& sizes = t.cost->parameter_block_sizes();
    Eigen::VectorXd r(rows);
    std::vector<RowMatrix> jac(t.blocks.size());
    std::vector<double*> jac_ptr(t.blocks.size());
    std::vector<const double*> params(t.blocks.begin(), t.blocks.end());
    for (size_t k = 0; k < t.blocks.size(); ++k) {
      jac[k].resize(rows, sizes[k]);
      jac_ptr[k] = jac[k].data();
    }
    if (!t.cost->Evaluate(params.data(), r.data(), jac_ptr.data()))
      throw std::invalid_argument("Marginalize: a residual could not be evaluated");
    // Tangent Jacobians (lifted pose Jacobians: the first 6 columns).
    std::vector<Eigen::MatrixXd> jt(t.blocks.size());
    for (size_t k = 0; k < t.blocks.size(); ++k) {
      auto man = manifold_blocks.find(t.blocks[k]);
      if (man == manifold_blocks.end()) {
        jt[k] = jac[k].leftCols(info[t.blocks[k]].tangent);
        continue;
      }
      RowMatrix plus(sizes[k], man->second->TangentSize());
      man->second->PlusJacobian(t.blocks[k], plus.data());
      jt[k] = jac[k] * plus;
    }
    if (t.loss) {
      // Ceres' corrector (ceres/internal/corrector.cc): sqrt(rho') scaling with the
      // second-order term of the kernel only where rho'' > 0 (else plain sqrt(rho') scaling).
      const double sq = r.squaredNorm();
      double rho[3];
      t.loss->Evaluate(sq, rho);
      const double sqrt_rho1 = std::sqrt(std::max(rho[1], 0.0));
      double residual_scaling = sqrt_rho1, alpha_sq_norm = 0.0;
      if (sq > 0.0 && rho[2] > 0.0 && rho[1] > 0.0) {
        const double d = 1.0 + 2.0 * sq * rho[2] / rho[1];
        const double alpha = 1.0 - std::sqrt(std::max(d, 0.0));
        residual_scaling = sqrt_rho1 / (1.0 - alpha);
        alpha_sq_norm = alpha / sq;
      }
      for (auto& J : jt) J = sqrt_rho1 * (J - alpha_sq_norm * r * (r.transpose() * J));
      r *= residual_scaling;
    }
    for (size_t a = 0; a < t.blocks.size(); ++a) {
      const BlockInfo& ia = info[t.blocks[a]];
      g.segment(ia.offset, ia.tangent) += jt[a].transpose() * r;
      for (size_t b = 0; b < t.blocks.size(); ++b) {
        const BlockInfo& ib = info[t.blocks[b]];
        H.block(ia.offset, ib.offset, ia.tangent, ib.tangent) += jt[a].transpose() * jt[b];
      }
    }
  }

  Eigen::MatrixXd H_star;
  Eigen::VectorXd g_star;
  if (m > 0) {
    const Eigen::MatrixXd Hmm = 0.5 * (H.topLeftCorner(m, m) + H.topLeftCorner(m, m).transpose());
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Hmm);
    const Eigen::VectorXd inv = (es.eigenvalues().array() > options.eigenvalue_threshold)
                                    .select(es.eigenvalues().array().inverse(), 0.0);
    const Eigen::MatrixXd Hmm_inv = es.eigenvectors() * inv.asDiagonal() * es.eigenvectors().transpose();
    const Eigen::MatrixXd Hrm = H.bottomLeftCorner(n, m);
    H_star = H.bottomRightCorner(n, n) - Hrm * Hmm_inv * Hrm.transpose();
    g_star = g.tail(n) - Hrm * Hmm_inv * g.head(m);
  } else {
    H_star = H;
    g_star = g;
  }
  H_star = 0.5 * (H_star + H_star.transpose());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(H_star);
  std::vector<int> keep;
  for (int i = 0; i < n; ++i)
    if (es.eigenvalues()[i] > options.eigenvalue_threshold) keep.push_back(i);

  auto prior = std::make_unique<MarginalizationPrior>();
  prior->J.resize(static_cast<int>(keep.size()), n);
  prior->r.resize(static_cast<int>(keep.size()));
  for (size_t k = 0; k < keep.size(); ++k) {
    const double lambda = es.eigenvalues()[keep[k]];
    const Eigen::VectorXd v = es.eigenvectors().col(keep[k]);
    prior->J.row(static_cast<int>(k)) = std::sqrt(lambda) * v.transpose();
    prior->r[static_cast<int>(k)] = v.dot(g_star) / std::sqrt(lambda);
  }
  for (double* b : kept) {
    const BlockInfo& bi = info[b];
    prior->blocks.push_back(b);
    prior->ambient_sizes.push_back(bi.ambient);
    prior->tangent_sizes.push_back(bi.tangent);
    prior->x0.emplace_back(b, b + bi.ambient);
  }
  return prior;
}

MarginalizationCost::MarginalizationCost(std::shared_ptr<const MarginalizationPrior> prior)
    : prior_(std::move(prior)) {
  set_num_residuals(static_cast<int>(prior_->r.size()));
  for (int a : prior_->ambient_sizes) mutable_parameter_block_sizes()->push_back(a);
}

bool MarginalizationCost::Evaluate(double const* const* parameters, double* residuals,
                                   double** jacobians) const {
  const MarginalizationPrior& p = *prior_;
  const int rows = static_cast<int>(p.r.size());
  Eigen::VectorXd dx(p.tangent_size());
  int offset = 0;
  for (size_t k = 0; k < p.blocks.size(); ++k) {
    dx.segment(offset, p.tangent_sizes[k]) =
        BlockDelta(parameters[k], p.x0[k], p.ambient_sizes[k], p.tangent_sizes[k]);
    offset += p.tangent_sizes[k];
  }
  Eigen::Map<Eigen::VectorXd>(residuals, rows) = p.r + p.J * dx;
  if (!jacobians) return true;
  offset = 0;
  for (size_t k = 0; k < p.blocks.size(); ++k) {
    if (jacobians[k]) {
      Eigen::Map<RowMatrix> J(jacobians[k], rows, p.ambient_sizes[k]);
      J.setZero();
      J.leftCols(p.tangent_sizes[k]) = p.J.middleCols(offset, p.tangent_sizes[k]);
    }
    offset += p.tangent_sizes[k];
  }
  return true;
}

}  // namespace inspectmap
